# Detector for the simulator's images (and clean, level views of a light-grey turbine):
# HSV segmentation with fixed thresholds, probabilistic Hough on the mask's edges.
name: sim
segmentation:
  median_px: 0
  solid_px: 5
  min_component_px: 0
lines:
  scale: 0.5
  min_length_px: 10
  threshold: 12
  refine: false
tower:
  max_tilt_deg: 30
angles:
  trace_tip: true
