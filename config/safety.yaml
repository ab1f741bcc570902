# Limits the drone adapter layer enforces on every command, whatever the controller asks
# (src/wind_turbine_inspection/drones/safety_filter.py). Home = the takeoff spot.
max_horizontal_speed: 1.0    # m/s over the ground (measured); the command alone when no speed is measured
max_horizontal_command: 2.5  # m/s, the most a command asks when the speed is measured (holding against wind)
max_vertical_speed: 0.7      # m/s
max_yaw_rate_deg: 45.0
geofence_radius: 60.0        # m around home
max_altitude: 40.0           # m above the takeoff spot
min_altitude: 0.5            # m, while flying
margin: 2.0                  # m inside the limits where outward speed fades out
