#!/usr/bin/python3
"""Trust nothing on the graph: what a hostile node cannot do to the stack. Each test starts from a
training stack (StackTestCase.require) and compares with what it found there (the agents the
learner knows, its counters), so a test does not depend on what the ones before it left."""
import os
import sys
import threading
import time

import rospy
import rostest
from e2dc.msg import LearnerStats, Progress, QuantileSummary, Transition
from e2dc.srv import GetWeights, SetWeights, SetWeightsRequest, SetWeightsResponse

from e2dc_rostest import (Collector, RosoutWatch, StackTestCase, default_key_file, read_key,
                          sign_transition, wait_for)

AGENT = "/actor_0"
KEY_FILE = default_key_file()


def as_push(w, **changes):
    """A SetWeights request with the weights of a GetWeights answer, fields changed as given."""
    req = SetWeightsRequest(version=w.version, run_id=w.run_id, names=w.names, rows=w.rows,
                            cols=w.cols, offsets=w.offsets, data=w.data, mac=w.mac)
    for k, v in changes.items():
        setattr(req, k, v)
    return req


def transition(agent, seq, stamp=None):
    t = Transition(agent=agent, seq=seq, episode=0, step=seq, observation=[0.0, 0.01, 0.0, 0.0],
                   action=[0.1], reward=1.0, next_observation=[0.0, 0.02, 0.0, 0.0])
    t.header.stamp = stamp or rospy.Time.now()
    return t


