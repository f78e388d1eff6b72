#!/usr/bin/python3
"""Learner and actors on different addresses (127.0.0.1, .2, .3): the actor with the stack's key
trains; the one with another key has its transitions refused and gets no weights."""
import sys
import unittest

import rosgraph
import rospy
import rostest
from e2dc.msg import LearnerStats, QuantileSummary

from e2dc_rostest import Collector, wait_for


class HostsTest(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        rospy.init_node("hosts_test")
        cls.stats = Collector("/learner/stats", LearnerStats, keep=False)
        cls.keyed = Collector("/actor_0/quantiles", QuantileSummary, keep=False)
        cls.other = Collector("/actor_1/quantiles", QuantileSummary)
        ok = wait_for(lambda: cls.stats.last is not None and cls.stats.last.updates > 1500 and
                      cls.keyed.last is not None and cls.keyed.last.policy_version > 1000, 90)
        assert ok, "the keyed actor did not train: %s" % cls.stats.last

    def test_1_each_node_advertises_its_address(self):
        master = rosgraph.Master("/hosts_test")
        for node, host in (("/learner", "127.0.0.1"), ("/actor_0/agent", "127.0.0.2"),
                           ("/actor_0/sim", "127.0.0.2"), ("/actor_1/agent", "127.0.0.3")):
            uri = master.lookupNode(node)
            self.assertIn("//%s:" % host, uri, node)

    def test_2_the_keyed_actor_trains(self):
        s = self.stats.last
        self.assertTrue(s.authenticated)
        self.assertEqual(s.agents, 1, "only the keyed actor is an agent of the learner")
        self.assertLessEqual(abs(s.update_to_data - 1.0), 0.1)
        v = self.keyed.last.policy_version
        self.assertTrue(wait_for(lambda: self.keyed.last.policy_version > v, 30))

    def test_3_the_other_key_gets_nothing_in_and_nothing_out(self):
        self.assertTrue(wait_for(lambda: self.other.count > 100, 30), "actor_1 does not act")
        self.assertGreater(self.stats.last.unauthenticated, 50,
                           "actor_1's transitions were not refused")
        self.assertEqual({m.policy_version for m in self.other.snapshot()}, {0},
                         "actor_1 acted with weights it should never have had")


if __name__ == "__main__":
    rostest.rosrun("e2dc", "hosts", HostsTest, sys.argv)
