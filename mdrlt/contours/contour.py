"""The `Contour` type: an ideal cutting pattern in sheet coordinates (mm, origin lower-left)."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
import shapely
from shapely.geometry import LineString, Polygon, box

from mdrlt.errors import ContourError

#: An open contour's ends must lie this close (mm) to the sheet's border.
EDGE_TOLERANCE_MM = 5.0
#: A closed contour's last point must lie this close (mm) to its first.
CLOSE_TOLERANCE_MM = 1e-6


@dataclass(frozen=True)
class Contour:
    """A polyline to cut out of a rectangular sheet.

    points: (K, 2) vertices in mm, sheet coordinates (origin at the sheet's lower-left corner).
    closed: a closed contour is a loop whose region is its interior; an open contour runs from
        one sheet edge to another and its region is the part of the sheet on its left (looking
        along the points' order).
    sheet_mm: (width, height) of the sheet in mm.
    """

    name: str
    points: np.ndarray
    closed: bool
    sheet_mm: tuple[float, float] = (100.0, 100.0)
    source: str = field(default="", compare=False)

    def __post_init__(self):
        pts = np.asarray(self.points, dtype=float)
        if self.closed and len(pts) >= 2 and np.linalg.norm(pts[0] - pts[-1]) <= CLOSE_TOLERANCE_MM:
            pts = pts[:-1]  # store a loop without its repeated end point
        pts.setflags(write=False)
        object.__setattr__(self, "points", pts)
        object.__setattr__(self, "sheet_mm", tuple(float(v) for v in self.sheet_mm))
        self.validate()

    def __eq__(self, other) -> bool:
        if not isinstance(other, Contour):
            return NotImplemented
        same = (self.name, self.closed, self.sheet_mm) == (other.name, other.closed, other.sheet_mm)
        return same and np.array_equal(self.points, other.points)

    def __hash__(self) -> int:
        return hash((self.name, self.closed, self.sheet_mm, self.points.tobytes()))

    # ----------------------------------------------------------------- checks
    def _fail(self, problem: str):
        where = self.source or self.name
        raise ContourError(f"{where}: {problem}")

    def validate(self):
        """Raise `ContourError` naming the problem if the contour cannot be cut."""
        pts = self.points
        if pts.ndim != 2 or pts.shape[1] != 2:
            self._fail(f"points must be a list of [x_mm, y_mm] pairs, got shape {pts.shape}")
        if not np.all(np.isfinite(pts)):
            self._fail("points contain NaN or infinite values")
        if len(pts) < (3 if self.closed else 2):
            self._fail(f"a {'closed' if self.closed else 'open'} contour needs at least "
                       f"{3 if self.closed else 2} distinct points, got {len(pts)}")
        w, h = self.sheet_mm
        tol = 1e-6
        if pts[:, 0].min() < -tol or pts[:, 1].min() < -tol or pts[:, 0].max() > w + tol \
                or pts[:, 1].max() > h + tol:
            self._fail(f"points lie outside the {w:g} x {h:g} mm sheet")
        if self.length_mm <= 0:
            self._fail("the contour has zero length")
        if not self.line.is_simple:
            self._fail("the contour intersects itself")
        if not self.closed:
            for end, p in (("first", pts[0]), ("last", pts[-1])):
                if self._edge_distance(p) > EDGE_TOLERANCE_MM:
                    self._fail(f"an open contour must run edge to edge: its {end} point "
                               f"({p[0]:.1f}, {p[1]:.1f}) mm is {self._edge_distance(p):.1f} mm "
                               f"from the sheet's edge")

    def _edge_distance(self, p) -> float:
        w, h = self.sheet_mm
        return float(min(p[0], p[1], w - p[0], h - p[1]))

    # -------------------------------------------------------------- geometry
    @property
    def line(self) -> LineString:
        """The path as a shapely line (a closed contour repeats its first point)."""
        pts = self.points
        return LineString(np.vstack([pts, pts[:1]]) if self.closed else pts)

    @property
    def length_mm(self) -> float:
        return float(self.line.length)

    @property
    def sheet(self) -> Polygon:
        return box(0.0, 0.0, *self.sheet_mm)

    def path(self) -> np.ndarray:
        """The path's vertices in cutting order; a closed path ends back at its start."""
        return np.vstack([self.points, self.points[:1]]) if self.closed else self.points.copy()

    def resample(self, step_mm: float) -> np.ndarray:
        """Points along the path every `step_mm` (the last point is the path's end)."""
        return resample_polyline(self.path(), step_mm)

    def ideal_region(self) -> Polygon:
        """The region this contour cuts out (see `region_of_path`)."""
        return region_of_path(self.path(), self.closed, self.sheet_mm)


def resample_polyline(path: np.ndarray, step_mm: float) -> np.ndarray:
    """Resample a polyline at arc-length steps of `step_mm`, keeping both end points."""
    if step_mm <= 0:
        raise ValueError("step_mm must be positive")
    seg = np.linalg.norm(np.diff(path, axis=0), axis=1)
    s = np.concatenate([[0.0], np.cumsum(seg)])
    n = max(int(np.ceil(s[-1] / step_mm)), 1)
    t = np.linspace(0.0, s[-1], n + 1)
    return np.column_stack([np.interp(t, s, path[:, 0]), np.interp(t, s, path[:, 1])])


def _snap_to_border(p: np.ndarray, w: float, h: float) -> np.ndarray:
    """The point of the sheet's border nearest to p."""
    d = [p[0], w - p[0], p[1], h - p[1]]
    k = int(np.argmin(d))
    q = np.clip(p, [0, 0], [w, h]).astype(float)
    if k == 0:
        q[0] = 0.0
    elif k == 1:
        q[0] = w
    elif k == 2:
        q[1] = 0.0
    else:
        q[1] = h
    return q


def _border_param(p: np.ndarray, w: float, h: float) -> float:
    """Counter-clockwise arc length of a border point from the corner (0, 0)."""
    x, y = p
    if abs(y) < 1e-9:
        return x
    if abs(x - w) < 1e-9:
        return w + y
    if abs(y - h) < 1e-9:
        return w + h + (w - x)
    return 2 * w + h + (h - y)


def _border_walk(a: np.ndarray, b: np.ndarray, w: float, h: float) -> list:
    """Border corners passed walking counter-clockwise from border point a to b."""
    corners = [(np.array([w, 0.0]), w), (np.array([w, h]), w + h), (np.array([0.0, h]), 2 * w + h),
               (np.array([0.0, 0.0]), 2 * (w + h))]
    perim = 2 * (w + h)
    sa, sb = _border_param(a, w, h), _border_param(b, w, h)
    span = (sb - sa) % perim
    out = []
    for c, sc in sorted(corners, key=lambda cs: (cs[1] - sa) % perim):
        if 0 < (sc - sa) % perim < span:
            out.append(c)
    return out


def region_of_path(path: np.ndarray, closed: bool, sheet_mm=(100.0, 100.0)):
    """The sheet region a cut along `path` (mm) separates.

    Closed: the loop's interior (a self-crossing loop: the union of the areas it encloses).
    Open: the part of the sheet left of the path; its ends are joined to the nearest border point
    and the border is walked counter-clockwise from the end back to the start.
    Returns a shapely (Multi)Polygon, empty when the path encloses nothing.
    """
    path = np.asarray(path, dtype=float)
    w, h = sheet_mm
    if len(path) < 2:
        return Polygon()
    if closed:
        ring = path
    else:
        a, b = _snap_to_border(path[0], w, h), _snap_to_border(path[-1], w, h)
        ring = np.vstack([a, path, b, *_border_walk(b, a, w, h)])
    if len(ring) < 3:
        return Polygon()
    poly = shapely.make_valid(Polygon(ring))
    polys = [g for g in getattr(poly, "geoms", [poly]) if g.geom_type in ("Polygon", "MultiPolygon")]
    region = shapely.unary_union(polys) if polys else Polygon()
    return region.intersection(box(0, 0, w, h))
