#!/usr/bin/python3
"""The learner killed (SIGINT, as roslaunch and Ctrl-C stop it) and relaunched from its checkpoint
continues from the saved update count with the replay buffer intact, and the agent takes its
weights again. The periodic checkpoints of the first run are checked too."""
import os
import shutil
import signal
import subprocess
import sys
import tempfile
import unittest

import rospy
import rostest
from e2dc.msg import LearnerStats, QuantileSummary

from e2dc_rostest import Collector, wait_for


def read_flat_yaml(path):
    out = {}
    with open(path) as f:
        for line in f:
            line = line.split("#", 1)[0].strip()
            if ":" in line:
                k, v = line.split(":", 1)
                out[k.strip()] = v.strip()
    return out


class ResumeTest(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        rospy.init_node("resume_test")
        cls.dir = tempfile.mkdtemp(prefix="e2dc_resume_")
        cls.ckpt = os.path.join(cls.dir, "learner.ckpt")
        cls.stats = Collector("/learner/stats", LearnerStats)
        cls.sums = Collector("/actor_0/quantiles", QuantileSummary, keep=False)
        cls.proc = None

    @classmethod
    def tearDownClass(cls):
        cls.stop()
        shutil.rmtree(cls.dir, ignore_errors=True)

    @classmethod
    def start(cls, resume):
        rospy.set_param("/learner/checkpoint", cls.ckpt)
        rospy.set_param("/learner/resume", resume)
        cls.proc = subprocess.Popen(["rosrun", "e2dc", "learner_node", "__name:=learner"])

    @classmethod
    def stop(cls):
        if cls.proc is None:
            return 0
        cls.proc.send_signal(signal.SIGINT)
        try:
            rc = cls.proc.wait(timeout=30)
        except subprocess.TimeoutExpired:
            cls.proc.kill()
            rc = cls.proc.wait()
        cls.proc = None
        return rc

    def test_resume(self):
        # First run: train past two periodic checkpoints.
        self.start(False)
        self.assertTrue(wait_for(lambda: self.stats.last is not None and
                                 self.stats.last.checkpoint_updates >= 500, 60),
                        "no checkpoint at 500 updates: %s" % self.stats.last)
        self.assertTrue(os.path.exists(self.ckpt + ".weights"))
        periodic = read_flat_yaml(self.ckpt + ".yaml")
        self.assertEqual(int(periodic["updates"]) % 250, 0)
        self.assertEqual(self.stop(), 0, "the learner did not exit cleanly")
        # The shutdown checkpoint is the one to continue from.
        saved = read_flat_yaml(self.ckpt + ".yaml")
        updates, replay = int(saved["updates"]), int(saved["replay_size"])
        self.assertGreaterEqual(updates, 500)
        self.assertGreater(replay, 500)
        old_version = self.sums.last.policy_version
        self.assertLessEqual(old_version, updates)
        rospy.loginfo("resume_test: saved %d updates, %d transitions; agent at version %d",
                      updates, replay, old_version)

        # Second run, from the checkpoint.
        n = self.stats.count
        self.start(True)
        self.assertTrue(wait_for(lambda: self.stats.count > n and self.stats.last.resumed, 30),
                        "the relaunched learner publishes no stats")
        first = [s for s in self.stats.snapshot()[n:] if s.resumed][0]
        self.assertEqual(first.resumed_updates, updates)
        self.assertEqual(first.resumed_replay_size, replay)
        self.assertGreaterEqual(first.updates, updates)
        self.assertGreaterEqual(first.replay_size, replay)
        # It goes on training and the agent takes the new weights.
        self.assertTrue(wait_for(lambda: self.stats.last.updates >= updates + 300 and
                                 self.sums.last.policy_version > updates, 60),
                        "no progress after resuming: %s, agent version %d" %
                        (self.stats.last, self.sums.last.policy_version))
        s = self.stats.last
        ratio = s.updates / float(s.transitions - s.learning_starts)
        self.assertLessEqual(abs(ratio - 1.0), 0.1, "update-to-data ratio %.3f" % ratio)
        self.assertEqual(self.stop(), 0)


if __name__ == "__main__":
    rostest.rosrun("e2dc", "resume", ResumeTest, sys.argv)
