"""MDRLT: multi-point deep-RL tensioning (the seed's method), and SDRLT on the same machinery.

Phases (MDRLT-1 has no fixed pins; MDRLT-2 welds one per joint area):
1. setup: segments and cutting order (exhaustive, `methods.choose_order`); fixed pins by
   `candidates.fixed_pins` (with the profile's `choose_pins`, only the subset that a nominal
   NTB cut scores best with, `methods.choose_pins`);
2. local search: per segment, vertices within d of it, M drawn (20 for 2 segments, 10 for
   more), direct neighbours dropped; one TRPO policy per candidate, trained on that segment
   with the earlier segments cut first and the fixed pins in place;
3. evaluation: every combination of one candidate per segment cuts the whole contour (the
   gripper moves to the next pinch point between segments), bounded by
   `candidates.bound_combinations` when the product is larger than `max_combinations`; with
   the profile's `keep_pinch`, a later stroke may also keep the previous one's pinch point;
4. final: the best combination, with the fixed pins; with the profile's `stroke_paths`,
   refined stroke by stroke with pull paths searched on the whole contour
   (`stroke_paths.refine`, each kept only where it cuts the selection trials better).
SDRLT: one "segment" (the whole contour), candidates anywhere on the sheet away from it.

Run directory: `manifest.json`, `candidates/S_NN/` (a training run and `result.json` each;
a finalist's base offset search, where its profile has one, in `train_base.json`; in a
shared search, the candidate held still in `still/`, a finalist trained from there in
`still/train/`, one fine-tuned from the shared policy in `finetune/`),
`combinations/*.json`, `stroke_paths/K.json` (where refined), `selection.json`. Rerunning the
same command resumes.
"""

from __future__ import annotations

import functools
import itertools
import json
import shutil
import subprocess
from dataclasses import replace
from pathlib import Path

import numpy as np

from mdrlt.config import Config
from mdrlt.contours import Contour, joint_points, split_segments
from mdrlt.envs.suite import TensionTaskConfig
from mdrlt.errors import MdrltError
from mdrlt.episode import CutPlan
from mdrlt.methods import MethodRun, choose_order, choose_pins
from mdrlt.policies import sample_pinch_candidates
from mdrlt.search import candidates as cands
from mdrlt.search.executors import run_jobs
from mdrlt.search.stroke_paths import Combination, refine, train_residuals
from mdrlt.search.jobs import CandidateJob, ComboJob, cuts_with, evaluate_run, gate_view, \
    nominal, run_candidate, score_combination
from mdrlt.sim.simulator import CuttingSim
from mdrlt.registry import DEFAULT_PROFILE, LEARNED, PROFILES, SHARED_SEARCH, SearchProfile, \
    ranking_score, search_profile
from mdrlt.rundir import current, describe, differences, finished, read_record, record, \
    write_json
from mdrlt.shared import pretrained_policy
from mdrlt.train import TrainConfig, policy_file, sha256

SHARED_COPY = "shared_policy.zip"  #: the shared policy, as the run directory keeps it

VARIANTS = LEARNED
KEEP = -1  #: a stroke's pick that keeps the previous stroke's pinch point (`keep_pinch`)


def versions() -> dict:
    """The versions of the code this process runs (and its CPU), as run records hold them."""
    return dict(_versions())


@functools.lru_cache(maxsize=1)
def _versions() -> dict:
    import mujoco
    import sb3_contrib
    import stable_baselines3
    import torch

    import mdrlt
    try:
        commit = subprocess.run(["git", "rev-parse", "HEAD"], capture_output=True, text=True,
                                cwd=Path(__file__).parent, timeout=5).stdout.strip() or None
    except (OSError, subprocess.SubprocessError):
        commit = None
    return dict(mdrlt=mdrlt.__version__, mujoco=mujoco.__version__, torch=torch.__version__,
                stable_baselines3=stable_baselines3.__version__,
                sb3_contrib=sb3_contrib.__version__, git_commit=commit, cpu=cpu_model())


def cpu_model() -> str | None:
    """The CPU's model name: trained policies (torch's kernels) differ across CPUs, the cuts do
    not (docs/reliability.md)."""
    import platform
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or None


def _pt(mesh, v) -> list[float]:
    return [round(float(x), 6) for x in mesh.rest_mm[v]]


