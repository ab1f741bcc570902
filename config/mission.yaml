# The mission executive (src/wind_turbine_inspection/control/executive.py, docs/mission.md).
detection_altitude: 6.0            # m above the takeoff spot where the turbine is detected (paper_sim's hub height)
view_tolerance: 2.0                # the detection view settles within 2x the waypoints' thresholds (the plan takes
                                   # the pose at the image's stamp; gusts swing the drone +-0.4-0.7 m)
detections_needed: 3               # consistent detections before planning
consistency_px: 10.0               # their hubs within this of the median ...
consistency_deg: 4.0               # ... and their blade angles within this
failed_detections_before_search: 3
search_yaw_deg: 25.0               # the search looks left and right ...
search_altitude_step: 2.0          # ... and higher and lower
search_max_altitude: 20.0
search_min_altitude: 2.0
pose_timeout: 0.5                  # s without a fresh pose, or SLAM lost: HOLD
max_odometry_disagreement: 2.0     # m: the SLAM's map -> odom moving the drone this much across ...
max_odometry_disagreement_z: 1.0   # m ... or this much in height ...
odometry_window: 3.0               # s ... within this (its pose frozen or jumping): abort, land
state_timeout: 2.0                 # s without the drone's flying state while airborne: HOLD
hold_recover_time: 1.0
land_resend_period: 3.0
min_battery_percent: 15.0          # below: return home and land
max_drift_m: 1.5                   # m off the straight leg being flown (a wind the drone cannot beat): abort, land;
                                   # near the turbine the plan's margin for the gusts is allowed on top
max_drift_far_m: 3.0               # m, the same on the climb and at the detection view, far from the turbine
# An abort near the turbine backs away (BACK_OFF), facing the rotor, then lands: with a good pose
back_off_distance: 2.5             # m to this far behind the waypoint it was flying (timeouts.BACK_OFF caps it);
back_off_speed: 0.5                # m/s without a pose: backwards on the drone's own velocity control ...
back_off_time: 4.0                 # s ... for this long (0: no BACK_OFF, land where the drone is)
# The wind's load: the share of the drone's tilt limit it flies (drones with a tilt command only)
wind_window: 20.0                  # s of load samples looked at
max_wind_load: 0.9                 # before INSPECT: mean + 2 sd of the load over this, land instead
min_wind_span: 5.0                 # s of samples needed for that check
saturation_load: 0.97              # while inspecting: at this load ...
saturation_time: 1.5               # s ... for this long, the wind wins: abort, backing away
# The gusts (control/gusts.py): the plan stands off farther by gain x the rms swing about the held
# position in the climb and at the detection view (a 0.5 m rms swing foretold 0.75 m closer than
# planned while inspecting), less the allowance the standoff's 0.3 m margin covers
gust_standoff_gain: 3.0            # 4.2 sd on one axis (2.5 let random seed 18 pass 3 cm inside)
gust_standoff_allowance: 0.15      # m
max_gust_standoff: 1.0             # m at most (from 4 m a 0.13 m defect spans 17 px on the Bebop 2)
gust_window: 30.0                  # s of the hold looked at
gust_settle_time: 3.0              # s into CLIMB before its swing counts (the take-over from the hover)
min_gust_span: 3.0                 # s of samples needed; with fewer the margin is max_gust_standoff
refine_timeout: 10.0               # s held at the last close view (VIEW) for the plan refined from the views;
                                   # then the plan is flown as it was
timeouts:                          # s per state; running out aborts (HOLD too)
  TAKEOFF: 20.0
  CLIMB: 60.0
  SEARCH: 120.0
  DETECT: 20.0
  PLAN: 10.0
  INSPECT: 900.0
  RETURN_HOME: 120.0
  LAND: 40.0
  HOLD: 15.0
  BACK_OFF: 20.0                   # with a pose; without one back_off_time ends it
