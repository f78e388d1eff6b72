#!/usr/bin/python3
"""A second simulator in Python (rospy + numpy) honouring the e2dc topic contract
(docs/simulators.md, docs/ros_interface.md).

A cart-pole with the same interface as the core's `cartpole` task (Gym's InvertedPendulum):
observation [cart position (m), pole angle (rad), cart velocity (m/s), pole angular velocity
(rad/s)], one action in [-1, 1] pushing the cart, reward 1 per step, termination when the state is
not finite or |angle| > 0.2 rad, time limit 1000 steps. The dynamics are the classic cart-pole
equations (Barto, Sutton & Anderson 1983) integrated with semi-implicit Euler, not MuJoCo, so the
agent and learner can be checked against a simulator written independently of the core.

The node around it is sim_contract.py's (topics relative to the node's namespace, like sim_node):
  observation (e2dc/Observation, out, latched)   action (e2dc/Action, in)   reset (e2dc/Reset)
  tf: <world_frame> -> <base_frame> (the cart)
Parameters (private): sim_mode (lockstep|realtime), seed, resend_period (s), realtime_factor,
  world_frame, base_frame, tf_period (s), max_steps.
"""
import math

import numpy as np

import sim_contract


class CartPole:
    """Cart-pole dynamics; all state in SI units."""

    NAME = "cartpole_py"
    OBS_DIM, ACT_DIM = 4, 1
    REWARD_TERMS = ["healthy"]
    MAX_STEPS = 1000
    GRAVITY, CART_MASS, POLE_MASS, HALF_LENGTH = 9.81, 1.0, 0.1, 0.3
    FORCE = 30.0  # N at action 1
    DT, SUBSTEPS = 0.04, 4
    MAX_ANGLE, RESET_NOISE = 0.2, 0.01

    def __init__(self):
        self.state = np.zeros(4)

    def reset(self, rng):
        self.state = rng.uniform(-self.RESET_NOISE, self.RESET_NOISE, 4)

    def observe(self):
        return self.state.astype(np.float32)

    def position(self):
        # The cart's; the pole angle rides on the observation.
        return self.state[0], 0.0, 0.0

    def step(self, action):
        """Returns ([reward 1], terminated)."""
        force = self.FORCE * float(np.clip(action[0], -1.0, 1.0))
        x, th, xd, thd = self.state
        m, mp, l, g = self.CART_MASS + self.POLE_MASS, self.POLE_MASS, self.HALF_LENGTH, self.GRAVITY
        h = self.DT / self.SUBSTEPS
        for _ in range(self.SUBSTEPS):
            s, c = math.sin(th), math.cos(th)
            tmp = (force + mp * l * thd * thd * s) / m
            thdd = (g * s - c * tmp) / (l * (4.0 / 3.0 - mp * c * c / m))
            xdd = tmp - mp * l * thdd * c / m
            xd += h * xdd
            x = float(np.clip(x + h * xd, -1.0, 1.0))
            thd += h * thdd
            th += h * thd
        self.state = np.array([x, th, xd, thd])
        terminated = (not np.all(np.isfinite(self.state))) or abs(th) > self.MAX_ANGLE
        return [1.0], terminated


if __name__ == "__main__":
    sim_contract.run(CartPole, "cartpole_sim.py")


