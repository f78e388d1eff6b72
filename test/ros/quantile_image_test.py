#!/usr/bin/python3
"""quantile_image_node.py: images of the requested size and encoding that show the summary sent,
malformed summaries refused with a logged reason (the node lives on), a scalar critic drawn, a
burst of summaries drawn at most ~rate times a second with the newest one last, and absurd sizes
refused at start with exit status 2.

Private parameters: width, height (what the node was given), rate (its ~rate, Hz).
"""
import os
import re
import subprocess
import sys
import time
import unittest

import numpy as np
import rosnode
import rospy
import rostest
from e2dc.msg import QuantileSummary
from sensor_msgs.msg import Image

from e2dc_rostest import Collector, RosoutWatch, delivers, wait_for

NODE = "/quantile_image"
SCRIPT = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "scripts",
                      "quantile_image_node.py")


THROTTLE = 5.0  # s: the node's refusal warning is logwarn_throttle(5.0): one per 5 s at most


def summary(stamp, L=3, N=8, chosen=1, values=None):
    m = QuantileSummary()
    m.header.stamp = stamp
    m.episode, m.step, m.policy_version = 4, 17, 250
    m.candidates, m.action_dim, m.summary_quantiles, m.chosen = L, 1, N, chosen
    m.rule, m.lambda_ = ("ucb", 1.0) if N else ("mean", 0.0)
    m.fractions = [(n + 0.5) / N for n in range(N)]
    m.actions = [0.1 * l for l in range(L)]
    rows = np.array([[10.0 + l + (1.0 + 0.5 * l) * (n - N / 2) for n in range(N)]
                     for l in range(L)]) if N else np.zeros((L, 0))
    m.values = rows.ravel().tolist() if values is None else values
    m.mean = rows.mean(axis=1).tolist() if N else [10.0 + l for l in range(L)]
    m.std = rows.std(axis=1).tolist() if N else [0.0] * L
    m.score = (np.array(m.mean) + m.lambda_ * np.array(m.std)).tolist()
    return m


