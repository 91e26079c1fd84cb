"""The built-in testbed: 14 multi-segment contours "A".."N" of our own design (100 x 100 mm sheet).

A-G are closed blobs kept >= 12 mm inside the sheet (its top and bottom rows are pinned);
H-N are open edge-to-edge curves. Each is a smooth curve made from a few parameters (a radial
function or a spline through a few control points) and sampled about every 2 mm.
"""

from __future__ import annotations

from functools import lru_cache
from typing import Callable

import numpy as np
from scipy.interpolate import splev, splprep

from mdrlt.contours.contour import Contour, resample_polyline

STEP_MM = 2.0
_DENSE = 2000


def _resample(dense: np.ndarray, closed: bool) -> np.ndarray:
    """Resample a dense polyline every ~STEP_MM (a loop without its repeated end point)."""
    pts = resample_polyline(dense, STEP_MM)
    return pts[:-1] if closed else pts


def _radial(cx: float, cy: float, r0: float,
            harmonics: list[tuple[int, float, float]]) -> np.ndarray:
    """Loop r(t) = r0 * (1 + sum a cos(k t + phase)) around (cx, cy), counter-clockwise."""
    t = np.linspace(0.0, 2 * np.pi, _DENSE)
    r = r0 * (1 + sum(a * np.cos(k * t + ph) for k, a, ph in harmonics))
    return _resample(np.column_stack([cx + r * np.cos(t), cy + r * np.sin(t)]), closed=True)


def _spline(ctrl: list[tuple[float, float]], closed: bool) -> np.ndarray:
    """Interpolating cubic spline through control points (periodic when closed)."""
    c = np.asarray(ctrl, dtype=float)
    if closed:
        c = np.vstack([c, c[:1]])
    tck, _ = splprep([c[:, 0], c[:, 1]], s=0, per=int(closed))
    dense = np.column_stack(splev(np.linspace(0.0, 1.0, _DENSE), tck))
    return _resample(dense, closed)


def _wave(x0: float, drift: float, waves: list[tuple[float, float, float]]) -> np.ndarray:
    """Top-to-bottom curve x(s) = x0 + drift s + sum A sin(pi f s + phase), y = 100 (1 - s)."""
    s = np.linspace(0.0, 1.0, _DENSE)
    x = x0 + drift * s + sum(a * np.sin(np.pi * f * s + ph) for a, f, ph in waves)
    return _resample(np.column_stack([x, 100.0 * (1 - s)]), closed=False)


#: name -> (description, closed, point builder)
_DESIGNS: dict[str, tuple[str, bool, Callable[[], np.ndarray]]] = {
    "A": ("kidney: an oval with a dent in its lower side", True,
          lambda: _radial(50, 52, 30, [(2, 0.18, 0.0), (1, 0.10, -np.pi / 2),
                                       (3, 0.08, np.pi / 2)])),
    "B": ("star-ish: five soft lobes, one pointing right", True,
          lambda: _radial(50, 50, 28, [(5, 0.22, 0.0)])),
    "C": ("heart: two upper lobes over a rounded tip", True,
          lambda: _spline([(50, 26), (66, 42), (77, 60), (70, 76), (58, 76), (50, 64), (42, 76),
                           (30, 76), (23, 60), (34, 42)], closed=True)),
    "D": ("L-blob: a rounded L, its foot to the right", True,
          lambda: _spline([(24, 20), (52, 19), (78, 22), (82, 30), (76, 37), (62, 39), (49, 42),
                           (44, 52), (42, 66), (39, 77), (30, 82), (21, 73), (18, 50), (19, 29)],
                          closed=True)),
    "E": ("peanut: two round ends with a waist", True,
          lambda: _spline([(16, 50), (24, 34), (38, 31), (50, 38), (62, 31), (76, 34), (84, 50),
                           (76, 66), (62, 69), (50, 62), (38, 69), (24, 66)], closed=True)),
    "F": ("trefoil: three lobes, one pointing right", True,
          lambda: _radial(50, 50, 27, [(3, 0.25, 0.0)])),
    "G": ("pac-man: a disc with a wedge-shaped bay opening to the right", True,
          lambda: _spline([(70, 72), (50, 80), (28, 70), (20, 50), (28, 30), (50, 20), (70, 28),
                           (60, 38), (47, 50), (60, 62)], closed=True)),
    "H": ("bow: one bulge to the right, top to bottom", False,
          lambda: _wave(50, 0, [(22, 1, 0)])),
    "I": ("S-curve: one full sine period, top to bottom", False,
          lambda: _wave(50, 0, [(16, 2, 0)])),
    "J": ("wave: one and a half periods drifting right, top to bottom", False,
          lambda: _wave(40, 20, [(12, 3, 0)])),
    "K": ("swoop: from the top edge, bulging left, to the right edge", False,
          lambda: _spline([(40, 100), (28, 80), (32, 58), (56, 46), (78, 44), (100, 36)],
                          closed=False)),
    "L": ("hook: from the left edge to the bottom edge", False,
          lambda: _spline([(0, 62), (22, 60), (34, 44), (28, 26), (44, 14), (62, 0)],
                          closed=False)),
    "M": ("overhanging S: doubles back below a left bulge, top to bottom", False,
          lambda: _spline([(58, 100), (64, 80), (46, 64), (24, 58), (26, 40), (54, 36), (72, 22),
                           (62, 0)], closed=False)),
    "N": ("slanted S: one and a quarter periods drifting right, top to bottom", False,
          lambda: _wave(30, 40, [(14, 2.5, 0.3)])),
}


@lru_cache(maxsize=1)
def _build() -> dict[str, Contour]:
    return {name: Contour(name, build(), closed, source=f"testbed:{name}")
            for name, (_, closed, build) in _DESIGNS.items()}


def get_testbed() -> dict[str, Contour]:
    """The testbed contours by name (built once, on the default 100 x 100 mm sheet)."""
    return dict(_build())


def testbed_names() -> list[str]:
    """The testbed's contour names, "A".."N"."""
    return list(_DESIGNS)


testbed_names.__test__ = False  # type: ignore[attr-defined]  # not a test for pytest


def describe(name: str) -> str:
    """One-line description of a testbed contour."""
    return _DESIGNS[name][0]
