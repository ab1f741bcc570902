"""lab_conversion.h (wind_turbine_inspection._segmentation_filters.rgb_to_lab): OpenCV's 8-bit
RGB -> L*a*b* in its own fixed point, held to cv2.cvtColor over every 8-bit colour, eight pixels at a
time (SSE2) and pixel by pixel."""

import cv2
import numpy as np
import pytest

from wind_turbine_inspection import _segmentation_filters as filters


@pytest.fixture(scope="module")
def every_colour():
    """The 2^24 colours as a 4096 x 4096 RGB image, and cv2's conversion of it."""
    code = np.arange(1 << 24, dtype=np.uint32)
    rgb = np.stack([code >> 16, (code >> 8) & 255, code & 255], axis=-1).astype(np.uint8).reshape(4096, 4096, 3)
    return rgb, cv2.cvtColor(rgb, cv2.COLOR_RGB2LAB)


@pytest.mark.parametrize("vectorised", [True, False])
def test_every_colour_is_opencvs(every_colour, vectorised):
    rgb, expected = every_colour
    lab = filters.rgb_to_lab(rgb, vectorised)
    wrong = np.count_nonzero(lab != expected, axis=(0, 1))
    assert wrong.tolist() == [0, 0, 0], f"colours whose L*, a*, b* differ from cv2's: {wrong.tolist()}"


def test_odd_widths_and_views_are_opencvs():
    """Rows that are not a multiple of eight (the pixel-by-pixel tail) and a non-contiguous view."""
    rng = np.random.default_rng(4)
    for width in (1, 7, 9, 23, 641):
        image = rng.integers(0, 256, (5, width, 3), dtype=np.uint8)
        assert np.array_equal(filters.rgb_to_lab(image), cv2.cvtColor(image, cv2.COLOR_RGB2LAB)), width
    image = rng.integers(0, 256, (40, 60, 3), dtype=np.uint8)[::2, 5:50]
    assert np.array_equal(filters.rgb_to_lab(image), cv2.cvtColor(np.ascontiguousarray(image), cv2.COLOR_RGB2LAB))


def test_bad_images_are_refused():
    with pytest.raises(ValueError, match="H x W x 3"):
        filters.rgb_to_lab(np.zeros((4, 4), np.uint8))
    with pytest.raises(ValueError, match="RGB uint8"):
        filters.rgb_to_lab(np.zeros((0, 4, 3), np.uint8))
