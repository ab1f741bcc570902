"""The schema of config/drones/*.yaml: everything that differs between the drones' drivers as data.

Behaviour that is not data (how a Twist is formed, how a photo is taken) lives in the per-drone
adapter modules; this file only describes and checks the YAML.
"""

from __future__ import annotations

import dataclasses
from typing import Dict, Literal, Optional, Tuple

from wind_turbine_inspection.drones.flying_state import FlyingState
from wind_turbine_inspection.geometry import PinholeCamera
from wind_turbine_inspection.schema import ConfigError, require


@dataclasses.dataclass(frozen=True)
class TopicsConfig:
    """Topic names, absolute, exactly as the driver publishes and subscribes them."""

    takeoff: str
    land: str
    emergency: str
    cmd_vel: str
    image: str
    camera_info: str
    flying_state: str
    odometry: Optional[str] = None
    snapshot: Optional[str] = None
    battery: Optional[str] = None
    # Simulator truth (tum_simulator, ours): for evaluation only, never read by the flight code.
    ground_truth: Optional[str] = None

    def validate(self) -> None:
        for name, value in dataclasses.asdict(self).items():
            if value is not None:
                require(value.startswith("/") and " " not in value, name,
                        f"topic names must be absolute, got {value!r}")

    def named(self) -> Dict[str, str]:
        return {k: v for k, v in dataclasses.asdict(self).items() if v is not None}


@dataclasses.dataclass(frozen=True)
class CommandConfig:
    """What a Twist on cmd_vel means to the driver, and how often it must hear one."""

    semantics: Literal["normalised_tilt", "velocity"]
    max_vertical_speed: float  # m/s
    max_yaw_rate_deg: float  # deg/s
    rate_hz: float  # how often the flight code publishes cmd_vel
    max_tilt_deg: Optional[float] = None  # normalised_tilt: the drone's configured maximum tilt
    linear_drag: Optional[float] = None  # normalised_tilt: 1/s, for the tilt <-> steady speed relation
    velocity_time_constant: float = 0.6  # normalised_tilt: s, of the inner velocity loop (commands.py)
    max_horizontal_speed: Optional[float] = None  # velocity: m/s per axis
    # Seconds without a new cmd_vel after which the driver hovers by itself; None = it keeps the last one.
    timeout: Optional[float] = None
    # ardrone_autonomy: an all-zero Twist switches the drone into its own position-hold (hover) mode.
    zero_twist_hovers: bool = False

    def validate(self) -> None:
        require(self.max_vertical_speed > 0, "max_vertical_speed", "must be > 0")
        require(self.max_yaw_rate_deg > 0, "max_yaw_rate_deg", "must be > 0")
        require(self.rate_hz > 0, "rate_hz", "must be > 0")
        require(self.velocity_time_constant > 0, "velocity_time_constant", "must be > 0")
        if self.semantics == "normalised_tilt":
            require(self.max_tilt_deg is not None and 0 < self.max_tilt_deg < 60, "max_tilt_deg",
                    "normalised_tilt needs a maximum tilt in (0, 60) degrees")
            require(self.linear_drag is not None and self.linear_drag > 0, "linear_drag",
                    "normalised_tilt needs a positive linear drag (1/s)")
        else:
            require(self.max_horizontal_speed is not None and self.max_horizontal_speed > 0,
                    "max_horizontal_speed", "velocity semantics needs a positive maximum horizontal speed")
        if self.timeout is not None:
            require(self.timeout > 0, "timeout", "must be > 0")
            # Two messages per timeout window, so one late message never makes the drone hover.
            require(self.rate_hz >= 2.0 / self.timeout, "rate_hz",
                    f"must be at least {2.0 / self.timeout:g} Hz for the driver's {self.timeout:g} s timeout")


@dataclasses.dataclass(frozen=True)
class FramesConfig:
    """TF frame names, and where the camera sits on the body (base -> camera optical frame, URDF rpy)."""

    base: str
    camera: str
    camera_mount_xyz: Tuple[float, float, float]
    camera_mount_rpy_deg: Tuple[float, float, float]
    odom: Optional[str] = None
    # The driver broadcasts odom -> base itself; then SLAM publishes map -> odom (DESIGN.md, Frames).
    driver_publishes_odom_tf: bool = False
    # The driver (or its description package) broadcasts base -> camera; else we must.
    driver_publishes_camera_tf: bool = False
    # The camera keeps the horizon level whatever the body's tilt (the Bebop 2 crops a level view out of
    # its fisheye): its frame is the body's heading frame, not the tilted body's.
    camera_stabilised: bool = False

    def validate(self) -> None:
        require(bool(self.base) and bool(self.camera), "base", "frame names must not be empty")
        require(not self.driver_publishes_odom_tf or bool(self.odom), "odom",
                "driver_publishes_odom_tf needs the odom frame's name")


