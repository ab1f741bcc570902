"""TurbineDetector: hub pixel and blade angles of a wind turbine in one RGB image.

The pipeline (each stage chosen and tuned in config/detection/*.yaml):

1. colour segmentation (`segmentation.py`: HSV or CIE L*a*b*, fixed or Otsu thresholds, morphology);
2. Gaussian blur, Canny, and line segments by standard Hough, probabilistic Hough or LSD (`lines.py`);
3. a first hub guess, the robust centroid of the segments' pairwise intersections (`hub.py`);
4. the segments pointing at that guess, grouped by direction into arms, each measured on the mask;
   the tower and clutter rejected, the blades kept (`grouping.py`);
5. the hub re-estimated from the blade axes, and 4-5 repeated from it (`hub.iterations`), so a poor
   first guess (the tower's edges pull it towards the nacelle) does not decide the result;
6. each blade's angle (axis or hub-to-tip) and visible length (to the tip the mask or, where a thin
   tip breaks up, the blade's edges reach); a blade hidden by the tower inferred
   along the tower's axis; a confidence.

`detect` never raises on image content (an image without a turbine gives found=False) and raises
ValueError only for what is not an image. Large images may be shrunk first (`work_width`) and small
ones enlarged (`min_work_width`), and a small rotor found nowhere looked at again enlarged
(`small_rotor_px`); a rotor smaller than `min_rotor_fraction` of the image's width is not reported. Every
result is in the input's pixels.
"""

from __future__ import annotations

import dataclasses
import math
import time
from typing import List, Optional, Tuple

import cv2
import numpy as np

from wind_turbine_inspection import _arm_grouping, _segmentation_filters
from wind_turbine_inspection.detection import grouping, lines, segmentation
from wind_turbine_inspection.detection import hub as hub_geometry
from wind_turbine_inspection.detection.config import DetectorConfig, load_detector_config
from wind_turbine_inspection.detection.detection import Detection, Segment, make_detection
from wind_turbine_inspection.detection.grouping import Arm

_MAX_ZOOM = 3.0  # the second look at a small rotor enlarges its box at most this much ...
_ZOOM_MARGIN = 0.15  # ... with this share of the box's longer side round it
_RESIDUAL_SCALE_PX = 4.0  # confidence falls off with the blade axes' distance from the hub


def check_image(rgb) -> np.ndarray:
    """The image as a C-contiguous H x W x 3 uint8 array; ValueError (saying why) if it is not one."""
    if not isinstance(rgb, np.ndarray):
        raise ValueError(f"expected an H x W x 3 uint8 numpy array, got {type(rgb).__name__}")
    if rgb.dtype != np.uint8:
        raise ValueError(f"expected a uint8 image, got dtype {rgb.dtype}")
    if rgb.ndim != 3 or rgb.shape[2] != 3:
        raise ValueError(f"expected an H x W x 3 (RGB) image, got shape {tuple(rgb.shape)}")
    if rgb.shape[0] == 0 or rgb.shape[1] == 0:
        raise ValueError(f"empty image: shape {tuple(rgb.shape)}")
    return np.ascontiguousarray(rgb)