class SecurityTest(StackTestCase):
    @classmethod
    def setUpClass(cls):
        rospy.init_node("security_test")
        cls.key = read_key(KEY_FILE)
        cls.rosout = RosoutWatch()
        cls.sums = Collector(AGENT + "/quantiles", QuantileSummary, keep=False)
        cls.stats = Collector("/learner/stats", LearnerStats, keep=False)
        cls.tr_pub = rospy.Publisher("/learner/transitions", Transition, queue_size=1000)
        cls.get_weights = rospy.ServiceProxy("/learner/get_weights", GetWeights)
        cls.set_weights = rospy.ServiceProxy(AGENT + "/set_weights", SetWeights)
        rospy.wait_for_service("/learner/get_weights", timeout=30)
        rospy.wait_for_service(AGENT + "/set_weights", timeout=30)
        ok = wait_for(lambda: cls.tr_pub.get_num_connections() > 0 and cls.stats.last is not None
                      and cls.stats.last.updates > 300 and cls.sums.last is not None
                      and cls.sums.last.policy_version > 0, 60)
        assert ok, "the stack did not start training"
        assert cls.stats.last.authenticated, "the learner runs without its key"

    def version(self):
        return self.sums.last.policy_version

    def setUp(self):
        v = self.version()
        self.require("a training stack (the agent taking new weights)",
                     lambda: self.version() > v, 30)

    def stats_window(self, seconds):
        """The distinct LearnerStats messages published over the next `seconds`."""
        seen, deadline = [], time.time() + seconds
        while time.time() < deadline:
            m = self.stats.last
            if not seen or m.header.stamp != seen[-1].header.stamp:
                seen.append(m)
            time.sleep(0.05)
        return seen

    def update_rate(self, seconds):
        a = self.stats.last
        time.sleep(seconds)
        b = self.stats.last
        return (b.updates - a.updates) / (b.header.stamp - a.header.stamp).to_sec()

    def test_1_forged_and_replayed_pushes_are_refused(self):
        old = self.get_weights()
        self.assertTrue(old.available)
        self.assertEqual(len(old.mac), 32)
        # Wait until the agent has moved past these weights, then replay them: not newer.
        self.assertTrue(wait_for(lambda: self.version() > old.version, 30))
        res = self.set_weights(as_push(old))
        self.assertFalse(res.accepted, "a replayed push was taken")
        self.assertIn("not newer", res.reason)
        for name, forged in (("a huge version", as_push(old, version=10 ** 15)),
                             ("the largest version", as_push(old, version=2 ** 64 - 1)),
                             ("another run id", as_push(old, run_id=old.run_id + 1)),
                             ("no mac", as_push(old, version=10 ** 15, mac=b"")),
                             ("changed data", as_push(old, data=[0.0] * len(old.data)))):
            res = self.set_weights(forged)
            self.assertFalse(res.accepted, name + " was taken")
            self.assertTrue(res.reason, name + ": no reason")
        self.assertTrue(self.rosout.wait(AGENT + "/agent", "not signed with this stack's key"))
        # The forgeries locked nothing: the learner's real pushes still arrive.
        v = self.version()
        self.assertLess(v, 10 ** 15)
        self.assertTrue(wait_for(lambda: self.version() > v, 30), "real pushes stopped")

    def test_2_unsigned_transitions_from_300_names_cost_nothing(self):
        before = self.stats.last
        for i in range(300):
            self.tr_pub.publish(transition("/bogus_%d" % i, 1))
        self.assertTrue(wait_for(lambda: self.stats.last.unauthenticated >=
                                 before.unauthenticated + 300, 20),
                        "unsigned transitions not refused: %s" % self.stats.last)
        s = self.stats.last
        self.assertEqual(s.agents, before.agents, "a bogus name became an agent")
        self.assertLessEqual(abs(s.update_to_data - 1.0), 0.1)

    def test_3_an_unsigned_flood_changes_nothing(self):
        before = self.stats.last
        acted = self.sums.count
        stop = time.time() + 5.0
        sent = 0
        while time.time() < stop:
            for _ in range(200):
                sent += 1
                self.tr_pub.publish(transition("/flood", sent))
            time.sleep(0.01)
        self.assertTrue(wait_for(lambda: self.stats.last.unauthenticated >=
                                 before.unauthenticated + sent * 0.9, 20))
        s = self.stats.last
        self.assertLessEqual(abs(s.update_to_data - 1.0), 0.1, str(s))
        self.assertEqual(s.agents, before.agents, "the flood's name became an agent")
        self.assertGreater(self.sums.count, acted + 100, "the real agent stopped acting")
        rospy.loginfo("security_test: %d flood transitions sent, %d refused as unauthenticated",
                      sent, s.unauthenticated - before.unauthenticated)

    def test_4_a_hanging_agent_costs_no_updates(self):
        baseline = self.update_rate(10.0)
        hung = threading.Event()

        def hang(req):
            hung.set()
            time.sleep(60.0)
            return SetWeightsResponse(accepted=False, reason="hung", version=0)

        rospy.Service("/hanging_agent/set_weights", SetWeights, hang)
        # One signed transition makes it a known agent: the learner pushes to it from now on.
        t = transition("/hanging_agent", 1)
        t.mac = sign_transition(self.key, t)
        self.tr_pub.publish(t)
        self.assertTrue(wait_for(hung.is_set, 30), "the learner never pushed to the hanging agent")
        # fair_share holds the real agent back until the new one has been silent half a second.
        time.sleep(2.0)
        v = self.version()
        timeouts = self.stats.last.weight_push_timeouts
        # A push waiting on the training thread would stop updates for push_timeout (5 s) per
        # push: every stats period (1 s) of the window must show updates, whatever the load.
        window = self.stats_window(12.0)
        during = ((window[-1].updates - window[0].updates) /
                  (window[-1].header.stamp - window[0].header.stamp).to_sec())
        rospy.loginfo("security_test: %.0f updates/s before, %.0f while a push hangs (%d stats "
                      "periods)", baseline, during, len(window) - 1)
        self.assertGreaterEqual(len(window), 6, "too few stats messages in 12 s")
        for a, b in zip(window, window[1:]):
            self.assertGreater(b.updates, a.updates, "no update between two stats messages while "
                               "a push hangs: %s -> %s" % (a.header.stamp, b.header.stamp))
        self.assertGreater(self.stats.last.weight_push_timeouts, timeouts,
                           "no push to the hanging agent timed out in the window")
        self.assertGreater(self.version(), v, "pushes to the real agent stopped")

    def test_5_oversized_transitions_are_dropped_on_arrival(self):
        # 20 transitions of 4 MB each, far larger than the task's (queued, a flood of them would
        # hold its whole size in the learner's memory): dropped by the intake thread before they
        # can queue, and counted.
        before = self.stats.last
        big = [0.0] * (1 << 20)
        for i in range(20):
            t = transition("/big", i + 1)
            t.observation = big
            self.tr_pub.publish(t)
        self.assertTrue(wait_for(lambda: self.stats.last.dropped >= before.dropped + 20, 30),
                        "oversized transitions not dropped: %s" % self.stats.last)
        v = self.version()
        self.assertTrue(wait_for(lambda: self.version() > v, 30), "training stopped")


if __name__ == "__main__":
    rostest.rosrun("e2dc", "security", SecurityTest, sys.argv)
