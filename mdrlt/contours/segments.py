"""Split a contour into x-monotone segments and enumerate the orders to cut them in.

The dVRK scissor cuts in one direction, so a contour is cut as segments that are each monotone in
x: the path is split at the local extrema of x (the seed's rule). Plateaus (runs of equal x) are
split at their middle vertex. With `tol_mm > 0` an extremum counts only once x has turned back by
more than `tol_mm` (hysteresis), so wiggles smaller than `tol_mm` do not split; the segments are
then monotone within `tol_mm`. The default, 0, gives exactly (non-strictly) monotone segments.
"""

from __future__ import annotations

from dataclasses import dataclass
from itertools import permutations

import numpy as np

from mdrlt.contours.contour import Contour

_EPS = 1e-9


@dataclass(frozen=True, eq=False)
class Segment:
    """One x-monotone stroke: `points` (L, 2) mm in contour traversal order; `index` is its
    position along the contour (0 = first)."""

    index: int
    points: np.ndarray

    def __post_init__(self):
        pts = np.array(self.points, dtype=float)
        pts.setflags(write=False)
        object.__setattr__(self, "points", pts)

    @property
    def direction(self) -> int:
        """+1 if x increases along the segment, -1 if it decreases, 0 if x is constant."""
        return int(np.sign(round(self.points[-1, 0] - self.points[0, 0], 9)))


def _turning_points(x: np.ndarray, tol: float) -> list[int]:
    """Indices (excluding both ends) where x turns, found with hysteresis `tol`."""
    turns: list[int] = []
    d = 0  # current direction: 0 unknown, +1 rising, -1 falling
    lo = hi = 0  # plateau [lo, hi] of the current candidate extremum
    for i in range(1, len(x)):
        if d == 0:
            if abs(x[i] - x[0]) > tol + _EPS:
                d, lo, hi = int(np.sign(x[i] - x[0])), i, i
            continue
        step = (x[i] - x[lo]) * d  # > 0: goes further; < 0: comes back
        if step > _EPS:
            lo = hi = i
        elif step >= -_EPS:
            hi = i
        elif -step > tol + _EPS:
            turns.append((lo + hi) // 2)
            d, lo, hi = -d, i, i
    return turns


def _loop_start(x: np.ndarray) -> int:
    """Index of the middle of the (cyclic) plateau of the loop's leftmost vertex."""
    n, i = len(x), int(np.argmin(x))
    back = fwd = 0
    while back < n - 1 and abs(x[(i - back - 1) % n] - x[i]) <= _EPS:
        back += 1
    while fwd < n - 1 - back and abs(x[(i + fwd + 1) % n] - x[i]) <= _EPS:
        fwd += 1
    return (i + (fwd - back) // 2) % n


def split_segments(contour: Contour, tol_mm: float = 0.0) -> list[Segment]:
    """Split the contour's path at the local extrema of x into monotone segments.

    A closed loop is first rotated to start (and end) at its leftmost vertex. Consecutive
    segments share their joint point; together they cover the whole path. A monotone open
    contour gives one segment.
    """
    pts = contour.points
    if contour.closed:
        pts = np.roll(pts, -_loop_start(pts[:, 0]), axis=0)
        pts = np.vstack([pts, pts[:1]])
    cuts = [0, *_turning_points(pts[:, 0], tol_mm), len(pts) - 1]
    return [Segment(k, pts[a:b + 1]) for k, (a, b) in enumerate(zip(cuts[:-1], cuts[1:]))]


def joint_points(contour: Contour, segments: list[Segment]) -> np.ndarray:
    """(J, 2) points where consecutive segments meet; a closed contour also joins last->first."""
    ends = [s.points[-1] for s in (segments if contour.closed else segments[:-1])]
    return np.array(ends, dtype=float).reshape(-1, 2)


def candidate_orders(n_segments: int) -> list[tuple[tuple[int, ...], bool]]:
    """All 2 * n! plans: every permutation of the segments, cut forward (False) or with every
    segment reversed (True)."""
    return [(p, rev) for p in permutations(range(n_segments)) for rev in (False, True)]


def plan_path(segments: list[Segment], order: tuple[int, ...], reverse: bool) -> list[np.ndarray]:
    """The strokes in cutting order (segments picked by `index`), each reversed if `reverse`."""
    by_index = {s.index: s for s in segments}
    if sorted(order) != sorted(by_index):
        raise ValueError(f"order {order} is not a permutation of the segment indices")
    return [by_index[i].points[::-1].copy() if reverse else by_index[i].points.copy()
            for i in order]
