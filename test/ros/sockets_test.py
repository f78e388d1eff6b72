#!/usr/bin/python3
"""Listening sockets of the whole stack (train.launch, cart-pole): every node the launch files
start listens on the asked address only (the bind_to_ros_ip shim, docs/security.md "Listening
sockets"), and nothing of the stack, the master and roslaunch included, listens beyond the
loopback interface; an unauthenticated XML-RPC shutdown of the learner is survived.

Private parameters: address (the ROS_IP the .test file gave train.launch), min_updates, timeout
(s), ros_home (the stack's scratch ROS_HOME, removed at the end).

Which process is which is read from /proc: the processes are the launcher (rostest or roslaunch,
this node's parent) and everything it started; their sockets are the entries of /proc/net/tcp{,6}
in LISTEN state and of /proc/net/udp{,6} unconnected, matched to a process by the socket inodes
in /proc/<pid>/fd. The launch files' nodes are the launcher's children registered with the master
other than /rosout and this test. The others (the launcher, the master, rosout, this test) are
started in the launcher's environment, where the package cannot preload the shim: they must
listen on the loopback address their environment names (rospy binds there), except rosout's
XML-RPC server and roscpp's own 127.0.0.1 binds there, which are the documented gap: logged as a
warning, not a failure.
"""
import os
import shutil
import socket
import sys
import xmlrpc.client

import rosgraph
import rospy
import rostest
from e2dc.msg import LearnerStats

from e2dc_rostest import Collector, StackTestCase, pid_of, wait_for
from proc_sockets import (SHIM, command, descendants, environ, is_loopback, listening_sockets,
                          maps_shim, ros_address, same_address, socket_inodes)

