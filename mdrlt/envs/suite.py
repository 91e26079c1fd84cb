"""The tensioning MDP as a dm_control suite domain.

`load("contour_a", pinch_mm=(50, 60))` (or, as dm_control spells it, `task_kwargs={...}`)
returns a `control.Environment` whose episode cuts testbed contour A (or one segment of it)
while the agent moves the gripper; the task constructors (`SUITE`, `ALL_TASKS`) take the same
keywords: the fields of `TensionTaskConfig`, `environment_kwargs` and `random`.

MDP (one agent step consumes `points_per_action` trajectory points, Berkeley: 2):
- actions: discrete, 1 mm gripper moves in the sheet plane (stay, +x, -x, +y, -y; without
  "stay" when `stay=False`), or continuous (dx, dy) in [-1, 1] x `move_mm`, or continuous
  target offsets from the grasp point (`offset_mm` around `base_offset_mm`, or around the
  path `base_path_mm` where given, approached at `move_mm` per action); a move that would
  take the gripper beyond `max_gripper_displacement_mm` from its grasp point is ignored.
- observation (cm, so entries are O(1)): `fiducials` (displacements of tracked vertices from
  rest, 3 each), `gripper` (displacement from the grasp point), `cut_error` (last cut's offset
  from its planned rest position), `lookahead` (the next trajectory points relative to the
  blade), `progress` (fraction of the stroke and of the episode's strokes done); with
  `site_obs`, `site` (grasp point and nearest fixed pin relative to the blade, dm).
- reward: dense, minus the deviation area added by each step (trapezoid rule on the cut's
  distance to the ideal contour, mm²), with a terminal correction so the return is exactly
  minus the episode's score: the whole contour's symmetric difference (mm²), or for a segment
  episode the change in it that the segment makes (later segments taken as ideally cut). It is
  computed in `after_step`; `get_reward` and `get_observation` only read state.
  `visualize_reward=True` tints the scissor red in proportion to the step's deviation.
  `reward="final"` is the seed's instead: 0 on every step and minus the score on the last,
  the same return.
- an episode is one segment (`segment=k`, the earlier ones cut first without tension, or
  restored from `mdrlt.branching.PREFIXES` where they were cut before, or, with a
  `prefix_file`, restored from a snapshot of them as some combination cut them) or the whole
  contour (`segment=None`); discount 1.
"""

from __future__ import annotations

import collections
from dataclasses import dataclass, field, replace
from typing import ClassVar

import numpy as np
import shapely
from dm_control.mujoco import engine, wrapper
from dm_control.rl import control
from dm_control.suite import base
from dm_control.utils import containers
from dm_env import specs

from mdrlt.branching import cut_prefix, load_snapshot, restore
from mdrlt.config import Config
from mdrlt.contours import Contour, load_contour, split_segments, testbed_names
from mdrlt.episode import CutPlan, Episode
from mdrlt.errors import MdrltError
from mdrlt.plan import default_pinch, make_plan
from mdrlt.registry import REWARDS
from mdrlt.sim.simulator import CuttingSim

SUITE = containers.TaggedTasks()
#: observation entries are in cm, clipped to +-OBS_CLIP (50 mm)
OBS_CLIP = 5.0
_MOVES = np.array([[0, 0], [1, 0], [-1, 0], [0, 1], [0, -1]], float)


