"""The turbine detector (issue 4): drawn turbines at every blade phase, images without a turbine,
bad input, the configuration schema, and the simulator's own paper_sim frame."""

import dataclasses
import math

import blade_drawing  # test/unit's helper
import cv2
import numpy as np
import pytest
import sim_views  # test/unit's helper

from wind_turbine_inspection import _arm_grouping
from wind_turbine_inspection.detection import (
    TurbineDetector,
    detector_config_from_mapping,
    grouping,
    load_detector_config,
    segmentation,
)
from wind_turbine_inspection.detection import detector as detector_module
from wind_turbine_inspection.evaluation.detection_scoring import angle_difference_deg
from wind_turbine_inspection.schema import ConfigError

SKY = (70, 120, 200)  # RGB, saturated blue: not turbine for the HSV thresholds
WHITE = (232, 232, 232)


def draw_turbine(phase_deg, hub=(320.0, 170.0), blade_px=130.0, size=(360, 640), tower=True, root_px=14.0):
    """A light-grey three-bladed turbine on a blue sky: tapered blades, a tower widening downwards."""
    height, width = size
    image = np.zeros((height, width, 3), np.uint8)
    image[:] = SKY
    hub = np.asarray(hub)
    scale = 16  # cv2 fixed-point shift 4
    if tower:
        tower_poly = np.array([[hub[0] - 5, hub[1]], [hub[0] + 5, hub[1]], [hub[0] + 12, height],
                               [hub[0] - 12, height]])
        cv2.fillPoly(image, [np.round(tower_poly * scale).astype(np.int32)], WHITE, cv2.LINE_AA, 4)
    angles = [math.radians(phase_deg + 120.0 * k) for k in range(3)]
    for a in angles:
        _draw_blade(image, hub, a, blade_px, root_px)
    cv2.circle(image, (int(hub[0] * scale), int(hub[1] * scale)), 10 * scale, WHITE, -1, cv2.LINE_AA, 4)
    return image, [math.degrees(a) % 360.0 for a in angles]


def _draw_blade(image, hub, angle, length, root_px):
    """A light-grey blade tapering from `root_px` at the hub to 3 px at its tip (angle in rad, CCW, v down)."""
    blade_drawing.draw_blade(image, hub, angle, length, root_px, 3.0, WHITE)


@pytest.fixture(scope="module")
def detector():
    return TurbineDetector(load_detector_config("sim"))


@pytest.mark.parametrize("phase", [0.0, 17.0, 45.0, 90.0, 100.0, 133.0])
def test_drawn_turbine_at_any_phase(detector, phase):
    image, truth = draw_turbine(phase)
    detection = detector.detect(image)
    assert detection.found, f"phase {phase}: not found"
    assert math.hypot(detection.hub_uv[0] - 320.0, detection.hub_uv[1] - 170.0) < 3.0
    found = detection.blade_angles_deg
    # a blade within 15 deg of straight down merges with the tower's silhouette and may be missed
    beside_tower = any(angle_difference_deg(angle, 270.0) < 15.0 for angle in truth)
    assert len(found) == 3 or (beside_tower and len(found) == 2), (phase, truth, found)
    for f in found:
        assert min(angle_difference_deg(angle, f) for angle in truth) < 1.5, (phase, truth, found)
    assert 0.0 < detection.confidence <= 1.0
    # the 3-px tips fade into the sky's colour in the last tenth of the blade
    assert all(95.0 < length < 135.0 for length in detection.blade_lengths_px)


def test_a_blade_along_the_tower_is_not_lost(detector):
    """Phase 30: one blade points straight down, in front of the tower (the inverted Y)."""
    image, truth = draw_turbine(30.0)
    detection = detector.detect(image)
    assert detection.found
    assert any(angle_difference_deg(270.0, f) < 3.0 for f in detection.blade_angles_deg)


@pytest.mark.parametrize("kind", ["sky", "noise", "tiny", "black"])
def test_no_turbine_no_detection(detector, kind):
    rng = np.random.default_rng(1)
    if kind == "sky":
        image = np.full((360, 640, 3), SKY, np.uint8)
    elif kind == "noise":
        image = rng.integers(0, 256, (360, 640, 3), dtype=np.uint8)
    elif kind == "tiny":
        image = np.full((4, 4, 3), 230, np.uint8)
    else:
        image = np.zeros((200, 300, 3), np.uint8)
    detection = detector.detect(image)
    assert not detection.found
    assert math.isnan(detection.hub_uv[0]) and detection.blade_angles == ()


@pytest.mark.parametrize("bad", [np.zeros((10, 10), np.uint8), np.zeros((10, 10, 4), np.uint8),
                                 np.zeros((10, 10, 3), np.float32), np.zeros((0, 10, 3), np.uint8), "image"])
def test_what_is_not_an_image_is_refused_with_a_reason(detector, bad):
    with pytest.raises(ValueError, match="expected|empty"):
        detector.detect(bad)


