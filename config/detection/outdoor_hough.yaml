# outdoor.yaml with the standard Hough transform (rho-theta) in place of LSD, for comparison
# (bench/detect_real.py --config outdoor_hough).
name: outdoor_hough
method: lab+hough
segmentation:
  colour_space: lab
  thresholds: otsu
  low: [0, 0, 0]
  high: [255, 255, 255]
  otsu_channel: 2
  otsu_side: low
  min_component_px: 40
  clipped_blue_excess: 20  # over-exposed sky glow (see segmentation.py)
lines:
  method: hough
angles:
  source: tip
  trace_tip: true
hub:
  tower_axis_weight: 2.0
