#!/usr/bin/python3
"""rosbag workflows on a short cart-pole run (docs/operations.md, "Bags"):

1. `rosbag record` of /learner/transitions, /actor_0/quantiles and /learner/stats, stopped with
   SIGINT to its process group (as Ctrl-C does): the bag is closed and indexed, and it holds every
   transition of the recorded stretch (consecutive seqs from /actor_0);
2. the bag's transitions played (`rosbag play --topics /learner/transitions --wait-for-subscribers
   --queue=0 -r 5`) into a fresh learner (/replay_learner, which only fills: its learning_starts
   is beyond the bag) are all counted: its transitions == the bag's count, none refused, no update;
3. the same bag played into the live learner while /actor_0 trains: /actor_0's last_seq in
   /learner/progress never goes down (the replayed seqs are old), every message is counted (the
   learner's transitions grow by the bag's count plus the live agent's new seqs), the agent is
   held only while the learner catches up with the replayed data and then acts on, and the
   update-to-data ratio is back within 10% of its target (bags.test sets 4 updates per step: see
   there why);
4. a bag "of an earlier run" (seqs beyond the live agent's, same name) played into the live
   learner: the learner acknowledges the live agent's transitions again right after it (the agent
   counts on from the learner's last_seq for its name) and the agent goes on;
5. plot_curves.py draws a PNG from the recorded bag's /learner/stats.
"""
import os
import shutil
import signal
import subprocess
import sys
import tempfile
import threading
import time

import rosbag
import rosgraph
import rospy
import rostest
from e2dc.msg import Action, LearnerStats, Progress

from e2dc_rostest import (Collector, StackTestCase, default_key_file, delivers, read_key,
                          sign_transition, wait_for)

AGENT = "/actor_0"
RECORD_UPDATES = 6000  # record until the learner has made this many updates ...
RECORD_TRANSITIONS = 2000  # ... and this many transitions reached it while the recorder listened
PLAY_RATE = 5          # rosbag play -r: 5x the recorded pace (see docs/operations.md, "Bags")
EARLIER = 1000         # transitions of the "earlier run" bag ...
SEQ_SHIFT = 10 ** 6    # ... whose seqs are shifted beyond the live agent's (and signed again)
KEY_FILE = default_key_file()  # train.launch's default key_file
SCRIPT = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "scripts",
                      "plot_curves.py")
PNG_MAGIC = b"\x89PNG\r\n\x1a\n"


class ProgressWatch:
    """The learner's Progress messages: the latest, and every time one agent's last_seq fell in a
    message stamped later. The learner publishes Progress from its training thread only, each
    stamped when it is made; a message older than the latest is one delivered out of order (rospy
    may read one publisher over two connections for a moment, see e2dc_rostest.Collector) and
    says nothing of the learner: it is counted in `reordered` and left out."""

    def __init__(self, topic, agent):
        self.lock = threading.Lock()
        self.agent = agent
        self.last = None
        self.count = 0
        self.reordered = 0
        self.max_seq = 0
        self.decreases = []  # (highest seen before, the lower one)
        self.sub = rospy.Subscriber(topic, Progress, self._cb, queue_size=10000, tcp_nodelay=True)

    def _cb(self, msg):
        with self.lock:
            self.count += 1
            if self.last is not None and msg.header.stamp < self.last.header.stamp:
                self.reordered += 1
                return
            self.last = msg
            seq = self.seq_of(msg)
            if seq is None:
                return
            if seq < self.max_seq:
                self.decreases.append((self.max_seq, seq))
            self.max_seq = max(self.max_seq, seq)

    def seq_of(self, msg):
        for name, seq in zip(msg.agents, msg.last_seq):
            if name == self.agent:
                return seq
        return None

    def latest(self):
        with self.lock:
            return self.last


