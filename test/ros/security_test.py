#!/usr/bin/python3
"""Trust nothing on the graph: what a hostile node cannot do to the stack. Each test starts from a
training stack (StackTestCase.require) and compares with what it found there (the agents the
learner knows, its counters), so a test does not depend on what the ones before it left."""
import sys
import threading
import time

import rospy
import rostest
from e2dc.msg import LearnerStats, QuantileSummary, Transition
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
        cls.stats_log = Collector("/learner/stats", LearnerStats)  # every one (4 a second)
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

    def stats_between(self, t0, t1):
        """The learner's stats messages stamped in [t0, t1] (seconds), oldest first."""
        return sorted((m for m in self.stats_log.snapshot() if t0 <= m.header.stamp.to_sec() <= t1),
                      key=lambda m: m.header.stamp)

    @staticmethod
    def update_rate(window):
        a, b = window[0], window[-1]
        return (b.updates - a.updates) / max(1e-9, (b.header.stamp - a.header.stamp).to_sec())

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
        self.assertTrue(self.rosout.wait(AGENT + "/agent", "not signed with this stack's key", 15))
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

        def counted():  # flood transitions the learner has refused or dropped so far
            s = self.stats.last
            return (s.unauthenticated - before.unauthenticated) + (s.dropped - before.dropped)
        # As fast as the learner takes them, never more in flight than the publisher's queue
        # (1000; more would be dropped unseen): batches of 500, each once at most 500 are
        # outstanding. It floods for 5 s and until the real agent has made 100 decisions beside
        # it, counted rather than timed: an agent the flood stops never makes them.
        start, sent, batch = time.time(), 0, 500
        while time.time() < start + 5.0 or self.sums.count <= acted + 100:
            self.assertLess(time.time(), start + 60.0, "the real agent stopped acting during "
                            "the flood: %d decisions" % (self.sums.count - acted))
            self.assertTrue(wait_for(lambda: sent - counted() <= batch, 30),
                            "the learner stopped counting the flood: %d of %d, %s" %
                            (counted(), sent, self.stats.last))
            for _ in range(batch):
                sent += 1
                self.tr_pub.publish(transition("/flood", sent))
        self.assertTrue(wait_for(lambda: counted() >= sent, 30),
                        "%d of %d flood transitions counted: %s" % (counted(), sent,
                                                                   self.stats.last))
        s = self.stats.last
        self.assertEqual(s.unauthenticated - before.unauthenticated, sent,
                         "not every flood transition refused as unauthenticated: %s" % s)
        self.assertLessEqual(abs(s.update_to_data - 1.0), 0.1, str(s))
        self.assertEqual(s.agents, before.agents, "the flood's name became an agent")
        rospy.loginfo("security_test: %d flood transitions sent in %.1f s, %d refused as "
                      "unauthenticated", sent, time.time() - start,
                      s.unauthenticated - before.unauthenticated)

    def test_4_a_hanging_agent_costs_no_updates(self):
        timeouts = self.stats.last.weight_push_timeouts
        push_timeout = float(rospy.get_param("/learner/push_timeout", 5.0))
        hung = threading.Event()

        def hang(req):
            hung.set()
            time.sleep(60.0)  # the agent that hangs (its call outlives the test's window)
            return SetWeightsResponse(accepted=False, reason="hung", version=0)

        rospy.Service("/hanging_agent/set_weights", SetWeights, hang)
        # One signed transition makes it a known agent: the learner pushes to it from now on.
        t = transition("/hanging_agent", 1)
        t.mac = sign_transition(self.key, t)
        self.tr_pub.publish(t)
        self.assertTrue(wait_for(hung.is_set, 30), "the learner never pushed to the hanging agent")
        # That push stays unanswered for the rest of the test. fair_share holds the real agent
        # back until the new one has been silent half a second: the window starts once the
        # real agent has taken weights pushed after that.
        v = self.version()
        self.assertTrue(wait_for(lambda: self.version() > v, 30),
                        "pushes to the real agent stopped when the hanging agent joined")
        v = self.version()
        t0 = rospy.get_time()
        # The window: 12 s at least, and until the learner has counted its push to the hanging
        # agent as timed out (push_timeout after the push).
        self.assertTrue(wait_for(lambda: rospy.get_time() >= t0 + 12.0 and
                                 self.stats.last.weight_push_timeouts > timeouts, 60),
                        "no push to the hanging agent timed out: %s" % self.stats.last)
        window = self.stats_between(t0, rospy.get_time())
        self.assertGreaterEqual(len(window), 6, "too few stats messages in %.0f s" %
                                (rospy.get_time() - t0))
        rospy.loginfo("security_test: %.0f updates/s before, %.0f while a push hangs (%d stats "
                      "periods)", self.update_rate(self.stats_between(t0 - 30.0, t0)),
                      self.update_rate(window), len(window) - 1)
        # A push waiting on the training thread would stop its stats and its updates for
        # push_timeout (5 s) per push. Stats come every stats period (0.25 s) and updates
        # with every transition, so neither may pause for half a push timeout: a margin of ten
        # stats periods, which a loaded machine does not eat, and still short of a push's stall.
        stall = push_timeout / 2
        for a, b in zip(window, window[1:]):
            self.assertLess((b.header.stamp - a.header.stamp).to_sec(), stall,
                            "no stats for %.1f s while a push hangs: %s -> %s" % (
                                (b.header.stamp - a.header.stamp).to_sec(), a.header.stamp,
                                b.header.stamp))
        for i, a in enumerate(window):
            later = [b for b in window[i:] if (b.header.stamp - a.header.stamp).to_sec() >= stall]
            if later:
                self.assertGreater(later[0].updates, a.updates, "no update for %.1f s while a "
                                   "push hangs: %s -> %s" % (stall, a.header.stamp,
                                                             later[0].header.stamp))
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
        self.assertTrue(wait_for(lambda: self.stats.last.dropped >= before.dropped + 20, 60),
                        "oversized transitions not dropped: %s" % self.stats.last)
        v = self.version()
        self.assertTrue(wait_for(lambda: self.version() > v, 30), "training stopped")


if __name__ == "__main__":
    rostest.rosrun("e2dc", "security", SecurityTest, sys.argv)
