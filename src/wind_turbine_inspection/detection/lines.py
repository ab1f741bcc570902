"""Line segments of the turbine's edges: Gaussian blur, Canny (Sobel gradients), then the standard
Hough transform, the probabilistic Hough transform, or LSD.

All three return the same thing, an N x 4 float32 array of segments (u1, v1, u2, v2), longest first,
so the grouping stage does not care which one found them:

- `hough`: cv2.HoughLines votes (rho, theta) lines; an infinite line says nothing about where the
  edge is, so each of the strongest lines is cut into the runs of edge pixels lying on it (gaps up
  to `max_gap_px` bridged), and (`refine`) each run is re-fitted to its pixels with cv2.fitLine, so
  the angle is not quantised to the accumulator's theta step.
- `hough_p`: cv2.HoughLinesP's segments (its method in C++, to the bit, faster); they are refined
  the same way.
- `lsd`: cv2.createLineSegmentDetector on the blurred source; it has its own gradient and
  validation (a contrario, no thresholds to tune), and sub-pixel endpoints. It skips Canny.

Work is restricted to the bounding box of the mask (plus a margin): the rest of the image cannot
hold turbine edges, and this is most of the time saved on a small turbine.
"""

from __future__ import annotations

import math
from typing import Tuple

import cv2
import numpy as np

from wind_turbine_inspection import _edge_segments
from wind_turbine_inspection.detection.config import EdgesConfig, LinesConfig

_LSD_REFINE = {"none": cv2.LSD_REFINE_NONE, "std": cv2.LSD_REFINE_STD, "adv": cv2.LSD_REFINE_ADV}
_EMPTY = np.zeros((0, 4), np.float32)


def mask_roi(mask: np.ndarray, margin: int) -> Tuple[int, int, int, int]:
    """(x0, y0, x1, y1) bounding box of the mask's pixels grown by `margin`, clipped; empty if no pixel."""
    x, y, w, h = cv2.boundingRect(mask)  # of the non-zero pixels (a uint8 image is taken as a mask)
    if w == 0 or h == 0:
        return 0, 0, 0, 0
    height, width = mask.shape[:2]
    return max(0, x - margin), max(0, y - margin), min(width, x + w + margin), min(height, y + h + margin)


def edge_source(gray: np.ndarray, mask: np.ndarray, config: EdgesConfig) -> np.ndarray:
    """The image whose edges are the turbine's: the mask itself, or the grey image."""
    return mask if config.source == "mask" else gray


def blur(image: np.ndarray, config: EdgesConfig) -> np.ndarray:
    if config.blur_ksize <= 1:
        return image
    return cv2.GaussianBlur(image, (config.blur_ksize, config.blur_ksize), config.blur_sigma)


def canny(blurred: np.ndarray, mask: np.ndarray, config: EdgesConfig) -> np.ndarray:
    edges = cv2.Canny(blurred, config.canny_low, config.canny_high, apertureSize=config.sobel_aperture,
                      L2gradient=config.l2_gradient)
    if config.source == "gray":
        near = cv2.dilate(mask, cv2.getStructuringElement(cv2.MORPH_ELLIPSE, (2 * config.mask_margin_px + 1,) * 2))
        edges = cv2.bitwise_and(edges, near)
    return edges


def detect_segments(gray: np.ndarray, mask: np.ndarray, edges_config: EdgesConfig,
                    lines_config: LinesConfig) -> np.ndarray:
    """Segments (N x 4 float32, image pixels) of the turbine's edges, longest first."""
    margin = max(4, edges_config.blur_ksize + edges_config.mask_margin_px + 2)
    x0, y0, x1, y1 = mask_roi(mask, margin)
    if x1 - x0 < 4 or y1 - y0 < 4:
        return _EMPTY
    source = edge_source(gray, mask, edges_config)[y0:y1, x0:x1]
    roi_mask = mask[y0:y1, x0:x1]
    scale = lines_config.scale
    if scale < 1.0:
        size = (max(4, int(round((x1 - x0) * scale))), max(4, int(round((y1 - y0) * scale))))
        # cv2.resize's INTER_AREA to the bit, its zeros skipped (area_shrink.h: the box is mostly sky)
        source = _edge_segments.shrink_by_area(source, *size) if source.ndim == 2 else cv2.resize(
            source, size, interpolation=cv2.INTER_AREA)
        roi_mask = cv2.resize(roi_mask, size, interpolation=cv2.INTER_NEAREST)
    blurred = blur(source, edges_config)
    if lines_config.method == "lsd":
        segments = _lsd(blurred, lines_config)
    else:
        edges = canny(blurred, roi_mask, edges_config)
        if lines_config.method == "hough":
            segments = _standard_hough(edges, lines_config)
        else:
            segments = _probabilistic_hough(edges, lines_config)
        if lines_config.refine and len(segments):
            segments = _refine(edges, segments)
    if not len(segments):
        return _EMPTY
    segments = segments.astype(np.float32)
    if scale < 1.0:
        # pixel centres: x = (x_small + 0.5) / scale - 0.5
        segments = (segments + 0.5) / scale - 0.5
    lengths = np.hypot(segments[:, 2] - segments[:, 0], segments[:, 3] - segments[:, 1])
    keep = lengths >= lines_config.min_length_px
    segments, lengths = segments[keep], lengths[keep]
    order = np.argsort(-lengths)[: lines_config.max_segments]
    segments = segments[order]
    segments[:, [0, 2]] += x0
    segments[:, [1, 3]] += y0
    return segments


def _lsd(image: np.ndarray, config: LinesConfig) -> np.ndarray:
    detector = cv2.createLineSegmentDetector(_LSD_REFINE[config.lsd_refine], config.lsd_scale, config.lsd_sigma_scale,
                                             config.lsd_quant, config.lsd_ang_th, config.lsd_log_eps,
                                             config.lsd_density_th, config.lsd_n_bins)
    found = detector.detect(image)[0]
    if found is None:
        return _EMPTY
    return found.reshape(-1, 4)


def _probabilistic_hough(edges: np.ndarray, config: LinesConfig) -> np.ndarray:
    """cv2.HoughLinesP's segments, to the bit, from src/detection/probabilistic_hough.cpp: the same
    method laid out for the cache (cv2's was the largest single cost of a simulator frame)."""
    return _edge_segments.probabilistic_hough(edges, config.rho_px, math.radians(config.theta_deg), config.threshold,
                                              config.min_length_px, config.max_gap_px)


def _standard_hough(edges: np.ndarray, config: LinesConfig) -> np.ndarray:
    """The strongest rho-theta lines (near-duplicates of stronger ones dropped: HoughLines returns a
    ridge of neighbours per edge), each cut into the runs of edge pixels within 1 px of it. (The runs
    and `_refine` are C++, src/detection/edge_segments.cpp: in numpy, a dozen array operations a line
    and a segment were three quarters of an outdoor detection. The lines are cv2.HoughLines', to the
    bit, from src/detection/standard_hough.cpp: cv2's was the largest single cost of an outdoor frame.)"""
    found = _edge_segments.standard_hough(edges, config.rho_px, math.radians(config.theta_deg), config.threshold)
    if not len(found):
        return _EMPTY
    return _edge_segments.hough_runs(edges, found, config.max_lines, config.max_gap_px, config.min_length_px)


def _refine(edges: np.ndarray, segments: np.ndarray) -> np.ndarray:
    """Re-fit each segment to the edge pixels within 1.5 px of it (total least squares), keeping its extent."""
    return _edge_segments.refine_segments(edges, np.asarray(segments, np.float32).reshape(-1, 4))
