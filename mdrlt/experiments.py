"""Reproduce the seed's evaluation: every method on every contour with the same trials, then
Table 1, Fig. 8 (mean relative improvement over NTB) and Fig. 9 (reliability).

Output directory: `contours/<name>/<method>.json` (each method's trials, its seconds `wall_s`
and its CPU seconds `cpu_s`, of this process and its workers; written when done, so rerunning
resumes; a damaged one is redone), `contours/<name>/search_<method>/` (search runs),
`contours/<name>/settings.json` (what produced them: a rerun with other settings is refused,
see `mdrlt.rundir`), `table1.csv`, `table1.md`, `fig8.png`, `fig9.png`, `summary.json`; in a
pooled run, `contours/<name>/.<method>.lock` while a worker runs a learned method.
On a contour without joint areas MDRLT-2 has no fixed pin and is MDRLT-1: its file repeats
MDRLT-1's results with `same_as: "mdrlt1"`, and it has no search of its own; so does it where
the profile's pin test (`SearchProfile.choose_pins`) keeps none of its pins (with the test in
`pin_test`). A result taken
from another reproduction (`reuse`) names it in `reused_from`; a search that took its trained
candidates from one (`registry.CANDIDATES_IGNORE`) names it in `candidates_from`, and
where that search differs only in its residuals (`registry.PATHS_IGNORE`), it took its
evaluation phase and stroke paths too.
"""

from __future__ import annotations

import csv
import json
import shutil
import time
from collections import Counter
from dataclasses import dataclass
from functools import partial
from pathlib import Path

import numpy as np

from mdrlt.config import Config, CutConfig
from mdrlt.contours import Contour, get_testbed, joint_points, load_contour, split_segments
from mdrlt.errors import MdrltError
from mdrlt.methods import run_baseline
from mdrlt.registry import (BASELINES, CANDIDATES_IGNORE, DEFAULT_PROFILE,
                            IGNORES, LABELS, LEARNED, METHODS, PATHS_IGNORE, PROFILES,
                            SHARED_SEARCH,
                            SearchProfile, baseline_candidates, method_cost, search_profile)
from mdrlt.search.executors import default_workers, run_jobs, worker_cpu_s
from mdrlt.rundir import (SETTINGS, claim, clear_locks, contour_settings, current, differences,
                          finished, lock, locked, record, unlock, write_json)


def resolve_contours(specs: list[str]) -> list[Contour]:
    """`testbed`, a folder of .json/.npz contour files, or names/files."""
    out: list[Contour] = []
    for s in specs or ["testbed"]:
        if s == "testbed":
            out += list(get_testbed().values())
        elif Path(s).is_dir():
            files = sorted(p for p in Path(s).iterdir() if p.suffix in (".json", ".npz"))
            if not files:
                raise MdrltError(f"{s}: no .json or .npz contour files in this folder")
            out += [load_contour(f) for f in files]
        else:
            out.append(load_contour(s))
    names = [c.name for c in out]
    if len(set(names)) != len(names):
        raise MdrltError(f"contour names repeat: {sorted(n for n in set(names) if names.count(n) > 1)}")
    return out


def method_path(folder, contour: str, method: str) -> Path:
    """Where a reproduction folder keeps a method's result on a contour."""
    return Path(folder) / "contours" / contour / f"{method}.json"


def search_path(folder, contour: str, method: str) -> Path:
    """Where a reproduction folder keeps a learned method's search on a contour."""
    return Path(folder) / "contours" / contour / f"search_{method}"


def finished_methods(folder, methods=METHODS) -> dict[str, dict[str, dict]]:
    """{contour: {method: result}} of a reproduction folder's finished methods, contours in
    name order (a damaged result counts as unfinished)."""
    root = Path(folder) / "contours"
    if not root.is_dir():
        raise MdrltError(f"{folder}: not a `mdrlt reproduce` folder (no contours/)")
    return {d.name: {m: r for m in methods if (r := finished(method_path(folder, d.name, m)))
                     is not None} for d in sorted(root.iterdir()) if d.is_dir()}


