"""The schema of config/detection/*.yaml: every stage of the detector and its parameters.

Loaded through `wind_turbine_inspection.schema`, so an unknown, missing or mistyped key is a
`ConfigError` naming its dotted path (``outdoor.yaml: lines.lsd_scael: unknown key ...``). The
defaults are those of the simulator (`sim.yaml`); `outdoor.yaml` overrides what differs for real
photographs. Pixel sizes are for the image as given; `work_width` (below) rescales large images
before anything else, and the pixel parameters are then scaled with it.
"""

from __future__ import annotations

import dataclasses
import os
from typing import Literal, Optional, Tuple, Union

from wind_turbine_inspection.paths import resolve_config_file
from wind_turbine_inspection.schema import ConfigError, from_mapping, load_yaml, require


def _check_range(path: str, low: Tuple[int, int, int], high: Tuple[int, int, int]) -> None:
    for i, (lo, hi) in enumerate(zip(low, high)):
        require(0 <= lo <= 255 and 0 <= hi <= 255, f"{path}[{i}]", "channel bounds must be within 0..255")
        require(lo <= hi, f"{path}[{i}]", f"lower bound {lo} exceeds the upper bound {hi}")


@dataclasses.dataclass(frozen=True)
class SegmentationConfig:
    """Colour segmentation: which pixels may be turbine.

    `colour_space` hsv (OpenCV 8-bit: H 0..180, S and V 0..255) or lab (CIE L*a*b*, OpenCV 8-bit:
    L 0..255, a and b offset by 128). A pixel is turbine when every channel lies within [low, high].
    With `thresholds: otsu` the bound of channel `otsu_channel` on the `otsu_side` is replaced by
    Otsu's threshold of that channel in this image (clamped into `otsu_limits`), so that a new scene
    needs little tuning; when the two classes Otsu separates differ by less than
    `otsu_min_separation` grey levels the image holds no object and the mask is empty. With
    `otsu_separation_lightness` (L*a*b* only) that separation is asked for at this median lightness
    and in proportion to it below (down to `otsu_separation_min_share` of it): chroma shrinks with
    exposure, and with it the gap between the sky's b* and the turbine's. With
    `otsu_separation_chroma` (L*a*b*, Otsu on a* or b*) likewise at this distance of the channel's
    median from neutral (128): a paler sky (less saturation, haze) narrows the gap the same way.
    """

    colour_space: Literal["hsv", "lab"] = "hsv"
    thresholds: Literal["fixed", "otsu"] = "fixed"
    presmooth_px: int = 3  # box filter before the colour conversion (0 = off), see segmentation.py
    low: Tuple[int, int, int] = (0, 0, 50)
    high: Tuple[int, int, int] = (180, 10, 255)
    otsu_channel: int = 2
    otsu_side: Literal["low", "high"] = "low"  # which bound Otsu sets: "low" = turbine above the threshold
    otsu_limits: Tuple[int, int] = (0, 255)
    otsu_min_separation: float = 10.0
    otsu_separation_lightness: float = 0.0  # L (0..255) where the full separation is asked for; 0 = always
    otsu_separation_chroma: float = 0.0  # |median - 128| of the Otsu channel for the full separation; 0 = off
    otsu_separation_min_share: float = 0.4  # the least share of it asked for, however dark or pale the image
    otsu_offset: int = 0  # added to Otsu's threshold (towards the background side when positive)
    median_px: int = 0  # median filter of the mask (odd; removes specks and pinholes, thin lines); 0 = off
    solid_px: int = 0  # speckle removal: keep the mask only near solid windows of this size (0 = off) ...
    solid_fraction: float = 0.8  # ... that are at least this full
    open_px: int = 0  # morphological opening (speckle removal), elliptical kernel diameter; 0 = off
    close_px: int = 0  # morphological closing (fills thin gaps); 0 = off
    min_component_px: int = 40  # connected components smaller than this are dropped
    clipped_blue_excess: int = 255  # where blue is clipped (>= 250), blue minus red above this is sky; 255 = off
    clipped_min_fraction: float = 0.2  # ... when such pixels are at least this fraction of the mask
    # ... and the bound rises by how much the median blue minus red of the mask's unclipped pixels (the
    # turbine's shade) exceeds this: a bluer light (white balance); 255 = off
    clipped_cast_reference: int = 255
    # > 0: when the rule fires and at most this share of the mask's blue-clipped pixels clip in green
    # too, those pixels are split by Otsu on green minus red instead of the bound (a brighter exposure);
    # 0 = off
    clipped_split_max_green_share: float = 0.0
    # the fill of a rotated, shifted or shrunk image (cv2.warpAffine's black, a letterbox's grey): the
    # pixels within this of the border's commonest colour (not white), in pieces touching the image
    # border, grown by fill_grow_px, are left out of the mask and of Otsu's histograms (black and grey
    # are neutral in b*, as the turbine is); -1 = off
    fill_tolerance: int = -1
    fill_grow_px: int = 3
    max_blue_excess: int = 255  # blue minus red (8-bit, after presmooth) above this is sky or cloud; 255 = off
    max_texture: float = 0.0  # neighbour grey step (mean over texture_px along a line) above this is texture; 0 = off
    texture_px: int = 3
    grow_core: bool = False  # with max_texture or max_blue_excess: keep the core connected to solid windows
    fill_holes_px: int = 0  # holes in the mask up to this area are filled (a shiny spinner, defects); 0 = off
    # the hazy ground at the horizon: rows whose long horizontal runs cover this share of the width,
    # in bands at most band_max_px thick, are cleared where nothing crosses them (0 = off)
    band_min_span: float = 0.0
    band_max_px: int = 12
    # noise above this per-channel sigma (grey levels, estimated per image) loosens the saturation
    # bound and the texture test (detection/noise.py); 0 = off
    noise_reference: float = 0.0
    noise_saturation_gain: float = 3.0  # saturation levels per grey level of noise above the reference
    noise_max: float = 0.0  # with noise_reference: above this estimate nothing is segmented (0 = no limit)

    def validate(self) -> None:
        _check_range("low", self.low, self.high)
        require(0 <= self.otsu_channel <= 2, "otsu_channel", "must be 0, 1 or 2")
        require(0 <= self.otsu_limits[0] <= self.otsu_limits[1] <= 255, "otsu_limits",
                "must be an increasing pair within 0..255")
        require(self.otsu_min_separation >= 0, "otsu_min_separation", "must be >= 0")
        require(0 <= self.otsu_separation_lightness <= 255, "otsu_separation_lightness",
                "must be within 0..255 (0 = off)")
        require(self.otsu_separation_lightness == 0 or self.colour_space == "lab", "otsu_separation_lightness",
                "reads the L*a*b* lightness: only with colour_space lab")
        require(0 <= self.otsu_separation_chroma <= 128, "otsu_separation_chroma", "must be within 0..128 (0 = off)")
        require(self.otsu_separation_chroma == 0 or (self.colour_space == "lab" and self.otsu_channel in (1, 2)),
                "otsu_separation_chroma", "reads a* or b*: only with colour_space lab and otsu_channel 1 or 2")
        require(0 < self.otsu_separation_min_share <= 1, "otsu_separation_min_share", "must be in (0, 1]")
        require(self.median_px == 0 or self.median_px % 2 == 1, "median_px", "must be 0 or odd")
        # the C++ filters sum a window in 16 bits (segmentation_filters.cpp): 257 levels of 255 at most
        require(0 <= self.presmooth_px <= 16, "presmooth_px", "must be within 0..16")
        require(0 <= self.solid_px <= 16, "solid_px", "must be within 0..16")
        require(0 < self.solid_fraction <= 1, "solid_fraction", "must be in (0, 1]")
        require(0 <= self.clipped_blue_excess <= 255, "clipped_blue_excess", "must be within 0..255")
        require(-1 <= self.fill_tolerance <= 64, "fill_tolerance", "must be within -1..64 (-1 = off)")
        require(0 <= self.fill_grow_px <= 32, "fill_grow_px", "must be within 0..32")
        require(-255 <= self.clipped_cast_reference <= 255, "clipped_cast_reference", "must be within -255..255")
        require(0 <= self.clipped_split_max_green_share <= 1, "clipped_split_max_green_share", "must be within 0..1")
        require(0 <= self.max_blue_excess <= 255, "max_blue_excess", "must be within 0..255")
        require(self.max_texture >= 0, "max_texture", "must be >= 0")
        require(self.fill_holes_px >= 0, "fill_holes_px", "must be >= 0")
        require(2 <= self.texture_px <= 255, "texture_px", "must be within 2..255")
        require(0.0 <= self.band_min_span <= 1.0, "band_min_span", "must be within 0..1")
        require(self.band_max_px >= 1, "band_max_px", "must be >= 1")
        require(self.noise_reference >= 0, "noise_reference", "must be >= 0 (0 = off)")
        require(self.noise_reference == 0 or self.colour_space == "hsv", "noise_reference",
                "loosens the HSV saturation bound: only with colour_space hsv")
        require(self.noise_saturation_gain >= 0, "noise_saturation_gain", "must be >= 0")
        require(self.noise_max == 0 or self.noise_max > self.noise_reference, "noise_max",
                "must be 0 (no limit) or above noise_reference")
        for name in ("median_px", "open_px", "close_px", "min_component_px"):
            require(getattr(self, name) >= 0, name, "must be >= 0")


