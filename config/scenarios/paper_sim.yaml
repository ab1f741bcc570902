# The paper's simulated setting: a small turbine, the drone taking off 10 m from the hub, facing it.
name: paper_sim
description: Simulated inspection as in the paper, 10 m from the hub, inverted-Y rotor facing the drone.
seed: 1
turbine:
  hub_height: 6.0
  blade_length: 3.5
  phase_deg: 90.0          # inverted Y: blade 0 straight up
  rotor_yaw_deg: 0.0
  colour: [235, 235, 235]
  defects:
    - {kind: erosion, blade: 0, position: 0.85, size: 0.12, offset: 0.1}
    - {kind: crack, blade: 1, position: 0.5, size: 0.15}
    - {kind: lightning, blade: 2, position: 0.95, size: 0.08}
environment:
  ground: grass
  horizon: mixed
  trees: 8
  clouds: 0.3
lighting:
  sun_azimuth_deg: 30.0     # behind the drone's left shoulder: the rotor's front is sunlit
  sun_elevation_deg: 45.0
  noise_std: 2.0
start:
  distance_to_hub: 10.0
  lateral_offset: 0.0
  heading_error_deg: 0.0
wind:
  speed: 0.5
  direction_deg: 90.0
  gust_std: 0.2
