# Flight control (src/wind_turbine_inspection/control/). Outputs are the BodyVelocity the drone
# adapter turns into each driver's Twist (tilt fractions for the Parrot drivers, m/s for tum_sim).
rate_hz: 20.0                 # control loop and cmd_vel rate (the Bebop hovers after 0.2 s without one)
altitude:                     # ALTITUDE: P on z -> vertical speed (m/s)
  kp: 1.0
  limit: 0.5
yaw:                          # ROTATION: PI on yaw -> yaw rate (rad/s)
  kp: 1.2
  ki: 0.1
  limit: 0.6
  integral_limit: 0.1
horizontal:                   # TRANSLATION: PI on the horizontal position -> speed (m/s)
  kp: 0.6                     # 1.0 swung +-0.7 m with the command 0.3 s late and a 10 Hz pose (test_control)
  ki: 0.15
  proportional_limit: 0.5     # cruise speed between waypoints
  limit: 2.0                  # with the integral: holds against the wind up to the tilt limit (7.1 m/s, Bebop 2 at 20 deg)
  integral_limit: 1.5
thresholds:
  altitude: 0.1               # m
  yaw_deg: 3.0
  horizontal: 0.15            # m
  settle_time: 1.0            # s, all three inside together (on average over that time)
  patience: 20.0              # s of TRANSLATION unsettled, then the thresholds widen up to 2x at 40 s (gusts)
fallback_factor: 3.0          # back to an earlier phase when its error exceeds 3x its threshold