@dataclasses.dataclass(frozen=True)
class EdgesConfig:
    """Gaussian blur and Canny (Sobel gradients) on the edge source.

    `source: mask` finds the edges of the segmentation (clean silhouettes; the paper's order),
    `gray` those of the grey image near the mask (also where the turbine overlaps something of its
    own colour). LSD computes its own gradients and uses only the blur.
    """

    source: Literal["mask", "gray"] = "mask"
    blur_ksize: int = 5  # odd; 0 = no blur
    blur_sigma: float = 1.0
    canny_low: float = 40.0
    canny_high: float = 120.0
    sobel_aperture: Literal[3, 5, 7] = 3
    l2_gradient: bool = True
    mask_margin_px: int = 3  # gray source: edges farther than this from the mask are ignored

    def validate(self) -> None:
        require(self.blur_ksize == 0 or (self.blur_ksize > 0 and self.blur_ksize % 2 == 1), "blur_ksize",
                "must be 0 or a positive odd number")
        require(self.blur_sigma >= 0, "blur_sigma", "must be >= 0")
        require(0 <= self.canny_low <= self.canny_high, "canny_low", "must be within 0..canny_high")
        require(self.mask_margin_px >= 0, "mask_margin_px", "must be >= 0")


@dataclasses.dataclass(frozen=True)
class LinesConfig:
    """Line segments: `hough` (standard rho-theta transform, each line cut into the runs of edge
    pixels it covers), `hough_p` (probabilistic Hough) or `lsd` (cv2.createLineSegmentDetector)."""

    method: Literal["hough", "hough_p", "lsd"] = "hough_p"
    scale: float = 1.0  # find lines on the edge source shrunk by this (the mask stage keeps full resolution)
    rho_px: float = 1.0
    theta_deg: float = 0.5
    threshold: int = 20  # accumulator votes
    min_length_px: float = 10.0
    max_gap_px: float = 3.0
    max_lines: int = 60  # standard Hough: strongest lines examined
    max_segments: int = 400  # strongest (longest) segments kept
    refine: bool = True  # fit each Hough segment to its edge pixels (sub-pixel position and angle)
    lsd_refine: Literal["none", "std", "adv"] = "std"
    lsd_scale: float = 0.8
    lsd_sigma_scale: float = 0.6
    lsd_quant: float = 2.0
    lsd_ang_th: float = 22.5
    lsd_log_eps: float = 0.0
    lsd_density_th: float = 0.7
    lsd_n_bins: int = 1024

    def validate(self) -> None:
        require(0.2 <= self.scale <= 1.0, "scale", "must be within 0.2..1")
        require(self.rho_px > 0, "rho_px", "must be > 0")
        require(0 < self.theta_deg <= 10, "theta_deg", "must be in (0, 10]")
        require(self.threshold >= 1, "threshold", "must be >= 1")
        require(self.min_length_px >= 2, "min_length_px", "must be >= 2")
        require(self.max_gap_px >= 0, "max_gap_px", "must be >= 0")
        require(self.max_lines >= 1, "max_lines", "must be >= 1")
        require(self.max_segments >= 3, "max_segments", "must be >= 3")
        require(0 < self.lsd_scale <= 1, "lsd_scale", "must be in (0, 1]")


