"""Writing simulator datasets into ROS 1 bags with rosbag's own writer (no master needed).

Topics are those of the impersonated driver (camera, camera_info, odometry, the AR.Drone's navdata)
plus the simulator's ground truth (/sim/*), the static camera mount on /tf_static (latched, so rosbag
play republishes it latched) and the ground-truth pose on /tf as world -> ground_truth/<base>.
Compression: none or bz2 (never LZ4, which other tools in our chain cannot read).
"""

from __future__ import annotations

import json

import numpy as np
import rosbag
from std_msgs.msg import String
from tf2_msgs.msg import TFMessage

from wind_turbine_inspection.drones import DroneAdapter
from wind_turbine_inspection.geometry import PinholeCamera, Transform
from wind_turbine_inspection.ros.messages import (
    camera_info,
    defects_truth_json,
    depth_image,
    detection_truth_msg,
    fill_navdata,
    odometry,
    rgb_image,
    transform_stamped,
)

COMPRESSIONS = ("none", "bz2")


def latched_header(topic: str, msg) -> dict:
    """A connection header that marks the topic latched (rosbag play then republishes it latched).
    rosbag takes it instead of the one it would build, so it must be complete."""
    return {"topic": topic, "type": msg._type, "md5sum": msg._md5sum, "message_definition": msg._full_text,
            "callerid": "/record_dataset", "latching": "1"}


class DatasetBag:
    """`with DatasetBag(path, adapter, compression) as bag:` then the write_* methods, in time order."""

    def __init__(self, path: str, adapter: DroneAdapter, compression: str = "none"):
        if compression not in COMPRESSIONS:
            raise ValueError(f"compression must be one of {', '.join(COMPRESSIONS)}, got {compression!r}")
        self.adapter = adapter
        self.path = path
        self._bag = rosbag.Bag(path, "w", compression=compression)
        self.counts = {}

    def __enter__(self) -> DatasetBag:
        return self

    def __exit__(self, *exc) -> None:
        self._bag.close()

    def write(self, topic: str, msg, stamp, latched: bool = False) -> None:
        self._bag.write(topic, msg, stamp, connection_header=latched_header(topic, msg) if latched else None)
        self.counts[topic] = self.counts.get(topic, 0) + 1

    def write_static(self, stamp, world_description: dict) -> None:
        frames = self.adapter.frames
        mount = transform_stamped(self.adapter.camera_mount(), stamp, frames.base, frames.camera)
        self.write("/tf_static", TFMessage(transforms=[mount]), stamp, latched=True)
        self.write("/sim/turbine", String(data=json.dumps(world_description)), stamp, latched=True)

    def write_camera(self, stamp, rgb: np.ndarray, camera: PinholeCamera) -> None:
        frame = self.adapter.frames.camera
        self.write(self.adapter.topics.image, rgb_image(rgb, stamp, frame), stamp)
        self.write(self.adapter.topics.camera_info, camera_info(camera, stamp, frame), stamp)

    def write_depth(self, stamp, depth: np.ndarray) -> None:
        self.write("/sim/depth", depth_image(depth, stamp, self.adapter.frames.camera), stamp)

    def write_ground_truth(self, stamp, pose: Transform, body_velocity, yaw_rate: float) -> None:
        base = self.adapter.frames.base
        msg = odometry(pose, body_velocity, stamp, "world", base, yaw_rate)
        self.write("/sim/ground_truth", msg, stamp)
        if self.adapter.topics.ground_truth:
            self.write(self.adapter.topics.ground_truth, msg, stamp)
        truth_tf = transform_stamped(pose, stamp, "world", f"ground_truth/{base}")
        self.write("/tf", TFMessage(transforms=[truth_tf]), stamp)

    def write_odometry(self, stamp, pose: Transform, body_velocity) -> None:
        frames = self.adapter.frames
        odom_frame = frames.odom or "odom"
        self.write(self.adapter.topics.odometry, odometry(pose, body_velocity, stamp, odom_frame, frames.base), stamp)
        if frames.driver_publishes_odom_tf:
            self.write("/tf", TFMessage(transforms=[transform_stamped(pose, stamp, odom_frame, frames.base)]), stamp)

    def write_navdata(self, stamp, pose: Transform, body_velocity, height: float, time_s: float) -> None:
        """The AR.Drone's Navdata (flying state HOVERING: the recorded flights are airborne throughout)."""
        from wind_turbine_inspection.drones import FlyingState
        from wind_turbine_inspection.drones.driver_messages import message_class

        config = self.adapter.config
        msg = message_class(config.message_types["flying_state"])()
        msg.header.stamp, msg.header.frame_id = stamp, self.adapter.frames.base
        setattr(msg, config.flying_state.field, self.adapter.flying_state_code(FlyingState.HOVERING))
        if config.flying_state.battery_field:
            setattr(msg, config.flying_state.battery_field, 100.0)
        fill_navdata(msg, pose, body_velocity, height, time_s)
        self.write(self.adapter.topics.flying_state, msg, stamp)

    def write_detection_truth(self, stamp, truth, camera: PinholeCamera) -> None:
        self.write("/sim/detection_truth", detection_truth_msg(truth, camera, stamp, self.adapter.frames.camera), stamp)
        if truth.defects:
            self.write("/sim/defects", String(data=defects_truth_json(truth)), stamp)
