"""A multi-point search's last phase where its profile has `stroke_paths`: the chosen
combination refined stroke by stroke with open-loop pull paths searched on the whole contour.

A stroke's own score, by which its candidates are ranked and trained, does not see what its
pull does to the strokes after it, and paths chosen on it cut worse (docs/learning.md, "Pull
paths"). Here each stroke in cutting order, the others cutting as chosen so far, searches a
path (`jobs.cross_entropy_path` from its base offset held throughout, following it instead
of its policy: `HoldBase`) on the whole contour's nominal cut, and keeps it only where it
cuts both that episode and the mean of the selection trials better than the combination as
it stands (trials `SELECTION_TRIAL0` on, never an evaluation trial).

With the profile's `stroke_residuals`, each stroke that then follows a kept path with no
policy trains a residual pull around it (`train_residuals`), as an SDRLT finalist learns one
around its path, and keeps it by the same rule.

Each stroke's search is kept in `stroke_paths/K.json` of the search's folder, with what it
started from, and its residual in `stroke_paths/K_residual/` (a training run),
`K_residual.json` and, trained on the strokes before it, `K_prefix.pkl`; rerunning resumes.
"""

from __future__ import annotations

import json
import os
import shutil
from dataclasses import asdict, dataclass, replace
from pathlib import Path

import numpy as np

from mdrlt.branching import Snapshot, save_snapshot
from mdrlt.config import Config
from mdrlt.contours import Contour
from mdrlt.envs.suite import TensionTaskConfig
from mdrlt.episode import EpisodeResult
from mdrlt.registry import SELECTION_TRIAL0, PathSearch, ranking_score
from mdrlt.rundir import finished, record, write_json
from mdrlt.search.jobs import CandidateJob, combination_prefix, cross_entropy_path, \
    cut_combination, load_policies, run_candidate
from mdrlt.train import TrainConfig

FOLDER = "stroke_paths"  #: in a search's folder: one file per stroke
PREFIX = "{}_prefix.pkl"  #: stroke k's residual's strokes before it (`residual_prefix`)


@dataclass
class Combination:
    """One task and policy (a directory or file; None: it holds its base) per stroke."""

    tasks: list[TensionTaskConfig]
    policy_dirs: list

    def with_path(self, k: int, knots) -> Combination:
        """Stroke `k` following the pull path `knots` (mm) with no policy."""
        tasks = list(self.tasks)
        tasks[k] = replace(tasks[k], base_path_mm=tuple((float(x), float(y)) for x, y in knots))
        return Combination(tasks, self.policy_dirs).with_policy(k, None)

    def with_policy(self, k: int, policy) -> Combination:
        """Stroke `k` cutting with `policy` (None: holding its base) around its base."""
        dirs = list(self.policy_dirs)
        dirs[k] = policy
        return Combination(list(self.tasks), dirs)

    def record(self, root: Path) -> list[dict]:
        """Per stroke: its pinch point, base and policy (relative to `root`), as JSON."""
        return [dict(pinch_mm=list(t.pinch_mm), base_offset_mm=list(t.base_offset_mm),
                     base_path_mm=[list(k) for k in t.base_path_mm],
                     policy=None if d is None else os.path.relpath(d, root))
                for t, d in zip(self.tasks, self.policy_dirs)]


def cut_along(contour: Contour, combo: Combination, policies: list, k: int, knots, seed: int,
              trial: int, config: Config, start: Snapshot | None = None) -> EpisodeResult:
    """Cut the whole contour's episode `trial` of `config` with `combo` (its loaded
    `policies`), stroke `k` following the pull path `knots` with no policy (None: as it is),
    from the episode's start or from `start` (its strokes before `k` cut by `combo`:
    `jobs.combination_prefix`)."""
    if knots is not None:
        combo, policies = combo.with_path(k, knots), policies[:k] + [None] + policies[k + 1:]
    return cut_combination(contour, combo.tasks, policies, seed, trial, config, start)