class TurbineDetector:
    """Detects the hub and blades; one instance per configuration (it keeps no per-image state)."""

    def __init__(self, config: Optional[DetectorConfig] = None):
        self.config = config if config is not None else load_detector_config("sim")
        self.method = self.config.method_label
        segmentation.prepare(self.config.segmentation)
        # every frame frees and allocates again a dozen image-sized buffers: kept in the heap, they are
        # not faulted in afresh each frame (heap_policy.h: 630 page faults a detection, 2 ms of a 2.9
        # ms negative view, on this machine)
        _segmentation_filters.keep_freed_memory()
        config = self.config
        # each pass's parameters, built once: the coarse pass on the mask shrunk by `coarse_scale`, its
        # radial test as wide as the first guess's uncertainty
        coarse = config.grouping.coarse_scale
        self._coarse_pass = grouping.pass_parameters(config.grouping, config.hub, config.angles, config.tower,
                                                     scale=coarse, slack_px=config.grouping.first_disk_px * coarse,
                                                     select_config=coarse_selection(config.grouping))
        self._fine_pass = grouping.pass_parameters(config.grouping, config.hub, config.angles, config.tower)
        # the rotor made of the search's best candidate (src/detection/rotor_completion.cpp)
        self._rotor = grouping.rotor_parameters(config.grouping, config.tower, config.hub, config.angles)
        # the hub search round the passes (src/detection/hub_search.cpp)
        self._hub_search = _arm_grouping.HubSearchParameters(
            axis_from_edges=config.hub.axis_from == "edges", least_squares=config.hub.method == "least_squares",
            tower_axis_weight=config.hub.tower_axis_weight, hub_blob_factor=config.hub.hub_blob_factor,
            iterations=config.hub.iterations, n_blades=config.grouping.n_blades,
            min_blades_seen=config.grouping.min_blades_seen, accept_residual_px=config.grouping.accept_residual_px,
            coarse_scale=coarse, coarse_slack_px=config.grouping.first_disk_px * coarse)
        self.trace: Optional[list] = None  # set to a list to collect each pass's arms (development aid)

    def detect(self, rgb: np.ndarray) -> Detection:
        started = time.perf_counter()
        image = check_image(rgb)
        scale = 1.0
        width = image.shape[1]
        if self.config.work_width and width > self.config.work_width:
            scale = self.config.work_width / width
        elif self.config.min_work_width and width < self.config.min_work_width:
            scale = self.config.min_work_width / width
        if scale != 1.0:
            size = (int(round(width * scale)), max(1, int(round(image.shape[0] * scale))))
            image = cv2.resize(image, size, interpolation=cv2.INTER_AREA if scale < 1.0 else cv2.INTER_LINEAR)
        detection = self._detect(image)
        if not detection.found and self.config.small_rotor_px > 0:
            detection = self._second_look(image, detection)
        if scale != 1.0:
            detection = _rescaled(detection, 1.0 / scale, rgb.shape[:2])
        if detection.found and max(detection.blade_lengths_px) < self.config.min_rotor_fraction * rgb.shape[1]:
            detection = Detection.not_found(self.method, segments=detection.segments, mask=detection.mask)
        return detection.with_elapsed(1000.0 * (time.perf_counter() - started))

    def _second_look(self, image: np.ndarray, first: Detection) -> Detection:
        """`first` (nothing found) or, when its mask's bounding box is smaller than `small_rotor_px`,
        what the pipeline finds on that box with a margin, enlarged to it (at most 3 x), in `image`'s
        pixels."""
        if first.mask is None or not first.mask.any():
            return first
        x0, y0, x1, y1 = lines.mask_roi(first.mask, 0)
        extent = max(x1 - x0, y1 - y0)
        if extent >= self.config.small_rotor_px:
            return first
        factor = min(_MAX_ZOOM, self.config.small_rotor_px / max(extent, 1))
        x0, y0, x1, y1 = lines.mask_roi(first.mask, int(math.ceil(_ZOOM_MARGIN * extent)) + 4)
        crop = image[y0:y1, x0:x1]
        size = (int(round((x1 - x0) * factor)), int(round((y1 - y0) * factor)))
        zoomed = self._detect(cv2.resize(crop, size, interpolation=cv2.INTER_LINEAR))
        if not zoomed.found:
            return first
        return _rescaled(zoomed, (x1 - x0) / size[0], (y1 - y0, x1 - x0), offset=(x0, y0), shape=image.shape[:2])

    def debug_image(self, rgb: np.ndarray, detection: Detection) -> np.ndarray:
        from wind_turbine_inspection.detection.overlay import draw_detection

        return draw_detection(check_image(rgb), detection)

    # --- the pipeline ----------------------------------------------------------------------------

    def _detect(self, image: np.ndarray) -> Detection:
        config = self.config
        if min(image.shape[:2]) < 8:
            return Detection.not_found(self.method)
        mask = segmentation.segment(image, config.segmentation)
        if not mask.any():
            return Detection.not_found(self.method, mask=mask)
        gray = cv2.cvtColor(image, cv2.COLOR_RGB2GRAY) if config.edges.source == "gray" else None
        segments = lines.detect_segments(gray, mask, config.edges, config.lines)
        grouping_config = config.grouping
        guesses = hub_geometry.vote_hubs(segments, mask, grouping_config.min_cross_deg, grouping_config.vote_cell_px,
                                         grouping_config.hypotheses, separation_px=grouping_config.first_disk_px)
        if not guesses:
            return Detection.not_found(self.method, segments=_segments(segments, {}), mask=mask)
        # Each guess is looked at once, on the mask shrunk by `coarse_scale`, with the disk and the
        # radial test as wide as its uncertainty, and the hub re-estimated from the blades it shows;
        # the guess whose blades agree best on a hub wins. Blade axes come from the arms' own centre
        # lines, which hardly depend on the guess, so a pass or two at full resolution from that hub
        # finish the job.
        coarse = grouping_config.coarse_scale
        small = mask if coarse >= 1.0 else cv2.resize(
            mask, (max(8, int(round(mask.shape[1] * coarse))), max(8, int(round(mask.shape[0] * coarse)))),
            interpolation=cv2.INTER_AREA)
        finished, coarse_passes, fine_passes = _arm_grouping.find_rotor(
            mask, small, guesses, np.asarray(segments, np.float64).reshape(-1, 4), self._coarse_pass, self._fine_pass,
            self._hub_search, self._rotor, lines.mask_roi(small, 1), trace=self.trace is not None)
        if self.trace is not None:
            self.trace.extend((stage, np.asarray(hub), [Arm(**f) for f in arms])
                              for stage, passes in (("coarse", coarse_passes), ("fine", fine_passes))
                              for hub, arms in passes)
        if finished is None:
            return Detection.not_found(self.method, segments=_segments(segments, {}), mask=mask)
        mask, hub, blade_fields, hidden_fields, residuals = finished
        hub = np.array(hub)
        blades = [Arm(**f) for f in blade_fields]
        hidden = Arm(**hidden_fields) if hidden_fields is not None else None
        all_blades = blades + ([hidden] if hidden is not None else [])
        angles = [grouping.blade_angle(b, config.angles.source, hub) for b in all_blades]
        lengths = [float(np.hypot(*(b.tip - hub))) if b.tip is not None else b.length for b in all_blades]
        confidence = self._confidence(blades, hidden, residuals)
        order = np.argsort([a % (2 * math.pi) for a in angles])
        rank = {int(k): i for i, k in enumerate(order)}
        owner = {}
        for k, blade in enumerate(all_blades):
            for s in blade.segment_ids:
                owner[int(s)] = rank[k]
        try:
            return make_detection(hub, angles, lengths, confidence, self.method, _segments(segments, owner), mask,
                                  inferred=[b.inferred for b in all_blades])
        except ValueError:
            return Detection.not_found(self.method, segments=_segments(segments, {}), mask=mask)

    def _confidence(self, blades: List[Arm], hidden: Optional[Arm], residuals: np.ndarray) -> float:
        n = self.config.grouping.n_blades
        seen = min(len(blades), n) / n
        fill = float(np.mean([b.fill for b in blades])) if blades else 0.0
        taper = float(np.mean([min(1.0, max(0.0, -b.taper)) for b in blades])) if blades else 0.0
        finite = residuals[np.isfinite(residuals)] if len(residuals) else residuals
        residual = float(np.median(finite)) if len(finite) else _RESIDUAL_SCALE_PX
        agreement = math.exp(-residual / _RESIDUAL_SCALE_PX)
        value = seen * (0.4 + 0.2 * fill + 0.2 * taper + 0.2 * agreement)
        if hidden is not None:
            value *= 0.85
        return float(min(1.0, max(0.0, value)))


