# The mission for the flight tests: detect at 2 m, 0.2 m and 3 deg (the issue's figures), shorter timeouts.
detection_altitude: 2.0
timeouts: {TAKEOFF: 20.0, CLIMB: 40.0, PLAN: 10.0, INSPECT: 90.0, RETURN_HOME: 60.0, LAND: 30.0, HOLD: 10.0}