def plan_search(contour: Contour, variant: str, profile: SearchProfile, seed: int,
                config: Config, quiet: bool = True) -> dict:
    """Setup phase and candidate draw (cheap, deterministic): the search's manifest body."""
    if variant not in VARIANTS:
        raise MdrltError(f"unknown variant {variant!r}; choose from {', '.join(VARIANTS)}")
    plan, _ = choose_order(contour, config, quiet=quiet)
    sim = CuttingSim(nominal(config))
    mesh = sim.mesh
    local_draw = variant != "sdrlt" and profile.draw_seed
    rng = np.random.default_rng([seed, profile.draw_seed] if local_draw else seed)
    segs = split_segments(contour)
    pins, pin_test = setup_pins(contour, variant, profile, config, plan, sim, quiet)
    if variant == "sdrlt":
        per_stroke = [[list(p) for p in sample_pinch_candidates(
            contour, mesh, profile.sdrlt_candidates, rng)]]
        drawn = per_stroke
    else:
        d = profile.d_frac * min(contour.sheet_mm)
        m = profile.m_two if len(segs) <= 2 else profile.m_more
        strokes = [s.points for s in (segs[i] for i in plan.order)]
        per_stroke, drawn = [], []
        for pts in strokes:
            b, c = cands.local_candidates(contour, pts, mesh, d, m, rng, exclude=pins)
            drawn.append([_pt(mesh, v) for v in b])
            per_stroke.append([_pt(mesh, v) for v in c])
    test = {} if pin_test is None else dict(pin_test=pin_test)
    return dict(variant=variant, contour=contour.name,
                contour_points=np.round(contour.points, 6).tolist(), closed=contour.closed,
                seed=seed, profile=record(profile), config=config.to_dict(),
                order=list(plan.order), reversed=plan.reverse,
                fixed_pins=[_pt(mesh, v) for v in pins], **test, drawn=drawn,
                candidates=per_stroke)


def setup_pins(contour: Contour, variant: str, profile: SearchProfile, config: Config,
               plan: CutPlan, sim: CuttingSim, quiet: bool = True) -> tuple[list[int], dict | None]:
    """The setup phase's fixed pins (vertex indices of `sim`'s mesh): none but MDRLT-2's, one
    per joint area or, with the profile's `choose_pins`, the subset the pin test keeps; and
    that test as the manifest records it (None without one): the pins it kept (numbered by
    joint) and each subset's nominal NTB score (mm²)."""
    if variant != "mdrlt2":
        return [], None
    mesh = sim.mesh
    pins = cands.fixed_pins(contour, joint_points(contour, split_segments(contour)), mesh)
    if not (pins and profile.choose_pins):
        return pins, None
    keep, tried = choose_pins(contour, plan, [_pt(mesh, v) for v in pins], config, sim, quiet)
    return [pins[i] for i in keep], dict(kept=list(keep), ntb_mm2=[[list(sub), round(score, 3)]
                                                                   for sub, score in tried])


def mdrlt2_pin_test(contour: Contour, profile: str | SearchProfile, config: Config
                    ) -> dict | None:
    """MDRLT-2's pin test on `contour` as its manifest would record it (`setup_pins`; run
    here unless cached), or None where the profile has none or the contour no joint area."""
    plan, _ = choose_order(contour, config)
    return setup_pins(contour, "mdrlt2", search_profile(profile), config, plan,
                      CuttingSim(nominal(config)))[1]


def candidate_task(manifest: dict, pinch, segment, config: Config, base=(0.0, 0.0),
                   site_obs: bool | None = None, path=()) -> TensionTaskConfig:
    """A candidate's task under a search's `manifest` (`site_obs` None: observing the grasp
    site in a shared search)."""
    prof = manifest.get("profile", {})  # runs made before profiles carried the action model
    return TensionTaskConfig(pinch_mm=(float(pinch[0]), float(pinch[1])),
                             base_offset_mm=(float(base[0]), float(base[1])),
                             base_path_mm=tuple((float(x), float(y)) for x, y in path),
                             move_mm=prof.get("move_mm", 1.0), discrete=prof.get("discrete", True),
                             offset_mm=prof.get("offset_mm", 0.0),
                             site_obs=prof.get("policy") == "shared" if site_obs is None
                             else site_obs,
                             fixed_pins_mm=tuple(tuple(p) for p in manifest["fixed_pins"]),
                             segment=segment, order=tuple(manifest["order"]),
                             reverse=manifest["reversed"], config=config)


