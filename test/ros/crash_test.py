#!/usr/bin/python3
"""kill -9 of each node and recovery: the agent respawns and acts at once on the learner's current
weights, the simulator respawns, a learner killed with SIGKILL
and relaunched with resume continues from its checkpoint, and the agent takes its
lower version. Each test starts from a training stack (StackTestCase.require): one that does not
recover is one failure, and the tests after it are skipped, naming it."""
import os
import shutil
import signal
import subprocess
import sys
import tempfile

import roslib.packages
import rospkg
import rospy
import rostest
from e2dc.msg import LearnerStats, QuantileSummary

from e2dc_rostest import Collector, StackTestCase, pid_of, wait_for


class CrashTest(StackTestCase):
    @classmethod
    def setUpClass(cls):
        rospy.init_node("crash_test")
        cls.dir = tempfile.mkdtemp(prefix="e2dc_crash_")
        cls.ckpt = os.path.join(cls.dir, "learner.ckpt")
        cls.stats = Collector("/learner/stats", LearnerStats, keep=False)
        cls.sums = Collector("/actor_0/quantiles", QuantileSummary)
        cls.proc = None
        cls.start(False)
        ok = wait_for(lambda: cls.stats.last is not None and cls.stats.last.updates > 600 and
                      cls.sums.last is not None and cls.sums.last.policy_version > 300, 60)
        assert ok, "the stack did not train"

    @classmethod
    def tearDownClass(cls):
        if cls.proc:
            cls.proc.send_signal(signal.SIGINT)
            try:
                cls.proc.wait(timeout=30)
            except subprocess.TimeoutExpired:
                cls.proc.kill()
        shutil.rmtree(cls.dir, ignore_errors=True)

    def saved_updates(self):
        """The update count of the newest complete checkpoint on disk (what a learner relaunched
        with resume takes), from e2dc_checkpoint_info; None while there is none."""
        if not os.path.exists(self.ckpt):
            return None
        share = rospkg.RosPack().get_path("e2dc")
        args = [roslib.packages.find_node("e2dc", "e2dc_checkpoint_info")[0]]
        for f in ("config/variants/e2dc.yaml", "config/tasks/cartpole.yaml", "config/ros.yaml",
                  "test/ros/small.yaml"):
            args += ["--config", os.path.join(share, f)]
        out = subprocess.run(args + ["--checkpoint", self.ckpt], stdout=subprocess.PIPE,
                             stderr=subprocess.STDOUT, universal_newlines=True, timeout=60)
        self.assertEqual(out.returncode, 0, out.stdout)
        kv = dict(line.split(" ", 1) for line in out.stdout.splitlines() if " " in line)
        return int(kv["updates"])

    @classmethod
    def start(cls, resume):
        rospy.set_param("/learner/checkpoint", cls.ckpt)
        rospy.set_param("/learner/resume", resume)
        cls.proc = subprocess.Popen(["rosrun", "e2dc", "learner_node", "__name:=learner"])

    def require_training(self):
        """The learner updates and the agent acts on pushed weights, now."""
        def training():
            s, n = self.stats.last, self.sums.count
            if s is None or self.sums.last is None or self.sums.last.policy_version == 0:
                return False
            return wait_for(lambda: self.stats.last.updates > s.updates and
                            self.sums.count > n + 10, 5)
        self.require("a training stack (learner updating, the agent acting on pushed weights)",
                     training, 30)

    def kill9(self, node):
        pid = pid_of(node)
        self.assertTrue(pid, node + " has no pid")
        os.kill(pid, signal.SIGKILL)
        self.assertTrue(wait_for(lambda: pid_of(node) not in (None, pid), 30),
                        node + " did not respawn")

    def test_1_agent(self):
        self.require_training()
        self.kill9("/actor_0/agent")
        n = self.sums.count
        self.assertTrue(wait_for(lambda: self.sums.count > n + 50, 30), "the new agent does not act")
        fresh = self.sums.snapshot()[n:]
        # The restarted agent took the learner's current weights before acting and did no
        # warm-up: not one of its first decisions was random or made with the initial weights.
        self.assertFalse([m for m in fresh if m.random], "the restarted agent redid its warm-up")
        self.assertFalse([m for m in fresh if m.policy_version == 0],
                         "the restarted agent acted on its initial weights")

    def test_2_simulator(self):
        self.require_training()
        self.kill9("/actor_0/sim")
        n = self.sums.count
        self.assertTrue(wait_for(lambda: self.sums.count > n + 50, 30),
                        "the agent does not act on the new simulator")

    def test_3_learner_kill9_and_resume(self):
        self.require_training()
        # Kill when the agent acts on weights newer than the last checkpoint and the next one is
        # far off: then the resumed learner has lost updates for certain (push_every 50,
        # checkpoint_every_updates 400).
        def lost_on_kill():
            s, m = self.stats.last, self.sums.last
            return (s.checkpoint_updates >= 400 and m.policy_version > s.checkpoint_updates and
                    s.updates - s.checkpoint_updates < 300)
        # The stats above are up to a stats period old, and the learner goes on between a look
        # and a kill: they only say when to look closer. The learner is stopped (SIGSTOP: no
        # update, save or push until SIGCONT) and the newest complete checkpoint read from the
        # disk; it is killed only if the agent acts on weights newer than that checkpoint (the
        # agent's version only rises until a learner resumes), else it goes on and the test
        # looks again.
        pid, saved, before = self.proc.pid, None, None
        deadline = rospy.get_time() + 120
        while before is None and rospy.get_time() < deadline:
            self.assertTrue(wait_for(lambda: lost_on_kill(), max(0.0, deadline - rospy.get_time()),
                                     period=0.01),
                            "no moment with the agent past the last checkpoint: %s" %
                            self.stats.last)
            os.kill(pid, signal.SIGSTOP)
            saved = self.saved_updates()
            if saved is not None and self.sums.last.policy_version > saved:
                os.kill(pid, signal.SIGKILL)
                before = self.sums.last.policy_version
            os.kill(pid, signal.SIGCONT)  # a killed process stays dead
        self.assertIsNotNone(before, "no moment with the agent past the newest checkpoint on "
                             "disk (%s): %s" % (saved, self.stats.last))
        self.proc.wait()
        n = self.stats.count
        relaunched = rospy.Time.now()  # decisions stamped later are the relaunched learner's
        self.start(True)
        self.assertTrue(wait_for(lambda: self.stats.count > n and self.stats.last.resumed, 30),
                        "the relaunched learner publishes no stats")
        resumed = self.stats.last.resumed_updates
        rospy.loginfo("crash_test: the agent was at version %d; the learner resumed at %d",
                      before, resumed)
        self.assertEqual(resumed, saved, "it did not resume the newest complete checkpoint")
        self.assertLess(resumed, before, "nothing was lost: the test proves nothing")
        # The agent takes the resumed learner's weights at once, though their version is lower:
        # some decision after the relaunch was made with them (a fast learner pushes past
        # `before` within a tenth of a second, so every decision is looked at, not the latest).
        # Decisions stamped before the relaunch are the old weights', at `before` or below it
        # (the agent's version only rose until then): they are not looked at.
        def took_lower():
            return [m.policy_version for m in self.sums.snapshot()
                    if m.header.stamp > relaunched and m.policy_version < before]
        self.assertTrue(wait_for(took_lower, 30),
                        "the agent refused the resumed learner's weights (not newer)")
        v = took_lower()[0]
        self.assertTrue(wait_for(lambda: self.sums.last.policy_version > v, 30))


if __name__ == "__main__":
    rostest.rosrun("e2dc", "crash", CrashTest, sys.argv)
