# Detector for real photographs outdoors (a white turbine against the sky and sunlit leaves):
# CIE L*a*b* segmentation with Otsu's threshold on the b* channel (the sky is blue, b* < 128;
# the white and grey turbine sits near b* = 128), LSD for the edge lines.
name: outdoor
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
  method: lsd
angles:
  source: tip
  trace_tip: true
hub:
  tower_axis_weight: 2.0