def run_search(contour: Contour, variant: str, out_dir,
               profile: str | SearchProfile = DEFAULT_PROFILE, seed: int = 0,
               config: Config | None = None, workers: int | None = None,
               executor: str = "local", ray_address: str | None = None,
               quiet: bool = False) -> dict:
    """Run (or resume) a search into `out_dir` with a profile (a name of `PROFILES`, or its
    sizes); returns the search summary (selection.json)."""
    prof = search_profile(profile)
    config = config or Config()
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    manifest = plan_search(contour, variant, prof, seed, config, quiet)
    shared = None
    if prof.policy == "shared":
        shared = policy_file(prof.shared_policy or pretrained_policy())
        manifest["shared_policy_sha256"] = sha256(shared)
        manifest["shared_search"] = SHARED_SEARCH
    path = out / "manifest.json"
    mine = current(json.loads(json.dumps(manifest)))
    if path.exists():
        old = read_record(path)
        if diff := differences(old, mine):
            raise MdrltError(f"{out}: holds a search with other settings: "
                             f"{describe(diff, old, mine)}; use another --out")
    else:
        write_json(path, mine)

    train = prof.train_config(seed)
    whole = variant == "sdrlt"
    if shared is not None:  # the run directory keeps the policy its candidates were scored by
        if not (out / SHARED_COPY).is_file() or sha256(out / SHARED_COPY) != sha256(shared):
            shutil.copyfile(shared, out / SHARED_COPY)
    # policies train on the nominal sheet (like the seed's deterministic simulator); the
    # trials that evaluate them vary it
    # every candidate trains its own policy (the seed), or is scored by the shared policy or by
    # holding still (finalists > 0), and only the best `finalists` of each stroke train
    ranked = shared is not None or prof.finalists > 0
    keys = [(k, i) for k, stroke in enumerate(manifest["candidates"]) for i in range(len(stroke))]
    jobs = [CandidateJob(contour, candidate_task(manifest, manifest["candidates"][k][i],
                                                 None if whole else k, nominal(config)),
                         None if ranked else train, str(out / "candidates" / f"{k}_{i:02d}"),
                         seed, i, None if shared is None else str(out / SHARED_COPY))
            for k, i in keys]
    what = ("candidates (shared policy)" if shared else
            "candidates (holding still)" if ranked else "candidates")
    results = run_jobs(run_candidate, jobs, executor, workers, ray_address,
                       f"{contour.name}: {variant} {what}", quiet)
    if shared is not None:  # and held still: the better of the two is the candidate's start
        still = [held_still(j) for j in jobs]
        held = run_jobs(run_candidate, still, executor, workers, ray_address,
                        f"{contour.name}: {variant} candidates (holding still)", quiet)
        jobs, results = zip(*(better_start(a, b) for a, b in zip(zip(jobs, results),
                                                                  zip(still, held))))
    per_stroke = [[(j, r) for (s, _), j, r in zip(keys, jobs, results) if s == k]
                  for k in range(len(manifest["candidates"]))]
    trained = 0 if ranked else len(jobs)
    if ranked and prof.finalists > 0:
        per_stroke, trained = _train_finalists(
            per_stroke, prof.finalists_of(variant), train, prof.selection_trials,
            (prof.base_offsets(), prof.base_search, prof.base_path), config, executor, workers,
            ray_address,
            f"{contour.name}: {variant} {'fine-tuning' if shared else 'training finalists'}",
            quiet, prof.path_start, prof.offset_start)

    if whole:  # each candidate was already scored on the whole contour
        best_job, best, chosen_by = best_single(per_stroke[0])
        chosen, best_score = [best_job], best["score_mm2"]
        evaluated, bounded = len(per_stroke[0]), False
    else:
        scores = [[ranking_score(r["score_mm2"], r["unstable"]) for _, r in s]
                  for s in per_stroke]
        kept = cands.bound_combinations(scores, prof.max_combinations)
        bounded = any(len(k) < len(s) for k, s in zip(kept, per_stroke))
        if prof.keep_pinch:  # every later stroke may keep the pinch point it comes after
            kept = [k + [KEEP] * (s > 0) for s, k in enumerate(kept)]
        combo_jobs = []
        for pick in itertools.product(*kept):
            js, key = _combination(per_stroke, pick)
            combo_jobs.append((js, ComboJob(contour, tuple(j.task for j in js),
                                            tuple(_str(j.policy) for j in js), seed,
                                            str(out / "combinations" / f"{key}.json"))))
        combo_res = run_jobs(score_combination, [c for _, c in combo_jobs], executor, workers,
                             ray_address, f"{contour.name}: combinations", quiet)
        i_best = select_best([ranking_score(r["symmetric_difference_mm2"], r["unstable"])
                              for r in combo_res])
        chosen = combo_jobs[i_best][0]
        best_score = combo_res[i_best]["symmetric_difference_mm2"]
        evaluated = len(combo_jobs)
        if prof.stroke_paths:
            chosen, best_score, refined, residuals = _refine(
                contour, chosen, best_score, combo_res[i_best]["unstable"], prof, train, seed,
                config, out, quiet)
    selection = dict(
        variant=variant, contour=contour.name, segments=len(manifest["order"]),
        fixed_pins=manifest["fixed_pins"],
        pinch_points=[list(j.task.pinch_mm) for j in chosen],
        base_offsets_mm=[list(j.task.base_offset_mm) for j in chosen],
        base_paths_mm=[[list(k) for k in j.task.base_path_mm] for j in chosen],
        site_obs=[j.task.site_obs for j in chosen],
        policies=[_str(j.policy and j.policy.relative_to(out)) for j in chosen],
        kept_pinch=[j.index == KEEP for j in chosen],
        order=manifest["order"], reversed=manifest["reversed"],
        policy=prof.policy, candidates_scored=len(jobs),
        candidates_trained=trained, combinations_evaluated=evaluated,
        combinations_bounded=bounded,
        best_symmetric_difference_mm2=round(float(best_score), 3),
        **(dict(chosen_by=chosen_by) if whole else {}),
        **(dict(stroke_paths=refined) if not whole and prof.stroke_paths else {}),
        **(dict(stroke_residuals=residuals) if not whole and prof.stroke_residuals else {}),
        resumed_candidates=sum(bool(r.get("resumed")) for r in results))
    write_json(out / "selection.json", selection)
    return selection