def test_results_are_in_the_input_pixels_when_work_width_shrinks_the_image():
    image, _ = draw_turbine(30.0, hub=(640.0, 340.0), blade_px=260.0, size=(720, 1280), root_px=28.0)
    config = detector_config_from_mapping({"work_width": 640})
    detection = TurbineDetector(config).detect(image)
    assert detection.found
    assert math.hypot(detection.hub_uv[0] - 640.0, detection.hub_uv[1] - 340.0) < 5.0
    # (the blade in front of the tower runs on along the tower's silhouette: its length is not measured)
    assert all(200.0 < length < 280.0 for angle, length in zip(detection.blade_angles_deg, detection.blade_lengths_px)
               if angle_difference_deg(angle, 270.0) > 15.0)


def test_the_debug_image_shows_the_detection(detector):
    image, _ = draw_turbine(20.0)
    detection = detector.detect(image)
    overlay = detector.debug_image(image, detection)
    assert overlay.shape == image.shape and overlay.dtype == np.uint8
    assert np.count_nonzero(np.any(overlay != image, axis=2)) > 500


@pytest.mark.parametrize("mapping, key", [({"lines": {"method": "hogh"}}, "lines.method"),
                                          ({"segmentation": {"low": [0, 0, 300]}}, "segmentation.low"),
                                          ({"grouping": {"n_blade": 3}}, "grouping.n_blade"),
                                          ({"hub": {"iterations": "two"}}, "hub.iterations"),
                                          ({"segmentation": {"solid_px": 17}}, "segmentation.solid_px"),
                                          ({"segmentation": {"presmooth_px": 20}}, "segmentation.presmooth_px"),
                                          ({"segmentation": {"texture_px": 300}}, "segmentation.texture_px"),
                                          ({"work_width": 320, "min_work_width": 640}, "min_work_width"),
                                          ({"segmentation": {"otsu_separation_lightness": 140}},
                                           "segmentation.otsu_separation_lightness"),
                                          ({"segmentation": {"clipped_split_max_green_share": 1.5}},
                                           "segmentation.clipped_split_max_green_share"),
                                          ({"segmentation": {"otsu_separation_chroma": 30}},
                                           "segmentation.otsu_separation_chroma"),
                                          ({"small_rotor_px": -1}, "small_rotor_px"),
                                          ({"min_rotor_fraction": 0.5}, "min_rotor_fraction")])
def test_bad_configuration_names_the_key(mapping, key):
    with pytest.raises(ConfigError, match=key.split(".")[-1]):
        detector_config_from_mapping(mapping)


def test_shipped_configurations_load():
    assert load_detector_config("sim").lines.method == "hough_p"
    outdoor = load_detector_config("outdoor")
    assert outdoor.segmentation.colour_space == "lab" and outdoor.lines.method == "lsd"
    with pytest.raises(ConfigError, match="no configuration"):
        load_detector_config("no_such_config")


def test_paper_sim_frame_from_the_simulator():
    """The mission's first detection: paper_sim from its detection pose, against the simulator's truth."""
    for drone in ("tum_sim", "bebop2"):
        [(image, truth)] = sim_views.detection_views(drone)
        detection = TurbineDetector(load_detector_config("sim")).detect(image)
        assert detection.found, drone
        assert math.hypot(*(np.asarray(detection.hub_uv) - truth.hub_uv)) < 2.0, drone
        for angle in truth.blade_angles:
            assert min(angle_difference_deg(math.degrees(angle), f) for f in detection.blade_angles_deg) < 1.0


def test_gravel_and_clouds_of_the_turbines_grey_stay_out_of_the_mask(detector):
    """Grey gravel (textured) under the rotor and a white, slightly blue cloud behind a blade pass the
    HSV test pixel by pixel; the texture and blueness tests of sim.yaml keep them out of the mask."""
    rng = np.random.default_rng(3)
    image, truth = draw_turbine(75.0, hub=(300.0, 150.0))
    ground = np.zeros(image.shape[:2], bool)
    ground[230:, :] = True
    turbine_before = np.all(image == WHITE, axis=2)
    grey = np.repeat(np.repeat(rng.integers(70, 240, (65, 320)), 2, axis=0), 2, axis=1)[:130]
    gravel = np.stack([grey, grey, grey + rng.integers(-2, 3, grey.shape)], axis=2).clip(0, 255).astype(np.uint8)
    image[230:][~turbine_before[230:]] = gravel[~turbine_before[230:]]
    cloud = np.zeros(image.shape[:2], np.uint8)
    cv2.ellipse(cloud, (460, 60), (90, 30), 0, 0, 360, 255, -1)
    cloud_px = (cloud > 0) & ~turbine_before
    image[cloud_px] = (232, 234, 239)
    detection = detector.detect(image)
    mask = detection.mask > 0
    assert mask[ground & ~turbine_before].mean() < 0.03
    assert mask[cloud_px].mean() < 0.03
    assert mask[turbine_before].mean() > 0.9
    assert detection.found
    assert math.hypot(detection.hub_uv[0] - 300.0, detection.hub_uv[1] - 150.0) < 3.0
    for angle in truth:
        assert min(angle_difference_deg(angle, f) for f in detection.blade_angles_deg) < 1.5


