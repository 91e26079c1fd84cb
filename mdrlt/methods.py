"""Setup phase (cutting order) and the baselines NTB, SFP and STP, evaluated over trials.

Selection (order, pinch point) uses nominal episodes (no trial variation); evaluation uses
`trials` varied episodes with seeds (seed, trial), so selection never sees the test trials.
"""

from __future__ import annotations

import hashlib
import json
import os
from dataclasses import asdict, dataclass
from pathlib import Path

import numpy as np
from tqdm.auto import tqdm

from mdrlt.config import Config
from mdrlt.contours import Contour, candidate_orders, split_segments
from mdrlt.episode import CutPlan, Episode, EpisodeResult
from mdrlt.errors import MdrltError
from mdrlt.fingerprint import code_fingerprint
from mdrlt.policies import AnalyticTension, hold_still, sample_pinch_candidates
from mdrlt.registry import BASELINES, DEFAULT_CANDIDATES, ranking_score
from mdrlt.sim.simulator import CuttingSim



def _nominal(config: Config) -> Config:
    return config.nominal()


def _bar(total: int, desc: str, quiet: bool):
    return tqdm(total=total, desc=desc, disable=quiet, leave=False, unit="cut")


def _order_cache(contour: Contour, config: Config) -> Path:
    """Where the order search's result for this contour and physics is kept
    ($MDRLT_CACHE, default ~/.cache/mdrlt), keyed on the whole configuration and the code's
    fingerprint, so another material or another commit never reuses an order."""
    key = json.dumps([np.round(contour.points, 6).tolist(), contour.closed, contour.sheet_mm,
                      asdict(config.sheet), asdict(config.sim), asdict(config.cut),
                      code_fingerprint()])
    root = Path(os.environ.get("MDRLT_CACHE", Path.home() / ".cache" / "mdrlt"))
    return root / "orders" / f"{hashlib.sha256(key.encode()).hexdigest()[:20]}.json"


def choose_order(contour: Contour, config: Config, sim: CuttingSim | None = None,
                 quiet: bool = True, cache: bool = True) -> tuple[CutPlan, list[tuple[CutPlan, float]]]:
    """Exhaustive search over segment orders and directions, each scored by a nominal NTB cut.

    Returns the best plan and every (plan, score) tried; results are cached on disk.
    """
    path = _order_cache(contour, config)
    if cache and path.exists():
        try:
            tried = [(CutPlan(tuple(o), bool(r)), float(s)) for o, r, s in json.loads(path.read_text())]
            return min(tried, key=lambda t: t[1])[0], tried
        except (ValueError, TypeError):
            pass  # a damaged cache entry is recomputed
    sim = sim or CuttingSim(_nominal(config))
    orders = candidate_orders(len(split_segments(contour)))
    tried = []
    with _bar(len(orders), f"{contour.name}: cutting order", quiet) as bar:
        for order, rev in orders:
            plan = CutPlan(tuple(order), bool(rev))
            r = Episode(contour, plan, _nominal(config), sim=sim).run()
            tried.append((plan, ranking_score(r.symmetric_difference_mm2, r.unstable)))
            bar.update()
    if cache:
        try:
            path.parent.mkdir(parents=True, exist_ok=True)
            tmp = path.with_suffix(f".{os.getpid()}.tmp")
            tmp.write_text(json.dumps([[list(p.order), p.reverse, s] for p, s in tried]))
            os.replace(tmp, path)
        except OSError:
            pass  # a read-only home still works, just without the cache
    return min(tried, key=lambda t: t[1])[0], tried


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
