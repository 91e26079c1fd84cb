"""A cutting-order search that scales: a beam search over partial orders that branches the
simulated prefix instead of cutting it again.

A plan is a permutation of the segments and one direction for all of them (2·n! plans). For
each direction the beam starts from the settled sheet; a node is a cut prefix (the segments cut
so far, in order) with a snapshot of its simulation. Each node is extended by every segment not
yet cut, simulating just that stroke from the snapshot; children are ranked by
`Episode.partial_symmetric_difference_mm2` (the prefix as cut, the rest taken as ideal) and the
best `width` are kept. Complete orders are scored by the whole episode, exactly as the
exhaustive search scores them: branching is exact (a branched episode equals one run from the
start, bit for bit; tests check it).
"""

from __future__ import annotations

from dataclasses import dataclass
from math import factorial, perm

import mujoco
import numpy as np

from mdrlt.contours import Contour, split_segments
from mdrlt.episode import CutPlan, Episode
from mdrlt.registry import ranking_score

_STATE = mujoco.mjtState.mjSTATE_INTEGRATION
DEFAULT_BEAM_WIDTH = 4  #: prefixes kept per level and direction


@dataclass(frozen=True)
class Snapshot:
    """What an NTB episode is between two strokes: the MuJoCo integration state, the derived
    vertex positions the next cut reads before stepping, the warning counters, the cut sheet
    (`SheetCut`) and the episode's record of what it cut."""

    state: np.ndarray
    xpos: np.ndarray
    warnings: np.ndarray
    warning_info: np.ndarray
    unstable: bool
    stiffness: np.ndarray
    matid: np.ndarray
    intact: np.ndarray
    cut_at: np.ndarray
    clock: int
    stroke: int
    material: tuple[tuple[np.ndarray, ...], ...]
    cut_log: tuple


def _check_branchable(ep: Episode):
    sim = ep.sim
    if sim.arms is not None or ep.plan.fixed_pins or any(
            ep.plan.pinch_for(k) is not None for k in range(len(ep.plan.order))):
        raise ValueError("only NTB episodes with kinematic tools can be branched")
    if ep.index != 0:
        raise ValueError("an episode is branched between strokes")


def snapshot(ep: Episode) -> Snapshot:
    """The state of `ep` (an NTB episode, between strokes), to continue it with another plan
    that shares the strokes cut so far."""
    _check_branchable(ep)
    m, d, cut = ep.sim.model, ep.sim.data, ep.sim.cut
    state = np.empty(mujoco.mj_stateSize(m, _STATE))
    mujoco.mj_getState(m, d, state, _STATE)
    return Snapshot(state, d.flexvert_xpos.copy(), d.warning.number.copy(),
                    d.warning.lastinfo.copy(), bool(ep.sim.unstable), cut._stiff.copy(),
                    m.flex_matid.copy(), cut.intact.copy(), cut.cut_at.copy(), cut.clock,
                    ep.stroke, tuple(tuple(s) for s in ep._material[:ep.stroke]),
                    tuple(ep.cut_log))


def restore(ep: Episode, snap: Snapshot):
    """Put a freshly reset `ep`, whose plan starts with the snapshot's strokes, in the state
    `snapshot` recorded."""
    _check_branchable(ep)
    m, d, cut = ep.sim.model, ep.sim.data, ep.sim.cut
    mujoco.mj_setState(m, d, snap.state, _STATE)
    d.flexvert_xpos[:] = snap.xpos
    d.warning.number[:] = snap.warnings
    d.warning.lastinfo[:] = snap.warning_info
    ep.sim.unstable = snap.unstable
    cut._stiff[:] = snap.stiffness
    m.flex_matid[:] = snap.matid
    cut.intact[:] = snap.intact
    cut.cut_at[:] = snap.cut_at
    cut.clock = snap.clock
    ep.stroke, ep.index, ep._prev = snap.stroke, 0, None
    ep._material[:snap.stroke] = [list(s) for s in snap.material]
    ep.cut_log = list(snap.cut_log)


def beam_strokes(n_segments: int, width: int, rollout: bool = True) -> int:
    """Strokes `beam_search` simulates (both directions): per level k, each of its nodes cuts
    n - k children, and with rollouts completes those whose plan is not known yet."""
    n, total = n_segments, 0
    for k in range(_levels(n, rollout)):
        rollouts = (n - k - (k > 0)) * (n - k - 1) if rollout else 0
        total += min(width, perm(n, k)) * (n - k + rollouts)
    return 2 * total


def _levels(n_segments: int, rollout: bool) -> int:
    """Levels the beam expands: rollouts complete the last child, so they stop one early."""
    return max(n_segments - 1, 1) if rollout else n_segments


def exhaustive_strokes(n_segments: int) -> int:
    return 2 * factorial(n_segments) * n_segments


@dataclass
class SearchStats:
    strokes: int = 0  #: strokes simulated
    points: int = 0  #: trajectory points simulated (one physics step each)


def beam_search(contour: Contour, config, sim, width: int = DEFAULT_BEAM_WIDTH,
                rollout: bool = True, on_stroke=None
                ) -> tuple[list[tuple[CutPlan, float]], SearchStats]:
    """Every complete plan simulated, with its ranking score, and what was simulated.

    A child prefix is ranked by a rollout (`rollout=True`: the rest cut in contour order from
    its snapshot, a whole episode, itself a candidate plan) or by its partial score (the rest
    taken as ideal). `config` must be nominal; `on_stroke()` is called after each stroke."""
    n = len(split_segments(contour))
    scores: dict[CutPlan, float] = {}
    stats = SearchStats()

    def cut(ep: Episode, until: int | None):
        before = len(ep.cut_log)
        while not ep.done and (until is None or ep.stroke < until):
            ep.run(until_stroke=ep.stroke + 1)
            stats.strokes += 1
            if on_stroke:
                on_stroke()
        stats.points += len(ep.cut_log) - before
        return ep.result() if ep.done else None

    def done(ep: Episode, result) -> float:
        scores[ep.plan] = ranking_score(result.symmetric_difference_mm2, result.unstable)
        return scores[ep.plan]

    for reverse in (False, True):
        beam: list[tuple[tuple[int, ...], Snapshot | None]] = [((), None)]
        for level in range(_levels(n, rollout)):
            children = []
            for prefix, snap in beam:
                for seg in (s for s in range(n) if s not in prefix):
                    head = prefix + (seg,)
                    plan = CutPlan(head + tuple(s for s in range(n) if s not in head), reverse)
                    ep = Episode(contour, plan, config, sim=sim)
                    if snap is not None:
                        restore(ep, snap)
                    result = cut(ep, level + 1)
                    if result is not None:
                        done(ep, result)
                        continue
                    child = snapshot(ep)
                    if not rollout:
                        score = ranking_score(ep.partial_symmetric_difference_mm2(level + 1),
                                              ep.sim.unstable)
                    else:
                        score = scores.get(plan)
                        if score is None:
                            score = done(ep, cut(ep, None))
                    children.append((score, head, child))
            children.sort(key=lambda c: c[0])
            beam = [(head, snap) for _, head, snap in children[:width]]
    return list(scores.items()), stats
