#!/usr/bin/python3
"""kill -9 of each node and recovery (issue 13, findings 8 and 9)."""
import os
import shutil
import signal
import subprocess
import sys
import tempfile
import time
import unittest

import rospy
import rostest
from e2dc.msg import LearnerStats, QuantileSummary

from e2dc_rostest import Collector, pid_of, wait_for


class CrashTest(unittest.TestCase):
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

    @classmethod
    def start(cls, resume):
        rospy.set_param("/learner/checkpoint", cls.ckpt)
        rospy.set_param("/learner/resume", resume)
        cls.proc = subprocess.Popen(["rosrun", "e2dc", "learner_node", "__name:=learner"])

    def kill9(self, node):
        pid = pid_of(node)
        self.assertTrue(pid, node + " has no pid")
        os.kill(pid, signal.SIGKILL)
        self.assertTrue(wait_for(lambda: pid_of(node) not in (None, pid), 30),
                        node + " did not respawn")

    def test_1_agent(self):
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
        self.kill9("/actor_0/sim")
        n = self.sums.count
        self.assertTrue(wait_for(lambda: self.sums.count > n + 50, 30),
                        "the agent does not act on the new simulator")

    def test_3_learner_kill9_and_resume(self):
        # Killed between two saves, with the agent's weights newer than the last one: the resumed
        # learner's weights are then older than the agent's.
        self.assertTrue(wait_for(lambda: self.stats.last.checkpoint_updates >= 400 and
                                 self.sums.last.policy_version >=
                                 self.stats.last.checkpoint_updates + 100, 60))
        os.kill(self.proc.pid, signal.SIGKILL)
        self.proc.wait()
        time.sleep(1.0)
        before = self.sums.last.policy_version
        n = self.stats.count
        self.start(True)
        self.assertTrue(wait_for(lambda: self.stats.count > n and self.stats.last.resumed, 30),
                        "the relaunched learner publishes no stats")
        resumed = self.stats.last.resumed_updates
        rospy.loginfo("crash_test: the agent was at version %d; the learner resumed at %d",
                      before, resumed)
        self.assertLess(resumed, before, "nothing was lost: the test proves nothing")
        # The agent takes the resumed learner's weights at once, though their version is lower.
        self.assertTrue(wait_for(lambda: self.sums.last.policy_version < before, 30),
                        "the agent refused the resumed learner's weights (not newer)")
        v = self.sums.last.policy_version
        self.assertTrue(wait_for(lambda: self.sums.last.policy_version > v, 30))


if __name__ == "__main__":
    rostest.rosrun("e2dc", "crash", CrashTest, sys.argv)
