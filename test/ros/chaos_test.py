#!/usr/bin/python3
"""The chaos soak: train.launch on the cart-pole while its nodes are killed with SIGKILL on a
seeded schedule, the learner several times and once (at least) in the middle of a checkpoint
write, found with inotify. After every fault the stack must heal by itself:
  learner    roslaunch starts it again and it resumes the newest complete checkpoint: update count,
             replay size and transitions exactly the checkpoint's, which is the newest complete
             save (never lower than one seen before the kill), and at most one checkpoint
             period of training old (if the learner updated after the next save was due, that
             save was under way: by the learner's own stamps, not the machine's speed); the
             transitions the crash cost
             are counted in LearnerStats.lost (at least those accepted after the save); the agent
             takes the resumed learner's weights; it saves again;
  agent      respawns, takes the current weights, acts without a warm-up;
  simulator  respawns and starts a new episode (step 0), which the learner does not add to the
             episode it cut off.
At the end: no transition is twice in the replay buffer (e2dc_checkpoint_info on the newest
checkpoint), LearnerStats.resumes equals the learner kills, and the cart-pole has reached its
solve threshold (the mean return of the last 20 training episodes, 950), during the faults or after
them, with at most `budget` (60,000) transitions in its replay.

Private parameters: seed (the schedule), duration (0: the bounded schedule of `make test`; else
seconds of random faults, `make soak`), report (a file for the report), ros_home (the scratch
ROS home of the stack, removed at the end), threshold, budget (transitions), overrides (the
stack's overrides file, for e2dc_checkpoint_info).
"""
import ctypes
import os
import random
import select
import shutil
import signal
import struct
import subprocess
import sys
import threading
import time
import unittest

import roslib.packages
import rospkg
import rospy
import rostest
from e2dc.msg import LearnerStats, QuantileSummary

from e2dc_rostest import RosoutWatch, pid_of, wait_for

LEARNER, AGENT, SIM = "/learner", "/actor_0/agent", "/actor_0/sim"
IN_CREATE, IN_MOVED_TO = 0x100, 0x80


def dead(pid):
    """Gone, or a zombie roslaunch has not reaped yet."""
    try:
        with open("/proc/%d/stat" % pid) as f:
            return f.read().rsplit(")", 1)[1].split()[0] == "Z"
    except OSError:
        return True


class Stats:
    """LearnerStats with the time each arrived; the last one of each learner run."""

    def __init__(self, threshold):
        self.lock = threading.Lock()
        self.last = None
        self.at = 0.0
        self.count = 0
        self.max_return = 0.0
        self.saved_at = 0.0  # when a save was last seen done (a new checkpoint_updates)
        self.threshold = threshold
        self.solved = None  # the first stats whose return reached the threshold
        self.log = []  # every stats message, in arrival order
        self.sub = rospy.Subscriber(LEARNER + "/stats", LearnerStats, self._cb, queue_size=100)

    def _cb(self, m):
        with self.lock:
            if self.last is None or m.checkpoint_updates != self.last.checkpoint_updates:
                self.saved_at = time.time()
            self.last, self.at = m, time.time()
            self.log.append(m)
            self.count += 1
            self.max_return = max(self.max_return, m.recent_return)
            if self.solved is None and m.recent_return >= self.threshold:
                self.solved = m

    def get(self):
        with self.lock:
            return self.last, self.at

    def of_run(self, run_id):
        """The stats of one learner process, oldest first (by the learner's own stamps)."""
        with self.lock:
            return sorted((m for m in self.log if m.run_id == run_id), key=lambda m: m.header.stamp)


class Decisions:
    """The agent's QuantileSummary stream: count, the last, and the ones since a mark."""

    def __init__(self):
        self.lock = threading.Lock()
        self.msgs = []
        self.sub = rospy.Subscriber("/actor_0/quantiles", QuantileSummary, self._cb,
                                    queue_size=1000)

    def _cb(self, m):
        with self.lock:
            self.msgs.append(m)
            if len(self.msgs) > 5000:
                del self.msgs[:2500]
                self.dropped = getattr(self, "dropped", 0) + 2500

    def mark(self):
        with self.lock:
            return getattr(self, "dropped", 0) + len(self.msgs)

    def since(self, mark):
        with self.lock:
            return self.msgs[max(0, mark - getattr(self, "dropped", 0)):]


