#!/usr/bin/python3
"""The whole stack: observations, actions, quantile summaries and transitions flow; the learner's
weights reach every agent; the update-to-data ratio holds within 10%; the nodes advertise
loopback; the simulators publish tf.

Private parameters: namespaces (actor namespaces), candidates (L), quantiles (N), min_updates,
timeout (s), tf (true: check the simulator's tf frame; a .test sets it, else the check is
skipped, saying so).

test_1 reports whether the run finished; the tests that need the finished run are skipped after
its failure instead of failing on its consequences (e2dc_rostest.StackTestCase).
"""
import sys

import numpy as np
import rospy
import rostest
import tf2_ros
from e2dc.msg import Action, LearnerStats, Observation, QuantileSummary, Transition

from e2dc_rostest import Collector, StackTestCase, wait_for


class StackTest(StackTestCase):
    @classmethod
    def setUpClass(cls):
        rospy.init_node("stack_test")
        cls.namespaces = rospy.get_param("~namespaces", ["/actor_0"])
        cls.L = int(rospy.get_param("~candidates", 4))
        cls.N = int(rospy.get_param("~quantiles", 8))
        cls.min_updates = int(rospy.get_param("~min_updates", 800))
        cls.timeout = float(rospy.get_param("~timeout", 90.0))
        cls.check_tf = bool(rospy.get_param("~tf", False))
        cls.obs, cls.act, cls.sums = {}, {}, {}
        for ns in cls.namespaces:
            cls.obs[ns] = Collector(ns + "/observation", Observation, keep=False)
            cls.act[ns] = Collector(ns + "/action", Action, keep=False)
            cls.sums[ns] = Collector(ns + "/quantiles", QuantileSummary)
        cls.transitions = Collector("/learner/transitions", Transition)
        cls.stats = Collector("/learner/stats", LearnerStats, keep=False)
        cls.tf_buffer = tf2_ros.Buffer()
        cls.tf_listener = tf2_ros.TransformListener(cls.tf_buffer)
        # Run until the learner has trained enough and, while this test watched, every agent
        # acted on more than 100 observations and took a weight push (the stack may have been
        # running for a while before this node subscribed).
        def watched(ns):
            sums = cls.sums[ns]
            if min(cls.obs[ns].count, cls.act[ns].count, sums.count) <= 100:
                return False
            with sums.lock:
                first, last = sums.msgs[0].policy_version, sums.last.policy_version
            return last > max(first, 0)

        def done():
            s = cls.stats.last
            if s is None or s.updates < cls.min_updates:
                return False
            return all(watched(ns) for ns in cls.namespaces)
        cls.finished = wait_for(done, cls.timeout)

    def require_run(self):
        self.require("the finished run (%d updates, a push seen at every agent)" % self.min_updates,
                     lambda: self.finished)

    def test_1_run_finished(self):
        s = self.stats.last
        self.assertTrue(self.finished, "no %d updates with weights at every agent in %.0f s (last "
                        "stats: %s)" % (self.min_updates, self.timeout, s))

    def test_2_messages_flow(self):
        self.require_run()
        for ns in self.namespaces:
            self.assertGreater(self.obs[ns].count, 100, ns + ": observations")
            self.assertGreater(self.act[ns].count, 100, ns + ": actions")
            self.assertGreater(self.sums[ns].count, 100, ns + ": quantile summaries")
        agents = {t.agent for t in self.transitions.snapshot()}
        self.assertEqual(agents, set(self.namespaces), "transitions come from every agent")

    def test_3_quantile_summaries(self):
        self.require_run()
        for ns in self.namespaces:
            msgs = self.sums[ns].snapshot()
            self.assertTrue(msgs, ns)
            for m in msgs[-200:]:
                L, N, A = m.candidates, m.summary_quantiles, m.action_dim
                self.assertEqual(L, self.L)
                self.assertEqual(N, self.N)
                self.assertEqual(m.rule, "ucb")
                self.assertEqual(m.risk_level, 0.0)
                self.assertGreater(m.lambda_, 0.0)
                self.assertEqual(len(m.actions), L * A)
                self.assertEqual(len(m.mean), L)
                self.assertEqual(len(m.score), L)
                self.assertEqual(len(m.fractions), N)
                self.assertTrue(np.all(np.diff(m.fractions) > 0))
                values = np.asarray(m.values).reshape(L, N)
                self.assertTrue(np.all(np.diff(values, axis=1) >= -1e-5),
                                "quantiles decrease along a row: %s" % values)
                score = np.asarray(m.score)
                self.assertGreaterEqual(score[m.chosen], score.max() - 1e-6 * max(1, abs(score.max())),
                                        "chosen is not the argmax of the UCB score")
                np.testing.assert_allclose(score, np.asarray(m.mean) + m.lambda_ * np.asarray(m.std),
                                           rtol=1e-4, atol=1e-3)
                np.testing.assert_allclose(m.mean, values.mean(axis=1), rtol=1e-4, atol=1e-3)

    def test_4_weights_reach_agents(self):
        self.require_run()
        for ns in self.namespaces:
            versions = [m.policy_version for m in self.sums[ns].snapshot()]
            self.assertGreater(versions[-1], versions[0], ns + ": the policy version never rose")
            self.assertTrue(all(b >= a for a, b in zip(versions, versions[1:])),
                            ns + ": policy version went down")

    def test_5_update_to_data_ratio(self):
        self.require_run()
        s = self.stats.last
        measured = s.updates / float(s.transitions - s.learning_starts)
        rospy.loginfo("stack_test: %d updates, %d transitions, learning starts %d: "
                      "update-to-data ratio %.4f (target %.2f)", s.updates, s.transitions,
                      s.learning_starts, measured, s.update_to_data_target)
        self.assertAlmostEqual(measured, s.update_to_data, delta=0.02)
        self.assertLessEqual(abs(measured - s.update_to_data_target), 0.1 * s.update_to_data_target)
        # Each reason a transition can be refused, by name, before the total.
        self.assertEqual(s.over_share, 0, "fair_share refused transitions (an agent ran "
                         "share_slack ahead of the slowest live one)")
        self.assertEqual(s.unauthenticated, 0, "transitions without the stack's MAC")
        self.assertEqual(s.refused, 0, "transitions refused for their sizes or values")

    def test_7_nodes_advertise_loopback(self):
        import rosgraph
        master = rosgraph.Master("/stack_test")
        for node in ["/learner"] + [ns + "/agent" for ns in self.namespaces]:
            self.assertIn("//127.0.0.1:", master.lookupNode(node), node)

    def test_6_tf(self):
        if not self.check_tf:
            rospy.logwarn("stack_test: ~tf is false: this simulator's tf is not checked")
            self.skipTest("~tf is false: this simulator's tf is not checked")
        for ns in self.namespaces:
            frame = ns.strip("/") + "/base"
            t = self.tf_buffer.lookup_transform("world", frame, rospy.Time(0), rospy.Duration(5.0))
            self.assertEqual(t.child_frame_id, frame)


if __name__ == "__main__":
    rostest.rosrun("e2dc", "stack_test", StackTest, sys.argv)
