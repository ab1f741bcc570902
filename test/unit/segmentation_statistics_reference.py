"""segmentation.py's numpy before its statistics moved to C++ (segmentation_statistics.cpp): the
references test_segmentation_statistics.py holds the C++ to."""

import numpy as np


def otsu_of_histogram(hist):
    """Otsu's (threshold, separation) from a 256-level histogram."""
    hist = np.asarray(hist, np.float64)
    total = hist.sum()
    if total <= 0:
        return 0.0, 0.0
    levels = np.arange(256, dtype=np.float64)
    weight_low = np.cumsum(hist)
    sum_low = np.cumsum(hist * levels)
    weight_high = total - weight_low
    mean_low = np.divide(sum_low, weight_low, out=np.zeros(256), where=weight_low > 0)
    mean_high = np.divide(sum_low[-1] - sum_low, weight_high, out=np.zeros(256), where=weight_high > 0)
    between = weight_low * weight_high * (mean_low - mean_high) ** 2
    between[(weight_low == 0) | (weight_high == 0)] = -1.0
    k = int(np.argmax(between))
    if between[k] <= 0:
        return float(k), 0.0
    return float(k), float(mean_high[k] - mean_low[k])


def commonest_border_colour(rgb):
    """((r, g, b), count, pixels) of the border's commonest colour, as border_fill took it."""
    border = np.concatenate([rgb[0], rgb[-1], rgb[:, 0], rgb[:, -1]]).astype(np.int32)
    codes = border[:, 0] << 16 | border[:, 1] << 8 | border[:, 2]
    values, counts = np.unique(codes, return_counts=True)
    k = int(np.argmax(counts))
    colour = (int(values[k] >> 16), int((values[k] >> 8) & 255), int(values[k] & 255))
    return colour, int(counts[k]), len(codes)
