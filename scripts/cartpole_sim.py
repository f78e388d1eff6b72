#!/usr/bin/python3
"""A second simulator in Python (rospy + numpy) honouring the e2dc topic contract
(docs/ros_interface.md).

A cart-pole with the same interface as the core's `cartpole` task (Gym's InvertedPendulum):
observation [cart position (m), pole angle (rad), cart velocity (m/s), pole angular velocity
(rad/s)], one action in [-1, 1] pushing the cart, reward 1 per step, termination when the state is
not finite or |angle| > 0.2 rad, time limit 1000 steps. The dynamics are the classic cart-pole
equations (Barto, Sutton & Anderson 1983) integrated with semi-implicit Euler, not MuJoCo, so the
agent and learner can be checked against a simulator written independently of the core.

Topics (relative to the node's namespace, like sim_node):
  observation (e2dc/Observation, out, latched)   action (e2dc/Action, in)   reset (e2dc/Reset)
  tf: <world_frame> -> <base_frame> (the cart)
Parameters (private): mode (lockstep|realtime), seed, resend_period (s), realtime_factor,
  world_frame, base_frame, tf_period (s), max_steps.
"""
import math
import threading

import numpy as np
import rospy
import tf2_ros
from e2dc.msg import Action, Observation
from e2dc.srv import Reset, ResetResponse
from geometry_msgs.msg import TransformStamped


class CartPole:
    """Cart-pole dynamics; all state in SI units."""

    OBS_DIM, ACT_DIM = 4, 1
    GRAVITY, CART_MASS, POLE_MASS, HALF_LENGTH = 9.81, 1.0, 0.1, 0.3
    FORCE = 30.0  # N at action 1
    DT, SUBSTEPS = 0.04, 4
    MAX_ANGLE, RESET_NOISE = 0.2, 0.01

    def __init__(self, seed, max_steps):
        self.rng = np.random.default_rng(seed)
        self.max_steps = max_steps
        self.state = np.zeros(4)
        self.steps = 0

    def reset(self):
        self.state = self.rng.uniform(-self.RESET_NOISE, self.RESET_NOISE, 4)
        self.steps = 0
        return self.observe()

    def observe(self):
        return self.state.astype(np.float32)

    def step(self, action):
        """Returns (reward, terminated, truncated)."""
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
        self.steps += 1
        terminated = (not np.all(np.isfinite(self.state))) or abs(th) > self.MAX_ANGLE
        truncated = self.steps >= self.max_steps and not terminated
        return 1.0, terminated, truncated


class CartPoleSimNode:
    def __init__(self):
        self.lockstep = rospy.get_param("~sim_mode", "lockstep") == "lockstep"
        if rospy.get_param("~sim_mode", "lockstep") not in ("lockstep", "realtime"):
            raise ValueError("~sim_mode must be lockstep or realtime")
        self.task = CartPole(int(rospy.get_param("~seed", 0)), int(rospy.get_param("~max_steps", 1000)))
        self.resend_period = float(rospy.get_param("~resend_period", 1.0))
        ns = rospy.get_namespace().strip("/")
        self.world_frame = rospy.get_param("~world_frame", "world")
        self.base_frame = rospy.get_param("~base_frame", (ns + "/" if ns else "") + "base")
        self.tf_period = float(rospy.get_param("~tf_period", 0.02))
        self.last_tf = -1e9
        # rospy runs subscribers, services and timers on their own threads.
        self.lock = threading.Lock()
        self.episode = 0
        self.action = np.zeros(CartPole.ACT_DIM)
        self.applied = []
        self.refused = 0
        self.last = Observation()
        self.last_publish = rospy.get_time()
        self.tf = tf2_ros.TransformBroadcaster()
        self.pub = rospy.Publisher("observation", Observation, queue_size=10, latch=True)
        rospy.Service("reset", Reset, self.on_reset)
        self.start_episode()
        rospy.Subscriber("action", Action, self.on_action, queue_size=10, tcp_nodelay=True)
        if self.lockstep:
            if self.resend_period > 0:
                rospy.Timer(rospy.Duration(self.resend_period / 4), self.on_resend)
        else:
            factor = float(rospy.get_param("~realtime_factor", 1.0))
            rospy.Timer(rospy.Duration(CartPole.DT / factor), self.on_step_timer)
        rospy.loginfo("cartpole_sim.py: obs %d, act %d, %s mode", CartPole.OBS_DIM,
                      CartPole.ACT_DIM, "lockstep" if self.lockstep else "realtime")

    def on_action(self, msg):
        a = np.asarray(msg.action, dtype=np.float64)
        why = None
        if a.size != CartPole.ACT_DIM:
            why = "action has %d values, expected %d" % (a.size, CartPole.ACT_DIM)
        elif not np.all(np.isfinite(a)):
            i = int(np.flatnonzero(~np.isfinite(a))[0])
            why = "action[%d] is %s (not finite)" % (i, a[i])
        if why:
            self.refused += 1
            rospy.logwarn("cartpole_sim.py: refusing an action for episode %d step %d: %s "
                          "(%d refused so far)", msg.episode, msg.step, why, self.refused)
            return
        with self.lock:
            if self.lockstep and (msg.episode != self.episode or msg.step != self.task.steps):
                return  # a resent or stale answer
            self.action = a
            if self.lockstep:
                self.step()

    def on_reset(self, req):
        with self.lock:
            if req.reseed:
                self.task.rng = np.random.default_rng(req.seed)
            self.episode += 1
            self.start_episode()
            return ResetResponse(success=True, message="", episode=self.episode,
                                 observation=list(self.last.observation))

    def on_resend(self, _):
        with self.lock:
            if rospy.get_time() - self.last_publish >= self.resend_period:
                self.last.header.stamp = rospy.Time.now()
                self.pub.publish(self.last)
                self.last_publish = rospy.get_time()

    def on_step_timer(self, _):
        with self.lock:
            self.step()

    def step(self):
        reward, terminated, truncated = self.task.step(self.action)
        self.applied = self.action.astype(np.float32).tolist()
        self.publish(reward, terminated, truncated)
        if terminated or truncated:
            self.episode += 1
            self.start_episode()

    def start_episode(self):
        self.task.reset()
        self.applied = []
        self.action = np.zeros(CartPole.ACT_DIM)
        self.publish(0.0, False, False)

    def publish(self, reward, terminated, truncated):
        m = Observation()
        m.header.stamp = rospy.Time.now()
        m.header.frame_id = "cartpole_py"
        m.episode = self.episode
        m.step = self.task.steps
        m.observation = self.task.observe().tolist()
        m.applied_action = self.applied
        m.reward = reward
        m.terminal = terminated
        m.truncated = truncated
        m.reward_healthy = reward
        self.last = m
        self.pub.publish(m)
        self.last_publish = rospy.get_time()
        if m.header.stamp.to_sec() - self.last_tf < self.tf_period:
            return
        self.last_tf = m.header.stamp.to_sec()
        t = TransformStamped()
        t.header.stamp = m.header.stamp
        t.header.frame_id = self.world_frame
        t.child_frame_id = self.base_frame
        t.transform.translation.x = float(self.task.state[0])
        # The cart's pose; the pole angle rides on the observation.
        t.transform.rotation.w = 1.0
        self.tf.sendTransform(t)


if __name__ == "__main__":
    rospy.init_node("sim")
    CartPoleSimNode()
    rospy.spin()
