"""The segmentation's C++ filters (wind_turbine_inspection._segmentation_filters) against the chains of
cv2 operations they replace, bit for bit: every 8-bit colour through the HSV test; simulator views,
real photographs and noise through the box filter, the texture test and the speckle filter; random
masks through the horizon band's row runs and the removal of small pieces. The references below are
the detector's own code before the filters moved to C++."""

import dataclasses
from pathlib import Path

import cv2
import numpy as np
import pytest
import sim_views  # test/unit's helper

from wind_turbine_inspection import _segmentation_filters as filters
from wind_turbine_inspection.detection import noise, segmentation
from wind_turbine_inspection.detection.config import load_detector_config
from wind_turbine_inspection.detection.lines import mask_roi

DATASET = Path(__file__).resolve().parents[3] / "shared" / "datasets" / "real_turbine"


def reference_hsv_in_range(rgb, presmooth, low, high, max_blue_excess):
    smoothed = cv2.blur(rgb, (presmooth, presmooth)) if presmooth > 1 else rgb
    mask = cv2.inRange(cv2.cvtColor(smoothed, cv2.COLOR_RGB2HSV), low, high)
    blue_excess = cv2.subtract(cv2.extractChannel(smoothed, 2), cv2.extractChannel(smoothed, 0))
    return mask, cv2.threshold(blue_excess, max_blue_excess, 255, cv2.THRESH_BINARY_INV)[1]


def reference_smooth_pixels(rgb, size, max_step):
    gray = cv2.cvtColor(rgb, cv2.COLOR_RGB2GRAY)
    height, width = gray.shape
    diagonal = np.eye(size, dtype=np.float32) / size
    best = None
    for dy, dx in ((0, 1), (1, 0), (1, 1), (1, -1)):
        step = np.zeros_like(gray)
        x0, x1 = max(dx, 0), width + min(dx, 0)
        step[dy:, x0:x1] = cv2.absdiff(gray[dy:, x0:x1], gray[:height - dy, x0 - dx:x1 - dx])
        if dy == 0:
            mean = cv2.blur(step, (size, 1))
        elif dx == 0:
            mean = cv2.blur(step, (1, size))
        else:
            mean = cv2.filter2D(step, -1, diagonal if dx == 1 else np.ascontiguousarray(diagonal[::-1]))
        best = mean if best is None else cv2.min(best, mean)
    return cv2.threshold(best, max_step, 255, cv2.THRESH_BINARY_INV)[1]


def reference_remove_speckle(mask, size, fraction, core=None, grow=False):
    density = cv2.blur(mask if core is None else core, (size, size))
    solid = cv2.threshold(density, int(round(255 * fraction)) - 1, 255, cv2.THRESH_BINARY)[1]
    if core is not None and grow:
        count, labels = cv2.connectedComponents(core, connectivity=8)
        seeds = cv2.findNonZero(cv2.bitwise_and(solid, core))
        if count > 1 and seeds is not None:
            chosen = np.zeros(count, np.uint8)
            chosen[labels[seeds[:, 0, 1], seeds[:, 0, 0]]] = 255
            chosen[0] = 0
            solid = cv2.bitwise_or(solid, chosen[labels])
    return cv2.bitwise_and(mask, cv2.dilate(solid, np.ones((size, size), np.uint8)))


def reference_remove_small_components(mask, min_area):
    count, labels, stats, _ = cv2.connectedComponentsWithStats(mask, connectivity=8)
    large = stats[:, cv2.CC_STAT_AREA] >= min_area
    large[0] = False  # the background
    return np.where(large[labels], 255, 0).astype(np.uint8)


def reference_remove_clipped_glow(rgb, mask, max_excess, min_fraction):
    blue, red = cv2.extractChannel(rgb, 2), cv2.extractChannel(rgb, 0)
    clipped = cv2.bitwise_and(cv2.compare(blue, 250, cv2.CMP_GE),
                              cv2.compare(cv2.subtract(blue, red), max_excess, cv2.CMP_GT))
    clipped = cv2.bitwise_and(clipped, mask)
    if cv2.countNonZero(clipped) > min_fraction * max(1, cv2.countNonZero(mask)):
        return cv2.bitwise_and(mask, cv2.bitwise_not(clipped))
    return mask


