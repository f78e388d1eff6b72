#!/usr/bin/python3
"""The simulator's tf frames and scene markers (scene.test): what a user sees in RViz.

The hopper's bodies and geoms are read from its MJCF here, independently of the core; the markers
must name every body's frame, one marker per geom (three per capsule), be latched for a late
subscriber, and the frames must move. The walker's markers follow its episodes and its rays are
the lidar's."""
import os
import time
import unittest
import xml.etree.ElementTree as ET

import rospkg
import rospy
import rostest
import tf2_ros
from e2dc.srv import Reset
from visualization_msgs.msg import Marker, MarkerArray

from e2dc_rostest import Collector, wait_for

MARKERS_PER_GEOM = {"capsule": 3}  # a cylinder and two spheres; every other geom one marker


def mjcf_bodies_and_geoms(path):
    """[(body name, [geom type, ...])] in document order, the world body's geoms as 'world'."""
    root = ET.parse(path).getroot()
    top = root.find("default/geom")  # the top default class's geom (MuJoCo's own: a sphere)
    default_type = top.get("type", "sphere") if top is not None else "sphere"
    out = []

    def walk(elem, name):
        geoms = [g.get("type", default_type) for g in elem.findall("geom")]
        out.append((name, geoms))
        for b in elem.findall("body"):
            walk(b, b.get("name"))

    walk(root.find("worldbody"), "world")
    return out


class SceneTest(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        rospy.init_node("scene_test")
        cls.tf = tf2_ros.Buffer(cache_time=rospy.Duration(30))
        cls.listener = tf2_ros.TransformListener(cls.tf)

    def latest(self, topic, timeout=20.0):
        c = Collector(topic, MarkerArray)
        try:
            self.assertTrue(wait_for(lambda: c.count > 0, timeout), "nothing on " + topic)
            return c.last
        finally:
            c.sub.unregister()

    def lookup(self, frame, timeout=10.0):
        return self.tf.lookup_transform("world", frame, rospy.Time(0), rospy.Duration(timeout))

    def test_hopper_markers_are_the_mjcf_geoms_in_body_frames(self):
        model = os.path.join(rospkg.RosPack().get_path("e2dc"), "models", "hopper.xml")
        expected = mjcf_bodies_and_geoms(model)
        time.sleep(1.0)  # subscribe late: the markers are latched
        arr = self.latest("/hop/scene_markers")
        self.assertEqual(arr.markers[0].action, Marker.DELETEALL, "a new layout clears the old")
        per_ns = {}
        for m in arr.markers[1:]:
            self.assertEqual(m.action, Marker.ADD)
            per_ns.setdefault(m.ns, []).append(m)
        for body, geoms in expected:
            ns = "hop/" + body
            want = sum(MARKERS_PER_GEOM.get(t, 1) for t in geoms)
            got = per_ns.pop(ns, [])
            self.assertEqual(len(got), want, "%s: %d markers for geoms %s" % (ns, len(got), geoms))
            frame = "world" if body == "world" else "hop/" + body
            for m in got:
                self.assertEqual(m.header.frame_id, frame)
                self.assertEqual(m.frame_locked, body != "world")
                self.assertEqual(m.color.a, 1.0)
            self.assertEqual(len({m.id for m in got}), len(got), ns + ": ids repeat")
        self.assertEqual(per_ns, {}, "markers of no MJCF body")

    def test_every_hopper_body_is_on_tf_and_moves(self):
        bodies = [b for b, _ in mjcf_bodies_and_geoms(os.path.join(
            rospkg.RosPack().get_path("e2dc"), "models", "hopper.xml")) if b != "world"]
        self.assertEqual(bodies[0], "torso")
        first = {b: self.lookup("hop/" + b).transform for b in bodies}
        base = self.lookup("hop/base").transform
        torso = self.lookup("hop/torso").transform
        self.assertAlmostEqual(base.translation.z, torso.translation.z, delta=0.2,
                               msg="the base frame is the root body's")
        self.assertGreater(first["torso"].translation.z, first["foot"].translation.z)

        def moved():
            now = self.lookup("hop/thigh").transform.translation
            was = first["thigh"].translation
            return abs(now.x - was.x) + abs(now.z - was.z) > 1e-3

        self.assertTrue(wait_for(moved, 10.0), "the thigh frame does not move")

    def test_walker_terrain_follows_its_episodes_and_rays_are_the_lidar(self):
        arr = self.latest("/walk/scene_markers")
        bodies = [m for m in arr.markers if m.ns.startswith("walk/") and m.ns != "walk/world"]
        self.assertEqual(sorted({m.ns for m in bodies}),
                         ["walk/hull", "walk/leg1_lower", "walk/leg1_upper", "walk/leg2_lower",
                          "walk/leg2_upper"])
        ground = [m for m in arr.markers if m.ns == "walk/world"]
        self.assertGreaterEqual(len(ground), 199, "199 ground pieces and the obstacles")
        for m in bodies + ground:
            self.assertEqual(m.type, Marker.TRIANGLE_LIST)
            self.assertEqual(len(m.points) % 3, 0)
        self.lookup("walk/hull")

        markers = Collector("/walk/scene_markers", MarkerArray)
        self.assertTrue(wait_for(lambda: markers.count > 0, 10.0))
        before = markers.count
        rospy.wait_for_service("/walk/reset", 10.0)
        rospy.ServiceProxy("/walk/reset", Reset)(reseed=True, seed=12345)
        self.assertTrue(wait_for(lambda: markers.count > before, 10.0),
                        "no new markers for the new episode's terrain")
        fresh = [m for m in markers.last.markers if m.ns == "walk/world"]
        self.assertNotEqual([p.z for m in ground for p in m.points],
                            [p.z for m in fresh for p in m.points], "the terrain is unchanged")

        rays = Collector("/walk/scene_rays", Marker)
        self.assertTrue(wait_for(lambda: rays.count > 0, 10.0), "no rays")
        r = rays.last
        self.assertEqual(r.type, Marker.LINE_LIST)
        self.assertEqual(len(r.points), 20, "10 lidar rays")
        hull = self.lookup("walk/hull").transform.translation
        self.assertAlmostEqual(r.points[0].x, hull.x, delta=1.0)
        for a, b in zip(r.points[0::2], r.points[1::2]):
            length = ((a.x - b.x) ** 2 + (a.z - b.z) ** 2) ** 0.5
            self.assertLessEqual(length, 160 / 30.0 + 1e-6, "longer than the lidar's range")

    def test_scene_markers_off_shows_the_base_frame_only(self):
        self.lookup("plain/base")
        time.sleep(1.0)
        topics = dict(rospy.get_published_topics())
        self.assertNotIn("/plain/scene_markers", topics)
        self.assertFalse(self.tf.can_transform("world", "plain/cart", rospy.Time(0)))


if __name__ == "__main__":
    rostest.rosrun("e2dc", "scene_test", SceneTest)
