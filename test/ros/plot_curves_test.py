#!/usr/bin/python3
"""plot_curves.py: PNGs from trainer CSVs (seeds grouped by label, each --x) and from a bag of
/learner/stats (with --losses); bad input (missing columns, empty files, a bag without the topic,
a wrong output name) exits 2 with a line naming the problem."""
import os
import shutil
import subprocess
import sys
import tempfile
import unittest

import rosbag
import rospy
import rostest
from e2dc.msg import LearnerStats

SCRIPT = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "scripts",
                      "plot_curves.py")
HEADER = "steps,updates,eval_mean,eval_std,eval_min,eval_max,eval_length,wall_s\n"
PNG_MAGIC = b"\x89PNG\r\n\x1a\n"


class PlotCurvesTest(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.dir = tempfile.mkdtemp(prefix="e2dc_plot_curves_")
        for variant, scale in (("sac", 1.0), ("e2dc", 1.5)):
            os.makedirs(cls.path(variant))
            for seed in (0, 1):
                rows = ["%d,%d,%g,%g,%g,%g,200,%g\n" % (s, max(0, s - 500), scale * s / 10 + seed,
                                                       3.0, scale * s / 10 - 5, scale * s / 10 + 5,
                                                       0.01 * s + seed)
                        for s in range(500, 5001, 500)]
                rows.append(rows[-1])  # a resumed run repeats its last row
                cls.write(os.path.join(variant, "seed%d.csv" % seed), HEADER + "".join(rows))
        cls.write("empty.csv", "")
        cls.write("header_only.csv", HEADER)
        cls.write("no_eval.csv", "steps,updates,wall_s\n500,0,1.0\n")
        cls.write("text.csv", HEADER + "500,0,abc,1,0,0,200,1\n")
        cls.write("fake.bag", "not a bag\n")
        with rosbag.Bag(cls.path("stats.bag"), "w") as bag:
            for i in range(40):
                m = LearnerStats()
                m.header.stamp = rospy.Time(1000 + i)
                m.transitions, m.updates, m.episodes = 250 * i, max(0, 250 * i - 1000), i // 4
                m.recent_return = 10.0 + 2.0 * i if m.episodes else 0.0
                m.critic1_loss, m.critic2_loss, m.alpha = 1.0 / (1 + i), 1.2 / (1 + i), 0.1
                bag.write("/learner/stats", m, m.header.stamp)
        with rosbag.Bag(cls.path("other.bag"), "w") as bag:
            bag.write("/other/stats", LearnerStats(), rospy.Time(1))

    @classmethod
    def tearDownClass(cls):
        shutil.rmtree(cls.dir, ignore_errors=True)

    @classmethod
    def path(cls, *parts):
        return os.path.join(cls.dir, *parts)

    @classmethod
    def write(cls, name, text):
        with open(cls.path(name), "w") as f:
            f.write(text)

    def plot(self, *args):
        p = subprocess.run(["/usr/bin/python3", SCRIPT] + [str(a) for a in args],
                           stdout=subprocess.PIPE, stderr=subprocess.STDOUT, timeout=60)
        return p.returncode, p.stdout.decode(errors="replace")

    def assert_png(self, out, min_size=5000):
        self.assertTrue(os.path.exists(out), out)
        self.assertGreater(os.path.getsize(out), min_size)
        with open(out, "rb") as f:
            self.assertEqual(f.read(8), PNG_MAGIC)

    def test_1_csvs(self):
        runs = [self.path(v, "seed%d.csv" % s) for v in ("sac", "e2dc") for s in (0, 1)]
        for x in ("steps", "updates", "wall_s"):
            out = self.path("curves_%s.png" % x)
            rc, text = self.plot(out, *runs, "--x", x, "--title", "test")
            self.assertEqual(rc, 0, text)
            self.assertIn("4 CSV(s), 2 label(s)", text)
            self.assert_png(out)
        out = self.path("labelled.png")
        rc, text = self.plot(out, runs[0], runs[2], "--label", "a", "--label", "b")
        self.assertEqual(rc, 0, text)
        self.assertIn("2 CSV(s), 2 label(s)", text)
        self.assert_png(out)

    def test_2_bag(self):
        for extra in ([], ["--losses", "--x", "updates"]):
            out = self.path("bag%d.png" % len(extra))
            rc, text = self.plot(out, self.path("stats.bag"), *extra)
            self.assertEqual(rc, 0, text)
            self.assertIn("1 bag(s), /learner/stats", text)
            self.assert_png(out)

    def test_3_bad_input(self):
        out = self.path("bad.png")
        good = self.path("sac", "seed0.csv")
        cases = [
            ([self.path("empty.csv")], "empty.csv: empty file"),
            ([self.path("header_only.csv")], "header_only.csv: no data rows"),
            ([self.path("no_eval.csv")], "no_eval.csv: missing column(s) eval_mean, eval_std"),
            ([self.path("no_eval.csv"), "--x", "updates"], "missing column(s) eval_mean"),
            ([self.path("text.csv")], "text.csv: line 2: not a number"),
            ([self.path("missing.csv")], "missing.csv: no such file"),
            ([self.path("fake.bag")], "fake.bag: not a rosbag"),
            ([self.path("other.bag")], "no topic /learner/stats in the bag (topics: /other/stats)"),
            ([self.path("stats.bag"), "--topic", "/nope"], "no topic /nope in the bag"),
            ([good, self.path("stats.bag")], "both CSVs and bags given"),
            ([good, "--losses"], "--losses needs bags"),
            ([good, good, "--label", "a", "--label", "b", "--label", "c"], "3 labels for 2 inputs"),
        ]
        for args, why in cases:
            rc, text = self.plot(out, *args)
            self.assertEqual(rc, 2, "%s: %s" % (args, text))
            self.assertIn("plot_curves.py: error: ", text)
            self.assertIn(why, text, args)
            self.assertFalse(os.path.exists(out), args)
        rc, text = self.plot(self.path("curves.jpg"), good)
        self.assertEqual(rc, 2, text)
        self.assertIn("the output must be a .png file", text)
        rc, text = self.plot(self.path("no_dir", "curves.png"), good)
        self.assertEqual(rc, 2, text)
        self.assertIn("no such folder for the output", text)


if __name__ == "__main__":
    rostest.rosrun("e2dc", "plot_curves_test", PlotCurvesTest, sys.argv)
