#!/usr/bin/python3
"""/diagnostics: every node's status appears with the documented keys, a healthy stack is OK, and
a learner whose training thread is blocked (a checkpoint write into a FIFO nobody reads) while
updates are due goes WARN, then ERROR, then OK once the write goes through.

Private parameters: stall_checkpoint (the blocked learner's checkpoint path), timeout (s).
"""
import glob
import os
import sys
import threading
import time
import unittest

import rospy
import rostest
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus
from e2dc.msg import Transition

from e2dc_rostest import wait_for

# The documented keys, in their order (docs/operations.md, "Diagnostics"; train/health.cpp).
KEYS = {
    "learner: training": [
        "updates", "update_rate", "transitions", "transition_rate", "update_to_data",
        "update_to_data_target", "learning_starts", "replay_size", "replay_capacity", "replay_fill",
        "refused", "refused_last_period", "update_due", "stalled_for", "since_update",
        "since_weight_push", "since_checkpoint", "agents"],
    "actor_0/agent: acting": [
        "mode", "rule", "warmup", "decisions", "decision_rate", "decision_latency_ms",
        "decision_latency_max_ms", "policy_version", "policy_age", "throttle", "held_for",
        "transitions_published", "since_observation"],
    "actor_0/sim: simulation": [
        "mode", "steps", "step_rate", "episodes", "divergences", "divergences_last_period",
        "last_divergence", "since_step"],
}
STALLED = "stall_learner: training"


class StatusLog:
    """Every status on /diagnostics by name, each with the wall time it arrived."""

    def __init__(self):
        self.lock = threading.Lock()
        self.by_name = {}
        self.sub = rospy.Subscriber("/diagnostics", DiagnosticArray, self._cb, queue_size=100)

    def _cb(self, msg):
        now = time.time()
        with self.lock:
            for s in msg.status:
                self.by_name.setdefault(s.name, []).append((now, s))

    def since(self, name, t0):
        with self.lock:
            return [(t, s) for t, s in self.by_name.get(name, []) if t >= t0]

    def last(self, name):
        with self.lock:
            got = self.by_name.get(name)
            return got[-1][1] if got else None


def values(status):
    return {kv.key: kv.value for kv in status.values}


