"""Cutting plans built and checked for a contour: segment order and direction, fixed pins and
the gripper's pinch points (the `CutPlan` of `mdrlt.episode`). The tensioning environment and
the searches both build their plans here."""

from __future__ import annotations

from mdrlt.contours import Contour, split_segments
from mdrlt.episode import CutPlan
from mdrlt.errors import MdrltError


def default_pinch(contour: Contour) -> tuple[float, float]:
    """The centroid of a closed contour's region, or of an open contour's line (mm)."""
    c = contour.ideal_region().centroid if contour.closed else contour.line.centroid
    return (float(c.x), float(c.y))


def make_plan(contour: Contour, pinch=None, order=None, reverse: bool = False,
              fixed_pins=(), pinch_points=None) -> CutPlan:
    """A checked plan: `order` (default: the contour's own) must permute its segments; the
    gripper holds `pinch` (default: `default_pinch`) for every stroke, or `pinch_points[k]`
    during stroke k; every point must lie on the sheet."""
    n_seg = len(split_segments(contour))
    order = tuple(order) if order is not None else tuple(range(n_seg))
    if sorted(order) != list(range(n_seg)):
        raise MdrltError(f"order {order} is not a permutation of the {n_seg} segments")
    if pinch_points is None:
        pinch_points = [pinch if pinch is not None else default_pinch(contour)] * n_seg
    if len(pinch_points) != n_seg:
        raise MdrltError(f"{len(pinch_points)} pinch points for {n_seg} strokes")
    w, h = contour.sheet_mm
    for what, p in ([("fixed pin", q) for q in fixed_pins]
                    + [("pinch point", q) for q in pinch_points if q is not None]):
        if not (0 <= p[0] <= w and 0 <= p[1] <= h):
            raise MdrltError(f"{what} ({p[0]:g}, {p[1]:g}) mm is off the {w:g} x {h:g} mm sheet")
    return CutPlan(order, bool(reverse), tuple(map(tuple, fixed_pins)),
                   tuple(None if q is None else (float(q[0]), float(q[1])) for q in pinch_points))