def test_without_the_texture_and_blueness_tests_gravel_and_clouds_pass():
    """The same scene with the two tests off: the mask swallows them (what the tests above guard against)."""
    from wind_turbine_inspection.detection import segmentation

    rng = np.random.default_rng(3)
    image, _ = draw_turbine(75.0, hub=(300.0, 150.0))
    grey = np.repeat(np.repeat(rng.integers(70, 240, (65, 320)), 2, axis=0), 2, axis=1)[:130]
    image[230:] = np.stack([grey] * 3, axis=2).astype(np.uint8)
    image[30:90, 380:540] = (232, 234, 239)
    config = load_detector_config("sim").segmentation
    plain = dataclasses.replace(config, max_texture=0.0, max_blue_excess=255)
    assert (segmentation.segment(image, plain)[30:90, 380:540] > 0).mean() > 0.9
    assert (segmentation.segment(image, plain)[240:, :] > 0).mean() > 0.2
    assert (segmentation.segment(image, config)[30:90, 380:540] > 0).mean() < 0.03
    assert (segmentation.segment(image, config)[240:, :] > 0).mean() < 0.03


def test_the_border_fill_is_the_borders_constant_colour():
    """border_fill: the black or grey corners of a rotated image, grown over their blend with the
    image; not a dark object inside the image, not a few dark pixels at the border, not clipped white,
    not a sky's gradient."""
    from wind_turbine_inspection.detection import segmentation

    sky = np.zeros((120, 160, 3), np.uint8)
    sky[:] = (np.linspace(150, 230, 120)[:, None, None] * np.array([0.4, 0.65, 1.0])).astype(np.uint8)
    # a smooth sky: its top row one colour, but the pixels near it are a gradient, not that colour
    assert segmentation.border_fill(sky, 4, 3) is None
    image = sky.copy()
    cv2.rectangle(image, (60, 40), (80, 60), (5, 5, 5), -1)  # dark, but inside
    image[0, 0:4] = 0  # four dark pixels at the border: a speck, not a fill
    assert segmentation.border_fill(image, 4, 3) is None
    matrix = cv2.getRotationMatrix2D((79.5, 59.5), 30.0, 1.0)
    for value in (0, 114):
        rotated = cv2.warpAffine(image, matrix, (160, 120), borderMode=cv2.BORDER_CONSTANT, borderValue=(value,) * 3)
        fill = segmentation.border_fill(rotated, 4, 3)
        assert fill is not None and fill[0, 0] == 255 and fill[119, 159] == 255, value
        assert fill[60, 80] == 0 and fill[50, 70] == 0, value  # the centre, and the dark square, are not fill
        exact = (rotated == value).all(axis=2)
        assert (fill[exact & (np.arange(160)[None, :] < 20)] == 255).all(), value
        assert fill.sum() > segmentation.border_fill(rotated, 4, 0).sum()  # grown over the blend
    white = cv2.warpAffine(image, matrix, (160, 120), borderMode=cv2.BORDER_CONSTANT, borderValue=(255, 255, 255))
    assert segmentation.border_fill(white, 4, 3) is None  # clipped white is the glow test's
    flat = np.full((120, 160, 3), (90, 150, 235), np.uint8)  # a flat (drawn) sky: blue, not a fill
    assert segmentation.border_fill(flat, 4, 3) is None
    assert segmentation.border_fill(rotated, -1, 3) is None  # off


def test_an_overexposed_sky_glow_is_not_turbine_outdoors():
    """Sun glow clipped to white in blue (over-exposure): b* reads it as grey like the turbine; the
    outdoor configuration drops such pixels when they take much of the mask, not a turbine clipped white."""
    from wind_turbine_inspection.detection import segmentation

    image = np.zeros((300, 400, 3), np.uint8)
    image[:] = (90, 150, 235)  # sky
    cv2.circle(image, (200, 220), 120, (226, 242, 255), -1)  # the glow, blue clipped
    image[60:280, 190:210] = (238, 238, 236)  # the tower, white
    image[60:80, 100:300] = (255, 255, 255)  # a blade clipped white in every channel
    config = load_detector_config("outdoor").segmentation
    glow = np.zeros(image.shape[:2], bool)
    cv2.circle(glow.view(np.uint8), (200, 220), 110, 1, -1)
    glow[:, 180:220] = False
    glow[50:90, :] = False
    turbine = np.zeros_like(glow)
    turbine[65:275, 194:206] = True
    turbine[64:76, 110:290] = True
    with_rule = segmentation.segment(image, config) > 0
    without = segmentation.segment(image, dataclasses.replace(config, clipped_blue_excess=255)) > 0
    assert without[glow].mean() > 0.9  # what the rule is for
    assert with_rule[glow].mean() < 0.05
    assert with_rule[turbine].mean() > 0.95


