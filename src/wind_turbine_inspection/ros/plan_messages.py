"""A Plan as ROS messages: InspectionPlan, nav_msgs/Path and the rviz MarkerArray (hub, blade axes,
numbered waypoint arrows, the standoff surface, the clearance envelope)."""

from __future__ import annotations

from typing import Sequence, Tuple

import numpy as np
from geometry_msgs.msg import Point, PoseStamped, Quaternion, Vector3
from nav_msgs.msg import Path
from scipy.spatial.transform import Rotation
from std_msgs.msg import ColorRGBA, Header
from visualization_msgs.msg import Marker, MarkerArray

from wind_turbine_inspection.msg import InspectionPlan, Waypoint
from wind_turbine_inspection.planning.plan import Plan, PlannedWaypoint, WaypointKind

_COLOURS = {WaypointKind.HUB: (1.0, 0.8, 0.1), WaypointKind.BLADE_MID: (0.2, 0.9, 0.3),
            WaypointKind.BLADE_TIP: (0.1, 0.6, 1.0), WaypointKind.TRANSIT: (0.7, 0.7, 0.7),
            WaypointKind.HOME: (1.0, 0.3, 0.8), WaypointKind.VIEW: (0.9, 0.5, 0.1)}


def _quaternion(yaw: float) -> Quaternion:
    x, y, z, w = Rotation.from_euler("z", yaw).as_quat()
    return Quaternion(x, y, z, w)


def _point(v) -> Point:
    return Point(float(v[0]), float(v[1]), float(v[2]))


def plan_msg(plan: Plan, stamp, frame_id: str = "map") -> InspectionPlan:
    turbine = plan.turbine
    msg = InspectionPlan(header=Header(stamp=stamp, frame_id=frame_id))
    msg.hub = _point(turbine.hub)
    msg.rotor_normal = Vector3(*(float(v) for v in turbine.normal))
    msg.blade_angles = [float(a) for a in turbine.blade_angles]
    msg.blade_length = float(turbine.blade_length)
    msg.standoff = float(plan.standoff)
    msg.distance_to_hub = float(plan.distance_to_hub)
    for w in plan.waypoints:
        waypoint = Waypoint(kind=int(w.kind), blade=int(w.blade), capture=bool(w.capture))
        waypoint.pose.position = _point(w.position)
        waypoint.pose.orientation = _quaternion(w.yaw)
        msg.waypoints.append(waypoint)
    return msg


def waypoints_from_msg(msg: InspectionPlan) -> Tuple[PlannedWaypoint, ...]:
    """The waypoints of an InspectionPlan message."""
    out = []
    for w in msg.waypoints:
        q = w.pose.orientation
        yaw = float(Rotation.from_quat([q.x, q.y, q.z, q.w]).as_euler("xyz")[2])
        p = w.pose.position
        out.append(PlannedWaypoint((p.x, p.y, p.z), yaw, WaypointKind(w.kind), int(w.blade), bool(w.capture)))
    return tuple(out)


def path_msg(plan: Plan, stamp, frame_id: str = "map") -> Path:
    return waypoints_path(plan.waypoints, stamp, frame_id)


def waypoints_path(waypoints: Sequence[PlannedWaypoint], stamp, frame_id: str = "map") -> Path:
    """The waypoints as a nav_msgs/Path (rviz draws it)."""
    header = Header(stamp=stamp, frame_id=frame_id)
    path = Path(header=header)
    for w in waypoints:
        pose = PoseStamped(header=header)
        pose.pose.position = _point(w.position)
        pose.pose.orientation = _quaternion(w.yaw)
        path.poses.append(pose)
    return path


def markers_msg(plan: Plan, stamp, min_clearance: float, frame_id: str = "map") -> MarkerArray:
    header = Header(stamp=stamp, frame_id=frame_id)
    turbine = plan.turbine
    markers = [Marker(header=header, ns="plan", id=0, action=Marker.DELETEALL)]

    def marker(ns, mid, kind, rgba, scale=(1.0, 1.0, 1.0)) -> Marker:
        m = Marker(header=header, ns=ns, id=mid, type=kind, action=Marker.ADD)
        m.pose.orientation.w = 1.0
        m.scale = Vector3(*scale)
        m.color = ColorRGBA(*rgba)
        markers.append(m)
        return m

    hub = marker("hub", 1, Marker.SPHERE, (1.0, 0.2, 0.1, 0.9), (2 * turbine.hub_radius,) * 3)
    hub.pose.position = _point(turbine.hub)
    axes = marker("blade_axes", 2, Marker.LINE_LIST, (0.95, 0.95, 0.95, 1.0), (0.05, 0.0, 0.0))
    for i in range(turbine.n_blades):
        axes.points += [_point(turbine.hub), _point(turbine.blade_tip(i))]
    envelope = marker("clearance", 3, Marker.SPHERE_LIST, (1.0, 0.1, 0.1, 0.12), (2 * min_clearance,) * 3)
    for i in range(turbine.n_blades):
        for f in np.linspace(0.0, 1.0, 8):
            envelope.points.append(_point(turbine.blade_point(i, f)))
    surface = marker("standoff", 4, Marker.CYLINDER, (0.2, 0.6, 1.0, 0.12),
                     (2 * turbine.blade_length + 1.0, 2 * turbine.blade_length + 1.0, 0.02))
    surface.pose.position = _point(turbine.hub + turbine.normal * plan.standoff)
    # the cylinder's axis (z) along the rotor normal
    x, y, z, w = Rotation.align_vectors([turbine.normal], [[0.0, 0.0, 1.0]])[0].as_quat()
    surface.pose.orientation = Quaternion(x, y, z, w)
    for i, w in enumerate(plan.waypoints):
        rgb = _COLOURS[w.kind]
        arrow = marker("waypoints", 10 + i, Marker.ARROW, (*rgb, 1.0), (0.6, 0.08, 0.08))
        arrow.pose.position = _point(w.position)
        arrow.pose.orientation = _quaternion(w.yaw)
        label = marker("labels", 10 + i, Marker.TEXT_VIEW_FACING, (1.0, 1.0, 1.0, 1.0), (0.0, 0.0, 0.3))
        label.pose.position = _point(np.asarray(w.position) + np.array([0.0, 0.0, 0.3]))
        blade = f" b{w.blade}" if w.blade >= 0 else ""
        label.text = f"{i} {w.kind.name.lower()}{blade}" + (" *" if w.capture else "")
    return MarkerArray(markers=markers)
