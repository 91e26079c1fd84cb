"""How well a cut matches its contour: symmetric difference (mm^2) and the Berkeley lattice score.

Pure geometry (shapely, scipy), no MuJoCo. A cut is given as `material_path`: (K, 2) points in
mm of the actual cut in material (rest) coordinates, in contour traversal order, with NaN rows
where the blade found no material.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import shapely
from scipy import ndimage

from mdrlt.contours.contour import Contour, region_of_path


def _runs(material_path: np.ndarray) -> list[np.ndarray]:
    """The runs of consecutive valid (NaN-free) rows of a (K, 2) path."""
    pts = np.asarray(material_path, dtype=float)
    pts = pts.reshape(0, 2) if pts.size == 0 else pts
    if pts.ndim != 2 or pts.shape[1] != 2:
        raise ValueError(f"material_path must be (K, 2) points in mm, got shape {pts.shape}")
    ok = np.all(np.isfinite(pts), axis=1)
    edges = np.flatnonzero(np.diff(np.concatenate([[0], ok.astype(int), [0]])))
    return [pts[a:b] for a, b in zip(edges[::2], edges[1::2])]


def symmetric_difference_mm2(contour: Contour, material_path: np.ndarray) -> tuple[float, float]:
    """(area of ideal region XOR actual region in mm^2, gap_mm).

    Unclosed-cut rule: NaN rows are dropped and consecutive valid points are joined by straight
    chords, so each gap is closed by its chord; a closed contour's cut is closed by the chord from
    its last valid point to its first. The actual region is `region_of_path` of the valid points
    (an open cut: the sheet left of it, its ends joined to the nearest border point). gap_mm is
    the total length of the chords bridging NaN runs plus, for a closed contour, the closing
    chord (0 when the cut ends where it began); NaN rows before the first or after the last valid
    point of an open cut are not bridged and add nothing. With fewer than 2 valid points nothing
    was cut: the actual region is empty (the area is the ideal region's) and gap_mm is the
    contour's whole length.
    """
    ideal = contour.ideal_region()
    runs = _runs(material_path)
    if sum(len(r) for r in runs) < 2:
        return float(ideal.area), contour.length_mm
    ends = [(a[-1], b[0]) for a, b in zip(runs[:-1], runs[1:])]
    if contour.closed:
        ends.append((runs[-1][-1], runs[0][0]))
    gap = float(sum(np.linalg.norm(q - p) for p, q in ends))
    actual = region_of_path(np.vstack(runs), contour.closed, contour.sheet_mm)
    return float(shapely.symmetric_difference(ideal, actual).area), gap


def _crossed_cells(run: np.ndarray, sx: float, sy: float) -> np.ndarray:
    """(K, 2) integer cells (floor(x/sx), floor(y/sy)) the polyline passes through, exactly:
    one point inside each piece between consecutive grid-line crossings of each chord."""
    if len(run) == 1:
        return np.floor(run / [sx, sy]).astype(int)
    pieces = []
    for p, q in zip(run[:-1], run[1:]):
        d, ts = q - p, [np.array([0.0, 1.0])]
        for k, step in ((0, sx), (1, sy)):
            if d[k] != 0:
                lo, hi = sorted((p[k], q[k]))
                lines = np.arange(np.ceil(lo / step), np.floor(hi / step) + 1) * step
                ts.append((lines - p[k]) / d[k])
        t = np.unique(np.clip(np.concatenate(ts), 0.0, 1.0))
        pieces.append(p + ((t[:-1] + t[1:]) / 2)[:, None] * d)
    return np.floor(np.vstack(pieces) / [sx, sy]).astype(int)


def _lattice_band(runs: list[np.ndarray], sheet_mm, lattice: tuple[int, int]) -> np.ndarray:
    """Vertices (n, m) [i along x, j along y] at the corners of lattice cells the runs pass
    through: the cells crossed, dilated 2 x 2 onto the vertex lattice."""
    (w, h), (n, m) = sheet_mm, lattice
    cells = np.zeros((n - 1, m - 1), bool)
    for run in runs:
        ij = _crossed_cells(run, w / (n - 1), h / (m - 1))
        cells[np.clip(ij[:, 0], 0, n - 2), np.clip(ij[:, 1], 0, m - 2)] = True
    band = np.zeros((n, m), bool)
    for di in (0, 1):
        for dj in (0, 1):
            band[di:n - 1 + di, dj:m - 1 + dj] |= cells
    return band


def _main_piece(blocked: np.ndarray, region: np.ndarray) -> np.ndarray:
    """The vertices of `region` in the 4-connected piece of unblocked vertices that holds most
    of the region's unblocked vertices."""
    labels, _ = ndimage.label(~blocked)
    ids = labels[region & ~blocked]
    return region & (labels == np.argmax(np.bincount(ids))) if len(ids) else np.zeros_like(region)


def lattice_score(contour: Contour, material_path: np.ndarray,
                  lattice: tuple[int, int] = (25, 25)) -> int:
    """The Berkeley (Sept-2016) score on the sheet's n x m vertex lattice; 0 is perfect.

    Our reading: vertices sit at (i w/(n-1), j h/(m-1)); the lattice cells are the squares
    between them. band = corners of the cells the ideal path crosses ("cells dilated 2 x 2");
    cut = corners of the cells the actual cut crosses (NaN gaps are NOT cut, nor is a closed
    cut's missing closing chord). Pieces are 4-connected sets of uncut vertices (like the
    sheet's structural links). For each side (inside = in the ideal region, outside = not; band
    vertices excluded) its main region is the side's vertices in the ideal cut's piece holding
    most of them (outside: the sheet-border piece; a vertex the band itself isolates is in
    neither, so the ideal cut scores exactly 0). The actual cut's main piece of a side is the
    piece holding most of that main region. Score = -(|cut XOR band| + main-outside vertices not
    in the actual main outside piece + main-inside vertices not in the actual main inside
    piece); vertices the cut removes count only in the XOR term.
    """
    (w, h), (n, m) = contour.sheet_mm, lattice
    band = _lattice_band([contour.path()], contour.sheet_mm, lattice)
    cut = _lattice_band(_runs(material_path), contour.sheet_mm, lattice)
    gx, gy = np.meshgrid(np.linspace(0, w, n), np.linspace(0, h, m), indexing="ij")
    in_region = shapely.intersects_xy(contour.ideal_region(), gx, gy)
    lost = 0
    for side in (in_region & ~band, ~in_region & ~band):
        main = _main_piece(band, side)  # the ideal cut's main inside / outside piece
        lost += int(np.sum(main & ~cut & ~_main_piece(cut, main)))
    return -int(np.sum(cut ^ band) + lost)


@dataclass
class CutScore:
    """All scores of one cut."""

    symmetric_difference_mm2: float
    gap_mm: float
    lattice_score: int


def score_cut(contour: Contour, material_path: np.ndarray,
              lattice: tuple[int, int] = (25, 25)) -> CutScore:
    """Score a cut (see `symmetric_difference_mm2` and `lattice_score`)."""
    area, gap = symmetric_difference_mm2(contour, material_path)
    return CutScore(area, gap, lattice_score(contour, material_path, lattice))