def test_sunlit_leaves_behind_the_tower_are_not_turbine_outdoors():
    """A tree line behind the tower (the sky below it turned to sunlit leaves): far yellower than the
    turbine in b*. Without the outdoor configuration's upper b* bound the leaves are in the mask and draw
    Otsu's split; with it the turbine is found where it is."""
    from wind_turbine_inspection.detection import segmentation
    from wind_turbine_inspection.evaluation.detection_scoring import ImageTransform, Label

    image, truth = draw_turbine(25.0, hub=(320.0, 150.0))
    label = Label("drawn", (320.0, 150.0), tuple(truth))
    image, _ = ImageTransform("leaves", foliage=0.3, seed=4).apply(image, label)
    leaves = (image[..., 1].astype(int) > image[..., 2].astype(int) + 20)  # green over blue
    assert leaves[300:].mean() > 0.5  # the transform did put leaves there
    config = load_detector_config("outdoor")
    unbounded = dataclasses.replace(config.segmentation, high=(255, 255, 255))
    assert (segmentation.segment(image, unbounded)[leaves] > 0).mean() > 0.5
    assert (segmentation.segment(image, config.segmentation)[leaves] > 0).mean() < 0.05  # the shade's darkest
    detection = TurbineDetector(config).detect(image)
    assert detection.found and np.hypot(detection.hub_uv[0] - 320.0, detection.hub_uv[1] - 150.0) < 4.0


def test_otsu_splits_within_the_channels_bounds():
    """Sky (b* 90), turbine (120) and many leaves (170): over the whole histogram Otsu splits the leaves
    from the rest, which leaves nothing of the turbine under the bound of 150; within the bound it
    splits the sky from the turbine."""
    from wind_turbine_inspection.detection import segmentation

    histogram = np.zeros(256)
    histogram[88:93] = 10000  # sky
    histogram[118:123] = 2000  # turbine
    histogram[165:176] = 4000  # sunlit leaves
    config = load_detector_config("outdoor").segmentation
    assert config.high[2] == 150
    low, high = segmentation.otsu_bounds(histogram, None, config)
    assert 92 <= low[2] <= 118 and high[2] == 150
    unbounded = dataclasses.replace(config, high=(255, 255, 255))
    assert segmentation.otsu_bounds(histogram, None, unbounded)[0][2] > 122  # above the turbine: the leaves' split


def _arm(kind, angle_deg, length, hub=(300.0, 200.0), root_width=0.0, reason=""):
    hub = np.asarray(hub)
    direction = np.array([math.cos(math.radians(angle_deg)), -math.sin(math.radians(angle_deg))])
    line = hub + np.outer(np.linspace(10.0, length, 20), direction)
    return grouping.Arm(index=0, kind=kind, direction=math.radians(angle_deg), length=length, extent=length - 10.0,
                        tip=line[-1], centre_line=line, root_width=root_width, reason=reason)


@pytest.mark.parametrize("evidence, expected, length", [
    ("tower", 270.0, 150.0), ("clutter", 257.0, 150.0), ("short clutter", None, None), ("clutter far off", None, None),
    ("tower and an arm beside it", 282.0, 60.0), ("tower and a speck beside it", 270.0, 150.0),
    ("two towers", 300.0, 80.0), ("two towers, the blade the wider", 250.0, 80.0),
    ("tower and the horizon through the hub", 270.0, 150.0)])
def test_the_blade_the_tower_hides_or_merges_with(evidence, expected, length):
    """Two blades at 17 and 137 deg: the third hides in the gap. Behind the tower it points where the
    tower does; merged with the tower into clutter it goes where the rotor's symmetry puts it; a
    separate arm beside the tower (the tower: the one straight down, the simulator's camera being level)
    is the blade itself, seen end-on."""
    hub = np.array([300.0, 200.0])
    blades = [_arm("blade", 17.0, 150.0), _arm("blade", 137.0, 150.0)]
    tower = _arm("tower", 270.0, 200.0)
    others = {"tower": [tower], "clutter": [_arm("clutter", 268.0, 210.0)],
              "short clutter": [_arm("clutter", 262.0, 40.0)], "clutter far off": [_arm("clutter", 215.0, 210.0)],
              "tower and an arm beside it": [tower, _arm("clutter", 282.0, 60.0, reason="does not taper")],
              "tower and a speck beside it": [tower, _arm("clutter", 282.0, 30.0, reason="does not taper")],
              # a blade's sliver that widens where it meets the tower's edge reads as a second tower
              "two towers": [_arm("tower", 270.0, 200.0, root_width=25.0), _arm("tower", 300.0, 80.0, root_width=10.0)],
              # a blade merged with the tower's side widens like it, and can be the wider at its root: the
              # simulator's level camera sees the tower straight down (random 26#0's Bebop 2 view)
              "two towers, the blade the wider": [_arm("tower", 270.0, 200.0, root_width=10.0),
                                                  _arm("tower", 250.0, 80.0, root_width=25.0)],
              "tower and the horizon through the hub": [tower, _arm(
                  "clutter", 180.0, 250.0, reason="one band with the arm opposite (the horizon through the hub)")]}
    config = load_detector_config("sim")
    hidden = grouping.hidden_blade(blades, blades + others[evidence], hub, config.grouping, config.tower)
    if expected is None:
        assert hidden is None
    else:
        assert hidden is not None and hidden.inferred
        assert angle_difference_deg(math.degrees(hidden.direction), expected) < 0.5
        assert hidden.length == pytest.approx(length)


