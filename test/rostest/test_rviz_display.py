#!/usr/bin/env python3
"""rviz/inspection.rviz in a real rviz under Xvfb: the test publishes one message of every displayed
type (TF, plan markers and path, the mission's plan, flown path, map points, mission state text, camera image), takes a
screenshot, and asserts that rviz stayed up and drew our data (the colours only our messages use).
The screenshot is kept as a test artefact."""

import os
import shutil
import signal
import subprocess
import time
import unittest

import cv2
import numpy as np
import rospy
import rostest
import tf2_ros
from geometry_msgs.msg import Point, PoseStamped, TransformStamped
from nav_msgs.msg import Path
from sensor_msgs import point_cloud2
from sensor_msgs.msg import Image, PointCloud2
from std_msgs.msg import ColorRGBA, Header
from visualization_msgs.msg import Marker, MarkerArray

RED = (255, 0, 0)  # hub marker, 3D view
MAGENTA = (255, 0, 255)  # camera image, image panel
GREEN = (0, 255, 0)  # the plan the mission flies (/inspection/path), 3D view


def start_xvfb():
    for number in range(90, 140):
        if not os.path.exists(f"/tmp/.X{number}-lock") and not os.path.exists(f"/tmp/.X11-unix/X{number}"):
            break
    else:
        raise RuntimeError("no free X display number in :90-:139")
    if shutil.which("Xvfb") is None:
        raise RuntimeError("Xvfb is not installed (Debian package xvfb): this test cannot run without it")
    proc = subprocess.Popen(["Xvfb", f":{number}", "-screen", "0", "1280x1024x24", "+extension", "GLX",
                             "-nolisten", "tcp"], stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    deadline = time.monotonic() + 10.0
    while not os.path.exists(f"/tmp/.X11-unix/X{number}"):
        if proc.poll() is not None or time.monotonic() > deadline:
            raise RuntimeError(f"Xvfb :{number} did not start")
        time.sleep(0.1)
    return proc, f":{number}"


def transform(parent, child, xyz, quaternion_xyzw):
    t = TransformStamped()
    t.header.stamp = rospy.Time.now()
    t.header.frame_id, t.child_frame_id = parent, child
    t.transform.translation.x, t.transform.translation.y, t.transform.translation.z = xyz
    (t.transform.rotation.x, t.transform.rotation.y, t.transform.rotation.z,
     t.transform.rotation.w) = quaternion_xyzw
    return t


def colour(rgb, a=1.0):
    return ColorRGBA(rgb[0] / 255.0, rgb[1] / 255.0, rgb[2] / 255.0, a)


def plan_markers(stamp):
    hub = Marker(header=Header(stamp=stamp, frame_id="map"), ns="hub", id=0, type=Marker.SPHERE,
                 action=Marker.ADD)
    hub.pose.position = Point(10.0, 0.0, 5.0)
    hub.pose.orientation.w = 1.0
    hub.scale.x = hub.scale.y = hub.scale.z = 2.0
    hub.color = colour(RED)
    blades = Marker(header=hub.header, ns="blades", id=1, type=Marker.LINE_LIST, action=Marker.ADD)
    blades.pose.orientation.w = 1.0
    blades.scale.x = 0.3
    blades.color = colour((230, 230, 230))
    for dy, dz in ((0.0, 4.0), (3.5, -2.0), (-3.5, -2.0)):
        blades.points += [Point(10.0, 0.0, 5.0), Point(10.0, dy, 5.0 + dz)]
    return MarkerArray(markers=[hub, blades])


def path(stamp, points):
    msg = Path(header=Header(stamp=stamp, frame_id="map"))
    for x, y, z in points:
        pose = PoseStamped(header=msg.header)
        pose.pose.position = Point(x, y, z)
        pose.pose.orientation.w = 1.0
        msg.poses.append(pose)
    return msg


def state_text(stamp):
    marker = Marker(header=Header(stamp=stamp, frame_id="base_link"), ns="state", id=0,
                    type=Marker.TEXT_VIEW_FACING, action=Marker.ADD, text="INSPECT blade 1/3: TRANSLATION")
    marker.pose.position.z = 1.0
    marker.pose.orientation.w = 1.0
    marker.scale.z = 0.6
    marker.color = colour((255, 255, 255))
    return marker


def camera_image(stamp):
    rgb = np.zeros((360, 640, 3), np.uint8)
    rgb[:] = (40, 90, 160)
    rgb[90:270, 160:480] = MAGENTA
    msg = Image(header=Header(stamp=stamp, frame_id="camera_optical"), height=360, width=640,
                encoding="rgb8", is_bigendian=0, step=640 * 3, data=rgb.tobytes())
    return msg


def count_colour(image_rgb, rgb, tolerance=40):
    diff = np.abs(image_rgb.astype(int) - np.array(rgb)[None, None, :]).max(axis=2)
    return int((diff <= tolerance).sum())


class TestRvizDisplay(unittest.TestCase):
    def setUp(self):
        self.xvfb, self.display = start_xvfb()
        self.rviz = None

    def tearDown(self):
        for proc in (self.rviz, self.xvfb):
            if proc is not None and proc.poll() is None:
                proc.send_signal(signal.SIGINT)
                try:
                    proc.wait(10)
                except subprocess.TimeoutExpired:
                    proc.kill()

    def test_rviz_shows_every_display(self):
        config = rospy.get_param("~config")
        shot = rospy.get_param("~screenshot")
        os.makedirs(os.path.dirname(shot), exist_ok=True)
        env = dict(os.environ, DISPLAY=self.display, LIBGL_ALWAYS_SOFTWARE="1")
        log = open(shot.replace(".png", ".log"), "wb")
        self.rviz = subprocess.Popen(["rviz", "-d", config], env=env, stdout=log, stderr=subprocess.STDOUT)

        static = tf2_ros.StaticTransformBroadcaster()
        static.sendTransform([transform("map", "base_link", (0.0, 0.0, 1.5), (0, 0, 0, 1)),
                              transform("base_link", "camera_optical", (0.1, 0, 0), (-0.5, 0.5, -0.5, 0.5))])
        markers = rospy.Publisher("/planner/markers", MarkerArray, queue_size=1, latch=True)
        plan = rospy.Publisher("/planner/path", Path, queue_size=1, latch=True)
        mission_plan = rospy.Publisher("/inspection/path", Path, queue_size=1, latch=True)
        flown = rospy.Publisher("/slam/path", Path, queue_size=1, latch=True)
        cloud = rospy.Publisher("/slam/map_points", PointCloud2, queue_size=1, latch=True)
        state = rospy.Publisher("/inspection/state_marker", Marker, queue_size=1, latch=True)
        image = rospy.Publisher("/detection/debug_image", Image, queue_size=1, latch=True)
        rng = np.random.default_rng(1)
        points = np.column_stack([np.full(300, 10.5), rng.uniform(-4, 4, 300), rng.uniform(1, 9, 300)])

        red = magenta = green = 0
        frame = None
        deadline = time.monotonic() + 120.0
        while time.monotonic() < deadline:
            self.assertIsNone(self.rviz.poll(), f"rviz exited with status {self.rviz.returncode} (see {log.name})")
            stamp = rospy.Time.now()
            markers.publish(plan_markers(stamp))
            plan.publish(path(stamp, [(0, 0, 1.5), (7, 0, 5), (7, 0, 9), (7, 3, 3), (7, 0, 5)]))
            mission_plan.publish(path(stamp, [(0, 0, 1.5), (7, 0.5, 5), (7, 0.5, 9), (7, -3, 3), (0, 0, 1.5)]))
            flown.publish(path(stamp, [(0, 0, 1.5), (3, 0.2, 3), (6, -0.2, 4.8)]))
            cloud.publish(point_cloud2.create_cloud_xyz32(Header(stamp=stamp, frame_id="map"), points.tolist()))
            state.publish(state_text(stamp))
            image.publish(camera_image(stamp))
            time.sleep(3.0)
            grab = subprocess.run(["import", "-display", self.display, "-window", "root", shot],
                                  capture_output=True, text=True)
            self.assertEqual(grab.returncode, 0, f"screenshot failed: {grab.stderr}")
            frame = cv2.cvtColor(cv2.imread(shot, cv2.IMREAD_COLOR), cv2.COLOR_BGR2RGB)
            red, magenta = count_colour(frame, RED), count_colour(frame, MAGENTA)
            green = count_colour(frame, GREEN, tolerance=60)
            if red > 200 and magenta > 2000 and green > 100:
                break
        self.assertIsNotNone(frame, "no screenshot was taken")
        self.assertIsNone(self.rviz.poll(), "rviz did not stay up")
        self.assertGreater(red, 200, f"the 3D view does not show the hub marker (red pixels: {red}); see {shot}")
        self.assertGreater(magenta, 2000, f"the image panel does not show the camera image ({magenta}); see {shot}")
        self.assertGreater(green, 100, f"the 3D view does not show the plan flown ({green} green pixels); see {shot}")
        # more than our two colours and the background: the grid, paths and text were drawn too
        distinct = len(np.unique((frame // 32).reshape(-1, 3), axis=0))
        self.assertGreater(distinct, 8, f"the screenshot is nearly uniform ({distinct} colour bins)")


if __name__ == "__main__":
    rospy.init_node("test_rviz_display")
    rostest.rosrun("wind_turbine_inspection", "rviz_display", TestRvizDisplay)