def run_method(contour: Contour, method: str, out: Path, trials: int, seed: int,
               profile: str | SearchProfile, candidates: int, workers, executor, ray_address,
               config: Config, quiet: bool, reuse=()) -> dict:
    """One method's result on one contour (resuming, or reusing one of the `reuse` folders'):
    a baseline choosing from `candidates` pinch points, or a search of `profile` and its
    trials."""
    path = method_path(out, contour.name, method)
    if (res := finished(path)) is not None or (res := reused(contour.name, method, out, reuse)):
        return res
    if repeats_mdrlt1(contour, method, profile, config):  # the same draw, policies and trials
        twin = run_method(contour, "mdrlt1", out, trials, seed, profile, candidates, workers,
                          executor, ray_address, config, quiet, reuse)
        res = {**twin, "method": method, "same_as": "mdrlt1", "wall_s": 0.0, "cpu_s": 0.0}
        if (test := pin_test(contour, profile, config)) is not None:
            res["pin_test"] = test  # it kept no pin
        write_json(path, res)
        return res
    start, cpu, seeded = time.perf_counter(), _cpu_s(), None
    if method in BASELINES:
        run = run_baseline(contour, method, trials, seed, config, candidates=candidates,
                           quiet=quiet)
    else:
        from mdrlt.search.multipoint import cut_with_run, run_search
        search_dir = search_path(out, contour.name, method)
        seeded = reused_candidates(contour.name, method, out, reuse)
        run_search(contour, method, search_dir, profile, seed, config, workers, executor,
                   ray_address, quiet)
        run = cut_with_run(contour, search_dir, method, trials, seed, config)
    # this sitting's seconds (a method resumed part-way counts what was left)
    res = {**run.to_json(), "wall_s": round(time.perf_counter() - start, 1),
           "cpu_s": round(_cpu_s() - cpu, 1)}
    if seeded:
        res["candidates_from"] = seeded
    path.parent.mkdir(parents=True, exist_ok=True)
    write_json(path, res)
    return res


def reusable(method: str, recorded: dict, settings: dict, ignores: dict = IGNORES) -> bool:
    """Whether a result of `method` made with the `recorded` contour settings is the one the
    `settings` would make: they differ only in what the method ignores (`registry.IGNORES`;
    `registry.CANDIDATES_IGNORE` for a search's trained candidates)."""
    return set(differences(recorded, settings)) <= set(ignores.get(method, ()))


def _reusable_from(contour: str, method: str, mine: dict | None, folders, ok):
    """(folder, its result) for each of the `folders` with a finished result of `method` on
    `contour` whose settings `ok(method, theirs, mine)` accepts (`mine` as a record made now
    holds it: with this process's versions, so no result of another MuJoCo is taken)."""
    mine = None if mine is None else current(json.loads(json.dumps(mine)))
    for folder in folders if mine is not None else ():
        res = finished(method_path(folder, contour, method))
        theirs = finished(Path(folder) / "contours" / contour / SETTINGS)
        if res is not None and theirs is not None and ok(method, theirs, mine):
            yield folder, res


def _settings(out: Path, contour: str, folders) -> dict | None:
    """`out`'s recorded settings of `contour` where there are `folders` to reuse from."""
    return finished(Path(out) / "contours" / contour / SETTINGS) if folders else None


def _candidates_from(contour: str, method: str, mine: dict | None, folders):
    """(folder, its result) for each of the `folders` whose search of `method` on `contour`
    trained the candidates `mine` would (`registry.CANDIDATES_IGNORE`)."""
    ok = partial(reusable, ignores=CANDIDATES_IGNORE)
    for folder, res in _reusable_from(contour, method, mine, folders, ok):
        if (search_path(folder, contour, method) / "candidates").is_dir():
            yield folder, res


def reuse_kind(contour: str, method: str, mine: dict | None, folders) -> str | None:
    """What a reproduction with the settings `mine` would take from the `folders` for
    `method` on `contour`: "result", "candidates" or None."""
    if next(_reusable_from(contour, method, mine, folders, reusable), None):
        return "result"
    return "candidates" if next(_candidates_from(contour, method, mine, folders), None) \
        else None


