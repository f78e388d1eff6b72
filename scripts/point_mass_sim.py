#!/usr/bin/python3
"""A simulator the core does not know: a planar point mass that must reach a goal (rospy + numpy).

It shows the path for your own simulator (docs/simulators.md): the core has no task of these
sizes, so the stack runs it with `roslaunch e2dc train.launch sim:=external obs_dim:=6 act_dim:=2`
and this node started beside it in the actor's namespace (test/ros/external_sim.test does both).

The task: a point of unit mass in the square arena [-1, 1]^2, pushed by a force. Observation (6):
[x, y, vx, vy, goal x - x, goal y - y] (m, m/s). Action (2): the force, a in [-1, 1]^2, an
acceleration of 2 * a m/s^2 against a drag of 0.5 * v; velocity then position integrated every
0.1 s (semi-implicit Euler), and a wall stops the motion into it. Reward terms:
  distance  -|goal - position| after the step
  effort    -0.05 * |a|^2
  arrival   +5 on the step that comes within 0.1 m of the goal
Arriving terminates the episode (a true termination: nothing follows); 100 steps truncate it.
Reset: position and goal uniform in [-0.9, 0.9]^2, at least 0.5 m apart; velocity 0. A policy
that heads for the goal scores far above a random one (docs/simulators.md measures both).

Private parameters: those of sim_contract.py (sim_mode, seed, resend_period, realtime_factor,
world_frame, base_frame, tf_period, max_steps).

`point_mass_sim.py --baselines [EPISODES]` runs no node: it prints the returns of a random policy
and of one that heads for the goal (EPISODES each, default 500, seed 0).
"""
import sys

import numpy as np


class PointMass:
    NAME = "point_mass"
    OBS_DIM, ACT_DIM = 6, 2
    DT = 0.1
    MAX_STEPS = 100
    REWARD_TERMS = ["distance", "effort", "arrival"]
    ACCEL, DRAG, EFFORT = 2.0, 0.5, 0.05
    ARENA, START, MIN_GAP = 1.0, 0.9, 0.5
    GOAL_RADIUS, ARRIVAL_BONUS = 0.1, 5.0

    def __init__(self):
        self.p = np.zeros(2)
        self.v = np.zeros(2)
        self.goal = np.zeros(2)

    def reset(self, rng):
        while True:
            self.p = rng.uniform(-self.START, self.START, 2)
            self.goal = rng.uniform(-self.START, self.START, 2)
            if np.linalg.norm(self.goal - self.p) >= self.MIN_GAP:
                break
        self.v = np.zeros(2)

    def observe(self):
        return np.concatenate([self.p, self.v, self.goal - self.p])

    def position(self):
        return self.p[0], self.p[1], 0.0

    def step(self, action):
        a = np.asarray(action, dtype=np.float64)
        self.v = self.v + (self.ACCEL * a - self.DRAG * self.v) * self.DT
        self.p = self.p + self.v * self.DT
        for i in range(2):  # the walls
            if abs(self.p[i]) > self.ARENA:
                self.p[i] = np.sign(self.p[i]) * self.ARENA
                self.v[i] = 0.0
        distance = float(np.linalg.norm(self.goal - self.p))
        arrived = distance < self.GOAL_RADIUS
        terms = [-distance, -self.EFFORT * float(a @ a), self.ARRIVAL_BONUS if arrived else 0.0]
        return terms, arrived


def random_policy(task, rng):
    return rng.uniform(-1.0, 1.0, 2)


def episodes_of(policy, episodes, seed=0):
    """(returns, lengths, arrivals) of `episodes` episodes of policy(task, rng)."""
    rng, task = np.random.default_rng(seed), PointMass()
    returns, lengths, arrived = [], [], 0
    for _ in range(episodes):
        task.reset(rng)
        ret, steps, done = 0.0, 0, False
        while steps < task.MAX_STEPS and not done:
            terms, done = task.step(np.clip(policy(task, rng), -1.0, 1.0))
            ret += sum(terms)
            steps += 1
        returns.append(ret)
        lengths.append(steps)
        arrived += done
    return returns, lengths, arrived


def baselines(episodes, seed=0):
    """Prints mean and std of the return, mean length and arrival rate of two fixed policies."""
    policies = [
        ("uniform random actions", random_policy),
        ("3 * (goal - position) - velocity", lambda t, rng: 3.0 * (t.goal - t.p) - t.v),
    ]
    for name, policy in policies:
        returns, lengths, arrived = episodes_of(policy, episodes, seed)
        print("%-34s return %8.2f +- %6.2f  length %6.2f  arrived %5.1f%%  (%d episodes)" % (
            name, np.mean(returns), np.std(returns), np.mean(lengths), 100.0 * arrived / episodes,
            episodes))


if __name__ == "__main__":
    if len(sys.argv) > 1 and sys.argv[1] == "--baselines":
        baselines(int(sys.argv[2]) if len(sys.argv) > 2 else 500)
    else:
        import sim_contract  # rospy and the e2dc messages: only the node needs them

        sim_contract.run(PointMass, "point_mass_sim.py")