def _refine(contour, chosen: list, score: float, unstable: bool, prof: SearchProfile,
            train: TrainConfig, seed: int, config: Config, out: Path, quiet: bool
            ) -> tuple[list, float, list, list]:
    """The final phase's stroke paths (`stroke_paths.refine`) for the chosen candidate jobs,
    whose nominal cut scored `score` (mm²; an unstable one ranks behind every stable path),
    then, with the profile's `stroke_residuals`, residual pulls around the kept paths
    (`stroke_paths.train_residuals`, trained by `train`): the jobs as they cut (a kept path
    with no policy, or with its residual), the refined nominal score, each stroke's path
    record and each residual's."""
    combo = Combination([j.task for j in chosen], [j.policy for j in chosen])
    combo, records = refine(contour, combo, ranking_score(score, unstable), prof.stroke_paths,
                            seed, config, prof.selection_trials, out, quiet)
    residuals = []
    if prof.stroke_residuals:
        combo, residuals = train_residuals(contour, combo, chosen, records, train, seed, config,
                                           prof.selection_trials, out, quiet,
                                           prof.residual_prefix)
    chosen = [j if (j.task, j.policy) == (t, p) else replace(
        j, task=t, train=None, init_policy=None if p is None else str(p))
        for j, t, p in zip(chosen, combo.tasks, combo.policy_dirs)]
    kept = [r["nominal_mm2"] for r in records + residuals if r["kept"]]
    return chosen, (kept[-1] if kept else score), records, residuals


def _combination(per_stroke, pick) -> tuple[list, str]:
    """One combination's candidate jobs per stroke and its file name: stroke k takes candidate
    `pick[k]` of its own, or (`KEEP`) the pinch point of stroke k - 1, held still with no
    regrasp and no policy."""
    js = []
    for k, i in enumerate(pick):
        if i == KEEP:
            last = js[-1]
            js.append(replace(last, index=KEEP, train=None, init_policy=None, task=replace(
                last.task, segment=k, base_offset_mm=(0.0, 0.0), base_path_mm=())))
        else:
            js.append(per_stroke[k][i][0])
    return js, "-".join("kk" if i == KEEP else f"{i:02d}" for i in pick)


