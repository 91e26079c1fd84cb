"""The non-learning baselines' controllers and pinch-point candidates (Berkeley, ICRA 2017)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import shapely

from mdrlt.contours import Contour
from mdrlt.sim.sheet import SheetMesh


def hold_still(episode) -> None:
    """SFP: the gripper holds its pinch point and never pulls."""
    return None


@dataclass
class AnalyticTension:
    """STP: pull perpendicular to the cut direction, on the gripper's side, by `gain` mm per mm
    of tracking error (distance of the last cut, in material coordinates, from the ideal
    contour), capped by the episode's maximum displacement."""

    gain: float = 0.3  #: measured best of 0, 0.3, 1, 3 (scripts/stp_gain.py)

    def __call__(self, episode):
        if episode.grasp_point_mm is None or episode.last_cut_mm is None:
            return None
        error = shapely.distance(episode.contour.line, shapely.Point(episode.last_cut_mm))
        traj = episode.trajectory[episode.stroke]
        i = min(episode.index, len(traj) - 1)
        tangent = traj[min(i + 1, len(traj) - 1)] - traj[max(i - 1, 0)]
        n = np.array([-tangent[1], tangent[0]])
        norm = np.linalg.norm(n)
        if norm == 0:
            return None
        n /= norm
        if np.dot(episode.grasp_point_mm[:2] - traj[i], n) < 0:
            n = -n
        return self.gain * float(error) * n


def sample_pinch_candidates(contour: Contour, mesh: SheetMesh, n: int,
                            rng: np.random.Generator, clearance_mm: float | None = None):
    """Up to n distinct free vertices (rest positions, mm) at least `clearance_mm` from the
    contour (default: two mesh spacings, like Berkeley's 5 x 5 dilation)."""
    rest = mesh.rest_mm
    if clearance_mm is None:
        clearance_mm = 2.0 * mesh.spacing_mm
    d = shapely.distance(contour.line, shapely.points(rest))
    ok = np.flatnonzero((mesh.vert_body > 0) & (d >= clearance_mm))
    pick = rng.choice(ok, size=min(n, len(ok)), replace=False)
    return [tuple(map(float, rest[v])) for v in sorted(pick)]