@dataclasses.dataclass(frozen=True)
class GroupingConfig:
    """Segments -> blades: the hub vote, the arms around the hub, clutter rejection."""

    n_blades: int = 3
    min_blades_seen: int = 2  # fewer blades seen (not inferred) than this: not found
    min_cross_deg: float = 20.0  # hub vote: only lines crossing at least this steeply intersect
    vote_cell_px: float = 4.0  # hub vote: accumulator cell
    first_disk_px: float = 28.0  # disk cut around the first hub guess (it may be this far off)
    radial_tolerance_px: float = 6.0  # a blade's root axis passes this close to the hub ...
    radial_tolerance: float = 0.15  # ... plus this fraction of its distance from the hub
    min_blade_separation_deg: float = 12.0  # two blades' directions differ at least this much
    # two or three blades are kept as one rotor's only if some view of a three-bladed rotor shows them
    # (rotor_shape.py: three never within a half-plane, two never opposite), one no more foreshortened
    # than `min_foreshortening` allows (1 face on, cos 75 deg = 0.26; 0: any view, as the photos from
    # below the hub need: their labels go down to 0.008)
    rotor_shape: bool = True
    min_foreshortening: float = 0.0
    min_blade_length_px: float = 18.0  # hub to tip
    min_relative_length: float = 0.15  # a blade shorter than this fraction of the longest is clutter
    min_taper: float = 0.15  # relative narrowing from root to tip a blade needs
    max_width_ratio: float = 0.45  # blade width at its root / its extent: wider is not a blade
    # ... unless it narrows at least this much (relative taper), its far part is within the ratio and it
    # is at least `foreshortened_min_relative` as long as the longest blade: a blade pointing at the
    # camera is short, and the spinner widens its root (the spinner's nose alone is shorter; 0 = off)
    foreshortened_taper: float = 0.6
    foreshortened_min_relative: float = 0.3
    min_mask_fill: float = 0.6  # fraction of the blade's extent covered by the mask
    rays: int = 360  # rays from the hub (polar resampling of the mask)
    ray_step_px: float = 1.0  # radial sampling step
    ray_gap_px: float = 3.0  # rays from the hub cross mask gaps up to this long
    width_jump: float = 1.8  # an arm ends where its width jumps above this x its narrowest so far (0 = off)
    # ... unless, cut there, the arm would not taper (`min_taper`) and within this many px it is one piece
    # under the jump's limit again, centred where it was: a cloud merged beside a blade for a stretch
    # (0 = off; sim.yaml sets it)
    width_bulge_px: float = 0.0
    hypotheses: int = 3  # hub guesses (vote peaks) tried before refining the best
    accept_residual_px: float = 0.0  # > 0: stop trying guesses once one shows every blade, axes meeting this close
    coarse_scale: float = 0.5  # the guesses are tried on the mask shrunk by this (1 = full resolution)
    min_ray_px: float = 6.0  # an arm's rays reach at least this far beyond the hub disk
    arm_margin_deg: float = 3.0  # an arm's pixels lie within its rays' angles widened by this (curved blades: more)
    # an edge segment turns from its arm's axis by at most this (a blade's edges converge by a few
    # degrees; the horizon crossing the hub is no blade's edge: bench/detect_sim.py, 40 scenarios,
    # Bebop 2 hub p95 5.06 -> 4.72 px, 2026-12-24); 90 = any
    max_edge_turn_deg: float = 20.0

    def validate(self) -> None:
        require(1 <= self.n_blades <= 6, "n_blades", "must be within 1..6")
        require(1 <= self.min_blades_seen <= self.n_blades, "min_blades_seen", "must be within 1..n_blades")
        require(0 < self.min_cross_deg < 90, "min_cross_deg", "must be in (0, 90)")
        require(self.vote_cell_px > 0, "vote_cell_px", "must be > 0")
        require(self.first_disk_px >= 0, "first_disk_px", "must be >= 0")
        require(0.2 <= self.coarse_scale <= 1.0, "coarse_scale", "must be within 0.2..1")
        require(self.hypotheses >= 1, "hypotheses", "must be >= 1")
        require(self.rays >= 90, "rays", "must be >= 90")
        require(self.min_blade_separation_deg > 0, "min_blade_separation_deg", "must be > 0")
        require(0 <= self.min_foreshortening < 1, "min_foreshortening", "must be within 0..1 (0: any view)")
        require(0 <= self.min_relative_length < 1, "min_relative_length", "must be within 0..1")
        require(0 <= self.min_mask_fill <= 1, "min_mask_fill", "must be within 0..1")
        require(self.foreshortened_taper >= 0, "foreshortened_taper", "must be >= 0 (0 = off)")
        require(0 < self.max_edge_turn_deg <= 90, "max_edge_turn_deg", "must be in (0, 90] (90 = any)")
        require(self.width_jump >= 0, "width_jump", "must be >= 0 (0 = off)")
        require(self.width_bulge_px >= 0, "width_bulge_px", "must be >= 0 (0 = off)")