@dataclass(frozen=True)
class TensionTaskConfig:
    """What the agent tensions: the pinch point, fixed pins, segment, and the MDP's shape."""

    pinch_mm: tuple[float, float] | None = None  #: default: the sheet point nearest the contour's centroid
    fixed_pins_mm: tuple[tuple[float, float], ...] = ()
    segment: int | None = None  #: stroke (in cutting order) to learn; None = whole contour
    order: tuple[int, ...] | None = None  #: cutting order; default: the contour's own
    reverse: bool = False
    points_per_action: int = 2
    n_fiducials: int = 12
    lookahead: int = 3
    discrete: bool = True
    stay: bool = True
    move_mm: float = 1.0
    #: continuous actions only: > 0 makes an action the gripper's target offset from its grasp
    #: point, (x, y) in [-1, 1] x offset_mm, approached by at most move_mm per action (a
    #: policy whose mean is 0 holds still; exploration is noise around a held offset)
    offset_mm: float = 0.0
    #: target offsets' axes: the sheet's (x, y), or "blade": (away from the blade along the
    #: blade-to-grasp line, its left normal), so that "pull away from the scissor" is one
    #: action wherever the pinch point is
    offset_frame: str = "sheet"
    #: target offsets only: the offset (mm, sheet plane) that an action of 0 holds, so that a
    #: policy whose mean starts at 0 holds it and learns a residual pull around it (a search
    #: finds it: `mdrlt.search.jobs.best_base_offset`)
    base_offset_mm: tuple[float, float] = (0.0, 0.0)
    #: target offsets only, where given instead of `base_offset_mm`: the offsets (mm, sheet
    #: plane) an action of 0 holds at knots spread evenly over the trajectory points of the
    #: task's strokes, interpolated linearly between them (a search finds them:
    #: `mdrlt.search.jobs.best_base_path`)
    base_path_mm: tuple[tuple[float, float], ...] = ()
    #: observe where the grasp point and the nearest fixed pin are relative to the blade
    #: (`site`): what a policy shared across pinch points and contours needs to see
    site_obs: bool = False
    #: "dense" (minus each step's deviation area, mm²) or "final" (the seed's: minus the
    #: score on the last step, 0 before); both return minus the episode's score
    reward: str = "dense"
    config: Config = field(default_factory=Config)
    #: a segment task only: the pinch points (mm) of the strokes before its segment, each
    #: stroke regrasping at its own (); () holds `pinch_mm` for them too
    prefix_pinches_mm: tuple[tuple[float, float], ...] = ()
    #: a segment task on the nominal sheet only: a snapshot (`branching.save_snapshot`) of
    #: its episode cut up to its segment, by the strokes before it as a combination cut them
    #: (with `prefix_pinches_mm`), restored at every reset instead of cutting them held still
    prefix_file: str = ""
    #: recorded by run directories only where not these (`mdrlt.rundir.record`)
    LATER_FIELDS: ClassVar[dict[str, object]] = {"base_offset_mm": (0.0, 0.0),
                                                 "base_path_mm": (), "reward": "dense",
                                                 "prefix_pinches_mm": (), "prefix_file": ""}


def task_plan(contour: Contour, cfg: TensionTaskConfig, pinch_points=None) -> CutPlan:
    """The cutting plan of `cfg`'s episodes: its pinch point for every stroke, but those of
    its `prefix_pinches_mm` for the strokes before them (or `pinch_points`, one per stroke)."""
    if pinch_points is None and cfg.prefix_pinches_mm:
        n_seg = len(split_segments(contour))
        pinch = cfg.pinch_mm if cfg.pinch_mm is not None else default_pinch(contour)
        pinch_points = [*cfg.prefix_pinches_mm, *[pinch] * (n_seg - len(cfg.prefix_pinches_mm))]
    return make_plan(contour, cfg.pinch_mm, cfg.order, cfg.reverse, cfg.fixed_pins_mm,
                     pinch_points)


def cut_before_segment(episode: Episode, cfg: TensionTaskConfig, stroke: int):
    """Cut a freshly reset `episode` of `cfg` up to `stroke`: restored from its task's
    `prefix_file` where it has one (the nominal sheet only), else held still
    (`branching.cut_prefix`)."""
    if not (cfg.prefix_file and stroke > 0):
        cut_prefix(episode, stroke)
        return
    if episode.config.variation != episode.config.nominal().variation:
        raise MdrltError("a task's prefix_file holds a nominal episode; it cannot start a "
                         "varied one")
    try:
        restore(episode, load_snapshot(cfg.prefix_file))
    except ValueError as e:  # another plan's or stroke's snapshot
        raise MdrltError(f"{cfg.prefix_file}: {e}") from None


class Physics(engine.Physics):
    """dm_control physics of one cutting episode; `step` advances one trajectory point."""

    episode: Episode

    @classmethod
    def for_episode(cls, episode: Episode) -> "Physics":
        physics = cls(wrapper.MjData(episode.sim.data))
        physics._warnings_cause_exception = False  # instability is flagged by the episode
        physics.episode = episode
        return physics

    def step(self, nstep: int = 1):
        """Cut up to `nstep` trajectory points; an action never spans two strokes."""
        stroke = self.episode.stroke
        for _ in range(nstep):
            if self.episode.done or self.episode.stroke != stroke:
                break
            self.episode.step()

    def vertex_positions_mm(self) -> np.ndarray:
        return self.episode.sim.vertex_positions_mm()

    def gripper_displacement_mm(self) -> np.ndarray:
        return self.episode.gripper_displacement_mm()

    def scissor_mm(self) -> np.ndarray:
        return self.episode.sim.data.mocap_pos[self.episode.sim._scissor] * 1000.0

    def cut_progress(self) -> np.ndarray:
        e = self.episode
        n = len(e.trajectory)
        if e.done:
            return np.array([1.0, 1.0])
        return np.array([e.index / len(e.trajectory[e.stroke]), e.stroke / n])


