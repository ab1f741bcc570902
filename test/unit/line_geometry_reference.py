"""The detector's geometry as numpy had it (hub.py, grouping.py and lines.py before
src/detection/line_geometry.cpp, arm_measurement.cpp's polar sampling and edge_segments.cpp): the
references test_line_geometry.py compares the C++ with."""

from __future__ import annotations

import math
from typing import List, Optional, Sequence, Tuple

import cv2
import numpy as np

_MAX_VOTE_SEGMENTS = 120
_VOTE_LENGTH_CAP_PX = 30.0
TWO_PI = 2.0 * math.pi


def wrap_pi(angle):
    return (np.asarray(angle) + math.pi) % TWO_PI - math.pi


def image_angle(du, dv):
    return np.arctan2(-np.asarray(dv, dtype=np.float64), np.asarray(du, dtype=np.float64)) % TWO_PI


def line_normals(segments: np.ndarray) -> Tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(unit normals N x 2, offsets N, lengths N) of the segments' lines n . x = c."""
    d = segments[:, 2:4] - segments[:, 0:2]
    lengths = np.hypot(d[:, 0], d[:, 1])
    safe = np.maximum(lengths, 1e-9)
    normals = np.column_stack([-d[:, 1] / safe, d[:, 0] / safe])
    offsets = np.einsum("ij,ij->i", normals, segments[:, 0:2])
    return normals, offsets, lengths


def pairwise_intersections(segments: np.ndarray, min_cross_deg: float):
    """(points P x 2, weights P, i, j) of the pairs of segment lines crossing at >= min_cross_deg."""
    normals, offsets, lengths = line_normals(segments.astype(np.float64))
    n = len(segments)
    i, j = np.triu_indices(n, k=1)
    det = normals[i, 0] * normals[j, 1] - normals[i, 1] * normals[j, 0]  # sin of the crossing angle
    steep = np.abs(det) >= math.sin(math.radians(min_cross_deg))
    i, j, det = i[steep], j[steep], det[steep]
    x = (offsets[i] * normals[j, 1] - offsets[j] * normals[i, 1]) / det
    y = (normals[i, 0] * offsets[j] - normals[j, 0] * offsets[i]) / det
    weights = np.sqrt(lengths[i] * lengths[j]) * np.abs(det)
    return np.column_stack([x, y]), weights, i, j


