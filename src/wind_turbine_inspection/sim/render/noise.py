"""Tileable procedural noise: the raw material of every texture of the simulated world.

Every field wraps around (its left edge continues its right edge, its top its bottom), so textures
built from them tile without seams. Fields are Gaussian-blurred white noise: cheap with OpenCV,
and a sum of a few of them at different scales gives the fractal look of natural surfaces.
OpenCV's filters do not support BORDER_WRAP, so the noise is padded periodically by hand.
"""

from __future__ import annotations

from typing import Tuple

import cv2
import numpy as np


def smooth_noise(rng: np.random.Generator, shape: Tuple[int, int], sigma: float) -> np.ndarray:
    """A tileable float32 field of the given shape, features about `4 * sigma` texels wide, zero mean, unit std.

    Large sigmas are computed on a decimated grid and upsampled (the result is smooth anyway), so the
    cost stays that of a small blur. Both dimensions must be divisible by the decimation factor,
    which holds for the power-of-two sizes used here.
    """
    height, width = shape
    factor = 1
    while sigma / (factor * 2) >= 2.0 and height % (factor * 2) == 0 and width % (factor * 2) == 0:
        factor *= 2
    small_sigma = sigma / factor
    small = rng.standard_normal((height // factor, width // factor), dtype=np.float32)
    pad = int(3.0 * small_sigma) + 3
    padded = np.pad(small, pad, mode="wrap")
    blurred = cv2.GaussianBlur(padded, (0, 0), small_sigma, borderType=cv2.BORDER_REPLICATE)
    if factor > 1:
        # resize maps output pixel x to input (x + 0.5) / factor - 0.5: cropping pad * factor pixels
        # puts the original grid's index 0 at output index (factor - 1) / 2, with period `width`.
        big = cv2.resize(blurred, (blurred.shape[1] * factor, blurred.shape[0] * factor),
                         interpolation=cv2.INTER_CUBIC)
        field = big[pad * factor:pad * factor + height, pad * factor:pad * factor + width]
    else:
        field = blurred[pad:pad + height, pad:pad + width]
    return _standardised(field)


def _standardised(field: np.ndarray) -> np.ndarray:
    """(field - mean) / std as a new contiguous float32 array (cv2.meanStdDev: numpy's std is slow)."""
    mean, std = cv2.meanStdDev(np.ascontiguousarray(field))
    out = np.subtract(field, np.float32(mean[0, 0]), dtype=np.float32)
    out *= np.float32(1.0 / max(float(std[0, 0]), 1e-6))
    return out


def fractal_noise(rng: np.random.Generator, shape: Tuple[int, int], sigmas, weights) -> np.ndarray:
    """A weighted sum of smooth_noise fields (unit std overall): several scales of detail in one field."""
    total = np.zeros(shape, np.float32)
    for sigma, weight in zip(sigmas, weights):
        total += np.float32(weight) * smooth_noise(rng, shape, sigma)
    return _standardised(total)


def noise_1d(rng: np.random.Generator, length: int, sigma: float) -> np.ndarray:
    """A periodic 1-D float32 profile of `length` samples (zero mean, unit std): silhouettes of hills.

    Filtered in the frequency domain, so it is exactly periodic for any length.
    """
    spectrum = np.fft.rfft(rng.standard_normal(length))
    frequency = np.fft.rfftfreq(length)
    spectrum *= np.exp(-0.5 * (2.0 * np.pi * frequency * sigma) ** 2)  # the Gaussian blur's transfer function
    spectrum[0] = 0.0
    row = np.fft.irfft(spectrum, n=length)
    return (row / max(float(row.std()), 1e-12)).astype(np.float32)


def smoothstep(edge0: float, edge1: float, x: np.ndarray) -> np.ndarray:
    """0 below edge0, 1 above edge1, a smooth cubic in between."""
    t = np.clip((x - edge0) / (edge1 - edge0), 0.0, 1.0)
    return t * t * (3.0 - 2.0 * t)


def wrapped_gradient(height: np.ndarray) -> Tuple[np.ndarray, np.ndarray]:
    """d/dx and d/dy of a tileable field (central differences that wrap around)."""
    gx = (np.roll(height, -1, axis=1) - np.roll(height, 1, axis=1)) * 0.5
    gy = (np.roll(height, -1, axis=0) - np.roll(height, 1, axis=0)) * 0.5
    return gx, gy
