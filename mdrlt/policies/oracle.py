"""What tension can gain: open-loop gripper offsets searched with the simulator as an oracle.

An `OffsetSchedule` holds one constant gripper offset per stroke, each ramped in linearly over
the stroke's first `ramp_points` trajectory points (from the previous stroke's offset while the
gripper keeps its pinch point, from zero after a new grasp). `best_constant_offset` tries one
offset for the whole cut on a grid; `best_stroke_offsets` then improves it stroke by stroke
(coordinate search). Both search on the nominal sheet: they know the sheet a policy would only
observe, so their scores bound what a tensioning policy at the same pinch point can reach.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from mdrlt.config import Config
from mdrlt.contours import Contour
from mdrlt.episode import CutPlan, Episode
from mdrlt.registry import ranking_score
from mdrlt.sim.simulator import CuttingSim


@dataclass(frozen=True)
class OffsetSchedule:
    """Controller: per-stroke constant offsets (mm, sheet plane) of the gripper."""

    offsets: tuple[tuple[float, float], ...]
    ramp_points: int = 20

    def offset(self, stroke: int) -> np.ndarray:
        return np.asarray(self.offsets[min(stroke, len(self.offsets) - 1)], float)

    def __call__(self, episode: Episode):
        if episode.grasp_point_mm is None:
            return None
        k = episode.stroke
        same_grasp = k > 0 and episode.plan.pinch_for(k) == episode.plan.pinch_for(k - 1)
        start = self.offset(k - 1) if same_grasp else np.zeros(2)
        a = min(1.0, (episode.index + 1) / max(self.ramp_points, 1))
        return start + a * (self.offset(k) - start)


def offset_grid(radius_mm: float = 8.0, n: int = 5) -> list[tuple[float, float]]:
    """n x n offsets spanning +-radius_mm (holding still, (0, 0), included for odd n)."""
    v = np.linspace(-radius_mm, radius_mm, n)
    return [(float(x), float(y)) for x in v for y in v]


def score(contour: Contour, plan: CutPlan, controller, config: Config, sim: CuttingSim) -> float:
    r = Episode(contour, plan, config, sim=sim).run(controller)
    return ranking_score(r.symmetric_difference_mm2, r.unstable)


def best_constant_offset(contour: Contour, plan: CutPlan, config: Config, grid, sim: CuttingSim,
                         ramp_points: int = 20):
    """The grid offset held for the whole cut that scores best; returns
    (offset, {offset: score})."""
    n = len(plan.order)
    table = {o: score(contour, plan, OffsetSchedule((o,) * n, ramp_points), config, sim)
             for o in grid}
    return min(table, key=table.get), table


def best_stroke_offsets(contour: Contour, plan: CutPlan, config: Config, grid, sim: CuttingSim,
                        start: tuple[float, float] = (0.0, 0.0), ramp_points: int = 20,
                        passes: int = 1):
    """Coordinate search over per-stroke offsets from `start` on every stroke; returns
    (offsets, score, episodes run)."""
    best = [tuple(start)] * len(plan.order)
    best_score = score(contour, plan, OffsetSchedule(tuple(best), ramp_points), config, sim)
    runs = 1
    for _ in range(passes):
        for k in range(len(best)):
            for o in grid:
                if o == best[k]:
                    continue
                trial = best[:k] + [o] + best[k + 1:]
                s = score(contour, plan, OffsetSchedule(tuple(trial), ramp_points), config, sim)
                runs += 1
                if s < best_score:
                    best, best_score = trial, s
    return tuple(best), best_score, runs