class QuantileImageTest(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        rospy.init_node("quantile_image_test")
        cls.width = int(rospy.get_param("~width", 320))
        cls.height = int(rospy.get_param("~height", 240))
        cls.rate = float(rospy.get_param("~rate", 2.0))
        cls.rosout = RosoutWatch()
        cls.images = Collector(NODE + "/image", Image)
        cls.arrivals = []  # (wall time, stamp) of each image
        cls.arrival_sub = rospy.Subscriber(NODE + "/image", Image, lambda m: cls.arrivals.append(
            (time.time(), m.header.stamp.to_sec())), queue_size=100)
        cls.pub = rospy.Publisher("/test/quantiles", QuantileSummary, queue_size=100)
        # Each link up before the first message: a message published while a subscriber is still
        # connecting is lost (the node's warnings on /rosout included).
        me = rospy.get_name()
        links = [(me, "/test/quantiles", NODE), (NODE, NODE + "/image", me), (NODE, "/rosout", me)]
        ok = wait_for(lambda: all(delivers(*link) for link in links), 30, period=0.1)
        assert ok, "the image node did not come up: %s" % [
            link for link in links if not delivers(*link)]
        cls.next_stamp = 100

    def stamp(self):
        QuantileImageTest.next_stamp += 1
        return rospy.Time(self.next_stamp)

    def image_of(self, stamp, timeout=20.0):
        def find():
            return [m for m in self.images.snapshot() if m.header.stamp == stamp]
        found = wait_for(find, timeout)
        return found[-1] if found else None

    def assert_picture(self, img):
        self.assertEqual((img.width, img.height), (self.width, self.height))
        self.assertEqual(img.encoding, "rgb8")
        self.assertEqual(img.step, 3 * img.width)
        self.assertEqual(len(img.data), img.step * img.height)
        px = np.frombuffer(img.data, dtype=np.uint8).reshape(img.height, img.width, 3)
        colors = np.unique(px.reshape(-1, 3), axis=0)
        self.assertGreater(len(colors), 20, "a nearly uniform picture")
        self.assertGreater(px.std(), 10.0)
        return px

    def assert_alive(self):
        self.assertTrue(rosnode.rosnode_ping(NODE, max_count=1), NODE + " died")

    def test_1_quantiles_drawn(self):
        s = self.stamp()
        self.pub.publish(summary(s))
        img = self.image_of(s)
        self.assertIsNotNone(img, "no image of the summary")
        px = self.assert_picture(img)
        # The chosen candidate is bold black; the others in colour.
        self.assertGreater(np.sum(px.max(axis=2) < 40), 300)
        saturated = (px.max(axis=2).astype(int) - px.min(axis=2)) > 100
        self.assertGreater(np.sum(saturated), 100)

    def refused_so_far(self, why, timeout=20.0):
        """The node's count in its warning about a refused summary for reason `why`."""
        found = self.rosout.wait(NODE, why, timeout)
        self.assertTrue(found, "no warning: %s in %s" % (why, self.rosout.logs))
        counts = re.findall(r"\((\d+) refused so far\)", found[-1])
        self.assertTrue(counts, found[-1])
        return int(counts[-1])

    def test_2_malformed_refused(self):
        # The node takes summaries through a subscriber queue of one (the newest wins), so two
        # sent close together may reach it as one: each is sent alone, after the one before it
        # was seen refused. Its warning, which names the reason and counts the refusals, is
        # throttled to one per THROTTLE s: the next one is sent only once that has passed since
        # the warning was seen (it was logged no later), so each is seen refused. A malformed
        # summary taken for drawing would be drawn at the next tick (1/rate = 0.5 s) while the
        # test waits out the throttle: ten ticks pass before the next summary.
        bad = [(summary(self.stamp(), values=[1.0] * 5), "values has 5 values, expected 24"),
               (summary(self.stamp(), values=[float("nan")] * 24), "values is not finite"),
               (summary(self.stamp(), chosen=3), "chosen 3 is not below candidates 3")]
        first = None
        for i, (m, why) in enumerate(bad):
            self.pub.publish(m)
            count = self.refused_so_far(why)
            if first is None:
                first = count
            self.assertEqual(count, first + i, "a malformed summary not counted as refused")
            time.sleep(THROTTLE + 0.2)  # the throttle's window, not an event (see above)
        stamps = {m.header.stamp for m, _ in bad}
        self.assertFalse([m for m in self.images.snapshot() if m.header.stamp in stamps],
                         "a malformed summary was drawn")
        self.assert_alive()
        s = self.stamp()
        self.pub.publish(summary(s))
        self.assertIsNotNone(self.image_of(s), "no image after the malformed summaries")
        self.assertFalse([m for m in self.images.snapshot() if m.header.stamp in stamps],
                         "a malformed summary was drawn")

    def test_3_scalar_critic(self):
        s = self.stamp()
        self.pub.publish(summary(s, N=0, chosen=2))
        img = self.image_of(s)
        self.assertIsNotNone(img, "no image of a scalar critic's summary")
        self.assert_picture(img)

    def test_4_rate_bounded(self):
        # The node draws on the ticks of a rospy.Rate(rate): after a stall a Rate runs late ticks
        # at once to catch up, at most 2 periods behind (it resets beyond that), so any k
        # images it publishes need k - 3 periods at least; none come from work queued up. The
        # images are counted, not timed: image j is published after summary i was (i <= j),
        # and received after it was published, so images i..j (one each per tick at most)
        # come from ticks within [sent(i), received(j)], however loaded the machine is.
        sent, stamps = [], []
        for _ in range(50):  # far more than the node's queue of 1: a burst, newest wins
            stamps.append(self.stamp())
            sent.append(time.time())
            self.pub.publish(summary(stamps[-1]))
            time.sleep(0.01)
        last = self.image_of(stamps[-1])
        self.assertIsNotNone(last, "the newest summary of the burst was not drawn")
        # A marker after the burst: once its image is in, any image of the burst drawn after
        # the newest one would be in before it (one connection, in order).
        marker = self.stamp()
        self.pub.publish(summary(marker))
        self.assertIsNotNone(self.image_of(marker), "no image of a summary after the burst")
        index = {st.to_sec(): i for i, st in enumerate(stamps)}
        got = [(t, st) for t, st in list(self.arrivals) if st in index]
        self.assertGreaterEqual(len(got), 1)
        self.assertEqual(got[-1][1], stamps[-1].to_sec(), "the last image is not of the newest")
        self.assertEqual([st for _, st in got], sorted(st for _, st in got),
                         "images of the burst out of order")
        for i in range(len(got)):
            for j in range(i + 1, len(got)):
                span = got[j][0] - sent[index[got[i][1]]]
                self.assertLessEqual(j - i + 1, int(span * self.rate) + 3,
                                     "%d images in %.2f s at ~rate %g: %s" % (
                                         j - i + 1, span, self.rate, got))
        self.assert_alive()

    def test_5_absurd_sizes_refused(self):
        # A node name each: private parameters from _name:=value stay on the parameter server.
        cases = [("_width:=10", "~width 10 pixels is not in [64, 4096]"),
                 ("_height:=100000", "~height 100000 pixels is not in [64, 4096]"),
                 ("_rate:=0", "~rate 0 Hz is not in (0, 60]")]
        for i, (arg, why) in enumerate(cases):
            name = "__name:=quantile_image_bad%d" % i
            p = subprocess.run(["/usr/bin/python3", SCRIPT, name, arg], stdout=subprocess.PIPE,
                               stderr=subprocess.STDOUT, timeout=30)
            out = p.stdout.decode(errors="replace")
            self.assertEqual(p.returncode, 2, out)
            self.assertIn(why, out)
        self.assert_alive()


if __name__ == "__main__":
    rostest.rosrun("e2dc", "quantile_image_test", QuantileImageTest, sys.argv)