def reused_candidates(contour: str, method: str, out: Path, folders) -> str | None:
    """Seed `out`'s search of `method` on `contour` with the trained candidates of the first of
    the `folders` whose search trained the same ones (`registry.CANDIDATES_IGNORE`), so that
    the search resumes them and runs only its evaluation phase; returns that folder (where
    they came from originally), or None."""
    settings = _settings(out, contour, folders)
    for folder, res in _candidates_from(contour, method, settings, folders):
        theirs, mine = search_path(folder, contour, method), search_path(out, contour, method)
        shutil.copytree(theirs / "candidates", mine / "candidates", dirs_exist_ok=True)
        if reusable(method, finished(Path(folder) / "contours" / contour / SETTINGS),
                    current(json.loads(json.dumps(settings))),
                    PATHS_IGNORE):  # its evaluation phase and stroke paths too
            from mdrlt.search.stroke_paths import FOLDER  # (with its residuals: each is
            for part in ("combinations", FOLDER):  # trained again unless made as it would be)
                if (theirs / part).is_dir():
                    shutil.copytree(theirs / part, mine / part, dirs_exist_ok=True)
        return res.get("candidates_from", res.get("reused_from", str(folder)))
    return None


def reused(contour: str, method: str, out: Path, folders) -> dict | None:
    """The first of the reproduction `folders` with a finished, `reusable` result of `method`
    on `contour` for `out`'s settings, copied into `out` with its search; None if none has."""
    for folder, res in _reusable_from(contour, method, _settings(out, contour, folders),
                                      folders, reusable):
        if search_path(folder, contour, method).is_dir():
            shutil.copytree(search_path(folder, contour, method), search_path(out, contour, method),
                            dirs_exist_ok=True)
        res = {**res, "reused_from": res.get("reused_from", str(folder))}
        write_json(method_path(out, contour, method), res)
        return res
    return None


def has_joint_areas(contour: Contour) -> bool:
    """Whether MDRLT-2's setup phase pins anything on `contour` (one fixed pin per joint)."""
    return len(joint_points(contour, split_segments(contour))) > 0


def repeats_mdrlt1(contour: Contour, method: str, profile: str | SearchProfile | None = None,
                   config: Config | None = None) -> bool:
    """MDRLT-2 where its setup phase welds no fixed pin, so MDRLT-1's results: on a contour
    without joint areas or, with a `profile` whose pin test (`choose_pins`) keeps none of them
    for this `config`, there too (that test runs here unless cached: after the contour's NTB,
    the cutting order is known; without a `profile`, only the joint areas count)."""
    if method != "mdrlt2":
        return False
    if not has_joint_areas(contour):
        return True
    test = None if profile is None else pin_test(contour, profile, config or Config())
    return test is not None and not test["kept"]


def pin_test(contour: Contour, profile: str | SearchProfile, config: Config) -> dict | None:
    """MDRLT-2's pin test with `profile` (`multipoint.mdrlt2_pin_test`), once per process;
    None where the profile has none (nothing is run) or the contour no joint area."""
    if not search_profile(profile).choose_pins:
        return None
    key = json.dumps([contour.name, np.round(contour.points, 6).tolist(), contour.closed,
                      record(search_profile(profile)), config.to_dict()])
    if key not in _PIN_TESTS:
        from mdrlt.search.multipoint import mdrlt2_pin_test
        _PIN_TESTS[key] = mdrlt2_pin_test(contour, profile, config)
    return _PIN_TESTS[key]


_PIN_TESTS: dict[str, dict | None] = {}


def _cpu_s() -> float:
    """CPU seconds of this process (all its threads) and of the jobs its workers ran."""
    return time.process_time() + worker_cpu_s()


def profile_settings(profile: str) -> dict:
    """A profile's name and sizes, as run directories record them."""
    prof = search_profile(profile)
    return dict(name=profile, search=record(prof), baseline_candidates=baseline_candidates(profile),
                **({"shared_search": SHARED_SEARCH} if prof.policy == "shared" else {}))


def run_settings(contour: Contour, trials: int, seed: int, profile: str, config: Config) -> dict:
    """What every result of a contour's folder depends on (its `settings.json`)."""
    return contour_settings(contour, trials=trials, seed=seed,
                            profile=profile_settings(profile), config=config.to_dict())


def recorded_regrasp_s(settings: dict) -> float:
    """The regrasp time of a run's settings record (records from before the field: instant)."""
    return settings["config"]["cut"].get("regrasp_s", CutConfig.LATER_FIELDS["regrasp_s"])


@dataclass(frozen=True)
class ContourJob:
    """Every method of one contour (a reproduction's unit of parallel work; in a pool, an idle
    worker may take some of its learned methods: `help_contours`); the profile's sizes travel
    with it (a worker need not know its name)."""

    contour: Contour
    methods: tuple
    out: Path
    trials: int
    seed: int
    search: SearchProfile
    candidates: int  #: the baselines' pinch-point candidates
    config: Config
    reuse: tuple = ()  #: reproduction folders whose reusable results it takes (`reused`)


