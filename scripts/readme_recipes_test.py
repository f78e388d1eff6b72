#!/usr/bin/python3
"""Runs the README's ROS recipes as the README prints them, the way a new user would: each shell
a plain `bash` with a minimal environment (no ROS variables, no terminal, stdin from /dev/null),
started in the repository, after `make build`.

- "run the stack ... by hand": `train.launch` until the learner has written its checkpoint, then
  Ctrl-C (SIGINT), then `eval.launch` on that checkpoint until its agent acts on the trained
  weights;
- "plug in my own simulator": `train.launch sim:=external ...` in one shell and
  `rosrun e2dc point_mass_sim.py ...` in a second, until the learner has trained on the
  simulator's transitions (rosrun must find exactly one script: no menu, no prompt); once with
  the default address and once with `ROS_IP=127.0.0.2` and `ROS_MASTER_URI` on it exported in
  both shells (as for actors on other hosts).

While each stack runs, every socket that any process of the user's shells listens on (the
master, roslaunch, rosout, the nodes, the simulator) must be on the shells' ROS address
(127.0.0.1 by default, from the workspace's setup.sh), never on every interface.

The commands are read from the README's bash blocks under those headings, so the test runs what
the README says. ROS_HOME points at a temporary folder (nothing lands in the user's ~/.ros), and
the recipe's /tmp/cartpole.ckpt is removed before and after. Writes one JUnit testcase per recipe
to DIR/readme_recipes.xml (scripts/test_summary.py counts it), the shells' output to
DIR/readme_recipes/.

    scripts/readme_recipes_test.py [DIR]   (DIR: default build/.ws/build/test_results/e2dc)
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
sys.path.insert(0, os.path.join(ROOT, "test", "ros"))
from proc_sockets import (command, descendants, listening_sockets, same_address,  # noqa: E402
                          socket_inodes)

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


def user_env(ros_home, ros_ip=None):
    env = {"HOME": os.environ.get("HOME", "/root"), "USER": os.environ.get("USER", "root"),
           "PATH": "/usr/local/sbin:/usr/local/bin:/usr/sbin:/usr/bin:/sbin:/bin",
           "LANG": "C.UTF-8", "ROS_HOME": ros_home}
    if ros_ip:  # and the master there: Debian's profile names localhost, which is 127.0.0.1
        env["ROS_IP"] = ros_ip
        env["ROS_MASTER_URI"] = "http://%s:11311" % ros_ip
    return env


def misplaced_sockets(shells, address):
    """A line for each socket of the shells' processes that listens elsewhere than `address`."""
    sockets = listening_sockets()
    bad, seen = [], 0
    for sh in shells:
        for pid in descendants(sh.proc.pid):
            for proto, host, port in (sockets[i] for i in socket_inodes(pid) if i in sockets):
                seen += 1
                if not same_address(host, address):
                    bad.append("%s (pid %d, %s shell): %s %s:%d" % (command(pid), pid, sh.name,
                                                                    proto, host, port))
    if seen == 0:
        bad.append("no listening socket found in the shells' processes")
    return bad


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
    sh = Shell("by_hand_train", source + "\n" + train, env, logdir)
    try:
        ok, seen = watch(source, "updates", 200, 120, env, logdir, "by_hand_watch_train")
        if not ok:
            return "train.launch made no 200 updates in 120 s:\n" + sh.output()[-3000:] + seen
        deadline = time.time() + 60
        while not os.path.exists(CHECKPOINT) and time.time() < deadline:
            time.sleep(0.5)  # the learner's first save comes 10 s after its start
        if not os.path.exists(CHECKPOINT):
            return "no checkpoint %s within 60 s:\n%s" % (CHECKPOINT, sh.output()[-3000:])
        bad = misplaced_sockets([sh], "127.0.0.1")
        if bad:
            return "sockets not on 127.0.0.1:\n  " + "\n  ".join(bad)
    finally:
        rc = sh.interrupt()
    if rc != 0:
        return "train.launch exited with %s after Ctrl-C:\n%s" % (rc, sh.output()[-3000:])
    ev = Shell("by_hand_eval", source + "\n" + evaluate, env, logdir)
    try:
        ok, seen = watch(source, "version", 1, 90, env, logdir, "by_hand_watch_eval")
        if not ok:
            return "eval.launch's agent did not act on the checkpoint's weights:\n" + \
                ev.output()[-3000:] + seen
    finally:
        ev.interrupt()
        remove_checkpoint()
    return None


def recipe_own_simulator(text, env, logdir, address="127.0.0.1", tag="own_sim"):
    block = section_blocks(text, "...plug in my own simulator")[0]
    cmds = commands(block)
    source = cmds[0][0]
    launch = cmds[1][0]
    sim = next(c for c, comment in cmds if "second shell" in comment)
    if not source.startswith("source ") or "sim:=external" not in launch:
        return "unexpected recipe: %s" % cmds
    first = Shell(tag + "_launch", source + "\n" + launch, env, logdir)
    second = None
    try:
        # The second shell starts once the first one's stack is up (a user reads its output).
        up, seen = watch(source, "updates", 0, 60, env, logdir, tag + "_watch_up")
        if not up:
            return "train.launch sim:=external published no stats in 60 s:\n" + \
                first.output()[-3000:] + seen
        second = Shell(tag + "_rosrun", source + "\n" + sim, env, logdir)
        ok, seen = watch(source, "updates", 300, 120, env, logdir, tag + "_watch_train")
        if second.proc.poll() is not None:
            return "rosrun exited with %s:\n%s" % (second.proc.returncode, second.output()[-3000:])
        if "non-unique executable" in second.output():
            return "rosrun found more than one point_mass_sim.py:\n" + second.output()[-3000:]
        if not ok:
            return "the learner made no 300 updates on the simulator's transitions in 120 s:\n" + \
                first.output()[-2000:] + second.output()[-2000:] + seen
        bad = misplaced_sockets([first, second], address)
        if bad:
            return "sockets not on %s:\n  %s" % (address, "\n  ".join(bad))
    finally:
        if second is not None:
            second.interrupt()
        first.interrupt()
    return None


def main():
    out = sys.argv[1] if len(sys.argv) > 1 else os.path.join(ROOT, "build", ".ws", "build",
                                                             "test_results", "e2dc")
    logdir = os.path.join(out, "readme_recipes")
    shutil.rmtree(logdir, ignore_errors=True)
    os.makedirs(logdir)
    with open(README) as f:
        text = f.read()
    suite = ET.Element("testsuite", name="readme_recipes")
    failed = 0
    other = "127.0.0.2"  # a second address on the loopback interface: an address of its own
    recipes = (
        ("run_the_stack_by_hand", None,
         lambda env: recipe_by_hand(text, env, logdir)),
        ("plug_in_my_own_simulator", None,
         lambda env: recipe_own_simulator(text, env, logdir)),
        ("plug_in_my_own_simulator_ros_ip_" + other.replace(".", "_"), other,
         lambda env: recipe_own_simulator(text, env, logdir, other, "own_sim_ros_ip")))
    for name, ros_ip, recipe in recipes:
        ros_home = tempfile.mkdtemp(prefix="e2dc_recipes_")
        t0 = time.time()
        try:
            why = recipe(user_env(ros_home, ros_ip))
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
    suite.set("tests", str(len(recipes)))
    suite.set("failures", str(failed))
    ET.ElementTree(suite).write(os.path.join(out, "readme_recipes.xml"), encoding="utf-8",
                                xml_declaration=True)
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
