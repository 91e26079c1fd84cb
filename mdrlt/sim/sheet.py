"""The gauze flex: rest geometry and topology (`SheetMesh`) and run-time cutting (`SheetCut`).

A cut removes a triangle by zeroing its 21 stiffness numbers in `model.flex_stiffness` (the
membrane then exerts no force through it) and giving it a fully transparent material, so it
vanishes from rendering. This matches removing the element and recompiling to 1e-14 m
(DESIGN-NOTES §3, checked by tests/test_sim.py) at ~4 µs per cut instead of 15–60 ms.
"""

from __future__ import annotations

from dataclasses import dataclass

import mujoco
import numpy as np
import shapely
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import connected_components

#: numbers per element in model.flex_stiffness for a 2-D flex (symmetric 6 x 6 block)
STIFFNESS_BLOCK = 21
#: the engine skips a flex whose first stiffness number is 0, so element 0 is "cut" to this scale
_ELEMENT0_RESIDUAL = 1e-12


@dataclass(frozen=True)
class SheetMesh:
    """Rest geometry and topology of the gauze flex of one compiled model (positions in mm)."""

    flex_id: int
    vert_adr: int
    grid: tuple[int, int]
    elem: np.ndarray  #: (E, 3) vertex indices (local to the flex)
    rest_mm: np.ndarray  #: (V, 2) rest positions in the sheet plane
    vert_body: np.ndarray  #: (V,) body id of each vertex (0: pinned to the world)
    vert_jnt: np.ndarray  #: (V,) first of the vertex's 3 slide joints (-1: pinned)
    stiff_adr: int
    tree: shapely.STRtree  #: rest triangles, for the kerf query

    @staticmethod
    def from_model(model: mujoco.MjModel, grid: tuple[int, int]) -> "SheetMesh":
        f = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_FLEX, "gauze")
        if model.flex_dim[f] != 2:
            raise ValueError("the gauze flex must be 2-D")
        vadr, nv = int(model.flex_vertadr[f]), int(model.flex_vertnum[f])
        ne = int(model.flex_elemnum[f])
        elem = model.flex_elem[model.flex_elemdataadr[f]:][: 3 * ne].reshape(ne, 3).copy()
        data = mujoco.MjData(model)
        mujoco.mj_kinematics(model, data)
        mujoco.mj_flex(model, data)
        rest = data.flexvert_xpos[vadr:vadr + nv, :2] * 1000.0
        body = model.flex_vertbodyid[vadr:vadr + nv].copy()
        jnt = np.where(body > 0, model.body_jntadr[body], -1)
        for v in np.flatnonzero(body > 0)[:1]:  # the flexcomp grid gives x, y, z slides in order
            axes = model.jnt_axis[jnt[v]:jnt[v] + 3]
            if model.body_jntnum[body[v]] != 3 or not np.allclose(axes, np.eye(3)):
                raise ValueError("expected three slide joints along x, y, z per vertex")
        for a in (elem, rest, body, jnt):
            a.setflags(write=False)
        return SheetMesh(f, vadr, grid, elem, rest, body, jnt, int(model.flex_stiffnessadr[f]),
                         shapely.STRtree(shapely.polygons(rest[elem])))

    @property
    def n_vert(self) -> int:
        return len(self.rest_mm)

    @property
    def n_elem(self) -> int:
        return len(self.elem)

    @property
    def spacing_mm(self) -> float:
        """The smaller grid step (mm): `SheetConfig.spacing_mm` of the sheet this mesh is."""
        extent = self.rest_mm.max(axis=0) - self.rest_mm.min(axis=0)
        return float(min(extent / (np.asarray(self.grid) - 1)))

    def nearest_vertex(self, point_mm, free_only: bool = False, exclude=()) -> int:
        """Index of the vertex whose rest position is nearest to `point_mm` (not pinned to the
        world if `free_only`, and not one of `exclude`)."""
        d = np.linalg.norm(self.rest_mm - np.asarray(point_mm, float)[:2], axis=1)
        if free_only:
            d = np.where(self.vert_body > 0, d, np.inf)
        d[np.asarray(exclude, int)] = np.inf
        return int(np.argmin(d))


