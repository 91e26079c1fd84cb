"""Where pinch points may go: MDRLT's local candidates, the neighbour drop, and fixed pins."""

from __future__ import annotations

import numpy as np
import shapely

from mdrlt.contours import Contour
from mdrlt.sim.sheet import SheetMesh


def mesh_neighbours(mesh: SheetMesh) -> set[tuple[int, int]]:
    """Vertex pairs joined by a triangle edge (both orders)."""
    e = mesh.elem
    pairs = np.concatenate([e[:, [0, 1]], e[:, [1, 2]], e[:, [2, 0]]])
    return {(int(a), int(b)) for a, b in pairs} | {(int(b), int(a)) for a, b in pairs}


def drop_neighbours(drawn: list[int], neighbours: set[tuple[int, int]]) -> list[int]:
    """Keep drawn vertices in draw order, dropping each that is a direct mesh neighbour of one
    already kept (B -> C in the seed)."""
    kept: list[int] = []
    for v in drawn:
        if not any((v, k) in neighbours for k in kept):
            kept.append(v)
    return kept


def eligible(contour: Contour, mesh: SheetMesh, exclude=()) -> np.ndarray:
    """Free vertices a pinch can hold: not pinned, not excluded, and more than one mesh spacing
    from the contour (the kerf would cut a vertex on it loose)."""
    spacing = mesh.spacing_mm
    d = shapely.distance(contour.line, shapely.points(mesh.rest_mm))
    ok = (mesh.vert_body > 0) & (d > spacing)
    ok[list(exclude)] = False
    return ok


def local_candidates(contour: Contour, segment_points: np.ndarray, mesh: SheetMesh,
                     d_mm: float, m: int, rng: np.random.Generator, exclude=()):
    """MDRLT local search: vertices within `d_mm` of the segment, M drawn at random (B), their
    direct neighbours dropped (C). Returns (B, C) as vertex indices."""
    seg = shapely.LineString(segment_points) if len(segment_points) > 1 else \
        shapely.Point(segment_points[0])
    near = shapely.distance(seg, shapely.points(mesh.rest_mm)) < d_mm
    pool = np.flatnonzero(near & eligible(contour, mesh, exclude))
    drawn = [int(v) for v in rng.choice(pool, size=min(m, len(pool)), replace=False)]
    return drawn, drop_neighbours(drawn, mesh_neighbours(mesh))


def fixed_pins(contour: Contour, joints: np.ndarray, mesh: SheetMesh,
               offset_mm: float | None = None) -> list[int]:
    """MDRLT-2's fixed pins, one per joint area: the eligible vertex nearest to the point
    `offset_mm` (default two mesh spacings) from the joint along the contour's inward normal
    (into the region the contour cuts out: a closed contour's inside, an open one's left)."""
    spacing = mesh.spacing_mm
    offset = 2.0 * spacing if offset_mm is None else offset_mm
    region = contour.ideal_region()
    ok = np.flatnonzero(eligible(contour, mesh))
    line = contour.line
    pins: list[int] = []
    for j in np.asarray(joints).reshape(-1, 2):
        s = line.project(shapely.Point(j))
        a = np.array(line.interpolate(max(s - 1.0, 0)).coords[0])
        b = np.array(line.interpolate(min(s + 1.0, line.length)).coords[0])
        t = (b - a) / (np.linalg.norm(b - a) or 1.0)
        normal = np.array([-t[1], t[0]])
        if not region.contains(shapely.Point(j + normal * min(offset, 1.0))):
            normal = -normal
        target = j + normal * offset
        free = [v for v in ok if v not in pins]
        pins.append(int(free[np.argmin(np.linalg.norm(mesh.rest_mm[free] - target, axis=1))]))
    return pins


def bound_combinations(scores: list[list[float]], max_combinations: int) -> list[list[int]]:
    """Which candidates of each segment enter the evaluation phase: all, unless the product of
    their counts exceeds `max_combinations`; then the best k of each (lowest local scores) with
    the largest k whose product fits (at least 1 each). Returns kept indices per segment."""
    counts = [len(s) for s in scores]
    if int(np.prod(counts)) <= max_combinations:
        return [list(range(n)) for n in counts]
    k = 1
    while int(np.prod([min(n, k + 1) for n in counts])) <= max_combinations:
        k += 1
    return [sorted(np.argsort(s, kind="stable")[:min(len(s), k)].tolist()) for s in scores]
