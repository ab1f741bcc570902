"""sensor_msgs/Image <-> numpy, without cv_bridge's surprises: every encoding the drivers publish,
with the message checked first, so a malformed image is refused with a reason instead of crashing
a node or being read as garbage."""

from __future__ import annotations

import numpy as np

# encoding -> (channels, how to turn the channels into RGB)
_ENCODINGS = {
    "rgb8": (3, lambda a: a),
    "bgr8": (3, lambda a: a[:, :, ::-1]),
    "rgba8": (4, lambda a: a[:, :, :3]),
    "bgra8": (4, lambda a: a[:, :, 2::-1]),
    "mono8": (1, lambda a: np.repeat(a, 3, axis=2)),
}
SUPPORTED_ENCODINGS = tuple(_ENCODINGS)


class ImageError(ValueError):
    """The message is not an image we can read; the text says why."""


def image_to_rgb(msg) -> np.ndarray:
    """An HxWx3 uint8 RGB array (C-contiguous, a copy) of a sensor_msgs/Image."""
    encoding = (msg.encoding or "").lower()
    if encoding not in _ENCODINGS:
        raise ImageError(f"unsupported image encoding {msg.encoding!r} (supported: {', '.join(_ENCODINGS)})")
    channels, to_rgb = _ENCODINGS[encoding]
    height, width, step = int(msg.height), int(msg.width), int(msg.step)
    if height <= 0 or width <= 0:
        raise ImageError(f"empty image ({width}x{height})")
    if step < width * channels:
        raise ImageError(f"step {step} is shorter than a row of {width} {encoding} pixels ({width * channels} bytes)")
    data = msg.data if isinstance(msg.data, (bytes, bytearray)) else bytes(msg.data)
    if len(data) < step * (height - 1) + width * channels:
        raise ImageError(f"{len(data)} bytes cannot hold {height} rows of step {step}")
    if len(data) != step * height:
        raise ImageError(f"{len(data)} bytes, but height x step is {height * step}")
    rows = np.frombuffer(data, np.uint8).reshape(height, step)
    pixels = rows[:, : width * channels].reshape(height, width, channels)
    return np.ascontiguousarray(to_rgb(pixels))