def test_a_tower_in_any_direction_is_the_widest_rooted_tower_arm():
    """Photos may be rotated (the tower's direction unbounded): of two tower arms the wider at its root is
    the tower, whichever points down, and the other the blade beside it."""
    hub = np.array([300.0, 200.0])
    blades = [_arm("blade", 17.0, 150.0), _arm("blade", 137.0, 150.0)]
    config = load_detector_config("sim")
    unbounded = dataclasses.replace(config.tower, max_tilt_deg=180.0)
    for tower_angle, beside_angle in ((270.0, 250.0), (250.0, 270.0)):
        arms = [_arm("tower", tower_angle, 200.0, root_width=25.0), _arm("tower", beside_angle, 80.0, root_width=10.0)]
        hidden = grouping.hidden_blade(blades, blades + arms, hub, config.grouping, unbounded)
        assert hidden is not None and angle_difference_deg(math.degrees(hidden.direction), beside_angle) < 0.5


def test_a_tip_walk_that_turns_off_the_blade_is_not_taken():
    """The tip walk of a short blade beside the tower can run down the tower: a walk that turns the
    hub-to-tip line by more than max_turn leaves the measured tip; a blade's own curve is taken. The
    blade measured to 100 px along 240 deg, its mask going on as an arc turning by `bend`."""
    hub = np.array([300.0, 200.0])
    along = np.array([math.cos(math.radians(240.0)), -math.sin(math.radians(240.0))])
    for bend_deg, max_turn_deg, taken in ((30.0, 20.0, True), (100.0, 20.0, False), (100.0, 180.0, True)):
        mask = np.zeros((500, 700), np.uint8)
        point, heading = hub + 100.0 * along, 240.0
        cv2.line(mask, (300, 200), tuple(int(x) for x in np.round(point)), 255, 7)
        for _ in range(80):  # the arc: 160 px, turning evenly
            heading += bend_deg / 80
            step = point + 2.0 * np.array([math.cos(math.radians(heading)), -math.sin(math.radians(heading))])
            cv2.line(mask, tuple(int(x) for x in np.round(point)), tuple(int(x) for x in np.round(step)), 255, 7)
            point = step
        arm = _arm("blade", 240.0, 100.0)
        arm.full_direction, arm.far_width = along.copy(), 6.0
        measured = arm.tip.copy()
        grouping.trace_tip(mask, arm, hub, max_turn=math.radians(max_turn_deg))
        if taken:  # walked to the arc's end (within the blade's half-width)
            assert np.hypot(*(arm.tip - point)) < 6.0, (bend_deg, arm.tip, point)
            assert arm.length == pytest.approx(math.hypot(*(arm.tip - hub)))
        else:  # the hub-to-tip line would turn by 31 deg
            assert np.array_equal(arm.tip, measured) and arm.length == 100.0, bend_deg


def test_a_blade_pointing_at_the_camera_is_short_and_wide_at_the_spinner_but_kept():
    """Seen from below, a blade pointing up at the camera is a short stub as wide at its root as the
    spinner: "too wide for its length" unless it narrows to a tip and is long enough not to be the
    spinner's nose alone (outdoor configuration)."""
    def arm(length, extent, root, far, taper):
        a = _arm("clutter", 80.0, length)
        return dataclasses.replace(a, extent=extent, root_width=root, far_width=far, taper=taper, fill=1.0)

    def kinds(config):
        arms = [dataclasses.replace(_arm("clutter", 190.0, 150.0), root_width=16.0, far_width=8.0, taper=-1.0,
                                    fill=1.0),
                dataclasses.replace(_arm("clutter", 340.0, 140.0), root_width=20.0, far_width=7.0, taper=-1.3,
                                    fill=1.0),
                arm(61.0, 39.5, 22.6, 11.7, -0.83),  # the end-on blade of MAH02363_MP4-0193
                arm(31.0, 14.0, 13.2, 3.6, -1.16),  # the spinner's nose (MAH02363_MP4-0401)
                arm(60.0, 40.0, 25.0, 20.0, -0.2)]  # a blob that hardly narrows
        grouping.classify_arms(arms, config.grouping, config.tower)
        return [a.kind for a in arms]

    outdoor = load_detector_config("outdoor")
    assert outdoor.grouping.foreshortened_taper > 0
    assert kinds(outdoor) == ["blade", "blade", "blade", "clutter", "clutter"]
    off = dataclasses.replace(outdoor, grouping=dataclasses.replace(outdoor.grouping, foreshortened_taper=0.0))
    assert kinds(off) == ["blade", "blade", "clutter", "clutter", "clutter"]


