#!/usr/bin/python3
"""An external simulator of sizes the core does not know trains: the agent and the learner take
obs_dim 6 and act_dim 2 from the launch arguments, point_mass_sim.py's observations carry its own
reward terms, and the return of its episodes rises from a random policy's until the mean of the
last 10 episodes passes `target` (a random policy averages about -110, one heading for the goal
about -2.5: docs/simulators.md), within `timeout` seconds. The random policy's return is measured
by the test on the simulator's own task code (500 episodes), not read off the first episodes it
happens to see: on a loaded machine it may subscribe after the warm-up.

Private parameters: namespace (the actor's, /actor_0), target, timeout (s).
"""
import importlib.util
import os
import sys
import threading
import unittest

import numpy as np
import rospy
import rostest
from e2dc.msg import LearnerStats, Observation, Transition

from e2dc_rostest import Collector, wait_for

SIM = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "scripts",
                   "point_mass_sim.py")


def random_policy_return(episodes=500):
    """The mean return of uniform random actions on point_mass_sim.py's task (no node)."""
    spec = importlib.util.spec_from_file_location("point_mass_sim", SIM)
    sim = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(sim)
    returns, _, _ = sim.episodes_of(sim.random_policy, episodes)
    return float(np.mean(returns))


class EpisodeReturns:
    """Sums each episode's rewards from the observations, counting every (episode, step) once (a
    lockstep simulator resends its observation while it waits)."""

    def __init__(self, topic):
        self.lock = threading.Lock()
        self.returns = []
        self.lengths = []
        self.current = None  # (episode, last step, return so far)
        self.terms_ok = 0
        self.terms_bad = []
        self.sub = rospy.Subscriber(topic, Observation, self._cb, queue_size=1000)

    def _cb(self, m):
        with self.lock:
            if m.step == 0:
                self.current = (m.episode, 0, 0.0)
                return
            if self.current is None or m.episode != self.current[0] or m.step != self.current[1] + 1:
                return  # a resend, or the middle of an episode this test joined late
            ret = self.current[2] + m.reward
            self.current = (m.episode, m.step, ret)
            if list(m.reward_term_names) == ["distance", "effort", "arrival"] and \
                    abs(sum(m.reward_terms) - m.reward) < 1e-4:
                self.terms_ok += 1
            elif len(self.terms_bad) < 5:
                self.terms_bad.append((list(m.reward_term_names), list(m.reward_terms), m.reward))
            if m.terminal or m.truncated:
                self.returns.append(ret)
                self.lengths.append(m.step)
                self.current = None

    def snapshot(self):
        with self.lock:
            return list(self.returns), list(self.lengths)


class ExternalSimTest(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        rospy.init_node("external_sim_test")
        ns = rospy.get_param("~namespace", "/actor_0")
        cls.target = float(rospy.get_param("~target", -20.0))
        cls.timeout = float(rospy.get_param("~timeout", 300.0))
        cls.episodes = EpisodeReturns(ns + "/observation")
        cls.transitions = Collector("/learner/transitions", Transition)
        cls.stats = Collector("/learner/stats", LearnerStats, keep=False)

        def learned():
            returns, _ = cls.episodes.snapshot()
            return len(returns) >= 15 and np.mean(returns[-10:]) >= cls.target
        cls.start = rospy.get_time()
        cls.learned = wait_for(learned, cls.timeout, period=0.5)
        cls.seconds = rospy.get_time() - cls.start

    def test_return_rises(self):
        returns, lengths = self.episodes.snapshot()
        first = np.mean(returns[:5]) if returns else float("nan")
        last = np.mean(returns[-10:]) if returns else float("nan")
        random = random_policy_return()
        s = self.stats.last
        rospy.loginfo("external_sim_test: %d episodes in %.0f s, first 5 seen %.1f, last 10 %.1f "
                      "(mean length %.1f), a random policy %.1f, %s updates", len(returns),
                      self.seconds, first, last,
                      np.mean(lengths[-10:]) if lengths else float("nan"), random,
                      s.updates if s else "no")
        self.assertTrue(self.learned, "the mean return of the last 10 of %d episodes is %.1f, not "
                        "above %.1f after %.0f s (first 5: %.1f; learner: %s)" % (
                            len(returns), last, self.target, self.seconds, first, s))
        self.assertGreater(last, random + 30.0, "the return did not rise: a random policy %.1f, "
                           "the last 10 episodes %.1f" % (random, last))

    def test_sizes_the_core_does_not_know(self):
        msgs = self.transitions.snapshot()
        self.assertTrue(msgs, "no transitions reached the learner")
        for m in msgs[-100:]:
            self.assertEqual(len(m.observation), 6)
            self.assertEqual(len(m.next_observation), 6)
            self.assertEqual(len(m.action), 2)
        s = self.stats.last
        self.assertIsNotNone(s)
        self.assertEqual(s.refused, 0, "the learner refused transitions")
        self.assertGreater(s.updates, 0)

    def test_reward_terms_are_the_simulators(self):
        self.assertGreater(self.episodes.terms_ok, 100)
        self.assertEqual(self.episodes.terms_bad, [], "observations whose terms are not "
                         "distance, effort, arrival summing to the reward")


if __name__ == "__main__":
    rostest.rosrun("e2dc", "external_sim_test", ExternalSimTest, sys.argv)