class Inotify:
    """Linux inotify on one folder through libc (no package needed): file names created or moved
    in, as they happen."""

    def __init__(self, folder):
        self.libc = ctypes.CDLL("libc.so.6", use_errno=True)
        self.fd = self.libc.inotify_init1(os.O_NONBLOCK | os.O_CLOEXEC)
        if self.fd < 0:
            raise OSError(ctypes.get_errno(), "inotify_init1")
        if self.libc.inotify_add_watch(self.fd, folder.encode(), IN_CREATE | IN_MOVED_TO) < 0:
            raise OSError(ctypes.get_errno(), "inotify_add_watch " + folder)

    def wait(self, names, timeout):
        """The first of `names` created or moved into the folder within timeout s, else None."""
        deadline = time.time() + timeout
        while time.time() < deadline:
            ready, _, _ = select.select([self.fd], [], [], max(0.0, deadline - time.time()))
            if not ready:
                continue
            try:
                data = os.read(self.fd, 65536)
            except BlockingIOError:
                continue
            i = 0
            while i + 16 <= len(data):
                _, _, _, n = struct.unpack_from("iIII", data, i)
                name = data[i + 16:i + 16 + n].split(b"\0", 1)[0].decode()
                i += 16 + n
                if name in names:
                    return name
        return None

    def close(self):
        os.close(self.fd)


