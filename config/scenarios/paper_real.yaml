# The paper's real setting: a 3 m scale turbine outdoors among trees, flown with a Bebop 2.
name: paper_real
description: A 3 m scale model turbine outdoors among trees, sun low and to the side, some wind.
seed: 2
turbine:
  hub_height: 2.2
  blade_length: 0.9
  blade_root_chord: 0.14
  blade_tip_chord: 0.05
  hub_radius: 0.1
  nacelle_length: 0.45
  nacelle_width: 0.22
  nacelle_height: 0.22
  tower_base_radius: 0.08
  tower_top_radius: 0.05
  phase_deg: 75.0
  rotor_yaw_deg: 5.0
  colour: [240, 240, 238]
  defects:
    - {kind: erosion, blade: 1, position: 0.8, size: 0.05}
environment:
  ground: dry_grass
  ground_texture_m: 0.02
  horizon: trees
  horizon_distance: 150.0
  trees: 40
  clouds: 0.6
  fog_distance: 180.0
lighting:
  sun_azimuth_deg: 220.0
  sun_elevation_deg: 25.0
  brightness: 1.1
  exposure_changes: 0.1
  noise_std: 3.0
start:
  distance_to_hub: 4.0
  lateral_offset: 0.2
  heading_error_deg: 3.0
wind:
  speed: 1.5
  direction_deg: 200.0
  gust_std: 0.5
