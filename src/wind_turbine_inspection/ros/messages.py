"""Building standard ROS messages from the cores' types (images, camera_info, odometry, TF, detections)."""

from __future__ import annotations

import json
import math

import numpy as np
from geometry_msgs.msg import TransformStamped
from nav_msgs.msg import Odometry
from sensor_msgs.msg import CameraInfo, Image

from wind_turbine_inspection.geometry import PinholeCamera, Transform
from wind_turbine_inspection.msg import TurbineDetection


def fill_transform(msg, transform: Transform) -> None:
    (msg.translation.x, msg.translation.y, msg.translation.z) = (float(v) for v in transform.translation)
    (msg.rotation.x, msg.rotation.y, msg.rotation.z, msg.rotation.w) = (float(v) for v in transform.quaternion_xyzw)


def fill_pose(msg, transform: Transform) -> None:
    (msg.position.x, msg.position.y, msg.position.z) = (float(v) for v in transform.translation)
    (msg.orientation.x, msg.orientation.y, msg.orientation.z,
     msg.orientation.w) = (float(v) for v in transform.quaternion_xyzw)


def rgb_image(rgb: np.ndarray, stamp, frame_id: str) -> Image:
    msg = Image()
    msg.header.stamp, msg.header.frame_id = stamp, frame_id
    msg.height, msg.width = rgb.shape[:2]
    msg.encoding, msg.is_bigendian, msg.step = "rgb8", 0, rgb.shape[1] * 3
    msg.data = np.ascontiguousarray(rgb, dtype=np.uint8).tobytes()
    return msg


def depth_image(depth: np.ndarray, stamp, frame_id: str) -> Image:
    msg = Image()
    msg.header.stamp, msg.header.frame_id = stamp, frame_id
    msg.height, msg.width = depth.shape
    msg.encoding, msg.is_bigendian, msg.step = "32FC1", 0, depth.shape[1] * 4
    msg.data = np.ascontiguousarray(depth, dtype=np.float32).tobytes()
    return msg


def camera_info(camera: PinholeCamera, stamp, frame_id: str) -> CameraInfo:
    msg = CameraInfo()
    msg.header.stamp, msg.header.frame_id = stamp, frame_id
    for key, value in camera.camera_info_fields().items():
        setattr(msg, key, value)
    return msg


def odometry(pose: Transform, body_velocity, stamp, frame_id: str, child: str, yaw_rate: float = 0.0) -> Odometry:
    msg = Odometry()
    msg.header.stamp, msg.header.frame_id, msg.child_frame_id = stamp, frame_id, child
    fill_pose(msg.pose.pose, pose)
    (msg.twist.twist.linear.x, msg.twist.twist.linear.y, msg.twist.twist.linear.z) = (float(v) for v in body_velocity)
    msg.twist.twist.angular.z = float(yaw_rate)
    return msg


def fill_navdata(msg, pose: Transform, body_velocity, height: float, time_s: float) -> None:
    """The ardrone_autonomy Navdata fields beside state and battery, in the driver's units: rotX/Y/Z
    in degrees, vx/vy/vz in mm/s in the body frame, altd (the altimeter) in mm above the ground, tm in
    microseconds. Fields the message lacks are skipped."""
    rpy = np.degrees(pose.rpy)
    for name, value in (("rotX", rpy[0]), ("rotY", rpy[1]), ("rotZ", rpy[2]),
                        ("vx", body_velocity[0] * 1000.0), ("vy", body_velocity[1] * 1000.0),
                        ("vz", body_velocity[2] * 1000.0), ("tm", time_s * 1e6)):
        if hasattr(msg, name):
            setattr(msg, name, float(value))
    if hasattr(msg, "altd"):
        msg.altd = int(round(height * 1000.0))


def transform_stamped(transform: Transform, stamp, parent: str, child: str) -> TransformStamped:
    msg = TransformStamped()
    msg.header.stamp, msg.header.frame_id, msg.child_frame_id = stamp, parent, child
    fill_transform(msg.transform, transform)
    return msg


def defects_truth_json(truth) -> str:
    """The defects' visibility in one frame, as JSON (the /sim/defects message): index, blade, kind,
    pixel, visible, pixels_across."""
    def number(v):
        return round(float(v), 2) if math.isfinite(float(v)) else None

    return json.dumps([{"index": d.index, "blade": d.blade, "kind": d.kind, "u": number(d.uv[0]), "v": number(d.uv[1]),
                        "visible": bool(d.visible), "pixels_across": number(d.pixels_across)}
                       for d in truth.defects])


def detection_truth_msg(truth, camera: PinholeCamera, stamp, frame_id: str) -> TurbineDetection:
    """The simulator's true hub and blades for one frame, as a TurbineDetection (method ground_truth)."""
    msg = TurbineDetection()
    msg.header.stamp, msg.header.frame_id = stamp, frame_id
    msg.found = bool(truth.rotor_in_view)
    msg.hub_u, msg.hub_v = (float(v) for v in np.nan_to_num(truth.hub_uv, nan=-1.0))
    msg.blade_angles = [float(a) for a in truth.blade_angles]
    msg.blade_lengths_px = [float(v) for v in np.nan_to_num(truth.blade_lengths_px, nan=0.0)]
    msg.confidence, msg.method = 1.0, "ground_truth"
    msg.image_width, msg.image_height = camera.width, camera.height
    return msg


def detection_msg(detection, stamp, frame_id: str, width: int, height: int) -> TurbineDetection:
    """A detector's Detection as a TurbineDetection (stamp = the image's)."""
    from wind_turbine_inspection.msg import LineSegment

    msg = TurbineDetection()
    msg.header.stamp, msg.header.frame_id = stamp, frame_id
    msg.found = bool(detection.found)
    if detection.found:
        msg.hub_u, msg.hub_v = (float(v) for v in detection.hub_uv)
        msg.blade_angles = [float(a) for a in detection.blade_angles]
        msg.blade_lengths_px = [float(v) for v in detection.blade_lengths_px]
        msg.confidence = float(detection.confidence)
    msg.method = detection.method
    msg.segments = [LineSegment(u1=float(s.u1), v1=float(s.v1), u2=float(s.u2), v2=float(s.v2), blade=int(s.blade))
                    for s in detection.segments]
    msg.image_width, msg.image_height = int(width), int(height)
    return msg
