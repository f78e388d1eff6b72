#!/usr/bin/python3
"""Bad input is refused with a logged reason, no node dies, and nothing bad enters the replay."""
import math
import sys
import unittest

import rosnode
import rospy
import rostest
from e2dc.msg import Action, LearnerStats, Observation, Progress, Transition
from e2dc.srv import SetWeights, SetWeightsRequest

from e2dc_rostest import Collector, RosoutWatch, delivers, wait_for

AGENT, SIM, LEARNER = "/actor_0/agent", "/sim_check/sim", "/learner"


def observation(episode, step, values, reward=1.0):
    m = Observation()
    m.header.stamp = rospy.Time.now()
    m.episode, m.step = episode, step
    m.observation = values
    m.applied_action = [0.1] if step > 0 else []
    m.reward = reward
    return m


class BadInputTest(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        rospy.init_node("bad_input_test")
        cls.rosout = RosoutWatch()
        cls.actions = Collector("/actor_0/action", Action)
        cls.transitions = Collector("/learner/transitions", Transition)
        cls.stats = Collector("/learner/stats", LearnerStats, keep=False)
        cls.sim_obs = Collector("/sim_check/observation", Observation)
        cls.obs_pub = rospy.Publisher("/actor_0/observation", Observation, queue_size=10)
        cls.act_pub = rospy.Publisher("/sim_check/action", Action, queue_size=10)
        cls.tr_pub = rospy.Publisher("/learner/transitions", Transition, queue_size=10)
        rospy.wait_for_message("/learner/progress", Progress, timeout=30)
        rospy.wait_for_service("/actor_0/set_weights", timeout=30)
        ok = wait_for(lambda: cls.obs_pub.get_num_connections() > 0 and
                      cls.act_pub.get_num_connections() > 0 and
                      cls.tr_pub.get_num_connections() > 0 and
                      cls.stats.last is not None and cls.sim_obs.count > 0, 30)
        assert ok, "the nodes did not come up"
        # Every link a test relies on, up before the first message: a message published while
        # a subscriber is still connecting is lost, and the refusals are logged once each.
        me = rospy.get_name()
        links = [(node, "/rosout", me) for node in (AGENT, SIM, LEARNER)] + [
            (AGENT, "/actor_0/action", me),
            (AGENT, "/learner/transitions", me), (AGENT, "/learner/transitions", LEARNER),
            (SIM, "/sim_check/observation", me), (LEARNER, "/learner/stats", me),
            (me, "/actor_0/observation", AGENT), (me, "/sim_check/action", SIM),
            (me, "/learner/transitions", LEARNER)]
        ok = wait_for(lambda: all(delivers(*link) for link in links), 30, period=0.1)
        assert ok, "links not up: %s" % [link for link in links if not delivers(*link)]

    def stats_after(self, pred, timeout=5.0):
        return wait_for(lambda: self.stats.last is not None and pred(self.stats.last), timeout)

    def assert_alive(self):
        for node in (AGENT, SIM, LEARNER):
            self.assertTrue(rosnode.rosnode_ping(node, max_count=1), node + " died")

    def test_1_agent_refuses_bad_observations(self):
        good = [0.0, 0.01, 0.0, -0.01]
        self.obs_pub.publish(observation(0, 0, good))
        self.assertTrue(wait_for(lambda: self.actions.count >= 1, 10), "no action for a good obs")
        self.obs_pub.publish(observation(0, 1, good))
        self.assertTrue(wait_for(lambda: self.transitions.count >= 1, 5), "no transition")
        self.assertTrue(self.stats_after(lambda s: s.transitions == 1), "transition not accepted")
        n_act, n_tr = self.actions.count, self.transitions.count

        # A wrong-size observation and a NaN reward: refused, logged, no action, no transition.
        self.obs_pub.publish(observation(0, 2, [0.0, 0.0, 0.0]))
        self.assertTrue(self.rosout.wait(AGENT, "observation has 3 values, expected 4"),
                        "wrong-size observation not logged: %s" % self.rosout.logs)
        self.obs_pub.publish(observation(0, 2, good, reward=float("nan")))
        self.assertTrue(self.rosout.wait(AGENT, "reward is nan"),
                        "NaN reward not logged: %s" % self.rosout.logs)

        # The agent goes on with good observations. Its answer to this one is the marker: the
        # agent handles observations in order, one at a time, and an action or transition for
        # a refused one would have been sent before the marker's on the same connection. So
        # once the marker's transition and action are in, whatever the refused observations
        # caused is in too, and nothing more can come of them.
        self.obs_pub.publish(observation(0, 2, good))
        self.assertTrue(wait_for(lambda: self.transitions.count > n_tr, 10),
                        "no transition for the good observation after the refused ones")
        marker = self.transitions.snapshot()[-1].header.stamp
        self.assertTrue(wait_for(lambda: [m for m in self.actions.snapshot()[n_act:]
                                          if m.header.stamp >= marker], 10),
                        "no action for the good observation after the refused ones")
        self.assertEqual(self.transitions.count, n_tr + 1,
                         "a transition from a refused observation")
        self.assertEqual(self.actions.count, n_act + 1, "acted on a refused observation")
        last = self.transitions.last
        self.assertTrue(all(math.isfinite(x) for x in last.observation + last.next_observation))
        self.assertTrue(math.isfinite(last.reward))
        self.assertTrue(self.stats_after(lambda s: s.transitions == 2 and s.replay_size == 2))
        self.assert_alive()

    def test_2_agent_refuses_wrong_weights(self):
        version = self.actions.last.policy_version if self.actions.last else 0
        set_weights = rospy.ServiceProxy("/actor_0/set_weights", SetWeights)
        bad_layout = SetWeightsRequest(version=999, names=["policy/bogus"], rows=[2], cols=[2],
                                       offsets=[0], data=[0.0] * 4)
        res = set_weights(bad_layout)
        self.assertFalse(res.accepted)
        self.assertTrue(res.reason, "no reason given")
        self.assertEqual(res.version, version)
        disagree = SetWeightsRequest(version=1000, names=["a", "b"], rows=[1], cols=[1, 1],
                                     offsets=[0, 1], data=[0.0, 0.0])
        res = set_weights(disagree)
        self.assertFalse(res.accepted)
        self.assertIn("disagree", res.reason)
        self.assertTrue(self.rosout.wait(AGENT, "refusing weights version 999"),
                        "refused weights not logged: %s" % self.rosout.logs)
        # The agent still acts, with its old weights (in warm-up: its actions have no summary).
        n = self.actions.count
        self.obs_pub.publish(observation(1, 0, [0.0, 0.0, 0.0, 0.0]))
        self.assertTrue(wait_for(lambda: self.actions.count > n, 5))
        self.assertEqual(self.actions.last.policy_version, version)
        self.assert_alive()

    def test_3_sim_refuses_bad_actions(self):
        first = self.sim_obs.snapshot()[-1]
        self.assertEqual(first.step, 0)
        n = self.sim_obs.count
        bad = Action(episode=first.episode, step=first.step, action=[0.0, 0.0])
        self.act_pub.publish(bad)
        self.assertTrue(self.rosout.wait(SIM, "action has 2 values, expected 1"),
                        "wrong-size action not logged: %s" % self.rosout.logs)
        self.act_pub.publish(Action(episode=first.episode, step=first.step, action=[float("inf")]))
        self.assertTrue(self.rosout.wait(SIM, "action[0] is inf"),
                        "Inf action not logged: %s" % self.rosout.logs)
        # It still steps on a good one, the marker: the simulator takes actions in order, and
        # a step on a refused action would have published its observation first (and made this
        # action, for step 0, a stale one that does not step). Observations come on one
        # connection in order: once the marker's step is in, so is any other.
        self.act_pub.publish(Action(episode=first.episode, step=first.step, action=[0.5]))
        self.assertTrue(wait_for(lambda: self.sim_obs.count > n, 10), "no step on a good action")
        stepped = self.sim_obs.snapshot()[n:]
        self.assertEqual([(m.step, list(m.applied_action)) for m in stepped], [(1, [0.5])],
                         "the simulator stepped on a refused action")
        self.assertEqual(self.sim_obs.last.step, 1)
        self.assertEqual(list(self.sim_obs.last.applied_action), [0.5])
        self.assert_alive()

    def test_4_learner_refuses_bad_transitions(self):
        self.assertTrue(self.stats_after(lambda s: s.transitions >= 2))
        before = self.stats.last
        good = dict(agent="/bad_agent", observation=[0.0] * 4, action=[0.0], reward=1.0,
                    next_observation=[0.0] * 4)
        bad = [dict(good, observation=[0.0] * 3), dict(good, reward=float("nan")),
               dict(good, action=[0.0, 0.0]), dict(good, next_observation=[0, 0, float("inf"), 0])]
        for i, fields in enumerate(bad):
            self.tr_pub.publish(Transition(seq=i + 1, **fields))
        self.assertTrue(self.stats_after(lambda s: s.refused == before.refused + 4),
                        "refused count did not rise by 4: %s" % self.stats.last)
        s = self.stats.last
        self.assertEqual(s.transitions, before.transitions, "a bad transition entered the replay")
        self.assertEqual(s.replay_size, before.replay_size)
        for text in ("observation has 3 values, expected 4", "reward is nan",
                     "action has 2 values, expected 1", "next observation[2] is inf"):
            self.assertTrue(self.rosout.wait(LEARNER, text), "not logged: %s in %s" %
                            (text, self.rosout.logs))
        self.assert_alive()


if __name__ == "__main__":
    rostest.rosrun("e2dc", "bad_input", BadInputTest, sys.argv)
