"""One cut of a contour: plan -> simulation (with a tensioning controller) -> score.

The same `Episode` serves the baselines, RL training, the search and rendering: callers step it
one trajectory point at a time, optionally moving the gripper before each step.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from mdrlt.config import Config, TrialVariation
from mdrlt.contours import Contour, plan_path, split_segments
from mdrlt.contours.contour import resample_polyline
from mdrlt.scoring import score_cut
from mdrlt.sim import settled
from mdrlt.sim.simulator import CuttingSim


@dataclass(frozen=True)
class CutPlan:
    """How a contour is cut: segment order and direction, fixed pins, a pinch point per stroke.

    pinch_points[k] is the gripper's pinch point (mm) while stroke k is cut, or None for no
    gripper; when it changes between strokes the gripper releases and grasps the next one.
    """

    order: tuple[int, ...]
    reverse: bool
    fixed_pins: tuple[tuple[float, float], ...] = ()
    pinch_points: tuple[tuple[float, float] | None, ...] | None = None

    def pinch_for(self, stroke: int):
        return None if self.pinch_points is None else self.pinch_points[stroke]

    def with_pinch(self, point) -> "CutPlan":
        """The same plan with one gripper pinch point held for every stroke."""
        p = None if point is None else (float(point[0]), float(point[1]))
        return CutPlan(self.order, self.reverse, self.fixed_pins, (p,) * len(self.order))


@dataclass
class EpisodeResult:
    symmetric_difference_mm2: float
    lattice_score: int
    pieces: int
    cut_length_mm: float
    gap_mm: float
    unstable: bool
    material_path: np.ndarray = field(repr=False)  #: (K, 2) mm in contour order, NaN = gap
    tool_tracking_error_mm: dict | None = None  #: {rms, max, points} with arm-driven tools

    def summary(self) -> dict:
        out = dict(symmetric_difference_mm2=round(self.symmetric_difference_mm2, 3),
                   lattice_score=self.lattice_score, pieces=self.pieces,
                   cut_length_mm=round(self.cut_length_mm, 3), gap_mm=round(self.gap_mm, 3),
                   unstable=self.unstable)
        if self.tool_tracking_error_mm is not None:
            out["tool_tracking_error_mm"] = {k: round(v, 4) for k, v in
                                             self.tool_tracking_error_mm.items() if k != "points"}
        return out


def _smooth_noise(rng: np.random.Generator, n: int, std: float, corr_pts: int = 15):
    """Zero-mean noise of standard deviation `std`, correlated over about `corr_pts` points."""
    if std <= 0 or n == 0:
        return np.zeros(n)
    white = rng.standard_normal(n + 2 * corr_pts)
    kernel = np.hanning(2 * corr_pts + 1)
    kernel /= np.sqrt((kernel ** 2).sum())
    return std * np.convolve(white, kernel, mode="valid")[:n]


def _with_lateral_noise(points: np.ndarray, offset: np.ndarray) -> np.ndarray:
    d = np.gradient(points, axis=0)
    nrm = np.linalg.norm(d, axis=1, keepdims=True)
    normal = np.column_stack([-d[:, 1], d[:, 0]]) / np.where(nrm > 0, nrm, 1.0)
    return points + normal * offset[:, None]


class Episode:
    """Cutting one contour under one plan; `trial` and `seed` pick the per-trial variation."""

    def __init__(self, contour: Contour, plan: CutPlan, config: Config | None = None,
                 seed: int = 0, trial: int = 0, sim: CuttingSim | None = None):
        self.contour, self.plan = contour, plan
        self.config = config or (sim.config if sim else Config())
        self.sim = sim or CuttingSim(self.config)
        self.seed, self.trial = seed, trial
        self.segments = split_segments(contour)
        strokes = plan_path(self.segments, plan.order, plan.reverse)
        self.strokes = [resample_polyline(s, self.config.cut.step_mm) for s in strokes]
        self.reset()

    # ---------------------------------------------------------------- stepping
    def reset(self):
        """Fresh sheet with this trial's material, pins placed, gripper closed, settled (the
        settled state comes from `mdrlt.sim.settled.CACHE` when this set-up was settled before)."""
        v: TrialVariation = self.config.variation
        rng = np.random.default_rng([self.seed, self.trial])
        young = max(0.2, 1.0 + v.young_rel_std * rng.standard_normal())
        mass = max(0.2, 1.0 + v.mass_rel_std * rng.standard_normal())
        self.trajectory = [_with_lateral_noise(s, _smooth_noise(rng, len(s), v.trajectory_noise_mm))
                           for s in self.strokes]
        self.sim.reset(young_scale=young, mass_scale=mass)
        for p in self.plan.fixed_pins:
            self.sim.pin(p)
        self._grasp(self.plan.pinch_for(0))
        #: what the settled sheet is made of (`mdrlt.sim.settled.setup_key`)
        self.setup_key = settled.setup_key(young, mass, self.plan.fixed_pins,
                                           self.plan.pinch_for(0))
        settled.settle(self.sim, self.setup_key)
        self.stroke, self.index = 0, 0
        self._material = [[] for _ in self.strokes]
        self._prev = None
        self.cut_log: list[tuple[int, np.ndarray | None]] = []  #: (stroke, rest cut or None)

    @property
    def last_cut_mm(self):
        """Rest position (mm) of the most recent cut in this stroke, or None."""
        return self._prev

    def _grasp(self, point):
        if point is None:
            self.sim.release()
            self.grasp_point_mm = None
        else:
            self.sim.grasp(point)
            self.grasp_point_mm = self.sim.pins.target(self.sim.gripper_slot) * 1000.0

    @property
    def done(self) -> bool:
        return self.stroke >= len(self.trajectory)

    @property
    def blade_mm(self) -> np.ndarray:
        """The scissor's next trajectory point (mm)."""
        return self.trajectory[self.stroke][self.index]

    def move_gripper(self, displacement_mm):
        """Move the gripper to its grasp point plus `displacement_mm` (x, y[, z]), clipped to
        the maximum displacement."""
        if self.grasp_point_mm is None:
            return
        d = np.zeros(3)
        d[:len(displacement_mm)] = displacement_mm
        cap = self.config.cut.max_gripper_displacement_mm
        n = np.linalg.norm(d)
        if n > cap:
            d *= cap / n
        self.sim.move_gripper(self.grasp_point_mm + d)

    def gripper_displacement_mm(self) -> np.ndarray:
        if self.grasp_point_mm is None:
            return np.zeros(3)
        return self.sim.pins.target(self.sim.gripper_slot) * 1000.0 - self.grasp_point_mm

    def step(self):
        """Cut at the next trajectory point and advance the physics."""
        if self.done:
            raise RuntimeError("the episode is over")
        mat = self.sim.cut_at(self.blade_mm, self._prev)
        self._prev = mat
        self._material[self.stroke].append(np.full(2, np.nan) if mat is None else mat)
        self.cut_log.append((self.stroke, mat))
        self.last_step_error_mm = (None if mat is None else
                                   mat - self.strokes[self.stroke][self.index])
        self.sim.step(self.config.cut.steps_per_point)
        self.index += 1
        if self.index >= len(self.trajectory[self.stroke]):
            self._next_stroke()

    def _next_stroke(self):
        self.stroke, self.index, self._prev = self.stroke + 1, 0, None
        self.sim.lift_scissor()
        if self.done:
            return
        nxt, cur = self.plan.pinch_for(self.stroke), self.plan.pinch_for(self.stroke - 1)
        if nxt != cur:
            self._travel()
            self._grasp(nxt)

    def _travel(self):
        """Between two pinch points: the sheet hangs unheld (bar fixed pins) for the cut
        config's `regrasp_s` while the gripper travels (kinematic tools; arms take their own)."""
        dt = self.sim.model.opt.timestep
        n = int(round(self.config.cut.regrasp_s / dt))
        if n and self.grasp_point_mm is not None and not self.sim.arms:
            self._grasp(None)
            self.sim.step(n)

    def run(self, controller=None, until_stroke: int | None = None) -> "EpisodeResult | None":
        """Cut to the end (or up to stroke `until_stroke`, then return None);
        `controller(episode)` returns a gripper displacement (mm) or None."""
        while not self.done and (until_stroke is None or self.stroke < until_stroke):
            if controller is not None:
                d = controller(self)
                if d is not None:
                    self.move_gripper(d)
            self.step()
        return self.result() if self.done else None

    # ----------------------------------------------------------------- results
    def material_path(self, cut_strokes: int | None = None) -> np.ndarray:
        """The actual cut in rest coordinates, strokes put back in contour order (NaN = gap);
        strokes from `cut_strokes` on (in cutting order) are taken as planned."""
        by_segment = {}
        for k, seg in enumerate(self.plan.order):
            done = cut_strokes is None or k < cut_strokes
            pts = self.stroke_material(k) if done else self.strokes[k]
            by_segment[seg] = pts[::-1] if self.plan.reverse else pts
        parts = [by_segment[i] for i in sorted(by_segment)]
        return np.vstack(parts) if parts else np.zeros((0, 2))

    def stroke_material(self, stroke: int) -> np.ndarray:
        """(K, 2) rest positions (mm) cut so far in a stroke, NaN where nothing was cut."""
        return np.array(self._material[stroke]).reshape(-1, 2)

    def partial_symmetric_difference_mm2(self, cut_strokes: int) -> float:
        """The symmetric difference (mm²) if the first `cut_strokes` strokes are as cut and the
        rest were cut ideally: a stroke's share of the score is the change it makes."""
        from mdrlt.scoring import symmetric_difference_mm2
        return symmetric_difference_mm2(self.contour, self.material_path(cut_strokes))[0]

    def result(self) -> EpisodeResult:
        path = self.material_path()
        if self.sim.unstable or not np.isfinite(self.sim.data.qpos).all():
            self.sim.unstable = True
        s = score_cut(self.contour, path, lattice=self.config.sheet.vertices)
        ok = np.isfinite(path).all(axis=1)
        steps = np.linalg.norm(np.diff(path, axis=0), axis=1)
        length = float(np.nansum(np.where(ok[1:] & ok[:-1], steps, np.nan))) if len(path) > 1 else 0.0
        track = self.sim.tool_tracking_error_mm() if self.config.sim.tools == "arm" else None
        return EpisodeResult(s.symmetric_difference_mm2, s.lattice_score, self.sim.pieces(),
                             length, s.gap_mm, self.sim.unstable, path, track)