class ChaosTest(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        rospy.init_node("chaos_test")
        cls.seed = int(rospy.get_param("~seed", 21))
        cls.duration = float(rospy.get_param("~duration", 0))
        cls.report_path = rospy.get_param("~report", "")
        cls.ros_home = rospy.get_param("~ros_home")
        cls.threshold = float(rospy.get_param("~threshold", 950))
        cls.budget = int(rospy.get_param("~budget", 60000))
        cls.period = float(rospy.get_param(LEARNER + "/checkpoint_period"))
        share = rospkg.RosPack().get_path("e2dc")
        cls.info_args = [
            roslib.packages.find_node("e2dc", "e2dc_checkpoint_info")[0],
            "--config", share + "/config/variants/e2dc.yaml",
            "--config", share + "/config/tasks/cartpole.yaml",
            "--config", share + "/config/ros.yaml",
            "--config", rospy.get_param("~overrides")]
        cls.rng = random.Random(cls.seed)
        cls.stats = Stats(cls.threshold)
        cls.decisions = Decisions()
        cls.rosout = RosoutWatch()
        cls.faults = []  # one dict per fault injected, in order
        cls.kills = {"learner": 0}
        cls.t0 = time.time()

    @classmethod
    def tearDownClass(cls):
        # rostest stops the stack after this test, the learner writing its final checkpoint into
        # the scratch ROS home: it is removed once the learner is gone (2 minutes at most).
        pid = pid_of(LEARNER)
        wait = "while kill -0 %d 2>/dev/null && [ $SECONDS -lt 120 ]; do sleep 1; done; " % pid \
            if pid else ""
        subprocess.Popen(["/bin/bash", "-c", wait + "rm -rf '%s'" % cls.ros_home],
                         start_new_session=True, stdout=subprocess.DEVNULL,
                         stderr=subprocess.DEVNULL)

    # ---- helpers

    def info(self, path):
        """e2dc_checkpoint_info's key/value lines for the checkpoint at path."""
        out = subprocess.run(self.info_args + ["--checkpoint", path], stdout=subprocess.PIPE,
                             stderr=subprocess.STDOUT, universal_newlines=True, timeout=120)
        self.assertEqual(out.returncode, 0, out.stdout)
        kv = dict(line.split(" ", 1) for line in out.stdout.splitlines() if " " in line)
        return {k: (int(v) if k not in ("checkpoint", "launch_id") else v) for k, v in kv.items()}

    def kill9(self, node, pid=None, before_kill=None):
        """SIGKILL to node (after before_kill() returns, if given); returns (pid, time) once it is
        dead."""
        pid = pid or pid_of(node)
        self.assertTrue(pid, node + " has no pid")
        if before_kill:
            before_kill()
        os.kill(pid, signal.SIGKILL)
        t = time.time()
        self.assertTrue(wait_for(lambda: dead(pid), 10, 0.005), node + " did not die")
        return pid, t

    def respawned(self, node, pid):
        self.assertTrue(wait_for(lambda: pid_of(node) not in (None, pid), 60),
                        node + " was not started again")

    def acting_again(self, mark, n=30, timeout=60):
        """n decisions since mark, none random and none on version 0 weights."""
        self.assertTrue(wait_for(lambda: len(self.decisions.since(mark)) >= n, timeout),
                        "the agent does not act again")
        fresh = self.decisions.since(mark)
        self.assertFalse([m for m in fresh if m.random], "the agent redid its warm-up")
        self.assertFalse([m for m in fresh if m.policy_version == 0],
                         "the agent acted on its initial weights")
        return fresh

    # ---- the faults

    def newest_checkpoint(self, path):
        """Hard links to the checkpoint and its summary as they are now (a save of the next
        learner renames new files over them, never changes these), for e2dc_checkpoint_info."""
        keep = os.path.join(self.ros_home, "chaos_kept")
        shutil.rmtree(keep, ignore_errors=True)
        os.makedirs(keep)
        copy = os.path.join(keep, os.path.basename(path))
        for ext in ("", ".yaml"):
            if os.path.exists(path + ext):
                os.link(path + ext, copy + ext)
        return copy

    def fault_learner(self, during_write=False):
        before, _ = self.stats.get()
        path = before.checkpoint
        folder, name = os.path.split(path)
        event = None
        if during_write:
            # A moment in the middle of a save, chosen by the schedule: the checkpoint's temporary
            # just created, its companions' (the checkpoint's written, not yet renamed), or the
            # companions renamed while the checkpoint is not (the window checkpoint_set.h names).
            watch = Inotify(folder)
            targets = self.rng.choice([[name + ".tmp"], [name + ".yaml.tmp"],
                                       [name + ".weights", name + ".yaml"]])
            seen = []
            try:
                pid, t_kill = self.kill9(
                    LEARNER, pid_of(LEARNER), lambda: seen.append(watch.wait(set(targets), 30)))
            finally:
                watch.close()
            event = seen[0]
            self.assertTrue(event, "no checkpoint write seen in 30 s")
        else:
            pid, t_kill = self.kill9(LEARNER)
        last, last_at = self.stats.get()  # the learner's last word before it died
        # How long before the kill the last save ended (as the test saw it): for the report.
        since_save = t_kill - self.stats.saved_at
        old_version = self.decisions.since(0)[-1].policy_version  # the agent's weights then
        self.kills["learner"] += 1
        interrupted = [f for f in (name + ".tmp", name + ".weights.tmp", name + ".yaml.tmp")
                       if os.path.exists(os.path.join(folder, f))]
        # The newest complete checkpoint: what must be resumed.
        saved = self.info(self.newest_checkpoint(path))
        self.assertEqual(saved["duplicates"], 0, saved)
        self.assert_saved_on_schedule(last, saved, interrupted, t_kill)
        self.assertGreaterEqual(saved["updates"], before.checkpoint_updates,
                                "the newest checkpoint is older than one saved before")
        self.respawned(LEARNER, pid)
        mark = self.decisions.mark()
        self.assertTrue(wait_for(lambda: self.stats.get()[0].run_id not in
                                 (before.run_id, last.run_id), 60), "no stats of a new learner")
        first, _ = self.stats.get()
        self.assertTrue(first.resumed, "the new learner did not resume")
        self.assertEqual(first.checkpoint, path, "it resumed another checkpoint")
        self.assertEqual(first.resumed_updates, saved["updates"])
        self.assertEqual(first.resumed_replay_size, saved["replay_size"])
        self.assertEqual(first.resumes, last.resumes + 1)
        self.assertTrue(wait_for(lambda: self.stats.get()[0].updates > first.resumed_updates, 60),
                        "the resumed learner does not update")
        updating = time.time()
        for f in interrupted:
            self.assertTrue(self.rosout.wait(LEARNER, "'%s'" % os.path.join(folder, f), 30),
                            "the interrupted save's %s was not removed and named" % f)
        if saved["summary_updates"] != saved["updates"]:  # killed between the renames
            self.assertTrue(self.rosout.wait(LEARNER, "rewrote '%s.yaml'" % path, 30),
                            "the companions were not rewritten from the checkpoint")
        # The agent's transitions reach it: the lost ones are counted, at least those it had
        # accepted after the save, and at most those and what the throttle lets the agent
        # send beyond them (utd_slack) since the learner's last stats message.
        self.assertTrue(wait_for(lambda: self.stats.get()[0].transitions > saved["transitions"]
                                 + 20, 60), "no transitions reach the resumed learner")
        after, _ = self.stats.get()
        lost = after.lost - last.lost
        accepted_then_lost = last.transitions - saved["transitions"]
        rate = max(last.transitions_per_second, 1.0)
        self.assertGreaterEqual(lost, accepted_then_lost,
                                "lost %d, but %d were accepted after the save" %
                                (lost, accepted_then_lost))
        self.assertLessEqual(lost, accepted_then_lost + rate * (t_kill - last_at + 0.5) + 50,
                             "lost %d of %d accepted after the save" % (lost, accepted_then_lost))
        # The agent takes its weights at once, and it saves again before the next fault.
        self.acting_again(mark)
        # The agent takes the resumed learner's weights although their versions are lower than
        # its own: it acts on a version between the two before the learner has caught up (which
        # pushes every push_every = 50 updates; with fewer updates lost than two pushes there may
        # be none in between, and then a version above the agent's old one must come).
        lower = old_version - first.resumed_updates >= 100

        def took():
            return [m for m in self.decisions.since(mark)
                    if (first.resumed_updates <= m.policy_version < old_version if lower
                        else m.policy_version > old_version)]
        self.assertTrue(wait_for(took, 60), "the agent did not take the resumed learner's weights "
                        "(it was at version %d, the learner resumed at %d)" %
                        (old_version, first.resumed_updates))
        self.assertTrue(wait_for(lambda: self.stats.get()[0].checkpoint_updates >
                                 first.resumed_updates, 60), "the resumed learner does not save")
        inside = event is not None and bool(interrupted or
                                            saved["summary_updates"] != saved["updates"])
        self.faults.append({
            "kind": "learner", "during_write": event, "inside": inside, "since_save": since_save,
            "interrupted": interrupted,
            "updates_before": last.updates, "updates_resumed": first.resumed_updates,
            "transitions_lost": lost, "accepted_then_lost": accepted_then_lost,
            "recovered_s": updating - t_kill})
        return inside

    def assert_saved_on_schedule(self, last, saved, interrupted, t_kill):
        """At most one checkpoint period of training is lost: a save starts once
        checkpoint_period has passed since the one before it started and the learner has
        updated since, so if the learner trained after the newest complete save ended plus a
        period, the next save was under way when it was killed (its temporaries left, or the
        companions renamed before the checkpoint). Judged by the learner's own stamps and
        counters, not by how long its saves take on this machine or when the test heard of
        them: the stats it publishes just after finishing a save mark the end, and the ones
        after the due time show whether it updated."""
        run = self.stats.of_run(last.run_id)
        done = [m for m in run if m.checkpoint_updates == saved["updates"]]
        if not done:
            return  # the newest save ended just before the kill, before its stats went out
        due = done[0].header.stamp.to_sec() + self.period  # no later than the due time
        after_due = [m for m in run if m.header.stamp.to_sec() >= due]
        # An update seen by stats stamped a second before the kill: the save it made due has
        # begun writing its temporary by then (a thread started beside training).
        trained = [m for m in after_due if m.updates > after_due[0].updates and
                   m.header.stamp.to_sec() <= t_kill - 1.0]
        if trained:
            self.assertTrue(interrupted or saved["summary_updates"] != saved["updates"],
                            "the learner updated %.1f s after its save at %d updates was due "
                            "(%d -> %d updates) and had not begun another" % (
                                trained[0].header.stamp.to_sec() - due, saved["updates"],
                                after_due[0].updates, trained[-1].updates))

    def fault_agent(self):
        before, _ = self.stats.get()
        pid, t_kill = self.kill9(AGENT)
        self.respawned(AGENT, pid)
        mark = self.decisions.mark()
        self.acting_again(mark)
        self.assertTrue(wait_for(lambda: self.stats.get()[0].updates > before.updates + 50, 60),
                        "the learner does not go on after the agent's restart")
        self.faults.append({"kind": "agent", "recovered_s": time.time() - t_kill})

    def fault_sim(self):
        pid, t_kill = self.kill9(SIM)
        mark = self.decisions.mark()
        self.respawned(SIM, pid)
        fresh = self.acting_again(mark)
        # The new simulator starts a new episode.
        self.assertIn(0, [m.step for m in fresh[:5]], "no episode start after the restart")
        self.faults.append({"kind": "simulator", "recovered_s": time.time() - t_kill})

    def inject(self, kind):
        rospy.loginfo("chaos_test: %.0f s: kill -9 %s", time.time() - self.t0, kind)
        if kind == "learner_write":
            return self.fault_learner(during_write=True)
        getattr(self, "fault_" + kind)()
        return False

    # ---- the soak

    def test_chaos(self):
        self.assertTrue(wait_for(lambda: self.stats.get()[0] is not None and
                                 self.stats.get()[0].checkpoint_updates > 0, 120),
                        "the stack did not train and save: %s" % (self.stats.get()[0],))
        self.assertTrue(self.stats.get()[0].checkpoint.startswith(
            os.path.join(self.ros_home, "e2dc", "checkpoints", "cartpole-e2dc-seed0-")),
            "not the default checkpoint path: %s" % self.stats.get()[0].checkpoint)
        self.assertTrue(os.path.exists(os.path.join(self.ros_home, "e2dc.key")))
        if self.duration > 0:
            # About one fault every 12 s, a third of them the learner's.
            kinds = ["learner", "learner_write", "agent", "agent", "sim", "sim"]
            plan = []
            deadline = self.t0 + self.duration
        else:
            plan = ["learner", "learner", "learner_write", "agent", "agent", "sim", "sim"]
            self.rng.shuffle(plan)
            deadline = None
        caught = 0
        while plan or (deadline and time.time() < deadline):
            kind = plan.pop(0) if plan else self.rng.choice(kinds)
            time.sleep(self.rng.uniform(0.5, 4.0) if deadline is None else self.rng.uniform(3, 15))
            if self.inject(kind):
                caught += 1
            elif kind == "learner_write" and caught == 0 and deadline is None:
                plan.insert(0, kind)  # the kill came after the save's renames: try another save
                self.assertLess(self.kills["learner"], 8, "no kill landed inside a save")
        self.assertGreaterEqual(caught, 1, "no learner kill landed inside a checkpoint write")

        # The run reaches its solve threshold (during the faults or after them) within the
        # budget of transitions in its replay.
        # The budget is in transitions, not time: however slow the machine, the wait goes on as
        # long as the learner takes transitions (the test's time-limit bounds the whole run).
        while self.stats.solved is None and self.stats.get()[0].transitions <= self.budget:
            seen = self.stats.get()[0].transitions
            self.assertTrue(wait_for(lambda: self.stats.solved is not None or
                                     self.stats.get()[0].transitions > seen, 120, 0.25),
                            "no transitions for 120 s at %d: %s" % (seen, self.stats.get()[0]))
        end, _ = self.stats.get()
        solved = self.stats.solved
        self.assertIsNotNone(solved, "return %.1f after %d transitions (budget %d, threshold %.0f)"
                             % (end.recent_return, end.transitions, self.budget, self.threshold))
        self.assertLessEqual(solved.transitions, self.budget)
        self.assertLessEqual(self.stats.max_return, 1000.0 + 1e-6,
                             "an episode longer than the cart-pole's 1000 steps: a cut-off one "
                             "was added to the next")
        self.assertEqual(end.resumes, self.kills["learner"], "resumes counted: %d" % end.resumes)
        # A save after the last fault: nothing in the replay twice.
        saved_at = end.checkpoint_updates
        self.assertTrue(wait_for(lambda: self.stats.get()[0].checkpoint_updates > saved_at, 60))
        final = self.info(end.checkpoint)
        self.assertEqual(final["duplicates"], 0, final)
        self.report(end, final, solved)

    @staticmethod
    def moment(f):
        """Where in a save a learner kill aimed, and where it landed."""
        name = f["during_write"]
        aim = ("as the checkpoint's temporary was created" if name.endswith(".ckpt.tmp") else
               "as the companions' temporaries were written" if name.endswith(".tmp") else
               "between the companions' renames and the checkpoint's")
        left = [n[n.index(".ckpt"):] for n in f["interrupted"]]
        landed = ("before the checkpoint's rename (left *%s)" % ", *".join(left)
                  if f["interrupted"] else
                  "after the companions' renames, before the checkpoint's" if f["inside"] else
                  "after the save (not counted)")
        return "aimed %s, landed %s" % (aim, landed)

    def report(self, end, final, solved):
        by = {}
        for f in self.faults:
            by.setdefault(f["kind"], []).append(f)
        learners = by.get("learner", [])
        moments = {}
        for f in learners:
            if f["during_write"]:
                moments[self.moment(f)] = moments.get(self.moment(f), 0) + 1

        def spread(values, unit=""):
            text = (lambda v: "%.1f" % v) if unit else (lambda v: "%d" % round(v))
            return "%s-%s%s (mean %s)" % (text(min(values)), text(max(values)), unit,
                                          text(sum(values) / len(values)))
        lines = [
            "e2dc chaos soak: seed %d, %.0f s, cart-pole, train.launch with %s" %
            (self.seed, time.time() - self.t0, os.path.basename(self.info_args[-1])),
            "faults injected %d, survived %d: %s" % (
                len(self.faults), len(self.faults),
                ", ".join("%s %d" % (k, len(v)) for k, v in sorted(by.items()))),
            "learner kills inside a checkpoint write: %d of %d tried" % (
                sum(1 for f in learners if f["inside"]),
                sum(1 for f in learners if f["during_write"])),
        ]
        lines += ["  %d x %s" % (n, m) for m, n in sorted(moments.items())]
        if learners:
            lines.append("learner restarts: killed %s after the last save ended (checkpoint_period"
                         " %.0f s); updates lost %s, transitions lost %s (of them accepted after "
                         "the save %s), updating again %s after the kill" % (
                             spread([f["since_save"] for f in learners], " s"), self.period,
                             spread([f["updates_before"] - f["updates_resumed"] for f in learners]),
                             spread([f["transitions_lost"] for f in learners]),
                             spread([f["accepted_then_lost"] for f in learners]),
                             spread([f["recovered_s"] for f in learners], " s")))
        for f in learners if len(learners) <= 10 else []:
            lines.append(
                "  learner at %d updates: resumed at %d (%d updates lost), %d transitions lost "
                "(%d of them accepted after the save), updating again %.1f s after the kill" % (
                    f["updates_before"], f["updates_resumed"],
                    f["updates_before"] - f["updates_resumed"], f["transitions_lost"],
                    f["accepted_then_lost"], f["recovered_s"]))
        for kind in ("agent", "simulator"):
            if kind in by:
                lines.append("%s restarts: acting again %s after the kill" %
                             (kind, spread([f["recovered_s"] for f in by[kind]], " s")))
        lines.append("solved: the mean return of the last 20 episodes first reached %.1f "
                     "(threshold %.0f) at %d transitions in the replay (budget %d); at the end "
                     "%.1f" % (solved.recent_return, self.threshold, solved.transitions,
                               self.budget, end.recent_return))
        lines.append("end: %d updates; %d transitions in the replay, none twice (duplicates %d); "
                     "%d transitions lost in %d restarts (LearnerStats.lost)" % (
                         end.updates, final["replay_size"], final["duplicates"], end.lost,
                         end.resumes))
        text = "\n".join(lines) + "\n"
        rospy.loginfo("chaos_test report:\n%s", text)
        if self.report_path:
            with open(self.report_path, "w") as f:
                f.write(text)


if __name__ == "__main__":
    rostest.rosrun("e2dc", "chaos", ChaosTest, sys.argv)
