"""Setup phase (cutting order) and the baselines NTB, SFP and STP, evaluated over trials.

Selection (order, pinch point) uses nominal episodes (no trial variation); evaluation uses
`trials` varied episodes with seeds (seed, trial), so selection never sees the test trials.
"""

from __future__ import annotations

import hashlib
import itertools
import json
import os
import sys
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from tqdm.auto import tqdm

from mdrlt.config import Config
from mdrlt.contours import Contour, candidate_orders, split_segments
from mdrlt.episode import CutPlan, Episode, EpisodeResult
from mdrlt import order_search
from mdrlt.errors import MdrltError
from mdrlt.fingerprint import code_fingerprint
from mdrlt.order_search import DEFAULT_BEAM_WIDTH, beam_strokes, exhaustive_strokes
from mdrlt.policies import AnalyticTension, hold_still, sample_pinch_candidates
from mdrlt.registry import BASELINES, DEFAULT_CANDIDATES, ranking_score
from mdrlt.sim.simulator import CuttingSim


def _nominal(config: Config) -> Config:
    return config.nominal()


def _bar(total: int, desc: str, quiet: bool, unit: str = "cut"):
    return tqdm(total=total, desc=desc, disable=quiet, leave=False, unit=unit)


EXHAUSTIVE_UP_TO = 4  #: segments up to which the order search is exhaustive (2·4! = 48 plans)
ORDER_SEARCHES = ("auto", "exhaustive", "beam")


def order_search_kind(n_segments: int, search: str | None = None,
                      beam_width: int = DEFAULT_BEAM_WIDTH) -> str:
    """"exhaustive" or "beam-<width>". `search`: "exhaustive", "beam", or "auto" (exhaustive
    up to EXHAUSTIVE_UP_TO segments); None reads $MDRLT_ORDER_SEARCH (default "auto")."""
    search = search or os.environ.get("MDRLT_ORDER_SEARCH") or "auto"
    if search not in ORDER_SEARCHES:
        raise MdrltError(f"unknown order search {search!r}; choose from {', '.join(ORDER_SEARCHES)}")
    if search == "auto":
        search = "exhaustive" if n_segments <= EXHAUSTIVE_UP_TO else "beam"
    if search == "exhaustive":
        return "exhaustive"
    if beam_width < 1:
        raise MdrltError(f"the beam width must be at least 1, got {beam_width}")
    return f"beam-{beam_width}"