@dataclasses.dataclass(frozen=True)
class TowerConfig:
    """Tower rejection.

    The tower is the one structure at the hub that widens away from it (a blade tapers towards its
    tip): its edges converge towards the nacelle, whether it is seen from the side (a slim cone,
    near-vertical below the hub) or from below (a wide cone). `max_tilt_deg` limits where it may
    point: 180 = any direction (photos may be rotated), small = near-vertical below the hub (the
    paper's rule, for a level camera). `infer_hidden_blade`: when one blade is missing and the tower
    lies in the gap the others leave, that blade is behind (or in front of) the tower: it is reported
    along the tower's axis, flagged as inferred, with a lower confidence.
    """

    reject: bool = True
    max_tilt_deg: float = 180.0
    min_widening: float = 0.05  # relative widening (far end vs root) from which an arm is the tower
    infer_hidden_blade: bool = True

    def validate(self) -> None:
        require(0 <= self.max_tilt_deg <= 180, "max_tilt_deg", "must be within 0..180")


@dataclasses.dataclass(frozen=True)
class HubConfig:
    """Hub from the blades: `intersections` = robust centroid of the pairwise intersections of the
    blade lines (the paper), `least_squares` = the point nearest to every blade axis (weighted);
    both iterate with the blades re-measured from the new hub."""

    method: Literal["intersections", "least_squares"] = "least_squares"
    iterations: int = 2
    axis_from: Literal["edges", "mask"] = "mask"  # blade axis: bisector of the edge lines, or mask principal axis
    root_fraction: float = 1.0  # hub: fit each blade axis on this fraction of its length nearest the hub
    tower_axis_weight: float = 0.0  # > 0: the tower's axis joins the blade axes in the hub fit, this many blades strong
    hub_blob_factor: float = 1.4  # mask pixels nearer than this x the hub blob's radius are hub, not blade
    close_factor: float = 0.0  # > 0: close the mask around the first hub (disk this x the blades' root width)

    def validate(self) -> None:
        require(0 <= self.iterations <= 10, "iterations", "must be within 0..10")
        require(0.1 <= self.root_fraction <= 1.0, "root_fraction", "must be within 0.1..1")
        require(self.close_factor >= 0, "close_factor", "must be >= 0")
        require(self.hub_blob_factor >= 1.0, "hub_blob_factor", "must be >= 1")


