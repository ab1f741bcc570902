# One point of an inspection plan.
uint8 HUB=0
uint8 BLADE_MID=1
uint8 BLADE_TIP=2
uint8 TRANSIT=3
uint8 HOME=4
# A close view at the hub waypoint (no photo): its frame measures the rotor plane before the blades
# are flown (planning/rotor_plane.py); after the last one the plan is refined from the views.
uint8 VIEW=5

# Pose of base_link to reach, in the plan's frame (map); the orientation carries the yaw that keeps
# the camera perpendicular to the blade surface.
geometry_msgs/Pose pose
uint8 kind
# Blade index (0, 1, 2 in the plan's blade_angles order); -1 for points on no blade (hub, home).
int32 blade
# True where the drone takes a photo once settled.
bool capture
