#!/usr/bin/python3
"""learner_node does not lose a run silently: started with resume false over an existing
checkpoint it refuses to start (exit status 1, naming the file and overwrite), and when its final
checkpoint cannot be written after SIGINT (the directory removed while it ran; permission bits
would not stop root) it logs the error and exits with status 2, not 0."""
import os
import shutil
import signal
import subprocess
import sys
import tempfile
import unittest

import rospy
import rostest
from e2dc.msg import LearnerStats

from e2dc_rostest import Collector, wait_for


class CheckpointFailureTest(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        rospy.init_node("checkpoint_failure_test")
        cls.dir = tempfile.mkdtemp(prefix="e2dc_ckpt_failure_")
        cls.stats = Collector("/learner/stats", LearnerStats)

    @classmethod
    def tearDownClass(cls):
        shutil.rmtree(cls.dir, ignore_errors=True)

    def learner(self, ckpt, resume=False):
        rospy.set_param("/learner/checkpoint", ckpt)
        rospy.set_param("/learner/resume", resume)
        rospy.set_param("/learner/overwrite", False)
        return subprocess.Popen(["rosrun", "e2dc", "learner_node", "__name:=learner"],
                                stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                                universal_newlines=True)

    def finish(self, proc, interrupt):
        if interrupt:
            proc.send_signal(signal.SIGINT)
        try:
            out, err = proc.communicate(timeout=30)
        except subprocess.TimeoutExpired:
            proc.kill()
            out, err = proc.communicate()
        return proc.returncode, out + err

    def test_refuses_to_replace_an_existing_checkpoint(self):
        ckpt = os.path.join(self.dir, "old.ckpt")
        with open(ckpt, "w") as f:
            f.write("a previous run's checkpoint")
        rc, log = self.finish(self.learner(ckpt), interrupt=False)
        self.assertEqual(rc, 1, log)
        self.assertIn("already exists", log)
        self.assertIn("overwrite", log)
        with open(ckpt) as f:
            self.assertEqual(f.read(), "a previous run's checkpoint")

    def test_a_failed_final_save_is_a_failed_exit(self):
        sub = os.path.join(self.dir, "gone")
        os.mkdir(sub)
        ckpt = os.path.join(sub, "learner.ckpt")
        n = self.stats.count
        proc = self.learner(ckpt)
        up = wait_for(lambda: self.stats.count > n or proc.poll() is not None, 30)
        self.assertTrue(up and proc.poll() is None, "the learner did not start")
        shutil.rmtree(sub)
        rc, log = self.finish(proc, interrupt=True)
        self.assertEqual(rc, 2, log)
        self.assertIn("final checkpoint not written", log)
        self.assertIn(ckpt, log)


if __name__ == "__main__":
    rostest.rosrun("e2dc", "checkpoint_failure", CheckpointFailureTest, sys.argv)
