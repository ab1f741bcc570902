# The mission executive's state, published on every change and at a steady rate.
Header header

# Executive state: IDLE, TAKEOFF, CLIMB, SEARCH, DETECT, PLAN, INSPECT, RETURN_HOME, LAND, DONE,
# HOLD, ABORT, BACK_OFF (an abort near the turbine backs away before LAND), EMERGENCY.
string state
# Waypoint controller phase while inspecting: ALTITUDE, ROTATION, TRANSLATION, SETTLED; else "".
string substate

# Current waypoint (0-based) and the plan's length.
uint32 waypoint_index
uint32 waypoint_count

# Errors to the current waypoint: altitude (m), yaw (rad), horizontal distance (m).
float64 error_z
float64 error_yaw
float64 error_horizontal

# Human-readable detail: why a transition happened, what is awaited.
string message
