"""Helpers shared by the e2dc rostests: collecting messages, waiting with a deadline, /rosout,
the stack's default key file, and a test case whose failures each name their own cause."""
import os
import threading
import time
import unittest
import xmlrpc.client

import rosgraph
import rospy
from rosgraph_msgs.msg import Log


def stamp_of(msg):
    """The header stamp of a message that has one, else None."""
    header = getattr(msg, "header", None)
    return header.stamp if header is not None else None


class Collector:
    """Keeps every message of one topic (and a count), thread-safe. `last` is the newest by header
    stamp: rospy may hold two connections to one publisher for a moment (a registration and a
    publisherUpdate both start one; the older is dropped once the newer is up), and their reader
    threads then deliver out of order. `reordered` counts the messages older than `last`."""

    def __init__(self, topic, msg_type, keep=True):
        self.lock = threading.Lock()
        self.msgs = []
        self.count = 0
        self.reordered = 0
        self.last = None
        self.keep = keep
        self.sub = rospy.Subscriber(topic, msg_type, self._cb, queue_size=1000, tcp_nodelay=True)

    def _cb(self, msg):
        with self.lock:
            self.count += 1
            if newer_or_same(msg, self.last):
                self.last = msg
            else:
                self.reordered += 1
            if self.keep:
                self.msgs.append(msg)

    def snapshot(self):
        with self.lock:
            return list(self.msgs)


def newer_or_same(msg, than):
    """Whether msg was stamped no earlier than `than` (always, without stamps)."""
    if than is None:
        return True
    a, b = stamp_of(msg), stamp_of(than)
    return a is None or b is None or a >= b


def wait_for(pred, timeout, period=0.05):
    """Polls pred() until it is true or timeout seconds pass; returns its last value."""
    deadline = time.time() + timeout
    value = pred()
    while not value and time.time() < deadline and not rospy.is_shutdown():
        time.sleep(period)
        value = pred()
    return value


class StackTestCase(unittest.TestCase):
    """Tests of one class that run in order on one live stack. Each test leaves the stack as it
    found it (a killed node respawned, a knob put back) and states what it needs at its start
    with require(): when that does not hold after an earlier test of the class failed, it is that
    failure's consequence, and the test is skipped naming it; otherwise the test fails, naming
    what does not hold. So one cause is one failure, not a cascade."""

    first_failure = None  # the first test of the class that failed or erred

    def run(self, result=None):
        before = (len(result.failures), len(result.errors)) if result is not None else None
        outcome = super().run(result)
        if (result is not None and type(self).first_failure is None and
                (len(result.failures), len(result.errors)) != before):
            type(self).first_failure = self._testMethodName
        return outcome

    def require(self, what, pred, timeout=0.0):
        """Waits up to timeout s for pred(); then skips (after an earlier failure) or fails."""
        if wait_for(pred, timeout):
            return
        if type(self).first_failure is not None:
            # rosunit's XML counts a skip as a pass: say why in the log as well.
            why = "needs %s, which does not hold after %s failed" % (what, type(self).first_failure)
            rospy.logwarn("%s skipped: %s", self._testMethodName, why)
            self.skipTest(why)
        self.fail("needs %s, which does not hold at the start of this test" % what)


class RosoutWatch:
    """Messages on /rosout of `level` or above (warnings and errors by default, to check that
    refusals are logged with a reason)."""

    def __init__(self, level=Log.WARN):
        self.lock = threading.Lock()
        self.logs = []
        self.level = level
        self.sub = rospy.Subscriber("/rosout", Log, self._cb, queue_size=1000)

    def _cb(self, msg):
        if msg.level >= self.level:
            with self.lock:
                self.logs.append((msg.name, msg.msg))

    def find(self, node, text):
        with self.lock:
            return [m for n, m in self.logs if n == node and text in m]

    def wait(self, node, text, timeout=5.0):
        return wait_for(lambda: self.find(node, text), timeout)


def delivers(pub_node, topic, sub_node):
    """Whether pub_node's publisher of topic is connected to sub_node's subscriber, as pub_node
    itself reports (getBusInfo lists a publisher's connections once the subscriber's header is
    in): every message it publishes from then on reaches sub_node. A publisher reached only
    through a connection still being set up would drop what it publishes meanwhile."""
    caller = rospy.get_name()
    try:
        uri = rosgraph.Master(caller).lookupNode(pub_node)
        code, _, info = xmlrpc.client.ServerProxy(uri).getBusInfo(caller)
    except (OSError, rosgraph.MasterError, xmlrpc.client.Error):
        return False
    return code == 1 and any(c[2] == "o" and c[4] == topic and c[1] == sub_node for c in info)


def pid_of(node, caller="/e2dc_rostest"):
    """The process id of a ROS node, from the node itself (None when it does not answer)."""
    try:
        uri = rosgraph.Master(caller).lookupNode(node)
        return xmlrpc.client.ServerProxy(uri).getPid(caller)[2]
    except (OSError, rosgraph.MasterError, xmlrpc.client.Error):
        return None


def default_key_file():
    """Where train.launch's key_file:=auto is: $ROS_HOME/e2dc.key, else ~/.ros/e2dc.key."""
    return os.path.join(os.environ.get("ROS_HOME") or os.path.expanduser("~/.ros"), "e2dc.key")


def read_key(path):
    """The stack's shared secret (util/key_file.h: one line of hex)."""
    with open(path) as f:
        return bytes.fromhex(f.read().strip())


def sign_transition(key, m):
    """The MAC the agents put on a Transition (train/transition.h, signTransition), as bytes."""
    import hashlib
    import hmac
    import struct
    h = hmac.new(key, digestmod=hashlib.sha256)

    def u64(v):
        h.update(struct.pack("<Q", v))

    def text(b):
        u64(len(b))
        h.update(b)

    def floats(a):
        u64(len(a))
        h.update(struct.pack("<%df" % len(a), *a))

    text(b"e2dc transition v1")
    text(m.agent.encode())
    u64(m.seq)
    u64(m.episode)
    h.update(struct.pack("<I", m.step))
    floats(m.observation)
    floats(m.action)
    h.update(struct.pack("<f", m.reward))
    floats(m.next_observation)
    h.update(bytes([1 if m.terminal else 0, 1 if m.truncated else 0]))
    u64(m.policy_version)
    u64(m.header.stamp.to_nsec())
    return h.digest()
