#!/usr/bin/python3
"""Runs the README's ROS recipes as the README prints them, the way a new user would: each shell
a plain `bash` with a minimal environment (no ROS variables, no terminal, stdin from /dev/null),
started in the repository, after `make build`.

- "run the stack ... by hand": `train.launch` until the learner has written its checkpoint, then
  Ctrl-C (SIGINT), then `eval.launch` on that checkpoint until its agent acts on the trained
  weights;
- "plug in my own simulator": `train.launch sim:=external ...` in one shell and
  `rosrun e2dc point_mass_sim.py ...` in a second, until the learner has trained on the
  simulator's transitions (rosrun must find exactly one script: no menu, no prompt).

The commands are read from the README's bash blocks under those headings, so the test runs what
the README says. ROS_HOME points at a temporary folder (nothing lands in the user's ~/.ros), and
the recipe's /tmp/cartpole.ckpt is removed before and after. Writes one JUnit testcase per recipe
to DIR/readme_recipes.xml (scripts/test_summary.py counts it), the shells' output to
DIR/readme_recipes/.

    scripts/readme_recipes_test.py [DIR]   (DIR: default build/build/test_results/e2dc)
"""
import glob
import os
import re
import shutil
import signal
import subprocess
import sys
import tempfile
import time
import xml.etree.ElementTree as ET

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
README = os.path.join(ROOT, "README.md")
CHECKPOINT = "/tmp/cartpole.ckpt"  # the path the README's recipe names

# Polls /learner/stats (or an agent's actions) until a condition holds; run in a sourced shell.
WATCH = r'''
import sys, time
import rospy
from e2dc.msg import Action, LearnerStats
what, need, timeout = sys.argv[1], int(sys.argv[2]), float(sys.argv[3])
rospy.init_node("readme_recipes_watch", anonymous=True, disable_signals=True)
deadline = time.time() + timeout
while time.time() < deadline:
    try:
        if what == "updates":
            m = rospy.wait_for_message("/learner/stats", LearnerStats, timeout=5)
            value = m.updates
        else:  # the policy version of /actor_0's actions
            m = rospy.wait_for_message("/actor_0/action", Action, timeout=5)
            value = m.policy_version
    except rospy.ROSException:
        continue
    print("%s %d" % (what, value), flush=True)
    if value >= need:
        sys.exit(0)
sys.exit(1)
'''


def section_blocks(text, heading):
    """The bash blocks of the README section whose heading starts with `heading`."""
    m = re.search(r"^#+ " + re.escape(heading) + r".*?$(.*?)(?=^#+ )", text, re.M | re.S)
    if not m:
        raise RuntimeError("README has no section '%s'" % heading)
    return re.findall(r"```bash\n(.*?)```", m.group(1), re.S)


def commands(block):
    """The block's commands: continuation lines joined, comments after a command kept apart."""
    out, current = [], ""
    for line in block.splitlines():
        current += line.rstrip()
        if current.endswith("\\"):
            current = current[:-1] + " "
            continue
        if current.strip():
            cmd, _, comment = current.partition("  #")
            out.append((cmd.strip(), comment.strip()))
        current = ""
    return out


class Shell:
    """One user's shell: bash with a minimal environment, in its own process group."""

    def __init__(self, name, script, env, logdir):
        self.name = name
        self.log_path = os.path.join(logdir, name + ".log")
        self.log = open(self.log_path, "w")
        self.log.write("$ " + script.replace("\n", "\n$ ") + "\n")
        self.log.flush()
        self.proc = subprocess.Popen(["bash", "--noprofile", "--norc", "-c", script], cwd=ROOT,
                                     env=env, stdin=subprocess.DEVNULL, stdout=self.log,
                                     stderr=subprocess.STDOUT, start_new_session=True)

    def wait(self, timeout):
        try:
            return self.proc.wait(timeout=timeout)
        except subprocess.TimeoutExpired:
            return None

    def interrupt(self, timeout=30):
        """Ctrl-C: SIGINT to the process group, then SIGKILL after timeout s."""
        if self.proc.poll() is None:
            os.killpg(self.proc.pid, signal.SIGINT)
            if self.wait(timeout) is None:
                os.killpg(self.proc.pid, signal.SIGKILL)
                self.proc.wait()
        self.log.close()
        return self.proc.returncode

    def output(self):
        with open(self.log_path, errors="replace") as f:
            return f.read()


def user_env(ros_home):
    return {"HOME": os.environ.get("HOME", "/root"), "USER": os.environ.get("USER", "root"),
            "PATH": "/usr/local/sbin:/usr/local/bin:/usr/sbin:/usr/bin:/sbin:/bin",
            "LANG": "C.UTF-8", "ROS_HOME": ros_home}


def watch(source, what, need, timeout, env, logdir, name):
    script = "%s\n/usr/bin/python3 -c '%s' %s %d %g" % (source, WATCH.replace("'", "'\"'\"'"),
                                                         what, need, timeout)
    sh = Shell(name, script, env, logdir)
    rc = sh.wait(timeout + 30)
    sh.interrupt(5)
    return rc == 0, sh.output()