def test_the_same_image_gives_the_same_detection():
    """cv2.warpPolar leaves the samples beyond the image unset unless told to fill them: results
    changed from call to call. A hub near the border has many such samples."""
    detector = TurbineDetector(load_detector_config("sim"))
    image, _ = draw_turbine(47.0, hub=(60.0, 300.0), blade_px=120.0)
    first = detector.detect(image)
    for _ in range(5):
        again = detector.detect(image.copy())
        assert again.found == first.found and again.hub_uv == first.hub_uv
        assert again.blade_angles_deg == first.blade_angles_deg


def test_a_band_of_even_width_to_the_border_is_no_blade():
    """The simulator's hazy horizon passes the turbine's colour tests and, from the hub blob out,
    seems to taper; but its outer part keeps its width to the border, where a cut blade narrows."""
    config = load_detector_config("sim")
    hub = np.array([300.0, 200.0])

    def arm(outer_taper):
        a = _arm("clutter", 180.0, 200.0, hub)
        a.kind, a.reaches_border, a.taper, a.fill, a.root_width = "clutter", True, -0.4, 0.9, 10.0
        a.outer_taper = outer_taper
        return a

    band, blade = arm(1.1), arm(0.7)
    grouping.classify_arms([band, blade], config.grouping, config.tower)
    assert band.kind == "clutter" and "even band" in band.reason
    assert blade.kind == "blade", blade.reason


@pytest.mark.parametrize("reach, expected", [(170.0, 170.0), (140.0, 150.0), (230.0, 150.0)])
def test_a_tip_lost_in_the_mask_is_found_at_the_end_of_its_edges(reach, expected):
    """A noisy thin tip's mask ends short (the traced length 10-25 % short turned the planner's rotor
    fit the wrong way); the blade's edges reaching further give the tip, unless they reach so far that
    they are something else's."""
    hub = np.array([300.0, 200.0])
    arm = _arm("blade", 30.0, 150.0)
    unit = np.array([math.cos(math.radians(30.0)), -math.sin(math.radians(30.0))])
    across = np.array([-unit[1], unit[0]])
    edges = [np.r_[hub + 20.0 * unit + 4.0 * across, hub + reach * unit + 2.0 * across],
             np.r_[hub + 20.0 * unit - 4.0 * across, hub + 0.9 * reach * unit - 2.0 * across]]
    arm.segment_ids = np.array([0, 1])
    grouping.extend_tip_to_edges(arm, np.array(edges, dtype=np.float32), hub)
    assert arm.length == pytest.approx(expected, abs=0.5)
    assert math.hypot(*(arm.tip - hub)) == pytest.approx(expected, abs=0.5)
    assert angle_difference_deg(math.degrees(math.atan2(-(arm.tip - hub)[1], (arm.tip - hub)[0])), 30.0) < 0.1


def test_the_time_savers_change_nothing():
    """The texture test made only where the colour mask is and a polar view cut at the mask's box give
    what the whole-image versions give."""
    from wind_turbine_inspection.detection import segmentation

    rng = np.random.default_rng(5)
    image, _ = draw_turbine(40.0, hub=(250.0, 140.0), blade_px=90.0, tower=False)
    image[100:180, 200:300] = np.clip(image[100:180, 200:300] + rng.integers(-9, 10, (80, 100, 1)), 0, 255)
    config = load_detector_config("sim").segmentation
    colour = cv2.inRange(segmentation.convert(cv2.blur(image, (3, 3)), "hsv"), config.low, config.high)
    whole = segmentation.smooth_pixels(image, config.texture_px, config.max_texture)
    sparse = segmentation.smooth_pixels(image, config.texture_px, config.max_texture, where=colour)
    inside = colour > 0
    assert 0.05 < whole[inside].mean() / 255 < 0.95  # rough and smooth parts: the test has work to do
    assert np.array_equal(whole[inside], sparse[inside])
    assert whole[-1, -1] == 255 and not sparse[~inside].any()  # the sky far from the turbine was not looked at

    mask = np.zeros((360, 640), np.uint8)
    cv2.line(mask, (300, 200), (420, 120), 255, 9)
    bounds = cv2.boundingRect(cv2.findNonZero(mask))
    bounds = (bounds[0], bounds[1], bounds[0] + bounds[2], bounds[1] + bounds[3])
    group = load_detector_config("sim").grouping
    full = grouping.polar_view(mask, np.array([300.0, 200.0]), 6.0, group, full=True)
    cut = grouping.polar_view(mask, np.array([300.0, 200.0]), 6.0, group, bounds=bounds, full=True)
    assert cut.samples.shape[1] < full.samples.shape[1] / 2
    assert cut.radius_step == pytest.approx(full.radius_step, rel=1e-9)
    assert np.allclose(cut.reach, full.reach)
    assert full.reach.max() > 100


def test_a_hole_at_the_hub_wider_than_the_blade_roots_is_closed():
    """A shiny spinner that fails the colour test leaves a hole the blades' root width cannot close."""
    mask = np.zeros((120, 120), np.uint8)
    cv2.circle(mask, (60, 60), 20, 255, -1)
    cv2.circle(mask, (60, 60), 9, 0, -1)
    mask[56:64, 60:] = 0  # the hole opens to the background on one side
    hub = np.array([60.0, 60.0])
    assert not detector_module.mask_near(detector_module.close_around(mask, hub, 14.0), hub, 1)
    closed = detector_module.close_hub(mask, hub, 14.0)
    assert closed[60, 60] == 255
    assert closed[60, 110] == 0 and closed[5, 5] == 0  # nothing far from the hub is touched


