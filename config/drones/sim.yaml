# The built-in simulator's quadrotor: dynamics, sensors and which real driver it impersonates.
# The driver's own conventions (topics, command semantics and limits, state codes, camera) come
# from config/drones/<interface>.yaml, the same file the flight code reads.
interface: bebop2                 # bebop2 | ardrone2 | tum_sim (inspection.launch sim_interface:=...)
physics_rate_hz: 200.0
clock_rate_hz: 100.0              # /clock messages per simulated second
ground_truth_rate_hz: 100.0       # /sim/ground_truth
state_rate_hz: 5.0                # flying state and battery, also sent at once on every change

airframe:
  attitude_time_constant: 0.15    # s, first-order lag from commanded to flown tilt
  vertical_time_constant: 0.3     # s, commanded to flown vertical speed
  yaw_time_constant: 0.2          # s, commanded to flown yaw rate
  velocity_time_constant: 0.6     # s, velocity-commanded drones (tum_sim): setpoint to flown velocity
  hover_brake_time_constant: 0.8  # s, the autopilot's hover mode braking the ground speed to zero
  takeoff_height: 1.0             # m, where a takeoff ends
  takeoff_speed: 0.7              # m/s
  landing_speed: 0.5              # m/s
  spin_up_time: 0.8               # s on the ground before a takeoff climbs

battery:
  flight_minutes: 22.0            # from full to empty while flying
  start_percent: 100.0

# Per interface: what the real drone's sensors do that the flight code must cope with.
interfaces:
  bebop2:
    camera_stabilised: true       # the Bebop 2 crops a horizon-level view out of its fisheye
    odometry_rate_hz: 5.0
  ardrone2:
    camera_stabilised: false      # the AR.Drone's camera tilts with the body
    odometry_rate_hz: 15.0
  tum_sim:
    camera_stabilised: false
    odometry_rate_hz: 0.0         # tum_simulator has no odometry (ground truth only)
