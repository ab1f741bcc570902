"""The few types every part of the system speaks: the camera model, poses and frames.

One camera model (`PinholeCamera`) serves the simulator, the detector, the planner and the
evaluation; there is no second one.
"""

from wind_turbine_inspection.geometry.pinhole_camera import PinholeCamera
from wind_turbine_inspection.geometry.segment import distance_to_segment
from wind_turbine_inspection.geometry.transform import OPTICAL_MOUNT_RPY, Transform, rotate_xy, wrap_angle
from wind_turbine_inspection.geometry.turbine_model import TurbineModel

__all__ = ["OPTICAL_MOUNT_RPY", "PinholeCamera", "Transform", "TurbineModel", "distance_to_segment", "rotate_xy",
           "wrap_angle"]
