# A plan for the flight tests (the plan_inspection file format): one capture waypoint 2 m ahead of
# the detection view (2 m above the takeoff spot, facing +x of the map), then home.
frame_id: map
waypoints:
  - {index: 0, kind: HUB, blade: -1, capture: true, position: [2.0, 0.0, 2.0], yaw_deg: 0.0}
  - {index: 1, kind: HOME, blade: -1, capture: false, position: [0.0, 0.0, 2.0], yaw_deg: 0.0}