def vote_hubs(segments: np.ndarray, mask: np.ndarray, min_cross_deg: float, cell_px: float, count: int = 1,
              separation_px: float = 20.0, near_px: float = 4.0) -> List[Tuple[float, float]]:
    """Hub guesses, best first: robust centroids of the segments' pairwise intersections around the
    `count` strongest peaks of their vote (at least `separation_px` apart).

    Each pair's vote is min(length_i, length_j) (capped) times the sine of the crossing angle, so
    one long edge (the tower's) crossing many short ones cannot outvote the blades; it is dropped
    where the point lies well inside either segment (a line passing, not arms meeting) or off the
    turbine mask, and shrinks with the distance beyond the segments' ends. The votes go into a
    coarse accumulator; a guess is the mean-shift centroid of the intersections around a peak.
    """
    if len(segments) < 2:
        return []
    segments = segments[:_MAX_VOTE_SEGMENTS].astype(np.float64)
    points, weights, i, j = pairwise_intersections(segments, min_cross_deg)
    if not len(points):
        return []
    height, width = mask.shape[:2]
    inside = (points[:, 0] >= 0) & (points[:, 0] <= width - 1) & (points[:, 1] >= 0) & (points[:, 1] <= height - 1)
    points, weights, i, j = points[inside], weights[inside], i[inside], j[inside]
    if not len(points):
        return []
    grown = cv2.dilate(mask, cv2.getStructuringElement(cv2.MORPH_ELLIPSE, (2 * int(near_px) + 1,) * 2))
    on = grown[points[:, 1].astype(np.int32), points[:, 0].astype(np.int32)] > 0
    gap, crossing = _gap_to_segments(points, segments, i, j)
    lengths = np.minimum(np.hypot(segments[:, 2] - segments[:, 0], segments[:, 3] - segments[:, 1]),
                         _VOTE_LENGTH_CAP_PX)
    pair_length = np.minimum(lengths[i], lengths[j])
    weights = (weights / np.sqrt(np.maximum(lengths[i] * lengths[j], 1e-9))) * pair_length
    weights = weights * (on & ~crossing) * np.exp(-gap / (2.0 * pair_length + 10.0))
    if weights.sum() <= 0:
        return []
    cols, rows = int(math.ceil(width / cell_px)), int(math.ceil(height / cell_px))
    grid = np.zeros(rows * cols, np.float64)
    cells = np.minimum((points[:, 1] // cell_px).astype(np.int64), rows - 1) * cols + np.minimum(
        (points[:, 0] // cell_px).astype(np.int64), cols - 1)
    np.add.at(grid, cells, weights)
    grid = cv2.GaussianBlur(grid.reshape(rows, cols).astype(np.float32), (0, 0), 1.5)
    guesses: List[Tuple[float, float]] = []
    suppress = max(1, int(round(separation_px / cell_px)))
    for _ in range(max(1, count)):
        peak_row, peak_col = np.unravel_index(int(np.argmax(grid)), grid.shape)
        if grid[peak_row, peak_col] <= 0:
            break
        centre = np.array([(peak_col + 0.5) * cell_px, (peak_row + 0.5) * cell_px])
        for radius in (4.0 * cell_px, 3.0 * cell_px, 2.0 * cell_px):
            near = np.hypot(points[:, 0] - centre[0], points[:, 1] - centre[1]) <= radius
            w = weights[near]
            if w.sum() <= 0:
                break
            centre = (points[near] * w[:, None]).sum(axis=0) / w.sum()
        guesses.append((float(centre[0]), float(centre[1])))
        rows = slice(max(0, peak_row - suppress), peak_row + suppress + 1)
        grid[rows, max(0, peak_col - suppress):peak_col + suppress + 1] = 0
    return guesses


def _gap_to_segments(points: np.ndarray, segments: np.ndarray, i: np.ndarray, j: np.ndarray):
    """(gap, crossing): how far beyond the two segments' ends the intersection lies (summed), and
    whether it lies well inside either segment.

    Edges radiate from the hub, so the hub is beyond an end of each of them; a point in the middle
    of a segment (the horizon crossing the tower) is where a line passes, not where arms meet.
    """
    total = np.zeros(len(points))
    crossing = np.zeros(len(points), bool)
    for index in (i, j):
        a, b = segments[index, 0:2], segments[index, 2:4]
        d = b - a
        length = np.maximum(np.hypot(d[:, 0], d[:, 1]), 1e-9)
        t = np.einsum("ij,ij->i", points - a, d) / length
        total += np.maximum(0.0, -t) + np.maximum(0.0, t - length)
        crossing |= np.minimum(t, length - t) > 3.0 + 0.1 * length
    return total, crossing


def nearest_point(points: np.ndarray, directions: np.ndarray, weights: np.ndarray) -> Optional[np.ndarray]:
    """The point minimising the weighted squared distances to the lines (point_k, direction_k);
    None when the lines are (nearly) parallel: the normal matrix's condition number beyond 1e6."""
    p = np.asarray(points, np.float64).reshape(-1, 2)
    d = np.asarray(directions, np.float64).reshape(-1, 2)
    w = np.asarray(weights, np.float64).reshape(-1)
    d = d / np.maximum(np.hypot(d[:, 0], d[:, 1]), 1e-12)[:, None]
    # sum of w (I - d d^T), and of the same times p
    a = np.eye(2) * w.sum() - np.einsum("k,ki,kj->ij", w, d, d)
    b = w @ p - np.einsum("k,ki,k->i", w, d, np.einsum("ki,ki->k", d, p))
    # the 2 x 2 symmetric matrix's eigenvalues in closed form (np.linalg.cond's SVD cost more than the rest)
    half_trace, det = 0.5 * (a[0, 0] + a[1, 1]), a[0, 0] * a[1, 1] - a[0, 1] * a[1, 0]
    root = math.sqrt(max(half_trace * half_trace - det, 0.0))
    largest, smallest = half_trace + root, half_trace - root
    if not smallest > 0.0 or largest > 1e6 * smallest:
        return None
    return np.array([(a[1, 1] * b[0] - a[0, 1] * b[1]) / det, (a[0, 0] * b[1] - a[1, 0] * b[0]) / det])


def centroid_of_intersections(points: np.ndarray, directions: np.ndarray, weights: np.ndarray,
                              min_cross_deg: float = 10.0) -> Optional[np.ndarray]:
    """Weighted centroid of the pairwise intersections of the lines (the paper's hub)."""
    found, total = np.zeros(2), 0.0
    for a in range(len(points)):
        for b in range(a + 1, len(points)):
            da, db = directions[a], directions[b]
            det = da[0] * db[1] - da[1] * db[0]
            if abs(det) < math.sin(math.radians(min_cross_deg)):
                continue
            delta = points[b] - points[a]
            t = (delta[0] * db[1] - delta[1] * db[0]) / det
            w = weights[a] * weights[b] * det * det
            found += w * (points[a] + t * da)
            total += w
    return found / total if total > 0 else None


def intersect_lines(points: Sequence, directions: Sequence, weights: Sequence, method: str = "least_squares",
                    outlier_px: float = 6.0) -> Tuple[Optional[np.ndarray], np.ndarray]:
    """(hub, residuals): the lines' meeting point and each line's distance from it.

    With three or more lines, the line farthest from the solution is dropped (and the rest
    re-solved) while it misses by more than `outlier_px` and more than three times the others.
    """
    p = np.asarray(points, dtype=np.float64).reshape(-1, 2)
    d = np.asarray(directions, dtype=np.float64).reshape(-1, 2)
    w = np.asarray(weights, dtype=np.float64).reshape(-1)
    active = np.ones(len(p), bool)
    solve = nearest_point if method == "least_squares" else centroid_of_intersections
    while True:
        hub = solve(p[active], d[active], w[active]) if active.sum() >= 2 else None
        if hub is None:
            return None, np.full(len(p), np.inf)
        residuals = np.abs((hub[0] - p[:, 0]) * d[:, 1] - (hub[1] - p[:, 1]) * d[:, 0]) / np.maximum(
            np.hypot(d[:, 0], d[:, 1]), 1e-12)
        if active.sum() < 3:
            return hub, residuals
        candidates = np.where(active, residuals, -1.0)
        worst = int(np.argmax(candidates))
        others = residuals[active & (np.arange(len(p)) != worst)]
        if residuals[worst] > outlier_px and residuals[worst] > 3.0 * max(float(others.max()), 1.0):
            active[worst] = False
            continue
        return hub, residuals


def _principal_axis(xs: np.ndarray, ys: np.ndarray, w: np.ndarray):
    """(centroid, unit major axis, major variance, minor variance) of a weighted point set."""
    total = float(w.sum())
    mx, my = float(xs @ w) / total, float(ys @ w) / total
    dx, dy = xs - mx, ys - my
    wdx, wdy = w * dx, w * dy
    sxx, syy, sxy = float(wdx @ dx) / total, float(wdy @ dy) / total, float(wdx @ dy) / total
    half_trace, det = 0.5 * (sxx + syy), sxx * syy - sxy * sxy
    root = math.sqrt(max(half_trace * half_trace - det, 0.0))
    major, minor = half_trace + root, half_trace - root
    if abs(sxy) > 1e-12:
        axis = np.array([major - syy, sxy])
    else:
        axis = np.array([1.0, 0.0]) if sxx >= syy else np.array([0.0, 1.0])
    return np.array([mx, my]), axis / math.hypot(axis[0], axis[1]), major, max(minor, 0.0)


def assign_segments(arms: list, segments: np.ndarray, hub: np.ndarray, config) -> None:
    """Give each arm the edge segments lying along it: within its angular extent seen from the hub,
    pointing (roughly) at the hub and running along the arm, as a blade's edges do."""
    if not len(segments) or not arms:
        return
    s = segments.astype(np.float64)
    a, b = s[:, 0:2] - hub, s[:, 2:4] - hub
    middle = 0.5 * (a + b)
    d = b - a
    lengths = np.maximum(np.hypot(d[:, 0], d[:, 1]), 1e-9)
    r_mid = np.hypot(middle[:, 0], middle[:, 1])
    offset = np.abs(a[:, 0] * d[:, 1] - a[:, 1] * d[:, 0]) / lengths  # the segment line's distance from the hub
    theta = image_angle(middle[:, 0], middle[:, 1])
    unit = d / lengths[:, None]
    turn = math.radians(config.max_edge_turn_deg)
    max_sin = 2.0 if turn >= 0.5 * math.pi else math.sin(turn)
    taken = np.zeros(len(s), bool)
    for arm in sorted(arms, key=lambda x: -x.extent):
        if arm.axis_direction is None:
            continue
        direction = float(image_angle(arm.axis_direction[0], arm.axis_direction[1]))
        half_width = 0.5 * max(arm.root_width, 2.0) + 3.0
        cone = np.arctan2(half_width, np.maximum(r_mid, 1.0)) + math.radians(config.arm_margin_deg)
        along = (np.abs(wrap_pi(theta - direction)) <= cone) & (r_mid <= arm.length + 5.0)
        radial = offset <= half_width + config.radial_tolerance * r_mid + 3.0
        parallel = np.abs(unit[:, 0] * arm.axis_direction[1] - unit[:, 1] * arm.axis_direction[0]) <= max_sin
        mine = along & radial & parallel & ~taken
        taken |= mine
        arm.segment_ids = np.nonzero(mine)[0]
        arm.edge_length = float(lengths[mine].sum())


def edge_axis(arm, segments: np.ndarray) -> Optional[Tuple[np.ndarray, np.ndarray]]:
    """(point, unit direction) of the bisector of the arm's two edge lines, or None without both edges."""
    if arm.axis_point is None or len(arm.segment_ids) < 2:
        return None
    s = segments[arm.segment_ids].astype(np.float64)
    middle = 0.5 * (s[:, 0:2] + s[:, 2:4])
    across = np.array([-arm.axis_direction[1], arm.axis_direction[0]])
    side = (middle - arm.axis_point) @ across
    lines = []
    for chosen in (side > 0, side < 0):
        if not chosen.any():
            return None
        points = np.vstack([s[chosen, 0:2], s[chosen, 2:4]])
        w = np.tile(np.hypot(s[chosen, 2] - s[chosen, 0], s[chosen, 3] - s[chosen, 1]), 2)
        centre, direction, _, _ = _principal_axis(points[:, 0], points[:, 1], w)
        if direction @ arm.axis_direction < 0:
            direction = -direction
        lines.append((centre, direction))
    (p1, d1), (p2, d2) = lines
    direction = d1 + d2
    return 0.5 * (p1 + p2), direction / np.linalg.norm(direction)


def polar_samples(mask: np.ndarray, hub, radius: float, columns: int, rays: int, start: int, gap: int):
    """grouping.polar_view's sampling as numpy had it: (samples, binary, reach)."""
    polar = cv2.warpPolar(mask, (columns, rays), (float(hub[0]), float(hub[1])), radius,
                          cv2.INTER_LINEAR + cv2.WARP_POLAR_LINEAR + cv2.WARP_FILL_OUTLIERS)
    polar = np.concatenate([polar[:1], polar[:0:-1]])
    radius_step = radius / columns
    binary = cv2.threshold(polar, 127, 1, cv2.THRESH_BINARY)[1]
    empty = 1 - binary[:, start:]
    if gap > 1:
        empty = cv2.erode(empty, np.ones((1, gap), np.uint8), anchor=(0, 0), borderType=cv2.BORDER_CONSTANT,
                          borderValue=1)
    ends = np.where(empty.any(axis=1), np.argmax(empty, axis=1), empty.shape[1])
    return polar, binary, (start + ends) * radius_step


# lines.py's standard Hough runs and segment fits as numpy had them
_EMPTY = np.zeros((0, 4), np.float32)


def standard_hough_runs(edges: np.ndarray, found: np.ndarray, config) -> np.ndarray:
    """The strongest rho-theta lines, each cut into the runs of edge pixels within 1 px of it."""
    lines = found.reshape(-1, 2)[: config.max_lines]
    ys, xs = np.nonzero(edges)
    points = np.column_stack([xs, ys]).astype(np.float32)
    out = []
    for rho, theta in _distinct_lines(lines, config):
        c, s = math.cos(theta), math.sin(theta)
        distance = points[:, 0] * c + points[:, 1] * s - rho
        on = np.abs(distance) <= 1.0
        if on.sum() < 2:
            continue
        along = points[on, 0] * -s + points[on, 1] * c
        along.sort()
        # runs of pixels along the line, split where the gap exceeds max_gap_px
        breaks = np.nonzero(np.diff(along) > config.max_gap_px + 1.0)[0]
        starts = np.concatenate([[0], breaks + 1])
        ends = np.concatenate([breaks, [len(along) - 1]])
        for a, b in zip(along[starts], along[ends]):
            if b - a >= config.min_length_px:
                out.append([rho * c - a * s, rho * s + a * c, rho * c - b * s, rho * s + b * c])
    return np.asarray(out, np.float32) if out else _EMPTY


def _distinct_lines(lines: np.ndarray, config):
    """Drop near-duplicates of stronger lines (HoughLines returns a ridge of neighbours per edge)."""
    kept = []
    for rho, theta in lines:
        duplicate = False
        for r, t in kept:
            dt = abs(theta - t)
            if dt < math.radians(2.0) and abs(rho - r) < 2.0:
                duplicate = True
                break
            if abs(dt - math.pi) < math.radians(2.0) and abs(rho + r) < 2.0:
                duplicate = True
                break
        if not duplicate:
            kept.append((float(rho), float(theta)))
    return kept


def refine_segments(edges: np.ndarray, segments: np.ndarray) -> np.ndarray:
    """Re-fit each segment to the edge pixels within 1.5 px of it (total least squares), keeping its extent."""
    ys, xs = np.nonzero(edges)
    if len(xs) < 2:
        return segments
    points = np.column_stack([xs, ys]).astype(np.float64)
    out = segments.astype(np.float64).copy()
    for i, (u1, v1, u2, v2) in enumerate(segments.astype(np.float64)):
        d = np.array([u2 - u1, v2 - v1])
        length = float(np.hypot(*d))
        if length < 1e-6:
            continue
        d /= length
        rel = points - (u1, v1)
        along = rel @ d
        across = rel[:, 0] * -d[1] + rel[:, 1] * d[0]
        near = (np.abs(across) <= 1.5) & (along >= -1.0) & (along <= length + 1.0)
        if near.sum() < 4:
            continue
        p = points[near]
        centre = p.mean(axis=0)
        cov = np.cov((p - centre).T)
        w, v = np.linalg.eigh(cov)
        direction = v[:, 1] if v[:, 1] @ d >= 0 else -v[:, 1]
        t = (p - centre) @ direction
        out[i] = [*(centre + direction * t.min()), *(centre + direction * t.max())]
    return out.astype(np.float32)


def hub_blob_radius(mask: np.ndarray, hub: np.ndarray, window: int = 48) -> float:
    """Radius of the mask's blob at the hub (the spinner, the nacelle): distance to the nearest background."""
    height, width = mask.shape[:2]
    u, v = int(round(hub[0])), int(round(hub[1]))
    if not (0 <= u < width and 0 <= v < height) or mask[v, u] < 128:
        return 0.0
    x0, y0 = max(0, u - window), max(0, v - window)
    x1, y1 = min(width, u + window + 1), min(height, v + window + 1)
    patch = np.where(mask[y0:y1, x0:x1] >= 128, 255, 0).astype(np.uint8)
    # the image border counts as background only where the mask does not run into it
    padded = cv2.copyMakeBorder(patch, 1, 1, 1, 1, cv2.BORDER_REPLICATE)
    distance = cv2.distanceTransform(padded, cv2.DIST_L2, 5)
    return float(distance[v - y0 + 1, u - x0 + 1])

