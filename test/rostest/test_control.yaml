# config/control.yaml for the issue's settle figures (0.2 m and 3 deg, checked on ground truth at the
# photo): settling inside 0.15 m, as the product does, leaves the pose's latency room to spare.
rate_hz: 20.0
altitude: {kp: 1.0, limit: 0.5}
yaw: {kp: 1.2, ki: 0.1, limit: 0.6, integral_limit: 0.1}
horizontal: {kp: 0.6, ki: 0.15, proportional_limit: 0.5, limit: 2.0, integral_limit: 1.5}
thresholds: {altitude: 0.1, yaw_deg: 3.0, horizontal: 0.15, settle_time: 1.0}
fallback_factor: 3.0