@dataclasses.dataclass(frozen=True)
class CameraConfig:
    """The front camera's stream and default calibration (used until camera_info arrives)."""

    width: int
    height: int
    fx: float
    fy: float
    cx: float
    cy: float
    encoding: str
    distortion_model: str = "plumb_bob"
    distortion: Tuple[float, ...] = (0.0, 0.0, 0.0, 0.0, 0.0)
    rate_hz: float = 30.0

    def validate(self) -> None:
        self.pinhole()  # raises with the field's name when the calibration is unusable
        require(self.encoding in ("rgb8", "bgr8", "mono8", "bgra8", "rgba8"), "encoding",
                f"unsupported image encoding {self.encoding!r}")
        require(self.rate_hz > 0, "rate_hz", "must be > 0")

    def pinhole(self) -> PinholeCamera:
        return PinholeCamera(width=self.width, height=self.height, fx=self.fx, fy=self.fy, cx=self.cx,
                             cy=self.cy, distortion=self.distortion, distortion_model=self.distortion_model)


@dataclasses.dataclass(frozen=True)
class PhotoConfig:
    """How an inspection photo is taken: the drone's own camera on a topic, or saving the stream frame."""

    mechanism: Literal["snapshot_topic", "save_frame"]


@dataclasses.dataclass(frozen=True)
class StateDecodingConfig:
    """How to read the flying state (and battery) out of the driver's messages."""

    field: str  # field of the flying-state message that holds the code
    # state -> the driver's codes for it, the canonical one (what a simulator publishes) first.
    # Keyed by state, not by code: ROS parameters (XML-RPC) only take string keys.
    codes: Dict[FlyingState, Tuple[int, ...]]
    battery_field: Optional[str] = None  # field of the battery message holding percent (0-100)

    def validate(self) -> None:
        seen: Dict[int, FlyingState] = {}
        for state, codes in self.codes.items():
            require(bool(codes), f"codes.{state.value}", "lists no code")
            for code in codes:
                require(code not in seen, f"codes.{state.value}",
                        f"code {code} is already {seen.get(code, state).value}")
                seen[code] = state
        for state in (FlyingState.LANDED, FlyingState.TAKING_OFF, FlyingState.LANDING):
            require(state in self.codes, "codes", f"no code decodes to {state.value}")
        require(any(s.airborne for s in self.codes), "codes", "no code decodes to hovering or flying")


@dataclasses.dataclass(frozen=True)
class DroneConfig:
    """One file of config/drones/: a drone and the driver that talks to it."""

    name: str
    driver: str  # the ROS driver package, for the reader and the README
    adapter: Literal["bebop2", "ardrone2", "tum_sim"]
    topics: TopicsConfig
    message_types: Dict[str, str]
    command: CommandConfig
    flying_state: StateDecodingConfig
    frames: FramesConfig
    camera: CameraConfig
    photo: PhotoConfig

    def validate(self) -> None:
        topics = self.topics.named()
        for key in self.message_types:
            require(key in topics, f"message_types.{key}", "names no configured topic")
        for key in topics:
            require(key in self.message_types, f"message_types.{key}", f"missing the type of topic {key!r}")
        for key, value in self.message_types.items():
            require(value.count("/") == 1, f"message_types.{key}", f"expected package/Type, got {value!r}")
        if self.photo.mechanism == "snapshot_topic":
            require(self.topics.snapshot is not None, "topics.snapshot", "the snapshot_topic mechanism needs it")
        if self.topics.battery is not None:
            require(self.flying_state.battery_field is not None, "flying_state.battery_field",
                    "a battery topic needs the field that holds the percentage")
        if self.command.zero_twist_hovers and self.command.semantics != "normalised_tilt":
            raise ConfigError("command.zero_twist_hovers", "only ardrone_autonomy's tilt commands hover on zero")