def every_colour() -> np.ndarray:
    code = np.arange(256 ** 3, dtype=np.uint32)
    return np.stack([code >> 16, (code >> 8) & 255, code & 255], axis=-1).astype(np.uint8).reshape(4096, 4096, 3)


def sample_images():
    """Natural and made-up content: simulator views, real photos (when beside the checkout), noise."""
    # the paper's view, and one with ground and sky beside the rotor
    images = [image for image, _ in sim_views.detection_views("tum_sim", shifts_m=(0.0, 6.0))]
    if not (DATASET / "images").is_dir():
        pytest.fail(f"the real photographs are missing: {DATASET} (the checkout must sit beside ../shared)")
    for path in sorted((DATASET / "images").iterdir())[::9]:
        images.append(cv2.cvtColor(cv2.imread(str(path)), cv2.COLOR_BGR2RGB))
    rng = np.random.default_rng(7)
    for _ in range(6):
        height, width = int(rng.integers(9, 120)), int(rng.integers(9, 160))
        images.append(rng.integers(0, 256, (height, width, 3), dtype=np.uint8))
        # low-contrast noise: the steps the texture test looks at sit around its threshold
        images.append((rng.integers(0, 24, (height, width, 3)) + 100).astype(np.uint8))
    return images


@pytest.fixture(scope="module")
def images():
    return sample_images()


@pytest.mark.parametrize("low,high", [((0, 0, 50), (180, 10, 255)), ((0, 20, 30), (179, 200, 220)),
                                      ((10, 20, 30), (100, 200, 220)),
                                      ((0, 0, 0), (0, 255, 255)), ((170, 0, 0), (179, 255, 255))])
def test_every_colour_gets_opencvs_hsv_test(low, high):
    colours = every_colour()
    mask, neutral = filters.hsv_in_range(colours, 0, low, high, 3)
    expected_mask, expected_neutral = reference_hsv_in_range(colours, 0, low, high, 3)
    assert np.array_equal(mask, expected_mask)
    assert np.array_equal(neutral, expected_neutral)


def test_the_blue_test_is_left_out_when_off():
    mask, neutral = filters.hsv_in_range(np.full((4, 5, 3), 200, np.uint8), 3, (0, 0, 50), (180, 10, 255), 255)
    assert neutral is None and mask.shape == (4, 5) and mask.all()


@pytest.mark.parametrize("presmooth", [3, 5, 11, 12])  # 12: 144 levels a mean, past the 16-bit product
def test_the_smoothed_hsv_test_is_opencvs(images, presmooth):
    for image in images:
        mask, neutral = filters.hsv_in_range(image, presmooth, (0, 0, 50), (180, 10, 255), 3)
        expected_mask, expected_neutral = reference_hsv_in_range(image, presmooth, (0, 0, 50), (180, 10, 255), 3)
        assert np.array_equal(mask, expected_mask), image.shape
        assert np.array_equal(neutral, expected_neutral), image.shape


@pytest.mark.parametrize("size,max_step", [(5, 4.0), (3, 2.0), (7, 6.5), (4, 3.0)])
def test_the_texture_test_where_asked_is_the_whole_images(images, size, max_step):
    """smooth_pixels_where: the whole image's test where the mask is set (the borders, where windows
    are reflected, included), 0 elsewhere; a mask dense enough to be tested 16 pixels at a time, and
    sparse ones tested pixel by pixel (or both in one row)."""
    rng = np.random.default_rng(size)
    shares = []
    for image in images:
        whole = filters.smooth_pixels(image, size, max_step)
        shares.append(whole.mean() / 255)
        height, width = whole.shape
        for where in (np.full((height, width), 255, np.uint8),
                      np.where(rng.random((height, width)) < 0.3, 255, 0).astype(np.uint8),
                      np.where(rng.random((height, width)) < 0.1, 1, 0).astype(np.uint8)):
            got = filters.smooth_pixels_where(image, where, size, max_step)
            assert np.array_equal(got, np.where(where > 0, whole, 0)), image.shape  # any non-zero is wanted
    assert 0.05 < np.mean(shares) < 0.95  # smooth and rough pixels both: the comparison can fail
    tiny = images[0][:3, :2]  # smaller than the window: every pixel a border one
    assert np.array_equal(filters.smooth_pixels_where(tiny, np.full((3, 2), 255, np.uint8), size, max_step),
                          filters.smooth_pixels(tiny, size, max_step))


