# A complete inspection plan, published latched. header.frame_id is the map frame and
# header.stamp the stamp of the detection it was built from (for a plan refined in flight from the
# close views, /planner/refine_rotor_plane, the time of the refinement).
Header header

# Estimated hub centre and rotor-plane unit normal (pointing from the rotor towards the drone).
geometry_msgs/Point hub
geometry_msgs/Vector3 rotor_normal

# Blade angles in the rotor plane, radians counter-clockwise from the plane's horizontal axis
# (seen from the drone), and the blade length in metres.
float64[] blade_angles
float64 blade_length

# Distance of the waypoints in front of the rotor plane, and the takeoff-to-hub distance D used.
float64 standoff
float64 distance_to_hub

Waypoint[] waypoints
