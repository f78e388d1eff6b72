#!/usr/bin/python3
"""RViz shows the robot and it moves, and the simulator records a video (rviz.test).

On a virtual display (Xvfb, its number chosen by Xvfb itself), `roslaunch e2dc eval.launch
checkpoint:=... task:=hopper mode:=realtime rviz:=true record:=FILE` with a checkpoint the test
writes with e2dc_train. Screenshots of the display (imagemagick's `import`, as PPM, read with
numpy) must show pixels of the hopper's colour (its MJCF rgba 0.8 0.6 0.4, lit: red > green >
blue) in the 3-D view, and two screenshots some seconds apart must differ there: the hopper falls
and restarts. The video of the first episode, read back with ffprobe, has the frames the
simulator says it wrote (on /rosout), at the default 480 x 480.
"""
import os
import shutil
import signal
import subprocess
import tempfile
import time
import unittest

import numpy as np
import roslib.packages
import rospkg
import rospy
import rostest
from rosgraph_msgs.msg import Log

from e2dc_rostest import RosoutWatch, wait_for

WIDTH, HEIGHT = 1024, 768
ROBOT_PIXELS = 300  # of the hopper's colour in the 3-D view: it covers several thousand


def read_ppm(data):
    """A binary PPM (P6, maxval 255) as an H x W x 3 uint8 array."""
    fields, pos = [], 0
    while len(fields) < 4:
        while data[pos:pos + 1].isspace():
            pos += 1
        if data[pos:pos + 1] == b"#":
            pos = data.index(b"\n", pos) + 1
            continue
        end = pos
        while not data[end:end + 1].isspace():
            end += 1
        fields.append(data[pos:end])
        pos = end
    if fields[0] != b"P6" or fields[3] != b"255":
        raise ValueError("not an 8-bit binary PPM: %r" % fields)
    w, h = int(fields[1]), int(fields[2])
    pixels = np.frombuffer(data[pos + 1:pos + 1 + w * h * 3], dtype=np.uint8)
    return pixels.reshape(h, w, 3)


def robot_mask(img):
    """Pixels of the hopper's tan in the 3-D view (the right 60% of the window, below the tool
    bar): red above green above blue by a margin, bright enough to be lit geometry."""
    h, w, _ = img.shape
    view = img[int(0.1 * h):int(0.95 * h), int(0.4 * w):].astype(int)
    r, g, b = view[..., 0], view[..., 1], view[..., 2]
    return (r > 90) & (r - g > 15) & (g - b > 15)


class RvizTest(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        rospy.init_node("rviz_test")
        cls.rosout = RosoutWatch(level=Log.INFO)
        cls.tmp = tempfile.mkdtemp(prefix="e2dc_rviz_test_")
        cls.procs = []
        share = rospkg.RosPack().get_path("e2dc")
        # The display: Xvfb picks a free number and writes it to the pipe.
        r, w = os.pipe()
        cls.xvfb = subprocess.Popen(
            ["Xvfb", "-displayfd", str(w), "-screen", "0", "%dx%dx24" % (WIDTH, HEIGHT),
             "-nolisten", "tcp"], pass_fds=(w,), stdout=subprocess.DEVNULL,
            stderr=open(os.path.join(cls.tmp, "xvfb.log"), "w"))
        os.close(w)
        with os.fdopen(r) as f:
            cls.display = ":" + f.readline().strip()
        # A checkpoint of the paper's sizes (what eval.launch's agent loads) after 10 updates.
        ckpt = os.path.join(cls.tmp, "hopper.ckpt")
        train = roslib.packages.find_node("e2dc", "e2dc_train")[0]
        subprocess.run([train, "--config", os.path.join(share, "config/variants/e2dc.yaml"),
                        "--config", os.path.join(share, "config/tasks/hopper.yaml"),
                        "--steps", "1010", "--warmup_steps", "1000", "--eval_every", "0",
                        "--checkpoint", ckpt], check=True, stdout=subprocess.DEVNULL,
                       timeout=120)
        env = dict(os.environ, DISPLAY=cls.display, ROS_HOME=os.path.join(cls.tmp, "ros"))
        cls.launch_log = open(os.path.join(cls.tmp, "launch.log"), "w")
        cls.video = os.path.join(cls.tmp, "hopper.mp4")
        cls.launch = subprocess.Popen(
            ["roslaunch", "e2dc", "eval.launch", "checkpoint:=" + ckpt, "task:=hopper",
             "mode:=realtime", "rviz:=true", "record:=" + cls.video, "output:=screen"], env=env,
            stdout=cls.launch_log, stderr=subprocess.STDOUT, start_new_session=True)

    @classmethod
    def tearDownClass(cls):
        for p in (cls.launch, cls.xvfb):
            if p.poll() is None:
                os.killpg(p.pid, signal.SIGINT) if p is cls.launch else p.terminate()
                try:
                    p.wait(timeout=30)
                except subprocess.TimeoutExpired:
                    p.kill()
        try:  # the launch's nodes too, should any outlive roslaunch
            os.killpg(cls.launch.pid, signal.SIGKILL)
        except ProcessLookupError:
            pass
        cls.launch_log.close()
        shutil.rmtree(cls.tmp, ignore_errors=True)

    def screenshot(self):
        out = subprocess.run(["import", "-display", self.display, "-window", "root", "-depth", "8",
                              "ppm:-"],
                             stdout=subprocess.PIPE, stderr=subprocess.DEVNULL, timeout=30)
        return read_ppm(out.stdout) if out.returncode == 0 and out.stdout else None

    def launch_output(self, full=False):
        with open(os.path.join(self.tmp, "launch.log")) as f:
            text = f.read()
        return text if full else text[-3000:]

    def test_the_first_episode_is_recorded(self):
        done = self.rosout.wait("/actor_0/sim", "sim_node: recorded", timeout=120.0)
        self.assertTrue(done, "no video closed after 120 s:\n" + self.launch_output())
        frames = int(done[0].split("sim_node: recorded ")[1].split()[0])
        probe = subprocess.run(
            ["ffprobe", "-v", "error", "-count_frames", "-show_entries",
             "stream=width,height,nb_read_frames", "-of", "csv=p=0", self.video],
            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, timeout=60)
        self.assertEqual(probe.returncode, 0, probe.stderr)
        width, height, count = (int(v) for v in probe.stdout.strip().split(","))
        self.assertEqual((width, height), (480, 480))
        self.assertEqual(count, frames, "the file holds the frames the simulator wrote")
        self.assertGreaterEqual(count, 2, "a frame after the reset and one per step")

    def test_the_robot_is_drawn_and_moves(self):
        shots = []

        def robot_drawn():
            img = self.screenshot()
            if img is not None and robot_mask(img).sum() >= ROBOT_PIXELS:
                shots.append(img)
                return True
            return False

        self.assertTrue(wait_for(robot_drawn, 120.0, period=2.0),
                        "no hopper in RViz's view after 120 s:\n" + self.launch_output())
        first = robot_mask(shots[0])

        def moved():
            img = self.screenshot()
            if img is None:
                return False
            now = robot_mask(img)
            return now.sum() >= ROBOT_PIXELS and (now ^ first).sum() >= ROBOT_PIXELS // 3

        self.assertTrue(wait_for(moved, 60.0, period=2.0),
                        "the hopper in RViz did not move in 60 s:\n" + self.launch_output())


if __name__ == "__main__":
    rostest.rosrun("e2dc", "rviz_test", RvizTest)