class DiagnosticsTest(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        rospy.init_node("diagnostics_test")
        cls.timeout = float(rospy.get_param("~timeout", 60.0))
        cls.checkpoint = rospy.get_param("~stall_checkpoint")
        cls.log = StatusLog()

    @classmethod
    def tearDownClass(cls):
        # The checkpoint lies in /tmp itself (a learner refuses a missing directory at start):
        # remove its files only.
        for path in glob.glob(cls.checkpoint + "*"):
            try:
                os.remove(path)
            except FileNotFoundError:  # the learner's own retry moved it meanwhile
                pass

    def test_1_every_node_reports_its_keys(self):
        # Until the stack trains with pushed weights, so every value has moved.
        def running():
            learner, agent = self.log.last("learner: training"), self.log.last("actor_0/agent: acting")
            return (learner is not None and int(values(learner)["updates"]) > 200 and
                    agent is not None and int(values(agent)["policy_version"]) > 0 and
                    self.log.last("actor_0/sim: simulation") is not None)
        self.assertTrue(wait_for(running, self.timeout),
                        "no statuses of a training stack in %.0f s: %s" %
                        (self.timeout, {n: self.log.last(n) for n in KEYS}))
        for name, keys in KEYS.items():
            s = self.log.last(name)
            self.assertEqual([kv.key for kv in s.values], keys, name)
            self.assertEqual(s.hardware_id, "none", name)
        # A healthy stack is OK throughout (after the learner's first update): the next three
        # reports of every node (one a second each; the deadline only bounds a dead node).
        t0 = time.time()
        reported = wait_for(lambda: all(len(self.log.since(name, t0)) >= 3 for name in KEYS), 30)
        self.assertTrue(reported, "not three reports of every node in 30 s: %s" %
                        {name: len(self.log.since(name, t0)) for name in KEYS})
        for name in KEYS:
            for _, s in self.log.since(name, t0):
                self.assertEqual(s.level, DiagnosticStatus.OK, "%s: %s" % (name, s.message))
        learner = values(self.log.last("learner: training"))
        agent = values(self.log.last("actor_0/agent: acting"))
        sim = values(self.log.last("actor_0/sim: simulation"))
        self.assertGreater(float(learner["update_rate"]), 0.0)
        self.assertEqual(learner["agents"], "1")
        self.assertNotEqual(learner["since_weight_push"], "never")
        self.assertEqual(learner["since_checkpoint"], "off (no checkpoint)")
        self.assertGreater(float(agent["decision_rate"]), 0.0)
        self.assertGreater(float(agent["decision_latency_ms"]), 0.0)
        self.assertEqual(agent["mode"], "train")
        self.assertEqual(agent["rule"], "ucb")
        self.assertIn(agent["throttle"], ("acting", "held"))
        self.assertGreater(float(sim["step_rate"]), 0.0)
        self.assertEqual(sim["divergences"], "0")

    def test_2_a_blocked_learner_goes_warn_then_error(self):
        fifo = self.checkpoint + ".weights.tmp"
        os.mkfifo(fifo)  # opening it for writing blocks until someone reads
        # The queue holds the whole burst: rospy drops what does not fit.
        pub = rospy.Publisher("/stall_learner/transitions", Transition, queue_size=1000)
        self.assertTrue(wait_for(lambda: pub.get_num_connections() > 0, 30), "no stall_learner")
        self.assertIsNotNone(wait_for(lambda: self.log.last(STALLED), 10), "no stall_learner status")
        t0 = time.time()
        for seq in range(1, 201):  # 40 (learning_starts), then enough to fill the side list
            if seq == 41:
                # The 50th update starts the checkpoint (on the training thread, before the 51st)
                # whose writer then blocks on the FIFO.
                started = wait_for(lambda: int(values(self.log.last(STALLED))["updates"]) >= 50,
                                   30)
                self.assertTrue(started, "no 50 updates on 40 transitions: %s" %
                                self.log.last(STALLED))
            m = Transition()
            m.header.stamp = rospy.Time.now()
            m.agent, m.seq, m.episode, m.step = "/diagnostics_test", seq, 0, seq
            m.observation = [0.01 * seq, 0.0, 0.0, 0.0]
            m.action = [0.1]
            m.reward = 1.0
            m.next_observation = [0.01 * (seq + 1), 0.0, 0.0, 0.0]
            pub.publish(m)

        def first(level):
            for t, s in self.log.since(STALLED, t0):
                if s.level == level:
                    return t, s
            return None
        warn = wait_for(lambda: first(DiagnosticStatus.WARN), 20)
        error = wait_for(lambda: first(DiagnosticStatus.ERROR), 20)
        self.assertTrue(warn, "no WARN: %s" % self.log.last(STALLED))
        self.assertTrue(error, "no ERROR: %s" % self.log.last(STALLED))
        self.assertLess(warn[0], error[0], "WARN comes before ERROR")
        for _, s in (warn, error):
            self.assertIn("stalled: no update for", s.message)
            self.assertEqual(values(s)["update_due"], "true")
        self.assertGreaterEqual(float(values(warn[1])["stalled_for"]), 1.0)
        self.assertGreaterEqual(float(values(error[1])["stalled_for"]), 4.0)
        self.assertEqual(values(warn[1])["updates"], values(error[1])["updates"],
                         "the training thread was not blocked")

        # Read the FIFO: the background write goes through (and fails at fsync, as a pipe cannot
        # sync; the learner logs it and writes a real file next), the loop resumes and catches up.
        def drain():
            with open(fifo, "rb") as f:
                f.read()
        threading.Thread(target=drain, daemon=True).start()
        t1 = time.time()

        blocked = int(values(error[1])["updates"])

        def recovered():
            # OK, training again, and a checkpoint written since (the learner's next one, 50
            # updates on).
            for _, s in self.log.since(STALLED, t1):
                if (s.level == DiagnosticStatus.OK and int(values(s)["updates"]) > blocked and
                        values(s)["since_checkpoint"] != "never"):
                    return s
            return None
        ok = wait_for(recovered, 30)
        self.assertTrue(ok, "not OK, training and checkpointed after the write: %s" %
                        self.log.last(STALLED))


if __name__ == "__main__":
    rostest.rosrun("e2dc", "diagnostics_test", DiagnosticsTest, sys.argv)
