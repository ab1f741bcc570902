# Detector for real photographs outdoors (a white turbine against the sky and sunlit leaves):
# CIE L*a*b* segmentation with Otsu's threshold on the b* channel (the sky is blue, b* < 128;
# the white and grey turbine sits near b* = 128), LSD for the edge lines.
name: outdoor
# every photo worked at 640 px wide, the size the pixel parameters were tuned on: enlarged when
# smaller (half-size photos: 88.7 -> 100 % detected), shrunk when larger (bench/detect_real.py
# --transforms stress, 2026-12-23)
min_work_width: 640
work_width: 640
# a far rotor (the photos shrunk to 0.5-0.3 in a black border: 92.5-45.3 % detected, its blades a few
# pixels wide) is looked at again, its box enlarged to 400 px (100 % detected, hub 1.2-1.7 px)
small_rotor_px: 400
segmentation:
  colour_space: lab
  thresholds: otsu
  low: [0, 0, 0]
  # b* at most 150: the turbine reads 104-146 (warm light: to 154, at its nacelle), sunlit leaves
  # 150-190, and Otsu's split is sought below it (a tree line behind the tower, bench/detect_real.py
  # --transforms stress, foliage0.2: 17.0 -> 100 % detected with LSD, 47.2 -> 100 % with Hough)
  high: [255, 255, 150]
  otsu_channel: 2
  otsu_side: low
  min_component_px: 40
  clipped_blue_excess: 20  # over-exposed sky glow (see segmentation.py)
  # the turbine's shade reads blue - red 59-61 in the photos; a bluer light (white balance R x 0.88,
  # B x 1.12) clips the white blades in blue, which read as glow: three blades 54.7 -> 100 % there
  clipped_cast_reference: 60
  # a brighter exposure clips the turbine's bluish shade in blue too (the tower read as glow): the
  # blue-clipped pixels split by green minus red instead, unless green clips in over 30 % of them
  clipped_split_max_green_share: 0.3
  # a darker exposure brings the sky's b* nearer the turbine's: the photos at 0.45 of their exposure were
  # all refused with a fixed separation of 10 (bench/detect_real.py --transforms stress, 2026-12-23)
  otsu_separation_lightness: 140
  # a paler sky (half the saturation: the split 17 -> 9 levels) likewise, by how far b*'s median is from
  # neutral: 36 levels in the photos as they are, 19 at half the saturation (0 % detected with 10 levels)
  otsu_separation_chroma: 30
  # a rotated or shifted photo's black or grey border (cv2.warpAffine's default, a letterbox) is left
  # out: black and grey are as neutral in b* as the turbine (rotated 30 deg with a black border, three
  # blades 66 %; shrunk to 0.6, 50.9 % detected)
  fill_tolerance: 4
lines:
  # the segments of the mask shrunk to half size (INTER_AREA smooths its stair-steps): all 10 sets
  # of bench/detect_real.py, LSD: hub 2.86 / 5.95 -> 2.65 / 5.18 px, three blades 98.7 -> 98.9 %,
  # a fifth less time; standard Hough: 2.60 / 6.04 -> 2.74 / 5.27 px, 97.7 -> 98.7 % (2026-12-23)
  scale: 0.5
  method: lsd
angles:
  source: tip
  trace_tip: true
hub:
  tower_axis_weight: 2.0