@dataclasses.dataclass(frozen=True)
class AnglesConfig:
    """Blade angle: `axis` = direction of the blade's fitted axis (straight blades), `tip` = the
    straight line from the hub to the blade's tip (curved blades; the labels' convention)."""

    source: Literal["axis", "tip"] = "axis"
    tip_fraction: float = 0.12  # the tip is the centroid of the blade's outermost fraction of its length
    # follow the blade along the mask, then its edges, to its real tip (grouping.trace_tip, extend_tip_to_edges)
    trace_tip: bool = False
    # a walk that turns the hub-to-tip line by more has left the blade (down the tower, into a cloud):
    # the measured tip stays (the real photos' blades turn it by at most 12 deg, one walk by 41)
    max_tip_turn_deg: float = 20.0

    def validate(self) -> None:
        require(0.01 <= self.tip_fraction <= 0.5, "tip_fraction", "must be within 0.01..0.5")
        require(0.0 < self.max_tip_turn_deg <= 180.0, "max_tip_turn_deg", "must be within 0..180")


@dataclasses.dataclass(frozen=True)
class TemporalConfig:
    """Filtering across video frames (`TemporalFilter`; the node, off for single shots)."""

    enabled: bool = False
    hub_time_constant_s: float = 0.15  # exponential smoothing of the hub pixel
    angle_time_constant_s: float = 0.2
    max_hub_jump_px: float = 25.0  # a larger jump restarts the filter (the scene changed)
    max_angle_jump_deg: float = 15.0
    hold_s: float = 0.5  # keep reporting the last detection this long when frames miss it

    def validate(self) -> None:
        for name in ("hub_time_constant_s", "angle_time_constant_s", "hold_s"):
            require(getattr(self, name) >= 0, name, "must be >= 0")
        require(self.max_hub_jump_px > 0, "max_hub_jump_px", "must be > 0")
        require(self.max_angle_jump_deg > 0, "max_angle_jump_deg", "must be > 0")