def search_stroke_path(contour: Contour, combo: Combination, k: int, search: PathSearch,
                       seed: int, config: Config, restore_prefix: bool = True
                       ) -> tuple[np.ndarray, list[float]]:
    """The pull path for stroke `k` of `combo` that cuts the whole contour's nominal episode
    best (`cross_entropy_path` from the stroke's base offset, seeded by `seed` and `k`), and
    every path's ranking score (mm²), the start's first. Every path continues the strokes
    before `k` as cut once (`jobs.combination_prefix`; `restore_prefix` False: cut again for
    each path, the same scores bit for bit)."""
    policies = load_policies(combo.policy_dirs)
    nominal = config.nominal()
    prefix = combination_prefix(contour, combo.tasks, policies, seed, 0, nominal, k) \
        if k and restore_prefix else None

    def whole(knots) -> float:
        r = cut_along(contour, combo, policies, k, knots, seed, 0, nominal, prefix)
        return ranking_score(r.symmetric_difference_mm2, r.unstable)

    start = np.tile(np.asarray(combo.tasks[k].base_offset_mm, float), (search.knots, 1))
    return cross_entropy_path(whole, start, search, combo.tasks[k].offset_mm,
                              np.random.default_rng([seed, k]))


def refine(contour: Contour, combo: Combination, nominal_mm2: float, search: PathSearch,
           seed: int, config: Config, trials: int, out_dir, quiet: bool = True
           ) -> tuple[Combination, list[dict]]:
    """Refine `combo` (whose nominal cut scores `nominal_mm2`) stroke by stroke (module
    docstring), keeping each search in `out_dir`/stroke_paths; the refined combination and
    each stroke's record: its path, its nominal and selection scores with it (mm²), the
    combination's before, and whether it was kept."""
    out = Path(out_dir)
    (out / FOLDER).mkdir(parents=True, exist_ok=True)
    settings = dict(search=asdict(search), selection_trials=trials)
    now = None  # the combination's (nominal, selection) scores, cut where a search needs them

    def on_trials(c: Combination) -> float:
        return on_selection_trials(contour, c, seed, config, trials)

    records = []
    for k in range(len(combo.tasks)):
        path = out / FOLDER / f"{k}.json"
        mine = dict(**settings, start=combo.record(out))
        if (res := finished(path)) is None or any(res.get(a) != b for a, b in mine.items()):
            if now is None:
                now = (float(nominal_mm2), on_trials(combo) if trials else None)
            knots, scores = search_stroke_path(contour, combo, k, search, seed, config)
            tried = combo.with_path(k, knots)
            res = dict(**mine, base_path_mm=[[float(x), float(y)] for x, y in knots],
                       nominal_mm2=float(min(scores)), before_nominal_mm2=now[0],
                       selection_mm2=on_trials(tried) if trials else None,
                       before_selection_mm2=now[1], scores_mm2=[float(s) for s in scores])
            res["kept"] = bool(res["nominal_mm2"] < now[0] and (
                not trials or res["selection_mm2"] < now[1]))
            write_json(path, res)
        if res["kept"]:
            combo = combo.with_path(k, res["base_path_mm"])
        now = _after(res)
        records.append(_reported(res, ("base_path_mm",), f"{contour.name}: stroke {k + 1}/"
                                 f"{len(combo.tasks)} path", quiet))
    return combo, records


def on_selection_trials(contour: Contour, combo: Combination, seed: int, config: Config,
                        trials: int) -> float:
    """The mean ranking score (mm²) of `combo`'s whole-contour cuts of `trials` selection
    trials of `config` (`SELECTION_TRIAL0` on)."""
    pols = load_policies(combo.policy_dirs)
    return float(np.mean([ranking_score(*_score(cut_combination(
        contour, combo.tasks, pols, seed, SELECTION_TRIAL0 + t, config)))
        for t in range(trials)]))


