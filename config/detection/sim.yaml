# Detector for the simulator's images (and clean, level views of a light-grey turbine):
# HSV segmentation with fixed thresholds, probabilistic Hough on the mask's edges.
# Two more tests clean the mask: clouds are bluer than the turbine (max_blue_excess), the grey
# gravel is textured where the turbine is smooth (max_texture).
name: sim
# a rotor whose longest blade is under 8 % of the image's width is not reported: the simulator's
# inspection views show theirs over 11 % (bench/detect_sim.py, all three samples), the rotor-like blobs
# of cloud round a pseudo-hub 5-6 % (the false detections a coarser Hough made: 2 of 61 negatives)
min_rotor_fraction: 0.08
segmentation:
  median_px: 0
  solid_px: 5
  solid_fraction: 0.8
  min_component_px: 0
  max_blue_excess: 3
  max_texture: 4.0
  texture_px: 5
  grow_core: true
  fill_holes_px: 0
  # the hazy ground along the horizon takes the turbine's grey (segmentation.remove_horizon_band);
  # removed, the Bebop 2's hub p95 over bench/detect_sim.py's 60 scenarios 5.49 -> 4.46 px (2026-12-21)
  band_min_span: 0.5
  # heavier sensor noise than the scenarios' 1-4 grey levels loosens the saturation and texture tests
  # (detection/noise.py; bench/detect_sim.py --noise 6: 59 -> 98 % of the tum_sim views detected)
  noise_reference: 3.5
  noise_saturation_gain: 3.0
  noise_max: 12.0
grouping:
  accept_residual_px: 3.0
  # the simulator's inspection views see the rotor within 30 deg of face on (its right blade sets are
  # all over 0.87 on bench/detect_sim.py's samples); three "blades" only a rotor seen over 75 deg off
  # face on has are the horizon's band and a blade (rotor_shape.py)
  min_foreshortening: 0.25
  # a blade whose width holds out to mid-span, cut where a cloud merged beside it, read as untapered:
  # measured past a growth of the width it comes back from within 12 px (bench/detect_sim.py, 40
  # scenarios: the Bebop 2's random 26#0 found, 98.3 -> 99.2 %, 2026-12-24). Not outdoors: on the
  # photos' stress set it turned four missed views of clouds into detections 135-233 px off
  width_bulge_px: 12
lines:
  scale: 0.5  # at full resolution (1.0) more segments in clouds: 10-13 % false detections on other scenarios' views
  min_length_px: 10
  threshold: 12
  refine: false
tower:
  max_tilt_deg: 30
angles:
  trace_tip: true
hub:
  close_factor: 1.0
  # each blade's axis is the bisector of its two edge lines: the mask's centre line is pulled off
  # the axis where a wide root merges with the spinner or the tower (with session 10's other changes,
  # bench/detect_sim.py --scenarios 60: hub p95 7.0 -> 4.1 px tum_sim, 11.1 -> 5.5 px Bebop 2)
  axis_from: edges
