"""Episodes continued from a snapshot taken between strokes, instead of cut again from the start.

Two users: the order search branches a cut prefix into every plan that shares it, and
`cut_prefix` keeps the strokes a segment episode cuts before its own (held still, the same in
every episode of a training run) in a process-wide LRU (`PREFIXES`), so that a later stroke's
episode costs what its own stroke costs.

A snapshot holds what an episode is between two strokes: the MuJoCo integration state, the
vertex positions the next cut reads before stepping, the warning counters, the cut sheet
(`SheetCut`), what the gripper holds (its vertex, patch and target: a regrasp between strokes
changes model fields, which restoring sets again by closing on the same vertex) and the
episode's record of what it cut. Restoring it into an episode freshly reset with the same
set-up (fixed pins and pinch points so far) continues exactly as the episode it was taken
from, bit for bit (tests check it). The tools must be kinematic (arms keep controller state
in Python), and a regrasp needs kinematic pinch holds.
"""

from __future__ import annotations

import functools
import hashlib
import os
import pickle
import tempfile
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from mdrlt.episode import Episode
from mdrlt.errors import MdrltError
from mdrlt.sim import settled
from mdrlt.sim.settled import StateCache

#: prefixes cut so far, per set-up (`cut_prefix`); `maxsize=0` switches the cache off
PREFIXES = StateCache(maxsize=32)


@dataclass(frozen=True)
class Snapshot:
    """An episode between two strokes (see the module docstring)."""

    sim: settled.SimState  #: integration state, warning counters, instability
    xpos: np.ndarray
    stiffness: np.ndarray
    matid: np.ndarray
    intact: np.ndarray
    cut_at: np.ndarray
    clock: int
    stroke: int
    material: tuple[tuple[np.ndarray, ...], ...]
    cut_log: tuple
    last_step_error: np.ndarray | None
    grip: tuple | None  #: the gripper slot's vertex, patch offsets and target (`PinchSlots.grip`)
    grasp_point_mm: np.ndarray | None  #: where the episode's gripper grasped (mm)
    setup: tuple  #: fixed pins and the pinch point of every stroke cut so far (and the next)


def _setup(ep: Episode, stroke: int) -> tuple:
    return ep.plan.fixed_pins, tuple(ep.plan.pinch_for(k) for k in range(stroke + 1))


def _not_branchable(ep: Episode, stroke: int) -> str | None:
    """Why `ep` cannot be branched at `stroke` (None: it can)."""
    if ep.sim.arms is not None:
        return "episodes with arm-driven tools cannot be branched"
    if len(set(_setup(ep, stroke)[1])) > 1 and ep.sim.config.sim.pinch != "kinematic":
        return f"an episode whose pinch point changes before stroke {stroke} cannot be " \
            f"branched there with {ep.sim.config.sim.pinch!r} pinch holds"
    if ep.index != 0:
        return "an episode is branched between strokes"
    return None


def _check_branchable(ep: Episode, stroke: int):
    if (why := _not_branchable(ep, stroke)) is not None:
        raise ValueError(why)


def snapshot(ep: Episode) -> Snapshot:
    """The state of `ep` (between strokes), to continue it, or another episode whose plan
    shares the strokes cut so far, from there."""
    _check_branchable(ep, ep.stroke)
    sim = ep.sim
    cut = sim.cut
    err = getattr(ep, "last_step_error_mm", None)
    grasp = None if ep.grasp_point_mm is None else ep.grasp_point_mm.copy()
    return Snapshot(settled.capture(sim), sim.data.flexvert_xpos.copy(), cut._stiff.copy(),
                    sim.model.flex_matid.copy(), cut.intact.copy(), cut.cut_at.copy(), cut.clock,
                    ep.stroke, tuple(tuple(s) for s in ep._material[:ep.stroke]),
                    tuple(ep.cut_log), None if err is None else err.copy(),
                    sim.pins.grip(sim.gripper_slot), grasp, _setup(ep, ep.stroke))


