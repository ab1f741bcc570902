"""Flight control, ROS-free: the paper's controllers, the per-waypoint state machine and the mission
executive. Pure functions and small state machines over plain types, driven by a clock the caller
supplies, so the tests run them against a kinematic model and a fake clock."""
