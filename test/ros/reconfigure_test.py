#!/usr/bin/python3
"""dynamic_reconfigure on the agent: the server starts from the agent's settings; a change applies
between two decisions and every later QuantileSummary shows it (rule, lambda, risk_level,
candidates); agent_mode eval acts deterministically and publishes no transitions, train brings
them back; an impossible change is refused, logged, and the server keeps the current values.
Each test after the first starts from the agent's initial settings (restore()), so it does not
depend on what the tests before it changed.
"""
import sys

import rospy
import rostest
from dynamic_reconfigure.client import Client
from e2dc.msg import QuantileSummary, Transition

from e2dc_rostest import Collector, RosoutWatch, StackTestCase, delivers, wait_for

AGENT, SAC_AGENT = "/actor_0/agent", "/sac_actor/agent"


class ReconfigureTest(StackTestCase):
    @classmethod
    def setUpClass(cls):
        rospy.init_node("reconfigure_test")
        cls.rosout = RosoutWatch()
        cls.sums = Collector("/actor_0/quantiles", QuantileSummary)
        cls.transitions = Collector("/learner/transitions", Transition)
        assert wait_for(lambda: cls.sums.count > 0, 60), "no quantile summaries"
        # The refusals are logged once each: /rosout of both agents connected first.
        me = rospy.get_name()
        links = [(AGENT, "/rosout", me), (SAC_AGENT, "/rosout", me)]
        assert wait_for(lambda: all(delivers(*link) for link in links), 30, period=0.1), \
            "not connected: %s" % [link for link in links if not delivers(*link)]
        cls.client = Client(AGENT, timeout=30)
        cls.initial = cls.client.get_configuration(timeout=10)

    def change(self, **values):
        """Sets values; returns the server's answer and a stamp that every decision made with
        the new values is later than (the change ran on the agent's one thread before it
        answered)."""
        config = self.client.update_configuration(values)
        return config, rospy.Time.now()

    def restore(self):
        """The agent's initial acting settings, and decisions made with them."""
        keys = ("selection", "ucb_lambda", "risk_level", "agent_mode")
        config, stamp = self.change(**{k: self.initial[k] for k in keys})
        self.require("the initial settings back (%s)" % {k: self.initial[k] for k in keys},
                     lambda: all(config[k] == self.initial[k] for k in keys))
        self.require("decisions with the initial settings",
                     lambda: len([m for m in self.sums.snapshot() if m.header.stamp > stamp and
                                  m.rule == self.initial["selection"]]) >= 5, 20)

    def after(self, stamp, n=20, timeout=20.0):
        """The first n summaries of decisions made after stamp."""
        later = lambda: [m for m in self.sums.snapshot() if m.header.stamp > stamp]
        self.assertTrue(wait_for(lambda: len(later()) >= n, timeout),
                        "fewer than %d summaries after the change" % n)
        return later()[:n]

    def test_1_the_server_starts_from_the_settings(self):
        c = self.initial
        self.assertEqual((c["selection"], c["agent_mode"]), ("ucb", "train"))
        self.assertAlmostEqual(c["risk_level"], 0.25)
        last = self.sums.last
        self.assertEqual(last.rule, "ucb")
        self.assertAlmostEqual(c["ucb_lambda"], last.lambda_, places=5)  # cartpole.yaml's 1
        # The sac variant's selection: sample, not the .cfg's default ucb.
        sac = Client(SAC_AGENT, timeout=30).get_configuration(timeout=10)
        self.assertEqual(sac["selection"], "sample")

    def test_2_cvar(self):
        self.restore()
        config, stamp = self.change(selection="cvar", risk_level=0.3)
        self.assertEqual(config["selection"], "cvar")
        self.assertAlmostEqual(config["risk_level"], 0.3)
        for m in self.after(stamp):
            self.assertEqual(m.rule, "cvar")
            self.assertAlmostEqual(m.risk_level, 0.3, places=5)
            self.assertEqual(m.lambda_, 0.0)
            self.assertEqual(m.candidates, 4)
        # Written where the settings are read at a restart, as the settings' own type.
        self.assertEqual(rospy.get_param(AGENT + "/selection"), "cvar")

    def test_3_one_sample(self):
        self.restore()
        config, stamp = self.change(selection="sample")
        self.assertEqual(config["selection"], "sample")
        for m in self.after(stamp):
            self.assertEqual(m.rule, "sample")
            self.assertEqual(m.candidates, 1)
            self.assertEqual(m.lambda_, 0.0)

    def test_4_eval_and_back_to_train(self):
        self.restore()
        config, stamp = self.change(agent_mode="eval")
        self.assertEqual(config["agent_mode"], "eval")
        for m in self.after(stamp):
            self.assertEqual(m.rule, "deterministic")
            self.assertFalse(m.random)
        # No transitions while the agent keeps acting (and is not held: the learner gets none).
        # Counted, not timed: the agent stamps a transition when it sends it, so one stamped
        # after the change was sent in eval (those stamped before may still be arriving). After
        # 60 decisions in eval, a transition per step would have been sent and nearly all of
        # them received by now.
        self.after(stamp, n=60, timeout=30.0)  # "eval stopped acting" when they do not come
        self.assertEqual([t.seq for t in self.transitions.snapshot() if t.header.stamp > stamp],
                         [], "eval published transitions")
        config, stamp = self.change(agent_mode="train", selection="ucb")
        self.assertEqual((config["agent_mode"], config["selection"]), ("train", "ucb"))
        for m in self.after(stamp):
            self.assertEqual(m.rule, "ucb")
            self.assertAlmostEqual(m.lambda_, self.initial["ucb_lambda"], places=5)
        self.assertTrue(wait_for(lambda: len([t for t in self.transitions.snapshot()
                                              if t.header.stamp > stamp]) > 10, 20),
                        "train mode publishes transitions again")

    def test_5_impossible_changes_are_refused(self):
        self.restore()
        config, _ = self.change(selection="median")
        self.assertEqual(config["selection"], "ucb", "the server keeps the current value")
        self.assertTrue(self.rosout.wait(AGENT, "selection = 'median' is not one of", 15),
                        "no refusal logged")
        self.assertEqual(self.client.get_configuration(timeout=10)["selection"], "ucb")
        sac = Client(SAC_AGENT, timeout=30)
        config = sac.update_configuration({"selection": "ucb", "ucb_lambda": 2.0})
        self.assertEqual(config["selection"], "sample", "a scalar critic cannot score by ucb")
        self.assertNotAlmostEqual(config["ucb_lambda"], 2.0, msg="refused whole")
        self.assertTrue(self.rosout.wait(SAC_AGENT, "needs a quantile critic", 15),
                        "no refusal logged")


if __name__ == "__main__":
    rostest.rosrun("e2dc", "reconfigure_test", ReconfigureTest, sys.argv)