def restore(ep: Episode, snap: Snapshot):
    """Put a freshly reset `ep`, whose plan starts with the snapshot's strokes and set-up, in
    the state `snapshot` recorded."""
    _check_branchable(ep, snap.stroke)
    if _setup(ep, snap.stroke) != snap.setup:
        raise ValueError("the episode's pins or pinch points differ from the snapshot's")
    sim, cut = ep.sim, ep.sim.cut
    if snap.grip is None:
        sim.release()
    else:  # closing on another vertex (a regrasp) sets the model's fields as it did
        sim.pins.hold_as(sim.gripper_slot, snap.grip)
    settled.restore(sim, snap.sim)
    sim.data.flexvert_xpos[:] = snap.xpos
    cut._stiff[:] = snap.stiffness
    sim.model.flex_matid[:] = snap.matid
    cut.intact[:] = snap.intact
    cut.cut_at[:] = snap.cut_at
    cut.clock = snap.clock
    ep.grasp_point_mm = None if snap.grasp_point_mm is None else snap.grasp_point_mm.copy()
    ep.stroke, ep.index, ep._prev = snap.stroke, 0, None
    ep._material[:snap.stroke] = [list(s) for s in snap.material]
    ep.cut_log = list(snap.cut_log)
    ep.last_step_error_mm = None if snap.last_step_error is None else snap.last_step_error.copy()


def save_snapshot(snap: Snapshot, path) -> Path:
    """Write `snap` to `path` atomically (pickle; a run directory's own file)."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(dir=path.parent, suffix=".tmp")
    with os.fdopen(fd, "wb") as f:
        pickle.dump(snap, f, protocol=pickle.HIGHEST_PROTOCOL)
    os.replace(tmp, path)
    return path


def load_snapshot(path) -> Snapshot:
    """The snapshot `save_snapshot` wrote to `path` (read once per process while the file
    stays the same); MdrltError where there is none."""
    try:
        st = os.stat(path)
        snap = _load_snapshot(str(path), st.st_mtime_ns, st.st_size)
    except (OSError, EOFError, pickle.UnpicklingError, AttributeError, ImportError) as e:
        raise MdrltError(f"{path}: no readable episode snapshot ({type(e).__name__})") from None
    if not isinstance(snap, Snapshot):
        raise MdrltError(f"{path}: holds no episode snapshot")
    return snap


@functools.lru_cache(maxsize=8)
def _load_snapshot(path: str, mtime_ns: int, size: int) -> Snapshot:
    with open(path, "rb") as f:
        return pickle.load(f)


def _prefix_key(ep: Episode, until: int) -> tuple:
    """What the strokes before `until` of a freshly reset `ep` are made of."""
    h = hashlib.blake2b(digest_size=16)
    h.update(np.ascontiguousarray(ep.contour.points, float).tobytes())
    for k in range(until):
        h.update(np.ascontiguousarray(ep.trajectory[k], float).tobytes())
    return (ep.sim.config, ep.config, ep.plan, until, ep.setup_key, h.hexdigest())


def cut_prefix(ep: Episode, until: int, cache: StateCache | None = None) -> bool:
    """Cut a freshly reset `ep` up to stroke `until`, the gripper held still (exactly as
    `ep.run(until_stroke=until)`), from `cache` (default `PREFIXES`) where the same prefix
    was cut before; returns True on a hit. Set-ups that cannot be branched are cut."""
    cache = PREFIXES if cache is None else cache
    if until <= 0:  # nothing before the first stroke (a whole-contour episode)
        return False
    fresh = ep.stroke == 0 and ep.index == 0 and not ep.cut_log and \
        not ep.gripper_displacement_mm().any()
    if until >= len(ep.trajectory) or cache.maxsize <= 0 or not fresh or \
            _not_branchable(ep, until) is not None:
        ep.run(until_stroke=until)
        return False
    key = _prefix_key(ep, until)
    snap = cache.get(key)
    if snap is not None:
        restore(ep, snap)
        return True
    ep.run(until_stroke=until)
    cache.put(key, snapshot(ep))
    return False