@pytest.mark.parametrize("opening", [False, True])
def test_a_spinner_the_colour_of_the_sky_does_not_hide_the_turbine(detector, opening):
    """The spinner (radius 10 px) reflects the sky but for a thin rim: the rays start in a hole (before
    close_hub: not found)."""
    image, truth = draw_turbine(20.0)
    cv2.circle(image, (320, 170), 8, SKY, -1)
    if opening:
        cv2.rectangle(image, (320, 167), (335, 173), SKY, -1)  # the rim broken on one side
    detection = detector.detect(image)
    assert detection.found
    assert math.hypot(detection.hub_uv[0] - 320.0, detection.hub_uv[1] - 170.0) < 3.0
    for angle in (20.0, 140.0):  # the third, 10 deg beside the tower, merges with it (as above)
        assert min(angle_difference_deg(angle, f) for f in detection.blade_angles_deg) < 2.0, detection.blade_angles_deg


def test_a_band_across_the_tower_is_not_taken_for_a_blade(detector):
    """The smooth distant ground at the horizon crossing the tower reads as two opposite thin arms from
    a hub guess on it (before: not found in this drawing; 13-50 px off on simulator views)."""
    image, truth = draw_turbine(80.0)
    cv2.rectangle(image, (0, 195), (639, 201), WHITE, -1)
    detection = detector.detect(image)
    assert detection.found
    assert math.hypot(detection.hub_uv[0] - 320.0, detection.hub_uv[1] - 170.0) < 3.0


def test_only_opposite_arms_of_like_width_make_a_band():
    config = load_detector_config("sim")
    tower = dataclasses.replace(config.tower, max_tilt_deg=180.0)  # a tower may point any way here

    def arm(direction_deg, width=8.0, extent=300.0, kind="blade"):
        """A blade by every test but the band's (it points at the hub, is long, tapers, is filled)."""
        a = grouping.Arm(index=0, direction=math.radians(direction_deg), root_width=width, extent=extent,
                         length=extent + 10.0, far_width=0.5 * width, taper=-0.5, fill=1.0)
        if kind == "clutter":
            a.reason = "patchy along its axis"
        elif kind == "tower":
            a.taper = 0.3  # widens away from the hub
        return a

    def band_taken(others):
        band = arm(2.0)
        grouping.classify_arms([band] + others, config.grouping, tower)
        assert band.kind in ("blade", "clutter"), band.kind
        return band.kind == "clutter" and "one band" in band.reason

    assert band_taken([arm(180.0, kind="clutter")])
    assert band_taken([arm(183.0)])
    assert not band_taken([arm(182.0 + 10.0)])  # not opposite
    assert not band_taken([arm(180.0, width=16.0)])  # unlike widths
    assert not band_taken([arm(182.0, kind="tower")])  # the tower widens
    assert not band_taken([arm(182.0, extent=50.0)])  # a short stub
    assert not band_taken([arm(122.0), arm(242.0)])  # a rotor


def _band_config(min_span=0.5):
    return dataclasses.replace(load_detector_config("sim").segmentation, band_min_span=min_span, band_max_px=24)


def test_the_horizon_band_goes_and_what_crosses_it_stays():
    mask = np.zeros((360, 640), np.uint8)
    mask[200:208, :] = 255  # the band, across the image
    mask[100:360, 310:330] = 255  # a tower crossing it
    mask[120:126, 340:600] = 255  # a horizontal blade: one run of 0.4 of the width
    out = segmentation.remove_horizon_band(mask, 0.5, 24)
    # kept beside the tower as far as the band is thick (a blade crossing at a slant keeps its edges)
    assert not out[200:208, :290].any() and not out[200:208, 350:].any()
    assert out[200:208, 310:330].all()  # the tower is whole
    assert np.array_equal(out[120:126], mask[120:126])  # the blade is no band


def test_a_band_broken_by_trees_goes_but_not_a_thick_one():
    mask = np.zeros((360, 640), np.uint8)
    for x0 in (0, 200, 420):  # three pieces, 0.52 of the width together
        mask[200:206, x0:x0 + 112] = 255
    assert not segmentation.remove_horizon_band(mask, 0.5, 24)[200:206].any()
    thick = np.zeros((360, 640), np.uint8)
    thick[200:240, :] = 255  # the ground near the camera, no band
    assert np.array_equal(segmentation.remove_horizon_band(thick, 0.5, 24), thick)


