# The inspection planner (src/wind_turbine_inspection/planning/, docs/planning.md).
distance_to_hub: 10.0      # m, D: the takeoff-to-hub estimate (paper_sim: 10 m)
standoff: 3.0              # m in front of the rotor plane
max_standoff_margin: 1.5   # m the mission may add for its gusts (/planner/replan_with_margin)
points_per_blade: 2        # mid-blade and tip (the paper's pattern); more spread evenly to the tip
blade_length: 0.0          # m; 0 = measured from the detection
# perpendicular: the paper's plane, facing the line of sight, with rotor_yaw_margin_deg of doubt;
# fit: the yaw from the blades' spacing and lengths (exact on exact lengths, but the detector's
# lengths turn it up to 23 deg the wrong way: docs/planning.md, "Which rotor plane")
rotor_plane: perpendicular
max_rotor_yaw_deg: 25.0    # the fit searches within +- this of the line of sight
length_weight: 1.0
angle_noise_deg: 0.5       # the detector's noise: the fit's residuals are in these units (Huber's loss)
length_noise: 0.03         # relative blade-length noise
fit_min_improvement: 1.0   # chi-square the fit must gain over the paper's plane to replace it
fit_max_length_chi2: 6.6   # and the lengths' chi-square in its plane at most this (1 dof, 99 %)
rotor_yaw_prior_deg: 10.0  # Gaussian prior on the rotor's yaw from the line of sight
rotor_yaw_margin_deg: 15.0 # the standoff holds for a rotor yawed this far from the paper's plane ...
fitted_yaw_margin_deg: 10.0 # ... or from a fitted one (points across the rotor stand farther off)
include_home: true
ground_z: 0.0              # m, the ground in the map frame (SLAM starts on the ground at takeoff)
min_altitude: 1.0          # m above the ground
max_altitude: 40.0
geofence_radius: 60.0      # m around home
min_clearance: 1.5         # m from the modelled turbine, at waypoints and along transits
# The rotor plane measured from close views at the hub waypoint (planning/rotor_plane.py,
# bench/rotor_plane_closeup.py, docs/planning.md): the plan flies them after its first HUB point
# and the mission re-plans the blades from them (/planner/refine_rotor_plane)
rotor_plane_measurement:
  fly: true                  # false: the paper's pattern, flown as first planned
  views: [[0.0, 0.0], [0.0, -0.8], [0.0, 0.8]]  # (right, up) m from the hub waypoint
  spread_views_with_distance: true  # a plan farther off for the gusts spreads the views as much
  close_px: 5
  step_px: 4.0
  min_samples: 20
  width_tolerance: 1.3
  max_line_rms_px: 3.0
  min_blades: 2              # axes (1: one alone may fix the plane when well conditioned, by
  single_axis_min_strength: 0.15  # sin(lean from vertical) x sin(views' planes' angle); not the default:
                             # seed 10's flight measured one 14 deg off, docs/benchmarks.md)
  min_plane_angle_deg: 6.0
  max_residual_deg: 3.0
  max_in_plane_error_deg: 8.0
  max_yaw_change_deg: 30.0
  tower_exclusion_deg: 8.0
  max_view_tilt_deg: 1.5     # a view from a camera tilted more than this is not used
  measured_yaw_margin_deg: 5.0  # the re-planned pattern's doubt about the measured plane ...
  single_axis_yaw_margin_deg: 6.0  # ... and about one measured from a single blade's axis