def run_contour(job: ContourJob, workers=1, executor: str = "local", ray_address=None,
                quiet: bool = False, bars: bool = True, shared: bool = False,
                poll_s: float = 5.0) -> dict[str, dict]:
    """{method: result} of the job's contour (resuming); `bars`: the searches' progress bars.
    `shared`: other workers of a pooled run may help (`help_contours`), so each learned method
    is locked before it starts, and one that a helper holds is waited for instead."""
    out, helped = {}, []
    for m in job.methods:
        path = method_path(job.out, job.contour.name, m)
        if shared and _helpable(job, m) and finished(path) is None and not lock(path):
            helped.append(m)
            continue
        if repeats_mdrlt1(job.contour, m, job.search, job.config) and "mdrlt1" in helped:
            helped.remove("mdrlt1")
            out["mdrlt1"] = _wait_for(job, "mdrlt1", quiet, poll_s)
        if not quiet:
            print(f"[reproduce] {job.contour.name} {LABELS[m]}", flush=True)
        try:
            out[m] = _run(job, m, workers, executor, ray_address, quiet or not bars)
        finally:
            if shared:
                unlock(path)
    for m in helped:
        out[m] = _wait_for(job, m, quiet, poll_s)
    return {m: out[m] for m in job.methods}


def _run(job: ContourJob, method: str, workers=1, executor: str = "local", ray_address=None,
         quiet: bool = True) -> dict:
    return run_method(job.contour, method, job.out, job.trials, job.seed, job.search,
                      job.candidates, workers, executor, ray_address, job.config, quiet,
                      job.reuse)


def _helpable(job: ContourJob, method: str) -> bool:
    """Whether another worker may run this method of the job's contour: a learned method with
    a search of its own (MDRLT-2's pin test runs here unless cached: ask once the contour's
    NTB is done)."""
    return method in LEARNED and not repeats_mdrlt1(job.contour, method, job.search, job.config)


def _ntb_done(job: ContourJob) -> bool:
    """Whether the job's NTB has chosen the cutting order (the learned methods start then)."""
    return finished(method_path(job.out, job.contour.name, "ntb")) is not None


def _wait_for(job: ContourJob, method: str, quiet: bool, poll_s: float) -> dict:
    """The result of a method that another worker runs (a failed worker stops the run)."""
    path = method_path(job.out, job.contour.name, method)
    if not quiet and finished(path) is None:
        print(f"[reproduce] {job.contour.name} {LABELS[method]}: waiting for the worker "
              "that runs it", flush=True)
    while (res := finished(path)) is None:
        time.sleep(poll_s)
    return res


@dataclass(frozen=True)
class HelpJob:
    """An idle worker's part of a pooled reproduction (`help_contours`)."""

    jobs: tuple  #: the run's ContourJobs


def help_contours(jobs, quiet: bool = False, poll_s: float = 5.0) -> list[tuple[str, str]]:
    """What an idle worker does at the end of a pooled reproduction: it runs the learned
    methods that no worker has started, of contours that others own, the longest first, each
    once its contour's NTB has chosen the cutting order; it returns the (contour, method) it
    ran when every such method has been started."""
    ran = []
    while True:
        # a method whose contour has no NTB yet may turn out to have no search of its own
        # (MDRLT-2 without pins): ask `_helpable` once the cutting order is known
        todo = [(j, m) for j in jobs for m in j.methods
                if m in LEARNED and not repeats_mdrlt1(j.contour, m)
                and not locked(p := method_path(j.out, j.contour.name, m))
                and finished(p) is None and (not _ntb_done(j) or _helpable(j, m))]
        if not todo:
            return ran
        ready = [(j, m) for j, m in todo if _ntb_done(j)]
        for j, m in sorted(ready, key=lambda t: _method_work(*t), reverse=True):
            path = method_path(j.out, j.contour.name, m)
            if lock(path):
                try:
                    if not quiet:
                        print(f"[reproduce] {j.contour.name} {LABELS[m]} (an idle worker)",
                              flush=True)
                    _run(j, m)
                    ran.append((j.contour.name, m))
                finally:
                    unlock(path)
                break
        else:
            time.sleep(poll_s)