def train_residuals(contour: Contour, combo: Combination, jobs: list[CandidateJob],
                    records: list[dict], train: TrainConfig, seed: int, config: Config,
                    trials: int, out_dir, quiet: bool = True, prefix: bool = False
                    ) -> tuple[Combination, list[dict]]:
    """After `refine` (its `records` of `combo`, the refined combination, whose candidate
    `jobs` per stroke train on their strokes' tasks): each stroke, in cutting order, that
    follows a kept path with no policy trains a residual pull around the path on its own
    stroke's task (`train`, from a still start: its untrained policy follows the path; with
    `prefix`, its episode continues the strokes before it as the combination cuts them on
    the nominal sheet, `residual_task`), kept only where the whole contour then cuts its
    nominal episode and the mean of the selection trials better than the combination as it
    stands, the rule of `refine`; the combination and each such stroke's record (its
    stroke, policy, nominal and selection scores with it, the combination's before, and
    whether it was kept)."""
    out = Path(out_dir)
    now = _after(records[-1]) if records else None
    done = []
    for k, job in enumerate(jobs):
        if combo.policy_dirs[k] is not None or not combo.tasks[k].base_path_mm:
            continue
        path = out / FOLDER / f"{k}_residual.json"
        mine = dict(train=json.loads(json.dumps(record(train))), selection_trials=trials,
                    start=combo.record(out), **(dict(prefix=True) if prefix and k else {}))
        if (res := finished(path)) is None or any(res.get(a) != b for a, b in mine.items()):
            run = replace(job, task=combo.tasks[k], train=train, init_policy=None,
                          out_dir=str(out / FOLDER / f"{k}_residual"), selection_trials=0,
                          base_grid=(), base_path=None, path_start=False, offset_start=False)
            if res is not None:  # trained from another start: train again
                shutil.rmtree(run.out_dir, ignore_errors=True)
            if prefix and k:
                run = replace(run, task=residual_task(contour, combo, k, seed, config,
                                                      out / FOLDER / PREFIX.format(k)))
            stroke = run_candidate(run)
            tried = combo.with_policy(k, run.policy)
            r = cut_combination(contour, tried.tasks, load_policies(tried.policy_dirs), seed, 0,
                                config.nominal())
            res = dict(**mine, stroke=k, policy=os.path.relpath(run.policy, out),
                       stroke_mm2=stroke["score_mm2"],
                       nominal_mm2=ranking_score(*_score(r)), before_nominal_mm2=now[0],
                       selection_mm2=on_selection_trials(contour, tried, seed, config, trials)
                       if trials else None, before_selection_mm2=now[1])
            res["kept"] = bool(res["nominal_mm2"] < now[0] and (
                not trials or res["selection_mm2"] < now[1]))
            write_json(path, res)
        if res["kept"]:
            combo = combo.with_policy(k, out / res["policy"])
        now = _after(res)
        done.append(_reported(res, ("stroke", "policy", "stroke_mm2"),
                              f"{contour.name}: stroke {k + 1}/{len(jobs)} residual", quiet))
    return combo, done


def _reported(res: dict, keys: tuple, what: str, quiet: bool) -> dict:
    """A stroke's record as the selection keeps it (`keys` and the gate's), printed as
    `what` unless `quiet`."""
    if not quiet:
        print(f"{what} {res['before_nominal_mm2']:.1f} -> {res['nominal_mm2']:.1f} mm² nominal, "
              f"{'kept' if res['kept'] else 'not kept'}", flush=True)
    return {a: res[a] for a in ("kept", *keys, "nominal_mm2", "before_nominal_mm2",
                                "selection_mm2", "before_selection_mm2")}


def residual_task(contour: Contour, combo: Combination, k: int, seed: int, config: Config,
                  path: Path) -> TensionTaskConfig:
    """Stroke `k`'s task whose episodes continue the strokes before it as `combo` cuts them
    on `config`'s nominal sheet: their snapshot (`jobs.combination_prefix`) saved to `path`
    (`TensionTaskConfig.prefix_file`) with their pinch points."""
    snap = combination_prefix(contour, combo.tasks, load_policies(combo.policy_dirs), seed, 0,
                              config.nominal(), k)
    return replace(combo.tasks[k], prefix_file=str(save_snapshot(snap, path)),
                   prefix_pinches_mm=tuple(tuple(t.pinch_mm) for t in combo.tasks[:k]))


def _after(res: dict) -> tuple[float, float | None]:
    """The combination's (nominal, selection) scores after a stroke's record: its own where
    it was kept, else those it started from."""
    return (res["nominal_mm2"], res["selection_mm2"]) if res["kept"] else \
        (res["before_nominal_mm2"], res["before_selection_mm2"])


def _score(result) -> tuple[float, bool]:
    return result.symmetric_difference_mm2, result.unstable