class TensionTask(base.Task):
    """Learn to move the gripper so the scissor's cut follows the contour."""

    def __init__(self, contour: Contour, cfg: TensionTaskConfig, random=None):
        super().__init__(random=random)
        self.contour, self.cfg = contour, cfg
        if cfg.offset_frame not in ("sheet", "blade"):
            raise MdrltError(f"offset_frame {cfg.offset_frame!r}: choose sheet or blade")
        if cfg.reward not in REWARDS:
            raise MdrltError(f"reward {cfg.reward!r}: choose from {', '.join(REWARDS)}")
        if (cfg.prefix_file or cfg.prefix_pinches_mm) and not cfg.segment:
            raise MdrltError("prefix_file and prefix_pinches_mm need a later stroke's task "
                             "(segment > 0)")
        if cfg.prefix_pinches_mm and len(cfg.prefix_pinches_mm) != cfg.segment:
            raise MdrltError(f"prefix_pinches_mm holds {len(cfg.prefix_pinches_mm)} pinch "
                             f"points for the {cfg.segment} strokes before segment "
                             f"{cfg.segment}")
        self.plan = task_plan(contour, cfg)
        n_seg = len(self.plan.order)
        if cfg.segment is not None and not 0 <= cfg.segment < n_seg:
            raise MdrltError(f"segment {cfg.segment} out of range: contour {contour.name} has "
                             f"{n_seg} segments (0..{n_seg - 1})")
        self.first = cfg.segment or 0
        self.last = cfg.segment if cfg.segment is not None else n_seg - 1
        self._episode: Episode | None = None
        self._line = contour.line
        shapely.prepare(self._line)

    # ------------------------------------------------------------------ setup
    def make_physics(self, sim: CuttingSim | None = None) -> Physics:
        return self.bind(Episode(self.contour, self.plan, self.cfg.config, sim=sim))

    def bind(self, episode: Episode) -> Physics:
        """Observe and act on `episode` (also one this task did not create)."""
        self._episode = episode
        self._fiducials = self._pick_fiducials()
        return Physics.for_episode(episode)

    def _pick_fiducials(self) -> np.ndarray:
        e = self._episode
        path = np.vstack(e.strokes[self.first:self.last + 1])
        idx = np.linspace(0, len(path) - 1, self.cfg.n_fiducials).round().astype(int)
        free = np.flatnonzero(e.sim.mesh.vert_body > 0)
        rest = e.sim.mesh.rest_mm[free]
        picked = []
        for p in path[idx]:
            order = np.argsort(np.linalg.norm(rest - p, axis=1))
            picked.append(next(free[j] for j in order if free[j] not in picked))
        return np.array(picked)

    #: (seed, trial) for the next episode's variation; None draws a seed from `self.random`
    next_variation: tuple[int, int] | None = None

    def initialize_episode(self, physics: Physics):
        e = physics.episode
        if self.next_variation is not None:
            (e.seed, e.trial), self.next_variation = self.next_variation, None
        else:
            e.seed, e.trial = int(self.random.randint(2 ** 31 - 1)), 0
        e.reset()
        cut_before_segment(e, self.cfg, self.first)  # earlier segments: held still, or restored
        self._start_score = (e.partial_symmetric_difference_mm2(self.first)
                             if self.cfg.segment is not None else 0.0)
        self._accumulated = self._reward = 0.0
        self._last_dist, self._last_stroke = None, -1
        self._cursor = len(e.cut_log)
        super().initialize_episode(physics)

    # ----------------------------------------------------------------- acting
    def action_spec(self, physics):
        if self.cfg.discrete:
            return specs.DiscreteArray(5 if self.cfg.stay else 4, name="move")
        return specs.BoundedArray((2,), np.float64, -1.0, 1.0, name="move")

    def before_step(self, action, physics: Physics):
        e = physics.episode
        here = e.gripper_displacement_mm()[:2]
        if self.cfg.discrete:
            move = _MOVES[int(action) + (0 if self.cfg.stay else 1)] * self.cfg.move_mm
        elif self.cfg.offset_mm > 0:
            move = self._frame(e) @ np.clip(np.asarray(action, float), -1, 1) \
                * self.cfg.offset_mm + self._base(e) - here
            n = np.linalg.norm(move)
            move *= min(1.0, self.cfg.move_mm / n) if n > 0 else 0.0
        else:
            move = np.clip(np.asarray(action, float), -1, 1) * self.cfg.move_mm
        d = here + move
        if np.linalg.norm(d) <= e.config.cut.max_gripper_displacement_mm + 1e-9:
            e.move_gripper(d)

    def _base(self, e: Episode) -> np.ndarray:
        """The offset (mm) an action of 0 holds now: `base_offset_mm`, or `base_path_mm` at
        the fraction of the task's trajectory points cut so far."""
        if not self.cfg.base_path_mm:
            return np.asarray(self.cfg.base_offset_mm, float)
        sizes = [len(e.trajectory[k]) for k in range(self.first, self.last + 1)]
        done = sum(sizes[:e.stroke - self.first]) + e.index
        at = np.linspace(0.0, 1.0, len(self.cfg.base_path_mm))
        knots = np.asarray(self.cfg.base_path_mm, float)
        p = done / max(sum(sizes) - 1, 1)
        return np.array([np.interp(p, at, knots[:, 0]), np.interp(p, at, knots[:, 1])])

    def _frame(self, e: Episode) -> np.ndarray:
        """Columns: the target offset's axes in the sheet plane (`offset_frame`)."""
        if self.cfg.offset_frame == "sheet" or e.done or e.grasp_point_mm is None:
            return np.eye(2)
        u = e.grasp_point_mm[:2] - e.blade_mm
        u = u / (np.linalg.norm(u) or 1.0)
        return np.column_stack([u, [-u[1], u[0]]])

    # ------------------------------------------------------------- observing
    def get_observation(self, physics: Physics):
        e = physics.episode
        sim = e.sim
        x = sim.vertex_positions_mm()[self._fiducials]
        rest = np.column_stack([sim.mesh.rest_mm[self._fiducials], np.zeros(len(self._fiducials))])
        obs = collections.OrderedDict()
        # a fiducial on a piece that fell free is ~1 m away: clip, so entries stay O(1)
        obs["fiducials"] = np.clip((x - rest) / 10.0, -OBS_CLIP, OBS_CLIP).ravel()
        obs["gripper"] = e.gripper_displacement_mm() / 10.0
        err = getattr(e, "last_step_error_mm", None)
        obs["cut_error"] = (np.zeros(2) if err is None or e.index == 0 else
                            np.clip(err / 10.0, -OBS_CLIP, OBS_CLIP))
        obs["lookahead"] = self._lookahead(e) / 10.0
        obs["progress"] = physics.cut_progress()
        if self.cfg.site_obs:
            obs["site"] = self._site(e)
        return obs

    def _site(self, e: Episode) -> np.ndarray:
        """(grasp point - blade, nearest fixed pin - blade) in dm (sheet-sized: O(1)), and
        whether there is a fixed pin; zeros where there is no grasp point or the cut is over."""
        out = np.zeros(5)
        if e.done:
            return out
        blade = e.blade_mm
        if e.grasp_point_mm is not None:
            out[:2] = (e.grasp_point_mm[:2] - blade) / 100.0
        pins = np.asarray(e.plan.fixed_pins, float).reshape(-1, 2)
        if len(pins):
            near = pins[np.argmin(np.linalg.norm(pins - blade, axis=1))]
            out[2:4], out[4] = (near - blade) / 100.0, 1.0
        return out

    def _lookahead(self, e: Episode) -> np.ndarray:
        out = np.zeros((self.cfg.lookahead, 2))
        if e.done:
            return out.ravel()
        traj = e.trajectory[e.stroke]
        here = traj[e.index]
        ahead = traj[e.index + 1:e.index + 1 + self.cfg.lookahead]
        out[:len(ahead)] = ahead - here
        return out.ravel()

    # -------------------------------------------------------------- rewarding
    def after_step(self, physics: Physics):
        """Score the step just taken (`get_reward` returns it)."""
        e = physics.episode
        total = self._dense_area(e) if self.cfg.reward == "dense" else 0.0
        if self._finished(e):
            final = (e.partial_symmetric_difference_mm2(self.last + 1) - self._start_score
                     if self.cfg.segment is not None else e.result().symmetric_difference_mm2)
            total = final  # the terminal correction: the return is exactly -score
        self._reward = -float(total - self._accumulated)
        self._accumulated = total
        if self.visualize_reward:
            self._show_reward(physics)

    def get_reward(self, physics: Physics) -> float:
        return self._reward

    def _show_reward(self, physics: Physics):
        """Tint the scissor from steel (no deviation) to red (1 mm of deviation or more)."""
        rgba = physics.named.model.mat_rgba
        if not hasattr(self, "_steel"):
            self._steel = rgba["steel"].copy()
        scale = self.cfg.points_per_action * physics.episode.config.cut.step_mm
        f = min(1.0, max(0.0, -self._reward) / scale)
        rgba["steel"] = (1 - f) * self._steel + f * np.array([0.9, 0.1, 0.1, 1.0])

    def _dense_area(self, e: Episode) -> float:
        """Deviation area so far (mm²): trapezoids of the cut's distance to the contour over
        the cuts made since the last reward; a gap or a new stroke restarts the trapezoids."""
        area, step = self._accumulated, e.config.cut.step_mm
        for stroke, m in e.cut_log[self._cursor:]:
            if m is None or stroke != self._last_stroke:
                self._last_dist = None
            if m is not None:
                dist = float(shapely.distance(self._line, shapely.Point(m)))
                if self._last_dist is not None:
                    area += 0.5 * (dist + self._last_dist) * step
                self._last_dist = dist
            self._last_stroke = stroke
        self._cursor = len(e.cut_log)
        return area

    def _finished(self, e: Episode) -> bool:
        return e.done or e.stroke > self.last

    def get_termination(self, physics: Physics):
        if self._finished(physics.episode):
            return 1.0  # discount 1: the return is the undiscounted sum
        return None