@pytest.mark.parametrize("size,max_step", [(5, 4.0), (3, 2.0), (7, 6.5)])
def test_the_texture_test_is_opencvs(images, size, max_step):
    for image in images:
        expected = reference_smooth_pixels(image, size, max_step)
        assert np.array_equal(filters.smooth_pixels(image, size, max_step), expected), image.shape
    # a view into a larger image (the detector passes the mask's bounding box) is read as its own image
    view = images[0][40:200, 100:420]
    expected = reference_smooth_pixels(view, size, max_step)
    assert np.array_equal(segmentation.smooth_pixels(view, size, max_step), expected)


@pytest.mark.parametrize("size,fraction,grow,with_core", [(5, 0.8, True, True), (5, 0.8, False, False),
                                                          (3, 0.5, True, True), (7, 0.9, False, True),
                                                          (4, 1.0, True, True), (16, 0.0, True, True),
                                                          (2, 0.3, True, True), (16, 0.9, False, True),
                                                          (13, 0.6, True, True)])
def test_the_speckle_filter_is_opencvs(images, size, fraction, grow, with_core):
    for image in images:
        mask = cv2.inRange(cv2.cvtColor(cv2.blur(image, (3, 3)), cv2.COLOR_RGB2HSV), (0, 0, 50), (180, 40, 255))
        core = cv2.bitwise_and(mask, reference_smooth_pixels(image, 5, 4.0)) if with_core else None
        expected = reference_remove_speckle(mask, size, fraction, core, grow)
        assert np.array_equal(segmentation.remove_speckle(mask, size, fraction, core, grow), expected), image.shape


def test_the_rows_runs_are_those_of_opencvs_opening():
    """horizontal_runs: per row, the pixels and runs left by cv2's opening with a 1 x run line (an even
    run's anchor is off centre; beyond the image the erosion sees mask and the dilation none)."""
    rng = np.random.default_rng(2)
    for trial in range(300):
        height, width = int(rng.integers(1, 30)), int(rng.integers(1, 200))
        mask = (rng.random((height, width)) < rng.uniform(0.3, 0.98)).astype(np.uint8) * 255
        if trial % 2:
            mask = cv2.morphologyEx(mask, cv2.MORPH_CLOSE, np.ones((1, int(rng.integers(2, 9))), np.uint8))
        run = int(rng.integers(1, 70))
        opened = cv2.morphologyEx(mask, cv2.MORPH_OPEN, np.ones((1, run), np.uint8)) > 0
        kept, runs = filters.horizontal_runs(mask, run)
        assert np.array_equal(kept, opened.sum(axis=1)), (height, width, run)
        assert np.array_equal(runs, np.count_nonzero(opened[:, 1:] & ~opened[:, :-1], axis=1) + opened[:, 0])


def test_small_pieces_go_as_opencvs_components_say(images):
    """remove_small_components: 8-connected pieces below the area go, on random specks (pieces touching
    at corners, at the borders) and on the outdoor segmentation of the photos."""
    rng = np.random.default_rng(4)
    masks = [(rng.random((int(rng.integers(1, 90)), int(rng.integers(1, 120)))) < rng.uniform(0.1, 0.6)).astype(
        np.uint8) * 255 for _ in range(60)]
    outdoor = load_detector_config("outdoor").segmentation
    raw = dataclasses.replace(outdoor, min_component_px=0)
    masks += [segmentation.segment(image, raw) for image in images]
    removed = 0
    for mask in masks:
        for min_area in (2, 5, 40):
            expected = reference_remove_small_components(mask, min_area)
            assert np.array_equal(filters.remove_small_components(mask, min_area), expected), (mask.shape, min_area)
            removed += int(np.count_nonzero(mask) - np.count_nonzero(expected))
    assert removed > 1000  # there were pieces to remove
    assert np.array_equal(filters.remove_small_components(masks[0], 1), masks[0])