def held_still(job: CandidateJob) -> CandidateJob:
    """A shared search's candidate held still (in its `still/` folder), as `pull3` holds it:
    its task does not observe the grasp site, so a finalist trained from it is `pull3`'s."""
    return replace(job, init_policy=None, out_dir=str(Path(job.out_dir) / "still"),
                   task=replace(job.task, site_obs=False))


def better_start(by_shared: tuple, held_still: tuple) -> tuple:
    """Of a candidate's (job, result) scored by the shared policy and held still, the one
    that cuts its nominal episode better (holding still on ties): its score ranks the
    candidate and, for a finalist, its policy is where training starts (none: from a still
    start, with the profile's offset search)."""
    score = lambda jr: ranking_score(jr[1]["score_mm2"], jr[1]["unstable"])  # noqa: E731
    return by_shared if score(by_shared) < score(held_still) else held_still


def _str(path) -> str | None:
    return None if path is None else str(path)


def _train_finalists(per_stroke, finalists: int, train: TrainConfig, selection_trials: int,
                     base: tuple, config: Config, executor, workers, ray_address, what: str,
                     quiet: bool, path_start: bool = False, offset_start: bool = False):
    """Train a policy for each stroke's best `finalists` candidates: fine-tune the shared
    policy they were scored by (into `candidates/S_NN/finetune/`) or, for candidates scored
    holding still, train one from scratch (`.../train/`); a finalist keeps the trained policy
    only where it scores better on the nominal episode and (`selection_trials` > 0) on the
    mean of that many varied selection trials of `config`; a fine-tuned one, and the shared
    policy it was refused for, only where they also cut those trials better than holding
    still (`jobs.cuts_with`; else the finalist holds still). `base` is (base_grid,
    base_search, base_path): with a grid, a finalist trained from scratch learns a residual
    pull around the best offset of the grid (`jobs.best_base_offset`, by `base_search`) or,
    with a `base_path` search and a whole-contour task (SDRLT), around the best path from it
    (`jobs.best_base_path`), and its task holds that base wherever the policy is kept. With
    `path_start`, such a path finalist's untrained start is its path: refused, it cuts along
    the path with no policy where that beats holding still on the selection trials; with
    `offset_start`, a multi-point finalist's is its offset (where not holding still) alike.
    Returns the updated per-stroke (job, result) lists and the number of policies trained."""
    base_grid, base_search, base_path = base
    picks = [(k, i) for k, s in enumerate(per_stroke) for i in np.argsort(
        [ranking_score(r["score_mm2"], r["unstable"]) for _, r in s], kind="stable")[:finalists]]
    jobs = [replace(job, train=train, selection_trials=selection_trials, selection_config=config,
                    base_grid=() if job.init_policy else base_grid, base_search=base_search,
                    base_path=None if job.init_policy or job.task.segment is not None
                    else base_path, path_start=path_start,
                    offset_start=offset_start and job.task.segment is not None,
                    out_dir=str(Path(job.out_dir) / ("finetune" if job.init_policy else "train")))
            for job in (per_stroke[k][i][0] for k, i in picks)]
    results = run_jobs(run_candidate, jobs, executor, workers, ray_address, what, quiet)
    out = [list(s) for s in per_stroke]
    for (k, i), job, res in zip(picks, jobs, results):
        start, before = out[k][i]
        res = gate_view(res, path_start or offset_start)
        kind = cuts_with(res, before)
        if kind == "trained":
            out[k][i] = (replace(job, task=based(job.task, res)),
                         {**res, "untrained_score_mm2": before["score_mm2"]})
        elif "start_score_mm2" in res:  # refused, a base start: its path or offset held, no
            if kind == "start":  # policy, or else held still
                out[k][i] = (replace(start, task=based(start.task, res)), {
                    **before, "score_mm2": res["start_score_mm2"],
                    "unstable": res["start_unstable"],
                    "selection_mm2": res["untrained_selection_mm2"]})
            else:
                out[k][i] = (start, {**before, "selection_mm2": res["still_selection_mm2"]})
        elif kind == "still":  # neither the fine-tune nor the shared policy beat holding still
            hold = held_still(start)
            out[k][i] = (hold, {**run_candidate(hold), "selection_mm2": res["still_selection_mm2"]})
        elif "untrained_selection_mm2" in res:  # refused: it cuts with its start, as scored
            out[k][i] = (start, {**before, "selection_mm2": res["untrained_selection_mm2"]})
    return out, len(jobs)