@dataclasses.dataclass(frozen=True)
class DetectorConfig:
    name: str = "sim"
    method: Optional[str] = None  # Detection.method; default "<colour space>+<line method>"
    work_width: int = 0  # images wider than this are shrunk to it first (0 = never); results in input pixels
    # images narrower than this are enlarged to it first (0 = never): the pixel sizes of a configuration
    # hold at the width it was tuned on (outdoor photos at half size: 88.7 -> 100 % detected)
    min_work_width: int = 0
    # when nothing is found and the mask's bounding box is smaller than this (its longer side, px), the
    # box (with a margin) is looked at again enlarged to it, at most 3 x: a far rotor's blades are too
    # thin for pixel sizes tuned on a near one (0 = never)
    small_rotor_px: int = 0
    # a rotor whose longest blade (hub to visible tip) is shorter than this share of the image's width is
    # not reported (0 = off): too far to plan an inspection from, and the size of the rotor-like blobs
    # clouds make round a pseudo-hub
    min_rotor_fraction: float = 0.0
    segmentation: SegmentationConfig = SegmentationConfig()
    edges: EdgesConfig = EdgesConfig()
    lines: LinesConfig = LinesConfig()
    grouping: GroupingConfig = GroupingConfig()
    tower: TowerConfig = TowerConfig()
    hub: HubConfig = HubConfig()
    angles: AnglesConfig = AnglesConfig()
    temporal: TemporalConfig = TemporalConfig()

    def validate(self) -> None:
        require(self.work_width == 0 or self.work_width >= 64, "work_width", "must be 0 (off) or >= 64")
        require(self.min_work_width == 0 or 64 <= self.min_work_width <= 4096, "min_work_width",
                "must be 0 (off) or within 64..4096")
        require(self.work_width == 0 or self.min_work_width <= self.work_width, "min_work_width",
                "must not exceed work_width")
        require(0 <= self.small_rotor_px <= 4096, "small_rotor_px", "must be within 0..4096 (0 = off)")
        require(0.0 <= self.min_rotor_fraction < 0.5, "min_rotor_fraction", "must be within 0..0.5 (0 = off)")

    @property
    def method_label(self) -> str:
        if self.method:
            return self.method
        return f"{self.segmentation.colour_space}+{self.lines.method.replace('_', '-')}"


def detector_config_from_mapping(data, path: str = "") -> DetectorConfig:
    return from_mapping(DetectorConfig, data, path)


def load_detector_config(name_or_path: Union[str, os.PathLike] = "sim") -> DetectorConfig:
    """`sim`, `outdoor`, ... (config/detection/<name>.yaml) or a path to a YAML file.

    Raises ConfigError naming the file and the dotted key of any problem.
    """
    text = os.fspath(name_or_path)
    path = resolve_config_file(text, "detection")
    if not path.is_file() and path.stem == text:
        raise ConfigError("detector config", f"no configuration {text!r} in config/detection/ (or give a file path)")
    return load_yaml(DetectorConfig, path)