class BagsTest(StackTestCase):
    @classmethod
    def setUpClass(cls):
        rospy.init_node("bags_test")
        cls.dir = tempfile.mkdtemp(prefix="e2dc_bags_")
        cls.bag = os.path.join(cls.dir, "run.bag")
        cls.stats = Collector("/learner/stats", LearnerStats, keep=False)
        cls.replay_stats = Collector("/replay_learner/stats", LearnerStats, keep=False)
        cls.actions = Collector(AGENT + "/action", Action)
        cls.progress = ProgressWatch("/learner/progress", AGENT)
        cls.start = time.time()
        # 1. Record the run from its start until the learner has trained a while.
        cls.record_log = cls.log("record")
        cls.recorder = subprocess.Popen(
            ["rosbag", "record", "-O", cls.bag, "/learner/transitions", AGENT + "/quantiles",
             "/learner/stats"], stdout=cls.record_log, stderr=subprocess.STDOUT,
            stdin=subprocess.DEVNULL, start_new_session=True)
        # The stack may have run a while before the recorder subscribed (a loaded machine starts
        # this test late): record from the moment the agent delivers its transitions to the
        # recorder, until RECORD_TRANSITIONS more have reached the learner.
        cls.subscribed = wait_for(lambda: cls.recorder_listens(), 60)
        start = cls.stats.last.transitions if cls.subscribed and cls.stats.last else 0
        cls.recorded = cls.subscribed and wait_for(
            lambda: cls.stats.last.updates >= RECORD_UPDATES and
            cls.stats.last.transitions >= start + RECORD_TRANSITIONS and
            cls.actions.last is not None and cls.actions.last.policy_version > 0, 60)
        cls.recorder_rc = cls.stop(cls.recorder)
        cls.record_log.close()
        # `rosbag record` is a Python wrapper around the recorder, which may still be writing the
        # index when the wrapper has exited: the bag is done once its .active file is renamed.
        cls.closed = wait_for(lambda: os.path.exists(cls.bag) and
                              not os.path.exists(cls.bag + ".active"), 20)
        with open(os.path.join(cls.dir, "record.log")) as f:
            rospy.loginfo("bags_test: recorded %.1f s; rosbag record exited with %s: %s",
                          time.time() - cls.start, cls.recorder_rc, f.read()[-300:])

    @classmethod
    def recorder_listens(cls):
        """Whether /actor_0's agent delivers /learner/transitions to rosbag record's node, and the
        learner's stats have been heard."""
        if cls.stats.last is None:
            return False
        try:
            _, subscribers, _ = rosgraph.Master(rospy.get_name()).getSystemState()
        except (OSError, rosgraph.MasterError):
            return False
        recorders = [n for topic, nodes in subscribers if topic == "/learner/transitions"
                     for n in nodes if n.startswith("/record")]
        return any(delivers(AGENT + "/agent", "/learner/transitions", r) for r in recorders)

    @classmethod
    def tearDownClass(cls):
        cls.stop(cls.recorder)
        rospy.loginfo("bags_test: %.1f s in all", time.time() - cls.start)
        shutil.rmtree(cls.dir, ignore_errors=True)

    @classmethod
    def log(cls, name):
        return open(os.path.join(cls.dir, name + ".log"), "w")

    @staticmethod
    def stop(proc):
        """SIGINT to the process group, as Ctrl-C in a terminal; its exit status."""
        if proc.poll() is None:
            os.killpg(proc.pid, signal.SIGINT)
            try:
                proc.wait(timeout=20)
            except subprocess.TimeoutExpired:
                os.killpg(proc.pid, signal.SIGKILL)
                proc.wait()
        return proc.returncode

    def play(self, *remap, bag=None):
        """rosbag play of the bag's transitions only (its old stats and summaries stay out)."""
        cmd = ["rosbag", "play", bag or self.bag, "--topics", "/learner/transitions",
               "--wait-for-subscribers", "--queue=0", "-r", str(PLAY_RATE)] + list(remap)
        with self.log("play") as out:
            p = subprocess.run(cmd, stdout=out, stderr=subprocess.STDOUT,
                               stdin=subprocess.DEVNULL, timeout=60)
        with open(os.path.join(self.dir, "play.log")) as f:
            self.assertEqual(p.returncode, 0, f.read()[-2000:])

    def bag_transitions(self):
        with rosbag.Bag(self.bag) as bag:
            return [m for _, m, _ in bag.read_messages(topics=["/learner/transitions"])]

    def require_bag(self):
        """The recording test_1 checks: the tests that play or plot it skip after its failure."""
        self.require("the recorded bag", lambda: self.recorded and self.closed)

    def test_1_record(self):
        self.assertTrue(self.subscribed, "rosbag record did not subscribe to /learner/transitions "
                        "in 60 s")
        self.assertTrue(self.recorded, "no %d updates and %d transitions with weights at the agent "
                        "in 60 s: %s" % (RECORD_UPDATES, RECORD_TRANSITIONS, self.stats.last))
        self.assertTrue(self.closed, "the bag was not closed: %s" % os.listdir(self.dir))
        with rosbag.Bag(self.bag) as bag:
            counts = {t: bag.get_message_count(topic_filters=[t]) for t in
                      ("/learner/transitions", AGENT + "/quantiles", "/learner/stats")}
        rospy.loginfo("bags_test: the bag holds %s", counts)
        self.assertGreater(counts["/learner/transitions"], 1000)
        self.assertGreater(counts[AGENT + "/quantiles"], 1000)
        self.assertGreater(counts["/learner/stats"], 10)
        seqs = [m.seq for m in self.bag_transitions()]
        self.assertEqual(len(seqs), counts["/learner/transitions"])
        gaps = [(a, b) for a, b in zip(seqs, seqs[1:]) if b != a + 1]
        self.assertEqual(gaps, [], "the bag's seqs jump %s: the recorder missed %d transitions "
                         "(with roscpp's debug log it says 'Incoming queue was full')"
                         % (gaps[:10], sum(b - a - 1 for a, b in gaps)))

    def test_2_prefill_fresh_learner(self):
        self.require_bag()
        n = len(self.bag_transitions())
        self.assertTrue(wait_for(lambda: self.replay_stats.last is not None, 10))
        self.assertEqual(self.replay_stats.last.transitions, 0, "the fresh learner is not fresh")
        t0 = time.time()
        self.play("/learner/transitions:=/replay_learner/transitions")
        played = time.time() - t0
        filled = wait_for(lambda: self.replay_stats.last.transitions >= n, 10)
        time.sleep(1.0)  # nothing more arrives
        s = self.replay_stats.last
        rospy.loginfo("bags_test: %d transitions in the bag, %d counted by the fresh learner "
                      "(played in %.1f s)", n, s.transitions, played)
        self.assertTrue(filled, "the fresh learner counted %d of %d" % (s.transitions, n))
        self.assertEqual(s.transitions, n)
        self.assertEqual(s.replay_size, n)
        self.assertEqual(s.refused, 0)
        self.assertEqual(s.updates, 0, "learning_starts is beyond the bag: it only fills")
        self.assertEqual(s.agents, 1, "the bag's agent name is listed")

    def test_3_replay_into_live_learner(self):
        self.require_bag()
        msgs = self.bag_transitions()
        n, bag_max = len(msgs), msgs[-1].seq
        self.assertTrue(wait_for(lambda: self.progress.latest() is not None, 10))
        p0 = self.progress.latest()
        seq0 = self.progress.seq_of(p0)
        self.assertGreaterEqual(seq0, bag_max, "the live agent is behind its own bag")
        t0 = rospy.Time.now()
        self.play()
        t1 = rospy.Time.now()
        # The replayed data used up the allowance; the learner catches up and the agent goes on.
        acted = wait_for(lambda: self.actions.last.header.stamp > t1, 30)
        resumed = self.actions.count
        more = wait_for(lambda: self.actions.count >= resumed + 200, 30)

        def counted():
            p = self.progress.latest()
            return p.transitions - p0.transitions - (self.progress.seq_of(p) - seq0)
        wait_for(lambda: counted() >= n, 10)
        stamps = [a.header.stamp.to_sec() for a in self.actions.snapshot()
                  if a.header.stamp >= t0]
        gap = max(b - a for a, b in zip(stamps, stamps[1:]))
        s = self.stats.last
        ratio = s.updates / float(s.transitions - s.learning_starts)
        target = float(rospy.get_param("/learner/updates_per_step"))
        rospy.loginfo("bags_test: %d replayed in %.1f s into the live learner: %d counted beyond "
                      "the live agent's; longest pause of the agent %.2f s; %d updates, %d "
                      "transitions, update/data %.3f (target %g)", n, (t1 - t0).to_sec(),
                      counted(), gap, s.updates, s.transitions, ratio, target)
        rospy.loginfo("bags_test: %d Progress messages, %d delivered out of order",
                      self.progress.count, self.progress.reordered)
        self.assertEqual(self.progress.decreases, [], "the learner lowered %s's last_seq" % AGENT)
        self.assertGreater(self.progress.max_seq, seq0, "the live agent's seq did not advance")
        self.assertEqual(counted(), n, "transitions lost or counted twice")
        self.assertTrue(acted, "the agent did not act within 30 s of the replay's end")
        self.assertTrue(more, "the agent stopped again after the replay")
        self.assertLessEqual(abs(ratio / target - 1.0), 0.1,
                             "update-to-data ratio %.3f, target %g" % (ratio, target))

    def test_4_replay_of_an_earlier_run(self):
        self.require_bag()
        # A bag of an earlier run under the same agent name has seqs beyond the live agent's: the
        # learner's last_seq for /actor_0 jumps there, and the agent counts on from it, so the
        # learner acknowledges its transitions again (before, none until its seq passed the bag's).
        path = os.path.join(self.dir, "earlier.bag")
        msgs = self.bag_transitions()[:EARLIER]
        with rosbag.Bag(path, "w") as bag:
            key = read_key(KEY_FILE)
            for m in msgs:
                m.seq += SEQ_SHIFT
                m.mac = sign_transition(key, m)  # an earlier run's genuine, signed transitions
                bag.write("/learner/transitions", m, m.header.stamp)
        top = msgs[-1].seq
        decreases = len(self.progress.decreases)  # test_3 reports its own
        self.play(bag=path)
        tracked = wait_for(lambda: self.progress.seq_of(self.progress.latest()) > top, 30)
        seq = self.progress.seq_of(self.progress.latest())
        acted = self.actions.count
        more = wait_for(lambda: self.actions.count >= acted + 200 and
                        self.progress.seq_of(self.progress.latest()) >= seq + 200, 30)
        rospy.loginfo("bags_test: %d transitions with seqs up to %d replayed; the learner's "
                      "last_seq for %s is %d", len(msgs), top, AGENT,
                      self.progress.seq_of(self.progress.latest()))
        self.assertTrue(tracked, "the learner acknowledges none of %s's transitions: last_seq "
                        "%d <= the bag's %d" % (AGENT, seq, top))
        self.assertTrue(more, "the agent does not go on")
        self.assertEqual(self.progress.decreases[decreases:], [])

    def test_5_plot_stats(self):
        self.require_bag()
        out = os.path.join(self.dir, "run.png")
        p = subprocess.run(["/usr/bin/python3", SCRIPT, out, self.bag, "--losses"],
                           stdout=subprocess.PIPE, stderr=subprocess.STDOUT, timeout=60)
        text = p.stdout.decode(errors="replace")
        self.assertEqual(p.returncode, 0, text)
        self.assertIn("1 bag(s), /learner/stats", text)
        self.assertGreater(os.path.getsize(out), 5000)
        with open(out, "rb") as f:
            self.assertEqual(f.read(8), PNG_MAGIC)


if __name__ == "__main__":
    rostest.rosrun("e2dc", "bags", BagsTest, sys.argv)
