"""The e2dc topic contract for a simulator written in Python, around a task that is only dynamics.

cartpole_sim.py and point_mass_sim.py are the examples; docs/simulators.md describes the contract.
A task is an object with:
  NAME           the frame_id of its observations (str)
  OBS_DIM        observation length; ACT_DIM: action length
  DT             simulated seconds per step (a realtime simulator steps every DT / realtime_factor s)
  MAX_STEPS      the time limit: an episode reaching it is truncated (not terminated)
  REWARD_TERMS   the names of the reward's terms (list of str; the reward is their sum)
  reset(rng)     starts an episode; rng is a numpy Generator seeded from ~seed (or a reset request)
  step(action)   one control period for ACT_DIM finite values, already clipped to [-1, 1]; returns
                 (terms, terminated): one value per REWARD_TERMS name, and whether the episode
                 ended in a true termination (no bootstrap: a fall, a success, a crash)
  observe()      the observation (OBS_DIM values)
  position()     the body's (x, y, z) for tf (optional; the origin without it)

run(make_task) starts the node: it publishes the observations (latched), applies the answers on
`action` (lockstep: only the one for the current episode and step; realtime: the latest, every
DT / realtime_factor s), refuses malformed actions with a warning, resends the current observation
every resend_period s in lockstep, resets at the end of an episode (and on the `reset` service),
counts steps against MAX_STEPS, and broadcasts <world_frame> -> <base_frame>.

Private parameters: sim_mode (lockstep|realtime), seed, resend_period (s), realtime_factor,
world_frame, base_frame, tf_period (s), max_steps (default: the task's MAX_STEPS).
"""
import threading

import numpy as np
import rospy
import tf2_ros
from e2dc.msg import Action, Observation
from e2dc.srv import Reset, ResetResponse
from geometry_msgs.msg import TransformStamped


class ContractNode:
    def __init__(self, make_task, log_name):
        mode = rospy.get_param("~sim_mode", "lockstep")
        if mode not in ("lockstep", "realtime"):
            raise ValueError("~sim_mode is '%s': lockstep or realtime" % mode)
        self.lockstep = mode == "lockstep"
        self.log_name = log_name
        self.task = make_task()
        self.rng = np.random.default_rng(int(rospy.get_param("~seed", 0)))
        self.max_steps = int(rospy.get_param("~max_steps", self.task.MAX_STEPS))
        if self.max_steps < 1:
            raise ValueError("~max_steps is %d: must be >= 1" % self.max_steps)
        self.resend_period = float(rospy.get_param("~resend_period", 1.0))
        ns = rospy.get_namespace().strip("/")
        self.world_frame = rospy.get_param("~world_frame", "world")
        self.base_frame = rospy.get_param("~base_frame", (ns + "/" if ns else "") + "base")
        self.tf_period = float(rospy.get_param("~tf_period", 0.02))
        self.last_tf = -1e9
        # rospy runs subscribers, services and timers on their own threads.
        self.lock = threading.Lock()
        self.episode = 0
        self.steps = 0
        self.action = np.zeros(self.task.ACT_DIM)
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
            rospy.Timer(rospy.Duration(self.task.DT / factor), self.on_step_timer)
        rospy.loginfo("%s: task %s (obs %d, act %d, dt %g s, %d steps per episode), %s mode",
                      log_name, self.task.NAME, self.task.OBS_DIM, self.task.ACT_DIM, self.task.DT,
                      self.max_steps, mode)

    def on_action(self, msg):
        a = np.asarray(msg.action, dtype=np.float64)
        why = None
        if a.size != self.task.ACT_DIM:
            why = "action has %d values, expected %d" % (a.size, self.task.ACT_DIM)
        elif not np.all(np.isfinite(a)):
            i = int(np.flatnonzero(~np.isfinite(a))[0])
            why = "action[%d] is %s (not finite)" % (i, a[i])
        if why:
            self.refused += 1
            rospy.logwarn("%s: refusing an action for episode %d step %d: %s (%d refused so far)",
                          self.log_name, msg.episode, msg.step, why, self.refused)
            return
        with self.lock:
            if self.lockstep and (msg.episode != self.episode or msg.step != self.steps):
                return  # a resent or stale answer
            self.action = a
            if self.lockstep:
                self.step()

    def on_reset(self, req):
        with self.lock:
            if req.reseed:
                self.rng = np.random.default_rng(req.seed)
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
        terms, terminated = self.task.step(np.clip(self.action, -1.0, 1.0))
        terms = [float(t) for t in terms]
        if len(terms) != len(self.task.REWARD_TERMS):
            raise RuntimeError("%s: task %s returned %d reward terms for %d names" % (
                self.log_name, self.task.NAME, len(terms), len(self.task.REWARD_TERMS)))
        self.steps += 1
        truncated = self.steps >= self.max_steps and not terminated
        self.applied = self.action.astype(np.float32).tolist()
        self.publish(terms, bool(terminated), truncated)
        if terminated or truncated:
            self.episode += 1
            self.start_episode()

    def start_episode(self):
        self.task.reset(self.rng)
        self.steps = 0
        self.applied = []
        self.action = np.zeros(self.task.ACT_DIM)
        self.publish([0.0] * len(self.task.REWARD_TERMS), False, False)

    def publish(self, terms, terminated, truncated):
        m = Observation()
        m.header.stamp = rospy.Time.now()
        m.header.frame_id = self.task.NAME
        m.episode = self.episode
        m.step = self.steps
        m.observation = np.asarray(self.task.observe(), dtype=np.float32).tolist()
        m.applied_action = self.applied
        m.reward = sum(terms)
        m.terminal = terminated
        m.truncated = truncated
        m.reward_term_names = list(self.task.REWARD_TERMS)
        m.reward_terms = terms
        self.last = m
        self.pub.publish(m)
        self.last_publish = rospy.get_time()
        if m.header.stamp.to_sec() - self.last_tf < self.tf_period:
            return
        self.last_tf = m.header.stamp.to_sec()
        x, y, z = self.task.position() if hasattr(self.task, "position") else (0.0, 0.0, 0.0)
        t = TransformStamped()
        t.header.stamp = m.header.stamp
        t.header.frame_id = self.world_frame
        t.child_frame_id = self.base_frame
        t.transform.translation.x = float(x)
        t.transform.translation.y = float(y)
        t.transform.translation.z = float(z)
        t.transform.rotation.w = 1.0
        self.tf.sendTransform(t)


def run(make_task, log_name):
    """Starts the node `sim` (unless a launch file renamed it) around make_task() and spins."""
    rospy.init_node("sim")
    ContractNode(make_task, log_name)
    rospy.spin()
