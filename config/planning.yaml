# The inspection planner (src/wind_turbine_inspection/planning/, docs/planning.md).
distance_to_hub: 10.0      # m, D: the takeoff-to-hub estimate (paper_sim: 10 m)
standoff: 3.0              # m in front of the rotor plane
points_per_blade: 2        # mid-blade and tip (the paper's pattern); more spread evenly to the tip
blade_length: 0.0          # m; 0 = measured from the detection
rotor_plane: fit           # fit: the rotor's yaw from the blades' spacing and lengths; perpendicular: the paper's
max_rotor_yaw_deg: 45.0
length_weight: 1.0
include_home: true
ground_z: 0.0              # m, the ground in the map frame (SLAM starts on the ground at takeoff)
min_altitude: 1.0          # m above the ground
max_altitude: 40.0
geofence_radius: 60.0      # m around home
min_clearance: 1.5         # m from the modelled turbine, at waypoints and along transits
