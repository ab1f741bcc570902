"""Hub geometry: where lines meet.

Two estimators, used at two stages:

- `vote_hub`: the paper's idea made robust, for the first guess. Every pair of edge segments that
  cross steeply enough intersects somewhere; the edges of different blades all pass close to the
  hub, so their intersections pile up there, while clutter, the tower and each blade's own two
  edges (which meet beyond its tip) scatter. The intersections vote into a coarse accumulator
  (weighted by the two lengths and the crossing angle, and only where the turbine mask is), and the
  hub is the mean-shift centroid of the intersections around the accumulator's peak: the robust
  centroid of the pairwise intersections.
- `intersect_lines`: once the blades are known, their axes are few and good; the hub is the point
  nearest to all of them in the weighted least-squares sense, or (`method: intersections`) the
  weighted centroid of their pairwise intersections. An axis that misses the consensus by far
  (a blade merged with a cloud, a bent blade) is dropped and the rest re-solved.
"""

from __future__ import annotations

from typing import List, Optional, Sequence, Tuple

import numpy as np

from wind_turbine_inspection import _line_geometry


def vote_hubs(segments: np.ndarray, mask: np.ndarray, min_cross_deg: float, cell_px: float, count: int = 1,
              separation_px: float = 20.0, near_px: float = 4.0) -> List[Tuple[float, float]]:
    """Hub guesses, best first: robust centroids of the segments' pairwise intersections around the
    `count` strongest peaks of their vote (at least `separation_px` apart).

    Each pair's vote is min(length_i, length_j) (capped at 30 px) times the sine of the crossing
    angle, so one long edge (the tower's) crossing many short ones cannot outvote the blades; it is
    dropped where the point lies well inside either segment (a line passing, not arms meeting) or
    off the turbine mask (grown by `near_px`), and shrinks with the distance beyond the segments'
    ends. The votes go into a coarse accumulator (cells of `cell_px`, smoothed); a guess is the
    mean-shift centroid of the intersections around a peak. Only the first 120 segments vote (the
    vote is quadratic in them).

    C++ (src/detection/line_geometry.cpp), as are `intersect_lines` and grouping's segment
    assignment and edge axes: in numpy their small array operations cost a fifth of a detection.
    """
    if len(segments) < 2:
        return []
    return _line_geometry.vote_hubs(np.asarray(segments, np.float64).reshape(-1, 4), mask, float(min_cross_deg),
                                    float(cell_px), int(count), float(separation_px), float(near_px))


def intersect_lines(points: Sequence, directions: Sequence, weights: Sequence, method: str = "least_squares",
                    outlier_px: float = 6.0) -> Tuple[Optional[np.ndarray], np.ndarray]:
    """(hub, residuals): the lines' meeting point and each line's distance from it.

    `method`: `least_squares`, the point nearest to all lines in the weighted least-squares sense
    (none when they are nearly parallel: the normal matrix's condition number beyond 1e6), or
    `intersections`, the weighted centroid of the pairwise intersections of lines crossing at 10 deg
    or more (the paper's hub). With three or more lines, the line farthest from the solution is
    dropped (and the rest re-solved) while it misses by more than `outlier_px` and more than three
    times the others. Without a hub the residuals are infinite.
    """
    if method not in ("least_squares", "intersections"):
        raise ValueError(f"unknown hub method {method!r}")
    return _line_geometry.intersect_lines(np.asarray(points, np.float64), np.asarray(directions, np.float64),
                                          np.asarray(weights, np.float64), method == "least_squares",
                                          float(outlier_px))