def _pool_unit(unit, quiet: bool = False):
    """A pooled reproduction's unit of work in a worker: a whole contour (no progress bars),
    or an idle worker's help."""
    if isinstance(unit, HelpJob):
        return help_contours(unit.jobs, quiet)
    return run_contour(unit, quiet=quiet, bars=False, shared=True)


def reproduce_cost(contour: Contour, method: str, trials: int, candidates: int,
                   profile, settings: dict | None = None, reuse=()) -> Counter:
    """`registry.method_cost` as a reproduction with the contour `settings` runs it: MDRLT-2
    on a contour without joint areas reuses MDRLT-1's results and costs nothing, and so does
    a result taken from one of the `reuse` folders; a search that takes its trained candidates
    from one trains nothing."""
    kind = reuse_kind(contour.name, method, settings, reuse)
    if kind == "result" or repeats_mdrlt1(contour, method):
        return Counter()
    return method_cost(contour, method, trials, candidates, profile,
                       trained=kind != "candidates")


def _method_work(job: ContourJob, method: str) -> float:
    """A method's expected work on the job's contour: its episodes plus its training steps
    at 45 per episode (a 500-step batch of a segment task holds about 11 episodes)."""
    c = reproduce_cost(job.contour, method, job.trials, job.candidates, job.search,
                       _settings(job.out, job.contour.name, job.reuse), job.reuse)
    return c["episodes"] + c["steps"] / 45


def _work(job: ContourJob) -> float:
    """A contour's expected work, to start the longest first."""
    return sum(_method_work(job, m) for m in job.methods)


def reproduce(contours: list[Contour], out_dir, methods=METHODS, trials: int = 10,
              seed: int = 0, profile: str = DEFAULT_PROFILE, workers=None, executor: str = "local",
              ray_address=None, config: Config | None = None, quiet: bool = False,
              overwrite: bool = False, reuse=()) -> dict:
    """Run everything (resuming) and write the tables and figures; returns the summary.
    A contour's folder holding other settings is refused before any work, unless
    `overwrite` (then it starts over). With several local workers and at least as many
    contours, each worker runs whole contours, the longest first, and a worker that finds
    none left runs the learned methods that the others have not started (every method is
    seeded on its own, so the results are those of one process); otherwise the contours run
    one by one, each search's jobs spread over the workers (or Ray). A result that one of the
    `reuse` reproduction folders holds, made with settings that differ only in what its
    method ignores, is copied instead of run (`reused`)."""
    unknown = [m for m in methods if m not in METHODS]
    if unknown:
        raise MdrltError(f"unknown methods {unknown}; choose from {', '.join(METHODS)}")
    if "ntb" not in methods:
        methods = ("ntb", *methods)  # the reference of the relative improvements
    out = Path(out_dir)
    config = config or Config()
    claim({out / "contours" / c.name: run_settings(c, trials, seed, profile, config)
           for c in contours}, overwrite)
    jobs = [ContourJob(c, tuple(methods), out, trials, seed, PROFILES[profile],
                       baseline_candidates(profile), config, tuple(map(Path, reuse)))
            for c in contours]
    pool = workers or default_workers()
    if executor == "local" and 1 < pool <= len(jobs):
        first = sorted(jobs, key=_work, reverse=True)
        for j in first:
            clear_locks(j.out / "contours" / j.contour.name)
        # after the contours, each worker that finds none left helps the others (HelpJob)
        units = [*first, *[HelpJob(tuple(first))] * (pool - 1)]
        done = run_jobs(partial(_pool_unit, quiet=quiet), units, workers=pool,
                        desc="reproduce: contours, then helpers", quiet=quiet)
        results = {j.contour.name: r for j, r in zip(first, done)}
        results = {c.name: results[c.name] for c in contours}
    else:
        results = {j.contour.name: run_contour(j, workers, executor, ray_address, quiet)
                   for j in jobs}
    summary = summarize(results, methods, dict(trials=trials, seed=seed, profile=profile),
                        closed={c.name: c.closed for c in contours})
    write_outputs(summary, out)
    return summary