class SheetCut:
    """Which triangles are cut, and the blade's lookup of the material under it."""

    def __init__(self, model: mujoco.MjModel, mesh: SheetMesh, recent_steps: int):
        self.model, self.mesh, self.recent_steps = model, mesh, recent_steps
        lo = mesh.stiff_adr
        self._stiff = model.flex_stiffness[lo:lo + STIFFNESS_BLOCK * mesh.n_elem].reshape(
            mesh.n_elem, STIFFNESS_BLOCK)
        self._stiff0 = self._stiff.copy()
        self._matid0 = model.flex_matid.copy()
        self._cut_mat = model.material("cut").id
        self._elem_t = np.ascontiguousarray(mesh.elem.T)  #: (3, E) corner vertex indices
        self.reset()

    def reset(self, stiffness_scale: float = 1.0):
        self._stiff[:] = self._stiff0 * stiffness_scale
        self.model.flex_matid[:] = self._matid0
        self.intact = np.ones(self.mesh.n_elem, bool)
        self.cut_at = np.full(self.mesh.n_elem, -(10 ** 9))
        self.clock = 0

    def remove(self, elems: np.ndarray):
        """Cut these triangles out of the sheet (physics and rendering)."""
        elems = elems[self.intact[elems]]
        if not len(elems):
            return
        self.intact[elems] = False
        self.cut_at[elems] = self.clock
        self._stiff[elems] = 0.0
        if self.intact.size and not self.intact[0] and 0 in elems:
            self._stiff[0] = self._stiff0[0] * _ELEMENT0_RESIDUAL
        self.model.flex_matid[elems] = self._cut_mat

    def material_under(self, xpos_m: np.ndarray, blade_m: np.ndarray, reach_m: float,
                       capture_m: float = 0.0):
        """The rest position (mm) of the top-most sheet material under the blade, or None.

        xpos_m: (V, 3) current vertex positions. Intact triangles and those cut in the last
        `recent_steps` steps count (the kerf removes material just ahead of the blade). Where
        no triangle lies under the tip in plan view (a flap hanging edge-on), the blade catches
        the nearest triangle edge within `capture_m`.
        """
        ok = self.intact | (self.cut_at >= self.clock - self.recent_steps)
        # plan-view corners as contiguous (3, E) rows: one 1-D gather per axis
        xs, ys = xpos_m[:, 0].take(self._elem_t), xpos_m[:, 1].take(self._elem_t)
        x0, y0 = xs[0], ys[0]
        v0x, v0y, v1x, v1y = xs[1] - x0, ys[1] - y0, xs[2] - x0, ys[2] - y0
        v2x, v2y = blade_m[0] - x0, blade_m[1] - y0
        den = v0x * v1y - v1x * v0y
        with np.errstate(divide="ignore", invalid="ignore"):
            l1 = (v2x * v1y - v1x * v2y) / den
            l2 = (v0x * v2y - v2x * v0y) / den
        l0 = 1.0 - l1 - l2
        eps = 1e-9
        inside = ok & (np.abs(den) > 1e-14) & (l0 >= -eps) & (l1 >= -eps) & (l2 >= -eps)
        if inside.any():
            idx = np.flatnonzero(inside)
            lam = np.column_stack([l0[idx], l1[idx], l2[idx]])
        elif capture_m > 0:
            idx, lam = self._edge_capture(xpos_m, blade_m, ok, capture_m)
        else:
            return None
        if not len(idx):
            return None
        pts = xpos_m[self.mesh.elem[idx]]  # (n, 3 vertices, 3)
        z = np.einsum("nk,nk->n", lam, pts[:, :, 2])
        keep = z >= blade_m[2] - reach_m
        if not keep.any():
            return None
        k = np.flatnonzero(keep)[np.argmax(z[keep])]
        return lam[k] @ self.mesh.rest_mm[self.mesh.elem[idx[k]]]

    def _edge_capture(self, xpos_m, blade_m, ok, capture_m):
        """Triangles with an edge within `capture_m` of the blade (plan view), and the
        barycentric coordinates of each one's nearest edge point."""
        near = np.flatnonzero(ok & (np.linalg.norm(
            xpos_m[self.mesh.elem, :2] - blade_m[:2], axis=2).min(axis=1) < capture_m + 0.02))
        if not len(near):
            return near, np.zeros((0, 3))
        tri = xpos_m[self.mesh.elem[near], :2]  # (n, 3, 2)
        best_d = np.full(len(near), np.inf)
        lam = np.zeros((len(near), 3))
        for i, j in ((0, 1), (1, 2), (2, 0)):
            a, e = tri[:, i], tri[:, j] - tri[:, i]
            ee = np.einsum("nk,nk->n", e, e)
            t = np.clip(np.einsum("nk,nk->n", blade_m[:2] - a, e) / np.where(ee > 0, ee, 1), 0, 1)
            d = np.linalg.norm(a + e * t[:, None] - blade_m[:2], axis=1)
            better = d < best_d
            best_d[better] = d[better]
            lam[better] = 0.0
            lam[better, i] = 1 - t[better]
            lam[better, j] = t[better]
        hit = best_d <= capture_m
        return near[hit], lam[hit]

    def cut_along(self, a_mm, b_mm, half_kerf_mm: float):
        """Remove every triangle within half the kerf of the rest-space segment a-b."""
        geom = shapely.points(b_mm) if a_mm is None else shapely.linestrings([a_mm, b_mm])
        hits = self.mesh.tree.query(geom, predicate="dwithin", distance=half_kerf_mm)
        self.remove(np.asarray(hits, dtype=int))

    def pieces(self) -> int:
        """Connected pieces of intact triangles (sharing a vertex joins them)."""
        labels = self.piece_labels()
        return int(len(np.unique(labels[labels >= 0])))

    def piece_labels(self) -> np.ndarray:
        """Per-vertex piece label (-1 for vertices with no intact triangle)."""
        e = self.mesh.elem[self.intact]
        n = self.mesh.n_vert
        rows = np.concatenate([e[:, 0], e[:, 1]])
        cols = np.concatenate([e[:, 1], e[:, 2]])
        g = coo_matrix((np.ones(len(rows)), (rows, cols)), shape=(n, n))
        _, labels = connected_components(g, directed=False)
        used = np.zeros(n, bool)
        used[np.unique(e)] = True
        return np.where(used, labels, -1)