def coarse_selection(grouping_config):
    """The coarse pass's blade selection. Its half-size view's blade directions are a few degrees
    rough: a rotor seen from below the hub (blades near a half-plane; the photos' labels go down to
    0.008) fails the rotor test by those degrees there, which moved the photos' hubs (median 2.83 ->
    3.12 px as they are); the test is kept only when held to a bound on the view, whose margin is wide
    (the simulator's rotors are all over 0.87)."""
    if grouping_config.min_foreshortening > 0.0:
        return grouping_config
    return dataclasses.replace(grouping_config, rotor_shape=False)


def close_around(mask: np.ndarray, point: np.ndarray, size: float) -> np.ndarray:
    """The mask closed (disk of diameter `size`) in a window around `point`, unchanged elsewhere.

    Where the blade roots meet, the mask has gaps that are no part of the turbine's outline: the
    faceted spinner fails the texture test, dark seams run between the parts. Closed, the hub is one
    blob again and the rays from it run along the blades. (C++, mask_morphology.cpp: cv2.morphologyEx's
    closing bit for bit.)
    """
    return _arm_grouping.close_around(mask, float(point[0]), float(point[1]), float(size))


def close_hub(mask: np.ndarray, hub: np.ndarray, size: float) -> np.ndarray:
    """The mask closed around the hub (`close_around`), with a larger disk while the hub is still in a
    hole: a shiny spinner fails the colour test as a whole and can leave a hole wider than the blades'
    roots, from inside which the rays see no blade (up to 2.5 x `size`; a larger disk everywhere
    would fill the gaps between the blades too)."""
    return _arm_grouping.close_hub(mask, float(hub[0]), float(hub[1]), float(size))