def summarize(results: dict, methods, settings: dict, closed: dict | None = None) -> dict:
    """Every number of the table and figures (and the mean improvement over closed and over
    open contours)."""
    per_contour = {}
    for name, by_method in results.items():
        ntb = by_method["ntb"]["mean_symmetric_difference_mm2"]
        per_contour[name] = {
            m: dict(trials=[t["symmetric_difference_mm2"] for t in r["trials"]],
                    mean=r["mean_symmetric_difference_mm2"], std=r["std_symmetric_difference_mm2"],
                    improvement_over_ntb=round((ntb - r["mean_symmetric_difference_mm2"]) /
                                               ntb, 4) if ntb > 0 else 0.0,
                    unstable_trials=sum(t["unstable"] for t in r["trials"]))
            for m, r in by_method.items()}
        best = min(methods, key=lambda m: per_contour[name][m]["mean"])
        per_contour[name]["best"] = best  # the first listed on ties; `best_on` counts each
    overall = {}
    for m in methods:
        imp = [per_contour[n][m]["improvement_over_ntb"] for n in results]
        spread = [per_contour[n][m]["std"] for n in results]
        overall[m] = dict(mean_improvement_over_ntb=round(float(np.mean(imp)), 4),
                          std_improvement_over_ntb=round(float(np.std(imp)), 4),
                          mean_spread_mm2=round(float(np.mean(spread)), 3),
                          std_spread_mm2=round(float(np.std(spread)), 3),
                          best_on=sum(per_contour[n][m]["mean"] == min(
                              per_contour[n][k]["mean"] for k in methods) for n in results),
                          mean_score_mm2=round(float(np.mean(
                              [per_contour[n][m]["mean"] for n in results])), 3))
        for kind, flag in (("closed", True), ("open", False)):
            sel = [per_contour[n][m]["improvement_over_ntb"] for n in results
                   if closed and closed.get(n) == flag]
            overall[m][f"mean_improvement_{kind}"] = round(float(np.mean(sel)), 4) if sel else None
    return dict(settings=settings, methods=list(methods), contours=per_contour,
                overall=overall, closed=closed or {})


def write_outputs(summary: dict, out: Path):
    out.mkdir(parents=True, exist_ok=True)
    methods, per = summary["methods"], summary["contours"]
    with open(out / "table1.csv", "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["contour", "method", "trial", "symmetric_difference_mm2"])
        for name, by in per.items():
            for m in methods:
                for i, v in enumerate(by[m]["trials"]):
                    w.writerow([name, m, i, v])
                w.writerow([name, m, "mean", by[m]["mean"]])
    lines = ["| contour | " + " | ".join(LABELS[m] for m in methods) + " |",
             "| --- |" + " --- |" * len(methods)]
    for name, by in per.items():
        cells = []
        for m in methods:
            txt = f"{by[m]['mean']:.1f} ± {by[m]['std']:.1f}"
            cells.append(f"**{txt}**" if by["best"] == m else txt)
        lines.append(f"| {name} | " + " | ".join(cells) + " |")
    trials = "\n".join(f"- {name} {LABELS[m]}: " + ", ".join(f"{v:.1f}" for v in by[m]["trials"])
                       for name, by in per.items() for m in methods)
    (out / "table1.md").write_text(
        "Symmetric difference (mm², mean ± std over trials; best mean in bold)\n\n"
        + "\n".join(lines) + "\n\nEvery trial:\n\n" + trials + "\n")
    _figures(summary, out)
    write_json(out / "summary.json", summary)


def _figures(summary: dict, out: Path):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    methods, ov = summary["methods"], summary["overall"]
    labels = [LABELS[m] for m in methods]
    for name, key, err, ylabel, title in (
            ("fig8.png", "mean_improvement_over_ntb", "std_improvement_over_ntb",
             "relative improvement over NTB", "Fig. 8: accuracy (mean over contours)"),
            ("fig9.png", "mean_spread_mm2", "std_spread_mm2",
             "std of symmetric difference over trials (mm²)",
             "Fig. 9: reliability (mean over contours)")):
        fig, ax = plt.subplots(figsize=(6, 3.6), dpi=120)
        ax.bar(labels, [ov[m][key] for m in methods], yerr=[ov[m][err] for m in methods],
               capsize=4, color=["0.6", "tab:olive", "tab:cyan", "tab:orange", "tab:purple",
                                 "tab:red"][:len(methods)])
        ax.axhline(0, color="k", lw=0.8)
        ax.set_ylabel(ylabel)
        ax.set_title(title, fontsize=10)
        fig.tight_layout()
        plotted = {m: [ov[m][key], ov[m][err]] for m in methods}
        fig.savefig(out / name, metadata={"Description": json.dumps(plotted)})
        plt.close(fig)