def test_with_the_band_removed_a_blade_along_the_horizon_does_not_pull_the_hub():
    """Random scenarios of the Bebop 2's bench: the hazy ground at the horizon, a little below the hub,
    was read as a blade and the hub put on it (p95 hub error 5.5-7.2 px over 60 scenarios)."""
    image, truth = draw_turbine(100.0)
    cv2.rectangle(image, (0, 180), (639, 186), WHITE, -1)
    config = dataclasses.replace(load_detector_config("sim"), segmentation=_band_config())
    detection = TurbineDetector(config).detect(image)
    assert detection.found and len(detection.blade_angles_deg) == 3
    assert math.hypot(detection.hub_uv[0] - 320.0, detection.hub_uv[1] - 170.0) < 2.0
    for angle in truth:
        assert min(angle_difference_deg(angle, f) for f in detection.blade_angles_deg) < 1.0


def test_the_band_settings_are_checked():
    with pytest.raises(ConfigError, match="band_min_span"):
        detector_config_from_mapping({"segmentation": {"band_min_span": 1.5}})


def _two_blades_cut_at_the_hub(cut_px):
    """Two tapered blades (20 and 160 deg) meeting in a spinner, with a gap of sky `cut_px` wide cut
    through the hub: two blobs of a cloud side by side look like this."""
    image = np.zeros((360, 640, 3), np.uint8)
    image[:] = SKY
    for angle in (math.radians(20.0), math.radians(160.0)):
        _draw_blade(image, np.array([320.0, 170.0]), angle, 130.0, 16.0)
    cv2.circle(image, (320 * 16, 170 * 16), 9 * 16, WHITE, -1, cv2.LINE_AA, 4)
    if cut_px:
        image[:, 320 - cut_px // 2:320 - cut_px // 2 + cut_px] = SKY
    return image


def test_the_pieces_of_the_mask_the_blades_lie_on_are_counted():
    mask = np.zeros((200, 300), np.uint8)
    mask[95:105, 20:280] = 255  # two blades along one line through a hub at (150, 100)
    left, right = _arm("blade", 180.0, 120.0, hub=(150.0, 100.0)), _arm("blade", 0.0, 120.0, hub=(150.0, 100.0))
    assert grouping.most_joined_blades(mask, [left, right]) == 2
    mask[:, 148:152] = 0  # cut at the hub
    assert grouping.most_joined_blades(mask, [left, right]) == 1
    assert grouping.most_joined_blades(np.zeros_like(mask), [left, right]) == 0


def test_two_arms_in_separate_pieces_are_no_rotor(detector):
    """Bebop 2's bench (random scenario 31, a view of the sky): two blobs of a cloud, a few pixels apart,
    were read as two blades of a hub between them (1 false detection in 61, target 1 %)."""
    assert detector.detect(_two_blades_cut_at_the_hub(0)).found  # the drawing is a detectable rotor
    assert not detector.detect(_two_blades_cut_at_the_hub(3)).found
    # what makes the difference: asked for one blade in one piece (not two), the cut pair is a rotor
    config = load_detector_config("sim")
    one = TurbineDetector(dataclasses.replace(config, grouping=dataclasses.replace(config.grouping, min_blades_seen=1)))
    assert one.detect(_two_blades_cut_at_the_hub(3)).found


@pytest.mark.parametrize("first, second, winner", [
    # blade counts (seen + inferred) of the rotors the two candidates' fine passes make, the first the
    # coarse favourite. Its passes keep two blades and nothing behind the tower; the other guess keeps two
    # and infers the third: the other wins (Bebop 2 bench, random scenario 20)
    ((2, False), (2, True), 1),
    ((2, False), (3, False), 1),
    # a tie keeps the coarse order
    ((2, False), (2, False), 0),
    # a favourite that accounts for every blade is taken without refining the others (a third "blade"
    # that is the tower does not beat the one inferred behind it)
    ((2, True), (3, False), 0),
    ((3, False), (3, False), 0),
    # a candidate without a rotor never wins
    ((None, False), (2, False), 1),
    ((None, False), (None, False), None),
])
def test_the_guess_whose_fine_passes_explain_most_blades_wins(first, second, winner):
    counts = [None if c[0] is None else c[0] + c[1] for c in (first, second)]
    # the second candidate listed first, weaker: the strongest coarse support goes first all the same
    chosen, tried = _arm_grouping.choose_rotor([2e6, 4e6], counts[::-1], 3)
    assert chosen == (None if winner is None else 1 - winner)
    complete = counts[0] is not None and counts[0] >= 3
    assert tried == ([1] if complete else [1, 0])


def test_a_rotor_too_small_to_plan_from_is_not_reported():
    """min_rotor_fraction (sim: 8 % of the width): the rotor-like blobs of cloud round a pseudo-hub are
    5-6 %, the simulator's inspection views' rotors over 11 % (bench/detect_sim.py)."""
    config = load_detector_config("sim")
    small, _ = draw_turbine(17.0, blade_px=46.0, root_px=8.0)
    unlimited = TurbineDetector(dataclasses.replace(config, min_rotor_fraction=0.0)).detect(small)
    assert unlimited.found
    assert max(unlimited.blade_lengths_px) < config.min_rotor_fraction * small.shape[1]
    gated = TurbineDetector(config).detect(small)
    assert not gated.found and math.isnan(gated.hub_uv[0]) and gated.mask is not None
    large, _ = draw_turbine(17.0)
    assert TurbineDetector(config).detect(large).found