def test_the_channel_histogram_and_the_glow_are_opencvs(images):
    """channel_histogram against cv2.calcHist of the extracted channel; remove_clipped_glow against the
    cv2 chain, on the photos and on images with a clipped, bluish patch (the glow), both sides of the
    fraction that decides."""
    rng = np.random.default_rng(9)
    for image in images:
        for channel in range(3):
            expected = cv2.calcHist([np.ascontiguousarray(image[:, :, channel])], [0], None, [256], [0, 256]).ravel()
            np.testing.assert_array_equal(filters.channel_histogram(image, channel), expected)
    glowing = []
    for image in images:
        glow = image.copy()
        h, w = glow.shape[:2]
        glow[: h // 2 + 2, : w // 2 + 2, 2] = 255
        glow[: h // 2, : w // 2, 0] = rng.integers(150, 256, (h // 2, w // 2))
        glowing.append(glow)
    for image in list(images) + glowing:
        mask = np.where(rng.random(image.shape[:2]) < 0.6, 255, 0).astype(np.uint8)
        for excess, fraction in ((20, 0.2), (20, 0.0), (5, 0.6), (254, 0.2)):
            expected = reference_remove_clipped_glow(image, mask, excess, fraction)
            assert np.array_equal(filters.remove_clipped_glow(image, mask, excess, fraction), expected)
    removed = [np.count_nonzero(m := np.full(g.shape[:2], 255, np.uint8)) - np.count_nonzero(
        filters.remove_clipped_glow(g, m, 20, 0.2)) for g in glowing]
    assert max(removed) > 0  # the glow went somewhere


@pytest.mark.parametrize("presmooth,channel", [(3, 2), (0, 2), (5, 1), (3, 0)])
def test_the_lab_channel_is_opencvs(images, presmooth, channel):
    """lab_channel (one channel of the 8-bit L*a*b* conversion after the box filter, looked up in a
    table of every colour made by OpenCV's fixed point, lab_conversion.h): cv2.blur and cv2.cvtColor's
    bits, with both histograms."""
    for image in images:
        smoothed = cv2.blur(image, (presmooth, presmooth)) if presmooth > 1 else image
        lab = cv2.cvtColor(smoothed, cv2.COLOR_RGB2LAB)
        plane, histogram, lightness = filters.lab_channel(image, presmooth, channel)
        assert np.array_equal(plane, lab[..., channel]), image.shape
        assert np.array_equal(histogram, np.bincount(lab[..., channel].ravel(), minlength=256))
        assert np.array_equal(lightness, np.bincount(lab[..., 0].ravel(), minlength=256))
    with pytest.raises(ValueError, match="0, 1 or 2"):
        filters.lab_channel(images[0], 3, 3)


def test_the_lab_channels_ignored_pixels_leave_the_histograms_only(images):
    """lab_channel's `ignore` (the border fill): those pixels are counted in neither histogram, and
    the plane is the same."""
    image = images[0]
    rng = np.random.default_rng(9)
    ignore = np.where(rng.random(image.shape[:2]) < 0.3, 255, 0).astype(np.uint8)
    plane, histogram, lightness = filters.lab_channel(image, 3, 2)
    kept_plane, kept, kept_lightness = filters.lab_channel(image, 3, 2, ignore)
    lab = cv2.cvtColor(cv2.blur(image, (3, 3)), cv2.COLOR_RGB2LAB)
    counted = ignore == 0
    assert np.array_equal(kept_plane, plane)
    assert np.array_equal(kept, np.bincount(lab[..., 2][counted], minlength=256))
    assert np.array_equal(kept_lightness, np.bincount(lab[..., 0][counted], minlength=256))
    assert kept.sum() < histogram.sum()
    with pytest.raises(ValueError, match="image's size"):
        filters.lab_channel(image, 3, 2, ignore[1:])


def test_the_outdoor_segmentation_is_the_same_on_both_paths(images):
    """segment() with outdoor.yaml (one channel looked up) gives the mask of the whole conversion."""
    outdoor = load_detector_config("outdoor").segmentation
    assert segmentation._otsu_on_one_lab_channel(outdoor)
    bounded = dataclasses.replace(outdoor, low=(0, 1, 0))  # a bound on a* too: the whole conversion
    assert not segmentation._otsu_on_one_lab_channel(bounded)
    found = 0
    for image in images:
        fast = segmentation.segment(image, outdoor)
        assert np.array_equal(fast, segmentation.segment(image, bounded)), image.shape  # a* >= 1 always holds
        found += fast.any()
    assert found >= 3  # the photos are segmented: the comparison can fail


def test_a_bluer_light_raises_the_glow_bound_by_its_cast():
    """Under a cool white balance the white blades clip in blue with red at 220 (blue - red 35): the
    fixed bound of 20 takes them for glow. The turbine's unclipped shade measures the cast (blue - red
    80 here, 20 over the reference), the bound rises by as much, and only the glow goes."""
    image = np.zeros((200, 300, 3), np.uint8)
    image[:] = (80, 140, 240)  # sky
    mask = np.zeros((200, 300), np.uint8)
    cv2.circle(image, (230, 60), 60, (200, 235, 255), -1)  # the sun's glow, blue clipped: blue - red 55
    cv2.circle(mask, (230, 60), 60, 255, -1)
    image[100:200, 60:100] = (150, 170, 230)  # the tower's shade, clipped in no channel: blue - red 80
    image[90:100, 0:160] = (220, 250, 255)  # a blade, clipped in blue: blue - red 35
    mask[90:200, 60:100] = 255
    mask[90:100, 0:160] = 255
    glow, blade = mask.copy(), np.zeros_like(mask)
    glow[90:, :160] = 0
    blade[90:100, 0:160] = 255
    fixed = filters.remove_clipped_glow(image, mask, 20, 0.2)
    cast = filters.remove_clipped_glow(image, mask, 20, 0.2, 60)
    assert not fixed[blade > 0].any() and not fixed[glow > 0].any()  # the fixed bound: both gone
    assert cast[blade > 0].all() and not cast[glow > 0].any()  # the raised bound: the glow only
    assert cast[150, 80] == 255  # the shade stays
    neutral = filters.remove_clipped_glow(image, mask, 20, 0.2, 90)  # the cast under the reference: as fixed
    assert np.array_equal(neutral, fixed)


def _brighter_exposure_scene():
    """A brighter exposure: the sky round the sun clips in blue (green - red 55, the sky's hue), and so
    does the tower's bluish shade (green - red 20, blue - red 60: glow to the fixed bound of 20); a
    blade is white. Returns (image, mask, glow, tower)."""
    image = np.zeros((200, 300, 3), np.uint8)
    image[:] = (120, 175, 240)  # sky, unclipped
    mask = np.zeros((200, 300), np.uint8)
    cv2.circle(image, (220, 70), 70, (170, 225, 255), -1)  # the glow, blue clipped
    cv2.circle(mask, (220, 70), 70, 255, -1)
    image[100:200, 60:110] = (195, 215, 255)  # the tower's shade, blue clipped
    image[90:100, 0:160] = (252, 252, 255)  # a sunlit blade, clipped in every channel
    mask[100:200, 60:110] = 255
    mask[90:100, 0:160] = 255
    glow = mask.copy()
    glow[90:, :160] = 0
    tower = np.zeros_like(mask)
    tower[100:200, 60:110] = 255
    return image, mask, glow > 0, tower > 0


def test_a_brighter_exposure_splits_the_clipped_pixels_by_hue():
    """The fixed bound takes the tower's clipped shade for glow; split by green minus red (Otsu) the glow
    goes and the tower and the blade stay. Off (0) it is the bound's result."""
    image, mask, glow, tower = _brighter_exposure_scene()
    fixed = filters.remove_clipped_glow(image, mask, 20, 0.2)
    split = filters.remove_clipped_glow(image, mask, 20, 0.2, 255, 0.3)
    assert not fixed[glow].any() and not fixed[tower].any()  # the bound: the tower went with the glow
    assert not split[glow].any() and split[tower].all()  # the split: the glow only
    assert split[95, 10] == 255  # the blade stays
    assert np.array_equal(filters.remove_clipped_glow(image, mask, 20, 0.2, 255, 0.0), fixed)


def test_the_hue_split_gives_way_when_green_clips_too():
    """Where green clips as well as blue (a brighter exposure still, near the sun) green minus red is
    grey for the glow too: over the share the bound decides, as without the split."""
    image, mask, glow, tower = _brighter_exposure_scene()
    image[glow] = (200, 255, 255)  # the glow clipped in green too
    fixed = filters.remove_clipped_glow(image, mask, 20, 0.2)
    assert np.array_equal(filters.remove_clipped_glow(image, mask, 20, 0.2, 255, 0.3), fixed)
    # the glow is over 30 % of the blue-clipped pixels here; allowing all of them, the split runs
    assert not np.array_equal(filters.remove_clipped_glow(image, mask, 20, 0.2, 255, 1.0), fixed)


def test_the_hue_split_waits_for_the_rule_to_fire():
    """A well exposed frame (little glow in the mask) is left as it is, split or not."""
    image, mask, glow, tower = _brighter_exposure_scene()
    blade = np.zeros_like(mask)
    blade[90:100, 0:160] = 255
    blade[30:40, 200:210] = 255  # and a few glow pixels: under min_fraction of the mask
    assert np.array_equal(filters.remove_clipped_glow(image, blade, 20, 0.2, 255, 0.3), blade)


def test_the_sim_segmentation_is_the_cv2_chains(images):
    """The whole of segment() with sim.yaml, against the same steps composed from the references (with
    the bounds the image's noise estimate sets: the random-noise images are refused or loosened)."""
    sim = load_detector_config("sim").segmentation
    refused = 0
    for image in images:
        sigma = noise.noise_sigma(image)
        if sigma > sim.noise_max:
            refused += 1
            assert not segmentation.segment(image, sim).any()
            continue
        config = noise.adapted_to_noise(sim, sigma)
        mask, neutral = reference_hsv_in_range(image, config.presmooth_px, config.low, config.high,
                                               config.max_blue_excess)
        core = cv2.bitwise_and(mask, neutral)
        x0, y0, x1, y1 = mask_roi(mask, config.texture_px + 2)
        smooth = np.zeros_like(mask)
        if x1 > x0 and y1 > y0:
            smooth[y0:y1, x0:x1] = reference_smooth_pixels(image[y0:y1, x0:x1], config.texture_px, config.max_texture)
        core = cv2.bitwise_and(core, smooth)
        expected = reference_remove_speckle(mask, config.solid_px, config.solid_fraction, core, config.grow_core)
        expected = segmentation.remove_horizon_band(expected, config.band_min_span, config.band_max_px)
        assert np.array_equal(segmentation.segment(image, sim), expected), image.shape
    assert 0 < refused < len(images)


def test_the_3x3_dilation_is_opencvs():
    """dilate3x3 (the arms' windows grown by a sample) against cv2.dilate: windows from 1 x 1 up, of
    0 and 1, 0 and 255, and any levels."""
    rng = np.random.default_rng(21)
    for _ in range(300):
        height, width = int(rng.integers(1, 40)), int(rng.integers(1, 40))
        levels = rng.choice([1, 255, 256])
        window = (rng.random((height, width)) < rng.uniform(0.02, 0.9)).astype(np.uint8) * min(levels, 255)
        if levels == 256:
            window = rng.integers(0, 256, (height, width), dtype=np.uint8)
        expected = cv2.dilate(window, np.ones((3, 3), np.uint8))
        assert np.array_equal(filters.dilate3x3(window), expected), (height, width, levels)
    assert filters.dilate3x3(np.zeros((0, 5), np.uint8)).shape == (0, 5)


def test_the_closing_with_an_ellipse_is_opencvs(images):
    """The hub's closing (detector.close_around) against cv2.morphologyEx: random specks and blobs, the
    sample images' masks and windows cut from them at the image border, discs from 1 to 101 px."""
    rng = np.random.default_rng(5)
    masks = []
    for _ in range(60):
        height, width = int(rng.integers(1, 90)), int(rng.integers(1, 90))
        specks = np.where(rng.random((height, width)) < rng.uniform(0.02, 0.9), 255, 0).astype(np.uint8)
        masks.append(specks)
        masks.append(cv2.dilate(cv2.bitwise_and(specks, np.where(rng.random((height, width)) < 0.03, 255, 0)
                                                .astype(np.uint8)), np.ones((5, 5), np.uint8)))
    config = load_detector_config("sim").segmentation
    for image in images[:6]:
        mask = segmentation.segment(image, config)
        masks += [mask, mask[:40, :70], mask[-50:, -30:]]
    for mask in masks:
        for size in (1, 3, 7, 17, 31, 101):
            disk = cv2.getStructuringElement(cv2.MORPH_ELLIPSE, (size, size))
            expected = cv2.morphologyEx(mask, cv2.MORPH_CLOSE, disk)
            assert np.array_equal(filters.close_with_ellipse(mask, size), expected), (mask.shape, size)


def test_bad_arguments_are_refused_not_crashed():
    rgb = np.zeros((8, 8, 3), np.uint8)
    with pytest.raises(ValueError, match="H x W x 3"):
        filters.hsv_in_range(np.zeros((8, 8), np.uint8), 3, (0, 0, 0), (180, 255, 255), 255)
    with pytest.raises(ValueError, match="H x W uint8"):
        filters.horizontal_runs(rgb, 8)
    with pytest.raises(ValueError, match="at least 1 px"):
        filters.smooth_pixels(rgb, 0, 4.0)
    with pytest.raises(ValueError, match="image's size"):
        filters.smooth_pixels_where(rgb, np.zeros((8, 9), np.uint8), 5, 4.0)
    with pytest.raises(ValueError, match="one size"):
        filters.remove_speckle(np.zeros((8, 8), np.uint8), np.zeros((8, 9), np.uint8), 5, 204, False)
    with pytest.raises(ValueError, match="at most 16"):
        filters.remove_speckle(np.zeros((8, 8), np.uint8), np.zeros((8, 8), np.uint8), 17, 204, False)
    with pytest.raises(ValueError, match="H x W uint8"):
        filters.remove_small_components(rgb, 40)
    with pytest.raises(ValueError, match="0, 1 or 2"):
        filters.channel_histogram(rgb, 3)
    with pytest.raises(ValueError, match="image's size"):
        filters.remove_clipped_glow(rgb, np.zeros((8, 9), np.uint8), 20, 0.2)
    for size in (0, 4, 257):
        with pytest.raises(ValueError, match="odd, 1..255"):
            filters.close_with_ellipse(np.zeros((8, 8), np.uint8), size)
    with pytest.raises(ValueError, match="H x W uint8"):
        filters.close_with_ellipse(rgb, 5)


def test_the_masks_returned_are_their_own_arrays():
    """Results go out over OpenCV's buffers uncopied (python_arrays.h), and a result that would be an
    input's own memory is copied: no output shares an input's memory, every one is writable and
    outlives the call."""
    mask = np.zeros((50, 60), np.uint8)
    mask[10:30, 10:40] = 255
    outputs = [filters.remove_small_components(mask, 0), filters.remove_small_components(mask, 5),
               filters.close_with_ellipse(mask, 1), filters.close_with_ellipse(mask, 5),
               filters.remove_speckle(mask, mask, 1, 0, False), filters.remove_speckle(mask, mask, 5, 200, True)]
    for out in outputs:
        assert not np.shares_memory(out, mask) and out.flags.writeable and out.flags.c_contiguous
        np.testing.assert_array_equal(out[10:30, 10:40], 255)
        out[:] = 1  # written, it leaves the input as it was
    assert mask.sum() == 255 * 20 * 30