def path_start_of(search_dir) -> bool:
    """Whether a search's finalists start from their bases (its manifest's profile,
    `SearchProfile.path_start` or `offset_start`): how its gate reads their results
    (`jobs.gate_view`)."""
    prof = (finished(Path(search_dir) / "manifest.json") or {}).get("profile", {})
    return bool(prof.get("path_start", False) or prof.get("offset_start", False))


def based(task: TensionTaskConfig, res: dict) -> TensionTaskConfig:
    """`task` holding the base offset and path a finalist's result searched (where it did)."""
    if "base_offset_mm" in res:
        task = replace(task, base_offset_mm=tuple(res["base_offset_mm"]))
    if "base_path_mm" in res:
        task = replace(task, base_path_mm=tuple(tuple(k) for k in res["base_path_mm"]))
    return task


def best_single(scored: list) -> tuple:
    """SDRLT's final phase: of its (job, result) candidates, the stable one that cuts best,
    and by what: where more than one finalist was scored on selection trials, the one with
    the lowest selection mean (what it cuts with: its kept pull, its path, or holding still;
    every other candidate, held still, cut worse on the nominal sheet), else the one with
    the lowest nominal score."""
    ok = [jr for jr in scored if not jr[1]["unstable"]] or scored
    fins = [jr for jr in ok if "selection_mm2" in jr[1]]
    if len(fins) > 1:
        return (*min(fins, key=lambda jr: jr[1]["selection_mm2"]), "selection trials")
    return (*min(ok, key=lambda jr: jr[1]["score_mm2"]), "nominal episode")


def select_best(scores: list[float]) -> int:
    """Final phase: the combination with the lowest symmetric difference (first on ties)."""
    return int(np.argmin(scores))


def load_run(contour: Contour, run_dir, method: str, config: Config | None = None):
    """A finished search's cutting plan, per-stroke tasks and policy directories."""
    run = Path(run_dir)
    try:
        sel = json.loads((run / "selection.json").read_text())
        man = json.loads((run / "manifest.json").read_text())
    except FileNotFoundError:
        raise MdrltError(f"{run}: no finished search here; run `mdrlt search` into it "
                         "first") from None
    except ValueError:
        raise MdrltError(f"{run}: selection.json or manifest.json is damaged") from None
    if sel.get("variant") != method:
        raise MdrltError(f"{run}: holds a {sel.get('variant')} search, not {method}")
    if sel.get("contour") != contour.name:
        raise MdrltError(f"{run}: was searched for contour {sel.get('contour')!r}, "
                         f"not {contour.name!r}")
    config = config or Config()
    n = len(man["order"])
    whole = method == "sdrlt"
    pinches = sel["pinch_points"] * (n if whole else 1)
    bases = sel.get("base_offsets_mm", [(0.0, 0.0)] * len(sel["pinch_points"])) * \
        (n if whole else 1)  # searches before base offsets held still around the pinch
    sites = sel.get("site_obs", [None] * len(sel["pinch_points"])) * (n if whole else 1)
    paths = sel.get("base_paths_mm", [[]] * len(sel["pinch_points"])) * (n if whole else 1)
    tasks = [candidate_task(man, p, None if whole else k, config, b, o, w)
             for k, (p, b, o, w) in enumerate(zip(pinches, bases, sites, paths))]
    dirs = [None if d is None else run / d for d in (sel["policies"] * (n if whole else 1))]
    plan = CutPlan(tuple(man["order"]), man["reversed"], tuple(map(tuple, man["fixed_pins"])),
                   tuple(tuple(p) for p in pinches))
    return plan, tasks, dirs


def cut_with_run(contour: Contour, run_dir, method: str, trials: int, seed: int,
                 config: Config | None = None) -> MethodRun:
    """Evaluate a finished search's selection over seeded trials (same JSON as baselines)."""
    plan, tasks, dirs = load_run(contour, run_dir, method, config)
    return MethodRun(contour, method, seed, plan, evaluate_run(contour, tasks, dirs, trials, seed))


__all__ = ["PROFILES", "SearchProfile", "VARIANTS", "cut_with_run", "load_run", "plan_search", "run_search",
           "select_best", "setup_pins", "mdrlt2_pin_test"]