def mask_near(mask: np.ndarray, point: np.ndarray, radius: int) -> bool:
    """Whether the mask has a pixel within `radius` of `point` (a hub must sit on the turbine; C++,
    mask_morphology.cpp, which the hub search asks of every hub it finds)."""
    return _arm_grouping.mask_near(mask, float(point[0]), float(point[1]), int(radius))


def _segments(segments: np.ndarray, owner: dict) -> Tuple[Segment, ...]:
    # tolist: the rows as Python floats at once (a float() an element was a tenth of an outdoor frame's Python)
    return tuple(Segment(u1, v1, u2, v2, owner.get(i, -1))
                 for i, (u1, v1, u2, v2) in enumerate(np.asarray(segments).reshape(-1, 4).tolist()))


def _rescaled(detection: Detection, factor: float, size, offset=(0, 0), shape=None) -> Detection:
    """A detection made on a resized image (or a resized box of one), in the input image's pixels:
    `factor` input pixels a work pixel, `size` (rows, columns) what the work image covers in the input,
    from `offset` (x, y); `shape` the input's (rows, columns), `size` when not given."""
    shape = size if shape is None else shape
    dx, dy = offset

    def moved(u, v):  # pixel centres: x_in = (x_work + 0.5) * factor - 0.5 + offset
        return (u + 0.5) * factor - 0.5 + dx, (v + 0.5) * factor - 0.5 + dy

    mask = detection.mask
    if mask is not None:
        mask = cv2.resize(mask, (size[1], size[0]), interpolation=cv2.INTER_NEAREST)
        if tuple(size) != tuple(shape[:2]):  # a box of the input: pasted where it was
            whole = np.zeros(shape[:2], np.uint8)
            whole[dy:dy + size[0], dx:dx + size[1]] = mask
            mask = whole
    segments = tuple(Segment(*moved(s.u1, s.v1), *moved(s.u2, s.v2), s.blade) for s in detection.segments)
    if not detection.found:
        return dataclasses.replace(detection, segments=segments, mask=mask)
    return dataclasses.replace(detection, hub_uv=moved(*detection.hub_uv),
                               blade_lengths_px=tuple(x * factor for x in detection.blade_lengths_px),
                               segments=segments, mask=mask)
