"""A cutting-order search that scales: a beam search over partial orders that branches the
simulated prefix instead of cutting it again, then a local search around the best plan.

A plan is a permutation of the segments and one direction for all of them (2·n! plans). For
each direction the beam starts from the settled sheet; a node is a cut prefix (the segments cut
so far, in order) with a snapshot of its simulation. Each node is extended by every segment not
yet cut, simulating just that stroke from the snapshot; a child is ranked by a rollout (the
rest cut in contour order from its snapshot: a whole plan, scored and kept) or, cheaper and
measurably worse, by `Episode.partial_symmetric_difference_mm2` (the rest taken as ideal), and
the best `width` are kept. Then a hill climb moves or swaps segments of the best plan, re-cutting
each neighbour only from the first stroke it changes. Every plan is scored by its whole
episode, exactly as the exhaustive search scores it: branching is exact (a branched episode
equals one run from the start, bit for bit; tests check it).
"""

from __future__ import annotations

from dataclasses import dataclass
from math import factorial, perm

from mdrlt.branching import Snapshot, restore, snapshot
from mdrlt.contours import Contour, split_segments
from mdrlt.episode import CutPlan, Episode
from mdrlt.registry import ranking_score

DEFAULT_BEAM_WIDTH = 8  #: prefixes kept per level and direction
DEFAULT_POLISH = 3  #: hill-climbing passes at most


def beam_strokes(n_segments: int, width: int, rollout: bool = True,
                 polish: int = DEFAULT_POLISH) -> int:
    """Strokes `beam_search` simulates at most (exactly without `polish`): per level k, each
    of its nodes cuts n - k children, and with rollouts completes those whose plan is not known
    yet; each polishing pass re-cuts the best plan's prefix and its neighbours' changed tails."""
    n, total = n_segments, 0
    for k in range(_levels(n, rollout)):
        rollouts = (n - k - (k > 0)) * (n - k - 1) if rollout else 0
        total += min(width, perm(n, k)) * (n - k + rollouts)
    ident = tuple(range(n))
    per_pass = max(n - 2, 0) + sum(n - _first_change(o, ident) for o in _neighbours(ident))
    return 2 * total + polish * per_pass


def _levels(n_segments: int, rollout: bool) -> int:
    """Levels the beam expands: rollouts complete the last child, so they stop one early."""
    return max(n_segments - 1, 1) if rollout else n_segments


def exhaustive_strokes(n_segments: int) -> int:
    return 2 * factorial(n_segments) * n_segments


@dataclass
class SearchStats:
    strokes: int = 0  #: strokes simulated
    points: int = 0  #: trajectory points simulated (one physics step each)


class _Search:
    """The plans scored so far and what was simulated, on one sim."""

    def __init__(self, contour: Contour, config, sim, on_stroke=None):
        self.contour, self.config, self.sim, self.on_stroke = contour, config, sim, on_stroke
        self.n = len(split_segments(contour))
        self.scores: dict[CutPlan, float] = {}
        self.stats = SearchStats()

    def episode(self, order: tuple[int, ...], reverse: bool, snap: Snapshot | None) -> Episode:
        """An episode of this order, continued from `snap` (a snapshot of its first strokes)."""
        ep = Episode(self.contour, CutPlan(order, reverse), self.config, sim=self.sim)
        if snap is not None:
            restore(ep, snap)
        return ep

    def cut(self, ep: Episode, until: int | None = None) -> float | None:
        """Cut up to stroke `until` (None: to the end and score the plan, kept in `scores`)."""
        before = len(ep.cut_log)
        while not ep.done and (until is None or ep.stroke < until):
            ep.run(until_stroke=ep.stroke + 1)
            self.stats.strokes += 1
            if self.on_stroke:
                self.on_stroke()
        self.stats.points += len(ep.cut_log) - before
        if not ep.done:
            return None
        r = ep.result()
        self.scores[ep.plan] = ranking_score(r.symmetric_difference_mm2, r.unstable)
        return self.scores[ep.plan]

    def beam(self, reverse: bool, width: int, rollout: bool):
        n = self.n
        beam: list[tuple[tuple[int, ...], Snapshot | None]] = [((), None)]
        for level in range(_levels(n, rollout)):
            children = []
            for prefix, snap in beam:
                for seg in (s for s in range(n) if s not in prefix):
                    head = prefix + (seg,)
                    ep = self.episode(head + tuple(s for s in range(n) if s not in head),
                                      reverse, snap)
                    if self.cut(ep, level + 1) is not None:
                        continue  # a complete plan, scored
                    child = snapshot(ep)
                    if not rollout:
                        score = ranking_score(ep.partial_symmetric_difference_mm2(level + 1),
                                              ep.sim.unstable)
                    else:
                        score = self.scores.get(ep.plan)
                        if score is None:
                            score = self.cut(ep)
                    children.append((score, head, child))
            children.sort(key=lambda c: c[0])
            beam = [(head, snap) for _, head, snap in children[:width]]

    def polish(self, passes: int):
        """Hill-climb from the best plan by moving one segment elsewhere in the order or
        swapping two, each neighbour cut again only from the first stroke it changes."""
        for _ in range(passes):
            best = min(self.scores, key=self.scores.get)
            ep, snaps = self.episode(best.order, best.reverse, None), [None]
            for k in range(1, self.n - 1):
                self.cut(ep, k)
                snaps.append(snapshot(ep))
            for order in _neighbours(best.order):
                if CutPlan(order, best.reverse) not in self.scores:
                    self.cut(self.episode(order, best.reverse,
                                          snaps[_first_change(order, best.order)]))
            if min(self.scores, key=self.scores.get) == best:
                return


def _first_change(a: tuple[int, ...], b: tuple[int, ...]) -> int:
    return next(k for k, (x, y) in enumerate(zip(a, b)) if x != y)


def _neighbours(order: tuple[int, ...]) -> list[tuple[int, ...]]:
    """Orders one move (a segment taken out and put back elsewhere) or one swap away."""
    out = []
    for i in range(len(order)):
        for j in range(len(order)):
            rest = order[:i] + order[i + 1:]
            out.append(rest[:j] + (order[i],) + rest[j:])
            swap = list(order)
            swap[i], swap[j] = swap[j], swap[i]
            out.append(tuple(swap))
    return sorted(set(out) - {order})


def beam_search(contour: Contour, config, sim, width: int = DEFAULT_BEAM_WIDTH,
                rollout: bool = True, polish: int = DEFAULT_POLISH, on_stroke=None
                ) -> tuple[list[tuple[CutPlan, float]], SearchStats]:
    """Every complete plan simulated, with its ranking score, and what was simulated.

    A child prefix is ranked by a rollout (`rollout=True`: the rest cut in contour order from
    its snapshot, a whole episode, itself a candidate plan) or by its partial score (the rest
    taken as ideal). Then up to `polish` passes of moves and swaps improve the best plan.
    `config` must be nominal; `on_stroke()` is called after each stroke."""
    search = _Search(contour, config, sim, on_stroke)
    for reverse in (False, True):
        search.beam(reverse, width, rollout)
    search.polish(polish)
    return list(search.scores.items()), search.stats
