"""Reading sensor_msgs/Image of every encoding the drivers publish, and refusing malformed ones."""

import numpy as np
import pytest
from sensor_msgs.msg import Image

from wind_turbine_inspection.ros.images import ImageError, image_to_rgb

RGB = np.arange(4 * 5 * 3, dtype=np.uint8).reshape(4, 5, 3)


def message(array, encoding, pad=0):
    height, width = array.shape[:2]
    rows = array.reshape(height, -1)
    if pad:
        rows = np.hstack([rows, np.zeros((height, pad), np.uint8)])
    return Image(height=height, width=width, encoding=encoding, step=rows.shape[1], data=rows.tobytes())


@pytest.mark.parametrize("encoding, array", [
    ("rgb8", RGB), ("bgr8", RGB[:, :, ::-1]), ("rgba8", np.dstack([RGB, np.full((4, 5), 255, np.uint8)])),
    ("bgra8", np.dstack([RGB[:, :, ::-1], np.full((4, 5), 7, np.uint8)])),
])
def test_colour_encodings_give_the_same_rgb(encoding, array):
    assert np.array_equal(image_to_rgb(message(np.ascontiguousarray(array), encoding)), RGB)


def test_mono_becomes_grey_rgb_and_padding_is_skipped():
    grey = RGB[:, :, 0].copy()
    rgb = image_to_rgb(message(grey[:, :, None], "mono8", pad=3))
    assert rgb.shape == (4, 5, 3) and np.array_equal(rgb[:, :, 1], grey)
    assert rgb.flags["C_CONTIGUOUS"]


@pytest.mark.parametrize("edit, words", [
    (dict(encoding="32FC1"), "unsupported image encoding"),
    (dict(encoding="bayer_rggb8"), "unsupported image encoding"),
    (dict(width=0), "empty image"),
    (dict(step=10), "step 10 is shorter"),
    (dict(height=9), "bytes"),
    (dict(data=b""), "bytes"),
])
def test_malformed_images_are_refused_with_a_reason(edit, words):
    msg = message(RGB, "rgb8")
    for key, value in edit.items():
        setattr(msg, key, value)
    with pytest.raises(ImageError, match=words):
        image_to_rgb(msg)
