"""The drone adapter: everything the flight code must know about one drone and its driver, ROS-free.

The flight code asks for a `BodyVelocity` and gets the `TwistCommand` this drone's driver expects;
it hands over a driver message and gets a `FlyingState` or a battery percentage back. Topic names,
frames, the camera's default calibration and the photo mechanism come from config/drones/*.yaml.
Subclasses (bebop2, ardrone2, tum_sim) hold what is behaviour rather than data.
"""

from __future__ import annotations

import math
from typing import Any, ClassVar, Optional, Tuple, Union

from wind_turbine_inspection.drones.commands import (
    BodyVelocity,
    NormalisedTilt,
    TiltSetpoint,
    TwistCommand,
    Velocity,
    VelocitySetpoint,
)
from wind_turbine_inspection.drones.config import DroneConfig
from wind_turbine_inspection.drones.flying_state import FlyingState, FlyingStateTable
from wind_turbine_inspection.geometry import PinholeCamera, Transform, rotate_xy


class DroneAdapter:
    adapter_name: ClassVar[str] = ""

    def __init__(self, config: DroneConfig):
        if config.adapter != self.adapter_name:
            raise ValueError(f"{type(self).__name__} cannot drive a {config.adapter!r} configuration")
        self.config = config
        self.states = FlyingStateTable(config.flying_state.codes)
        command = config.command
        if command.semantics == "normalised_tilt":
            self.mapping: Union[NormalisedTilt, Velocity] = NormalisedTilt(
                max_tilt=math.radians(command.max_tilt_deg), max_vertical_speed=command.max_vertical_speed,
                max_yaw_rate=math.radians(command.max_yaw_rate_deg), linear_drag=command.linear_drag,
                velocity_time_constant=command.velocity_time_constant)
        else:
            self.mapping = Velocity(max_horizontal_speed=command.max_horizontal_speed,
                                    max_vertical_speed=command.max_vertical_speed,
                                    max_yaw_rate=math.radians(command.max_yaw_rate_deg))

    @property
    def name(self) -> str:
        return self.config.name

    @property
    def topics(self):
        return self.config.topics

    @property
    def frames(self):
        return self.config.frames

    # --- commands -----------------------------------------------------------------------------

    def command(self, cmd: BodyVelocity, measured: Optional[BodyVelocity] = None) -> TwistCommand:
        """The Twist that makes this drone fly `cmd`; a non-finite request gives the hover command.
        `measured` (the body velocity now) lets a tilt-commanded drone reach the speed faster."""
        if not cmd.is_finite():
            return self.hover()
        if measured is not None and not measured.is_finite():
            measured = None
        return self.mapping.to_twist(cmd, measured)

    def hold_command(self, pitch_forward: float, roll_left: float) -> BodyVelocity:
        """The command that holds the drone as its autopilot's hover holds it now, tilted this way
        against the wind (rad; nose down and to the left positive): the controller's first wind
        estimate, so that taking over from the hover does not let the wind carry the drone off."""
        vx, vy = self.mapping.hold_velocity(pitch_forward, roll_left)
        return BodyVelocity(vx=vx, vy=vy)

    def hold_command_from_pose(self, attitude: Transform, yaw: Optional[float] = None) -> Tuple[float, float]:
        """hold_command for a drone tilted as `attitude` says (base_link in a gravity-aligned frame,
        REP-103: roll about x, nose-down pitch positive), in the x and y of a frame where the drone's
        heading is `yaw` (default: the attitude's own frame)."""
        roll, pitch, own_yaw = attitude.rpy
        hold = self.hold_command(pitch, -roll)  # rolling right (positive roll) accelerates to the right
        return rotate_xy(hold.vx, hold.vy, own_yaw if yaw is None else yaw)

    def tilt_load(self, attitude: Transform) -> Optional[float]:
        """How much of its tilt limit the drone, tilted as `attitude` says (base_link in a
        gravity-aligned frame), flies now (`NormalisedTilt.tilt_load`); None for a drone commanded by
        velocity, whose tilt limit is its own autopilot's business, or a non-finite attitude."""
        if not isinstance(self.mapping, NormalisedTilt):
            return None
        roll, pitch, _ = attitude.rpy
        if not (math.isfinite(roll) and math.isfinite(pitch)):
            return None
        return self.mapping.tilt_load(pitch, -roll)

    def hover(self) -> TwistCommand:
        """The Twist that holds the drone where it is: all zero for every driver we know."""
        return TwistCommand()

    def interpret(self, twist: TwistCommand) -> Union[TiltSetpoint, VelocitySetpoint]:
        """What the drone does with a Twist (the simulator's side of the interface)."""
        return self.mapping.interpret(twist)

    @property
    def command_period(self) -> float:
        return 1.0 / self.config.command.rate_hz

    @property
    def hovers_on_silence(self) -> bool:
        """True if the driver hovers by itself when cmd_vel stops; else we must send the hover."""
        return self.config.command.timeout is not None

    @property
    def max_horizontal_speed(self) -> float:
        return self.mapping.max_horizontal_speed

    # --- what the drone reports -----------------------------------------------------------------

    def flying_state(self, msg: Any) -> FlyingState:
        """Decode the driver's flying-state message (or its bare integer code)."""
        code = msg if isinstance(msg, int) else getattr(msg, self.config.flying_state.field)
        return self.states.decode(code)

    def flying_state_code(self, state: FlyingState) -> int:
        """The code this driver reports for `state` (what a simulator of this drone publishes)."""
        return self.states.code_of(state)

    def battery_percent(self, msg: Any) -> Optional[float]:
        field = self.config.flying_state.battery_field
        if field is None:
            return None
        value = float(getattr(msg, field))
        return value if math.isfinite(value) and 0.0 <= value <= 100.0 else None

    # --- camera and photos -----------------------------------------------------------------------

    def default_camera(self) -> PinholeCamera:
        """The calibration to use until the driver's camera_info arrives."""
        return self.config.camera.pinhole()

    def camera_mount(self) -> Transform:
        """base -> camera optical frame (maps camera coordinates into base coordinates)."""
        frames = self.config.frames
        return Transform.from_xyz_rpy(frames.camera_mount_xyz, [math.radians(a) for a in frames.camera_mount_rpy_deg])

    @property
    def takes_onboard_photos(self) -> bool:
        """True if the drone stores a photo of its own when sent the snapshot message."""
        return self.config.photo.mechanism == "snapshot_topic"