def remove_checkpoint():
    for path in glob.glob(CHECKPOINT + "*"):
        os.remove(path)


def recipe_by_hand(text, env, logdir):
    blocks = section_blocks(text, "...run the stack and watch it learn")
    block = next(b for b in blocks if "roslaunch e2dc eval.launch" in b)
    cmds = [c for c, _ in commands(block)]
    source, train, evaluate = cmds[0], cmds[1], cmds[2]
    if not source.startswith("source ") or "train.launch" not in train:
        return "unexpected recipe: %s" % cmds
    remove_checkpoint()
    sh = Shell("by_hand_train", source + "\nexec " + train, env, logdir)
    try:
        ok, seen = watch(source, "updates", 200, 120, env, logdir, "by_hand_watch_train")
        if not ok:
            return "train.launch made no 200 updates in 120 s:\n" + sh.output()[-3000:] + seen
        deadline = time.time() + 60
        while not os.path.exists(CHECKPOINT) and time.time() < deadline:
            time.sleep(0.5)  # the learner's first save comes 10 s after its start
        if not os.path.exists(CHECKPOINT):
            return "no checkpoint %s within 60 s:\n%s" % (CHECKPOINT, sh.output()[-3000:])
    finally:
        rc = sh.interrupt()
    if rc != 0:
        return "train.launch exited with %s after Ctrl-C:\n%s" % (rc, sh.output()[-3000:])
    ev = Shell("by_hand_eval", source + "\nexec " + evaluate, env, logdir)
    try:
        ok, seen = watch(source, "version", 1, 90, env, logdir, "by_hand_watch_eval")
        if not ok:
            return "eval.launch's agent did not act on the checkpoint's weights:\n" + \
                ev.output()[-3000:] + seen
    finally:
        ev.interrupt()
        remove_checkpoint()
    return None


def recipe_own_simulator(text, env, logdir):
    block = section_blocks(text, "...plug in my own simulator")[0]
    cmds = commands(block)
    source = cmds[0][0]
    launch = cmds[1][0]
    sim = next(c for c, comment in cmds if "second shell" in comment)
    if not source.startswith("source ") or "sim:=external" not in launch:
        return "unexpected recipe: %s" % cmds
    first = Shell("own_sim_launch", source + "\nexec " + launch, env, logdir)
    second = None
    try:
        # The second shell starts once the first one's stack is up (a user reads its output).
        up, seen = watch(source, "updates", 0, 60, env, logdir, "own_sim_watch_up")
        if not up:
            return "train.launch sim:=external published no stats in 60 s:\n" + \
                first.output()[-3000:] + seen
        second = Shell("own_sim_rosrun", source + "\n" + sim, env, logdir)
        ok, seen = watch(source, "updates", 300, 120, env, logdir, "own_sim_watch_train")
        if second.proc.poll() is not None:
            return "rosrun exited with %s:\n%s" % (second.proc.returncode, second.output()[-3000:])
        if "non-unique executable" in second.output():
            return "rosrun found more than one point_mass_sim.py:\n" + second.output()[-3000:]
        if not ok:
            return "the learner made no 300 updates on the simulator's transitions in 120 s:\n" + \
                first.output()[-2000:] + second.output()[-2000:] + seen
    finally:
        if second is not None:
            second.interrupt()
        first.interrupt()
    return None


def main():
    out = sys.argv[1] if len(sys.argv) > 1 else os.path.join(ROOT, "build", "build",
                                                             "test_results", "e2dc")
    logdir = os.path.join(out, "readme_recipes")
    shutil.rmtree(logdir, ignore_errors=True)
    os.makedirs(logdir)
    with open(README) as f:
        text = f.read()
    suite = ET.Element("testsuite", name="readme_recipes")
    failed = 0
    for name, recipe in (("run_the_stack_by_hand", recipe_by_hand),
                         ("plug_in_my_own_simulator", recipe_own_simulator)):
        ros_home = tempfile.mkdtemp(prefix="e2dc_recipes_")
        t0 = time.time()
        try:
            why = recipe(text, user_env(ros_home), logdir)
        except Exception as exc:  # a broken README or test is a failure, named
            why = "%s: %s" % (type(exc).__name__, exc)
        finally:
            shutil.rmtree(ros_home, ignore_errors=True)
        seconds = time.time() - t0
        case = ET.SubElement(suite, "testcase", classname="readme_recipes", name=name,
                             time="%.1f" % seconds)
        if why:
            failed += 1
            ET.SubElement(case, "failure", message=why.splitlines()[0]).text = why
        print("readme_recipes_test: %s %s (%.0f s)" % (name, "FAILED: " + why if why else "passed",
                                                      seconds), flush=True)
    suite.set("tests", "2")
    suite.set("failures", str(failed))
    ET.ElementTree(suite).write(os.path.join(out, "readme_recipes.xml"), encoding="utf-8",
                                xml_declaration=True)
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