def flatten_observation(obs) -> np.ndarray:
    """The observation dict as one float32 vector (in the dict's order)."""
    return np.concatenate([np.asarray(v, np.float32).ravel() for v in obs.values()])


def make_environment(contour: Contour, *, environment_kwargs: dict | None = None, random=None,
                     cfg: TensionTaskConfig | None = None, **fields) -> control.Environment:
    """A dm_control environment for any contour; `fields` of `TensionTaskConfig` replace
    `cfg`'s."""
    cfg = replace(cfg or TensionTaskConfig(), **fields)
    task = TensionTask(contour, cfg, random=random)
    physics = task.make_physics()
    env_kw = dict(environment_kwargs or {})
    env_kw.setdefault("n_sub_steps", cfg.points_per_action)
    env_kw.setdefault("time_limit", float("inf"))
    return control.Environment(physics, task, **env_kw)


def _register(name: str):
    def task(**kwargs):
        return make_environment(load_contour(name), **kwargs)
    task.__name__ = f"contour_{name.lower()}"
    task.__doc__ = f"Tension while cutting testbed contour {name}."
    SUITE.add("testbed", "closed" if load_contour(name).closed else "open")(task)


for _n in testbed_names():
    _register(_n)


@SUITE.add("file")
def contour_file(path: str, **kwargs):
    """Tension while cutting the contour in a JSON or Berkeley .npz file."""
    return make_environment(load_contour(path), **kwargs)


ALL_TASKS = tuple(SUITE.keys())


def load(task_name: str, task_kwargs: dict | None = None, environment_kwargs: dict | None = None,
         visualize_reward: bool = False, **kwargs) -> control.Environment:
    """Load a task by name (`ALL_TASKS`), dm_control style: `task_kwargs` and `kwargs` go to
    its constructor (`random`, `path` for `contour_file`, fields of `TensionTaskConfig`)."""
    if task_name not in SUITE:
        raise MdrltError(f"unknown task {task_name!r}; choose from {', '.join(ALL_TASKS)}")
    env = SUITE[task_name](**{**(task_kwargs or {}), **kwargs},
                           environment_kwargs=environment_kwargs)
    env.task.visualize_reward = visualize_reward
    return env