def order_search_cost(contour: Contour, kind: str) -> dict:
    """What an order search of this kind simulates at most, in strokes and in whole episodes'
    worth."""
    n = len(split_segments(contour))
    strokes = (exhaustive_strokes(n) if kind == "exhaustive"
               else beam_strokes(n, int(kind.split("-")[1])))
    return dict(kind=kind, segments=n, strokes=strokes, episodes=strokes / n,
                exhaustive_episodes=exhaustive_strokes(n) // n)


def _cache_file(what: str, contour: Contour, config: Config, *extra) -> Path:
    """Where a setup-phase result (`what`: "orders", "pins") for this contour and physics is
    kept ($MDRLT_CACHE, default ~/.cache/mdrlt), keyed on the whole configuration, the code's
    fingerprint and `extra`, so another material or another commit never reuses one."""
    cfg = config.to_dict()
    cfg["cut"].pop("regrasp_s", None)  # an NTB cut holds no gripper: no regrasp to wait for
    parts = [np.round(contour.points, 6).tolist(), contour.closed, contour.sheet_mm,
             cfg["sheet"], cfg["sim"], cfg["cut"], code_fingerprint(), *extra]
    key = json.dumps(parts)
    root = Path(os.environ.get("MDRLT_CACHE", Path.home() / ".cache" / "mdrlt"))
    return root / what / f"{hashlib.sha256(key.encode()).hexdigest()[:20]}.json"


def _order_cache(contour: Contour, config: Config, kind: str | None = None) -> Path:
    """Where the order search's result for this contour and physics is kept (`_cache_file`);
    an approximate search's key also holds its kind and its code, so it is never taken for
    the exhaustive one. `kind` defaults to what `order_search_kind` picks."""
    kind = kind or order_search_kind(len(split_segments(contour)))
    extra = [] if kind == "exhaustive" else \
        [kind, hashlib.sha256(Path(order_search.__file__).read_bytes()).hexdigest()]
    return _cache_file("orders", contour, config, *extra)


def _read_cache(path: Path, parse):
    """`parse` of a cache file's JSON; None where it is missing or damaged (recomputed)."""
    try:
        return parse(json.loads(path.read_text()))
    except (OSError, ValueError, TypeError):
        return None


def _read_orders(path: Path) -> list[tuple[CutPlan, float]] | None:
    return _read_cache(path, lambda v: [(CutPlan(tuple(o), bool(r)), float(s)) for o, r, s in v])


def _write_orders(path: Path, tried: list[tuple[CutPlan, float]]):
    _write_cache(path, [[list(p.order), p.reverse, s] for p, s in tried])


def _write_cache(path: Path, value):
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        tmp = path.with_suffix(f".{os.getpid()}.tmp")
        tmp.write_text(json.dumps(value))
        os.replace(tmp, path)
    except OSError:
        pass  # a read-only home still works, just without the cache


def choose_order(contour: Contour, config: Config, sim: CuttingSim | None = None,
                 quiet: bool = True, cache: bool = True, search: str | None = None,
                 beam_width: int = DEFAULT_BEAM_WIDTH
                 ) -> tuple[CutPlan, list[tuple[CutPlan, float]]]:
    """The best segment order and direction, each plan scored by a nominal NTB cut: every plan
    (exhaustive), or a beam search over partial orders (`mdrlt.order_search`); `search` and
    `beam_width` as `order_search_kind` takes them.

    Returns the best plan and every complete (plan, score) tried; results are cached on disk
    (a cached exhaustive result also answers a beam search). Unless `quiet`, a line on stderr
    says what the search will simulate before it starts.
    """
    kind = order_search_kind(len(split_segments(contour)), search, beam_width)
    paths = [_order_cache(contour, config, kind)]
    if kind != "exhaustive":
        paths.append(_order_cache(contour, config, "exhaustive"))
    for path in paths if cache else ():
        tried = _read_orders(path) if path.exists() else None
        if tried:
            return min(tried, key=lambda t: t[1])[0], tried
    sim = sim or CuttingSim(_nominal(config))
    cost = order_search_cost(contour, kind)
    if not quiet:
        print(f"{contour.name}: cutting order, {kind} search over {cost['segments']} segments: "
              f"at most {cost['strokes']} strokes, {cost['episodes']:.0f} episodes' worth "
              f"(exhaustive: {cost['exhaustive_episodes']})", file=sys.stderr, flush=True)
    desc = f"{contour.name}: cutting order"
    if kind == "exhaustive":
        tried = []
        orders = candidate_orders(cost["segments"])
        with _bar(len(orders), desc, quiet) as bar:
            for order, rev in orders:
                plan = CutPlan(tuple(order), bool(rev))
                r = Episode(contour, plan, _nominal(config), sim=sim).run()
                tried.append((plan, ranking_score(r.symmetric_difference_mm2, r.unstable)))
                bar.update()
    else:
        with _bar(cost["strokes"], desc, quiet, unit="stroke") as bar:
            tried, _ = order_search.beam_search(contour, _nominal(config), sim, beam_width,
                                                on_stroke=bar.update)
    if cache:
        _write_orders(paths[0], tried)
    return min(tried, key=lambda t: t[1])[0], tried


def pin_subsets(n: int) -> list[tuple[int, ...]]:
    """Every subset of n fixed pins (indices), the smaller first: (), (0,), ..., (0, ..., n-1)."""
    return [s for r in range(n + 1) for s in itertools.combinations(range(n), r)]


def choose_pins(contour: Contour, plan: CutPlan, pins_mm, config: Config,
                sim: CuttingSim | None = None, quiet: bool = True, cache: bool = True
                ) -> tuple[tuple[int, ...], list[tuple[tuple[int, ...], float]]]:
    """MDRLT-2's pin test (`SearchProfile.choose_pins`): which of the setup phase's fixed pins
    `pins_mm` to weld, each subset scored by one nominal NTB cut in `plan`'s order (2^n cuts);
    the best subset, ties keeping more pins (then the first in `pin_subsets` order).

    Returns it (indices into `pins_mm`) and every (subset, score) tried; cached on disk like
    the orders."""
    pins = [[float(x) for x in p] for p in pins_mm]
    path = _cache_file("pins", contour, config, list(plan.order), bool(plan.reverse), pins)
    parse = lambda v: [(tuple(map(int, sub)), float(score)) for sub, score in v]  # noqa: E731
    tried = _read_cache(path, parse) if cache and path.exists() else None
    if not tried:
        sim = sim or CuttingSim(_nominal(config))
        tried = []
        subsets = pin_subsets(len(pins))
        with _bar(len(subsets), f"{contour.name}: fixed pins", quiet) as bar:
            for sub in subsets:
                pinned = CutPlan(plan.order, plan.reverse, tuple(tuple(pins[i]) for i in sub))
                r = Episode(contour, pinned, _nominal(config), sim=sim).run()
                tried.append((sub, ranking_score(r.symmetric_difference_mm2, r.unstable)))
                bar.update()
        if cache:
            _write_cache(path, [[list(sub), score] for sub, score in tried])
    return min(tried, key=lambda t: (t[1], -len(t[0])))[0], tried


def controller_for(method: str):
    if method == "ntb":
        return None
    if method == "sfp":
        return hold_still
    if method == "stp":
        return AnalyticTension()
    raise MdrltError(f"unknown method {method!r}; choose from {', '.join(BASELINES)}")


def select_pinch(contour: Contour, plan: CutPlan, controller, config: Config, n: int,
                 seed: int, sim: CuttingSim | None = None, quiet: bool = True):
    """The best of n sampled pinch points for this controller (nominal episodes)."""
    sim = sim or CuttingSim(_nominal(config))
    cands = sample_pinch_candidates(contour, sim.mesh, n, np.random.default_rng(seed))
    scored = []
    with _bar(len(cands), f"{contour.name}: pinch points", quiet) as bar:
        for p in cands:
            r = Episode(contour, plan.with_pinch(p), _nominal(config), sim=sim).run(controller)
            scored.append((p, ranking_score(r.symmetric_difference_mm2, r.unstable)))
            bar.update()
    return min(scored, key=lambda t: t[1])[0], scored


def evaluate(contour: Contour, plan: CutPlan, controller, config: Config, trials: int, seed: int,
             sim: CuttingSim | None = None, quiet: bool = True) -> list[EpisodeResult]:
    """Cut the contour `trials` times with seeded per-trial variation."""
    sim = sim or CuttingSim(config)
    out = []
    with _bar(trials, f"{contour.name}: trials", quiet) as bar:
        for t in range(trials):
            out.append(Episode(contour, plan, config, seed=seed, trial=t, sim=sim).run(controller))
            bar.update()
    return out


@dataclass
class MethodRun:
    contour: Contour
    method: str
    seed: int
    plan: CutPlan
    trials: list[EpisodeResult]

    def to_json(self) -> dict:
        sd = np.array([t.symmetric_difference_mm2 for t in self.trials])
        out = dict(
            contour=self.contour.name, method=self.method, seed=self.seed,
            order=list(self.plan.order), reversed=self.plan.reverse,
            pinch_point=None if self.plan.pinch_for(0) is None else list(self.plan.pinch_for(0)),
            pinch_points=[None if self.plan.pinch_for(k) is None else list(self.plan.pinch_for(k))
                          for k in range(len(self.plan.order))],
            fixed_pins=[list(p) for p in self.plan.fixed_pins],
            trials=[t.summary() for t in self.trials],
            mean_symmetric_difference_mm2=round(float(sd.mean()), 3),
            std_symmetric_difference_mm2=round(float(sd.std()), 3))
        track = [t.tool_tracking_error_mm for t in self.trials if t.tool_tracking_error_mm]
        if track:  # over every cut point of every trial
            n = sum(t["points"] for t in track)
            rms = np.sqrt(sum(t["rms"] ** 2 * t["points"] for t in track) / max(n, 1))
            out["tool_tracking_error_mm"] = dict(rms=round(float(rms), 4),
                                                 max=round(max(t["max"] for t in track), 4))
        return out


def run_baseline(contour: Contour, method: str, trials: int = 10, seed: int = 0,
                 config: Config | None = None, candidates: int = DEFAULT_CANDIDATES,
                 plan: CutPlan | None = None, quiet: bool = True) -> MethodRun:
    """Setup phase (order), pinch selection where the method has a gripper, then the trials."""
    config = config or Config()
    controller = controller_for(method)
    nominal_sim = CuttingSim(_nominal(config))
    if plan is None:
        plan, _ = choose_order(contour, config, nominal_sim, quiet)
    if method != "ntb":
        best, _ = select_pinch(contour, plan, controller, config, candidates, seed, nominal_sim, quiet)
        plan = plan.with_pinch(best)
    results = evaluate(contour, plan, controller, config, trials, seed, nominal_sim, quiet)
    return MethodRun(contour, method, seed, plan, results)