class SocketsTest(StackTestCase):
    @classmethod
    def setUpClass(cls):
        rospy.init_node("sockets_test")
        cls.address = rospy.get_param("~address", "127.0.0.1")
        cls.min_updates = int(rospy.get_param("~min_updates", 300))
        cls.timeout = float(rospy.get_param("~timeout", 90.0))
        cls.master = rosgraph.Master(rospy.get_name())
        cls.stats = Collector("/learner/stats", LearnerStats, keep=False)
        cls.ros_home = rospy.get_param("~ros_home", "")
        cls.trained = wait_for(lambda: cls.stats.last is not None and
                               cls.stats.last.updates >= cls.min_updates, cls.timeout)

    @classmethod
    def tearDownClass(cls):
        if cls.ros_home.startswith("/tmp/"):  # the .test file's scratch ROS_HOME
            shutil.rmtree(cls.ros_home, ignore_errors=True)

    def require_training(self):
        self.require("a learner that has made %d updates" % self.min_updates, lambda: self.trained)

    def node_pids(self):
        """{pid: node name} of every node registered with the master that answers."""
        names = set()
        for kind in self.master.getSystemState():
            for _, nodes in kind:
                names.update(nodes)
        pids = {}
        for name in names:
            pid = pid_of(name, rospy.get_name())
            if pid:
                pids[pid] = name
        return pids

    def stack_sockets(self, only=None):
        """(bad, gaps, seen, nodes): a line for every socket of the stack (of node `only`, when
        given) not where it should be, one for each socket of the documented gap, one for each
        socket; and {pid: node name} of the nodes."""
        launcher = os.getppid()
        master_pid = self.master.getPid()
        pids = set(descendants(launcher)) | {master_pid}
        nodes = self.node_pids()
        rosout_port = None
        try:
            rosout_port = int(self.master.lookupNode("/rosout").rsplit(":", 1)[1].strip("/"))
        except (rosgraph.MasterError, ValueError, IndexError):
            pass
        sockets = listening_sockets()
        bad, gaps, seen = [], [], []
        for pid in sorted(pids):
            mine = [sockets[i] for i in socket_inodes(pid) if i in sockets]
            if not mine:
                continue
            name = nodes.get(pid)
            roles = [r for p, r in ((launcher, "launcher"), (master_pid, "master")) if p == pid]
            label = "%s (pid %d, %s)" % (name or " and ".join(roles) or "?", pid, command(pid))
            env = environ(pid)
            launched = (name is not None and name not in ("/rosout", rospy.get_name()) and
                        pid not in (launcher, master_pid))
            if only is not None and name != only:
                continue
            if launched:
                wanted = self.address  # where the launch files asked
                why = "a node of the launch files: the asked address"
                if ros_address(env) != self.address:
                    why += "; its environment names %s" % ros_address(env)
                if not maps_shim(pid):
                    why += "; %s is not loaded (LD_PRELOAD=%r)" % (SHIM, env.get("LD_PRELOAD"))
            else:
                wanted = ros_address(env)  # where rospy binds, when it is loopback
                why = "started in the launcher's environment, which names %s" % wanted
                if wanted is None or not is_loopback(wanted):
                    why = ("started in the launcher's environment, which names %s: rospy binds "
                           "every interface unless ROS_IP or ROS_HOSTNAME is a loopback address "
                           "(the workspace's setup.sh sets ROS_IP=127.0.0.1 when neither is set)" %
                           ("no address" if wanted is None else wanted))
                    wanted = None
            for proto, host, port in mine:
                seen.append("%s %s %s:%d" % (label, proto, host, port))
                if wanted is not None and same_address(host, wanted):
                    continue
                # roscpp without the shim: its XML-RPC server binds every interface and its
                # TCPROS and UDPROS servers 127.0.0.1 whatever 127/8 address it has.
                if name == "/rosout" and not maps_shim(pid) and wanted is not None and \
                        (port == rosout_port or host == "127.0.0.1"):
                    gaps.append("%s %s %s:%d" % (label, proto, host, port))
                    continue
                bad.append("%s: %s %s:%d, expected %s (%s)" % (
                    label, proto, host, port, wanted or "a loopback address", why))
        return bad, gaps, seen, nodes

    def check_sockets(self, only=None):
        bad, gaps, seen, nodes = self.stack_sockets(only)
        rospy.loginfo("sockets_test: listening sockets of the stack:\n  %s", "\n  ".join(seen))
        for gap in gaps:
            rospy.logwarn("sockets_test: rosout is started by roslaunch without the shim, in its "
                          "own environment: %s (docs/security.md, Listening sockets)", gap)
        if bad:
            self.fail("sockets not on the asked address:\n  " + "\n  ".join(bad))
        for node in [only] if only else ("/learner", "/actor_0/sim", "/actor_0/agent"):
            self.assertIn(node, nodes.values(), node + " is not running")

    def test_1_trains(self):
        self.assertTrue(self.trained, "no %d updates in %.0f s (last stats: %s)" %
                        (self.min_updates, self.timeout, self.stats.last))

    def test_2_sockets_on_the_asked_address(self):
        self.require_training()
        self.check_sockets()

    def test_3_xmlrpc_not_reachable_elsewhere(self):
        # A bind to any address would take a connection to every local address; the learner's
        # XML-RPC port takes one on the asked address only.
        self.require_training()
        uri = self.master.lookupNode("/learner")
        port = int(uri.rsplit(":", 1)[1].strip("/"))
        other = "127.0.0.3" if self.address != "127.0.0.3" else "127.0.0.4"
        with socket.socket() as s:
            s.settimeout(5.0)
            self.assertNotEqual(s.connect_ex((other, port)), 0,
                                "the learner's XML-RPC port %d takes connections on %s" %
                                (port, other))
        with socket.socket() as s:
            s.settimeout(5.0)
            self.assertEqual(s.connect_ex((self.address, port)), 0,
                             "the learner's XML-RPC port %d refuses %s" % (port, self.address))

    def test_4_xmlrpc_shutdown_survived(self):
        self.require_training()
        saved = wait_for(lambda: self.stats.last.checkpoint_updates > 0, 30)
        self.assertTrue(saved, "no checkpoint in 30 s: %s" % self.stats.last)
        before = self.stats.last
        old_pid = pid_of("/learner", rospy.get_name())
        self.assertTrue(old_pid, "/learner has no pid")
        uri = self.master.lookupNode("/learner")
        code, msg, _ = xmlrpc.client.ServerProxy(uri).shutdown("/intruder", "sockets_test")
        self.assertEqual(code, 1, "the learner refused the shutdown call: %s" % msg)
        # train.launch respawns it (respawn_delay 2 s): a new process, a new run id, training.
        self.assertTrue(wait_for(lambda: pid_of("/learner", rospy.get_name()) not in
                                 (None, old_pid), 30), "/learner was not started again")
        new_pid = pid_of("/learner", rospy.get_name())
        rospy.loginfo("sockets_test: /learner shut down by /intruder (pid %d, run %d, %d updates) "
                      "and started again (pid %d)", old_pid, before.run_id, before.updates,
                      new_pid)

        def new_run_updates():
            s = self.stats.last
            return s is not None and s.run_id != before.run_id and s.updates > 0 and s

        first = wait_for(new_run_updates, 60)
        self.assertTrue(first, "the new learner makes no updates (last stats: %s)" %
                        self.stats.last)
        # It resumed the run's checkpoint (one at least as new as the one saved before the call)
        # and counts the restart.
        self.assertEqual(first.resumes, before.resumes + 1, "the restart is not counted")
        self.assertGreaterEqual(first.checkpoint_updates, before.checkpoint_updates)
        self.assertGreaterEqual(first.updates, before.checkpoint_updates,
                                "the new learner did not resume the checkpoint")
        self.assertTrue(wait_for(lambda: self.stats.last.run_id == first.run_id and
                                 self.stats.last.updates > first.updates + 50, 30),
                        "the new learner's updates do not rise past %d" % first.updates)
        # The new process listens where the old one did.
        self.check_sockets("/learner")


if __name__ == "__main__":
    rostest.rosrun("e2dc", "sockets", SocketsTest, sys.argv)
