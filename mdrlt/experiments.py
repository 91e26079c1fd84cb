"""Reproduce the seed's evaluation: every method on every contour with the same trials, then
Table 1, Fig. 8 (mean relative improvement over NTB) and Fig. 9 (reliability).

Output directory: `contours/<name>/<method>.json` (each method's trials, its seconds `wall_s`
and its CPU seconds `cpu_s`, of this process and its workers; written when done, so rerunning
resumes; a damaged one is redone), `contours/<name>/search_<method>/` (search runs),
`contours/<name>/settings.json` (what produced them: a rerun with other settings is refused,
see `mdrlt.rundir`), `table1.csv`, `table1.md`, `fig8.png`, `fig9.png`, `summary.json`.
On a contour without joint areas MDRLT-2 has no fixed pin and is MDRLT-1: its file repeats
MDRLT-1's results with `same_as: "mdrlt1"`, and it has no search of its own. A result taken
from another reproduction (`reuse`) names it in `reused_from`; a search that took its trained
candidates from one (`registry.CANDIDATES_IGNORE`) names it in `candidates_from`.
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
from mdrlt.registry import (BASELINE_CANDIDATES, BASELINES, CANDIDATES_IGNORE, DEFAULT_PROFILE,
                            IGNORES, LABELS, METHODS, PROFILES, SearchProfile, method_cost,
                            search_profile)
from mdrlt.search.executors import default_workers, run_jobs, worker_cpu_s
from mdrlt.rundir import (SETTINGS, claim, contour_settings, differences, finished, record,
                          write_json)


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
    if method == "mdrlt2" and not has_joint_areas(contour):
        # no joint area, no fixed pin: MDRLT-2 is MDRLT-1 (the same draw, policies and trials)
        twin = run_method(contour, "mdrlt1", out, trials, seed, profile, candidates, workers,
                          executor, ray_address, config, quiet, reuse)
        res = {**twin, "method": method, "same_as": "mdrlt1", "wall_s": 0.0, "cpu_s": 0.0}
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
    `contour` whose settings `ok(method, theirs, mine)` accepts (`mine` as JSON records it)."""
    mine = None if mine is None else json.loads(json.dumps(mine))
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
    for folder, res in _candidates_from(contour, method, _settings(out, contour, folders),
                                        folders):
        shutil.copytree(search_path(folder, contour, method) / "candidates",
                        search_path(out, contour, method) / "candidates", dirs_exist_ok=True)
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


def _cpu_s() -> float:
    """CPU seconds of this process (all its threads) and of the jobs its workers ran."""
    return time.process_time() + worker_cpu_s()


def profile_settings(profile: str) -> dict:
    """A profile's name and sizes, as run directories record them."""
    return dict(name=profile, search=record(search_profile(profile)),
                baseline_candidates=BASELINE_CANDIDATES[profile])


def run_settings(contour: Contour, trials: int, seed: int, profile: str, config: Config) -> dict:
    """What every result of a contour's folder depends on (its `settings.json`)."""
    return contour_settings(contour, trials=trials, seed=seed,
                            profile=profile_settings(profile), config=config.to_dict())


def recorded_regrasp_s(settings: dict) -> float:
    """The regrasp time of a run's settings record (records from before the field: instant)."""
    return settings["config"]["cut"].get("regrasp_s", CutConfig.LATER_FIELDS["regrasp_s"])


@dataclass(frozen=True)
class ContourJob:
    """Every method of one contour, in one process (a reproduction's unit of parallel work);
    the profile's sizes travel with it (a worker need not know its name)."""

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
                quiet: bool = False, bars: bool = True) -> dict[str, dict]:
    """{method: result} of the job's contour (resuming); `bars`: the searches' progress bars."""
    out = {}
    for m in job.methods:
        if not quiet:
            print(f"[reproduce] {job.contour.name} {LABELS[m]}", flush=True)
        out[m] = run_method(job.contour, m, job.out, job.trials, job.seed, job.search,
                            job.candidates, workers, executor, ray_address, job.config,
                            quiet or not bars, job.reuse)
    return out


def reproduce_cost(contour: Contour, method: str, trials: int, candidates: int,
                   profile, settings: dict | None = None, reuse=()) -> Counter:
    """`registry.method_cost` as a reproduction with the contour `settings` runs it: MDRLT-2
    on a contour without joint areas reuses MDRLT-1's results and costs nothing, and so does
    a result taken from one of the `reuse` folders; a search that takes its trained candidates
    from one trains nothing."""
    kind = reuse_kind(contour.name, method, settings, reuse)
    if kind == "result" or (method == "mdrlt2" and not has_joint_areas(contour)):
        return Counter()
    return method_cost(contour, method, trials, candidates, profile,
                       trained=kind != "candidates")


def _work(job: ContourJob) -> float:
    """A contour's expected work, to start the longest first: its episodes plus its training
    steps at 45 per episode (a 500-step batch of a segment task holds about 11 episodes)."""
    mine = _settings(job.out, job.contour.name, job.reuse)
    costs = [reproduce_cost(job.contour, m, job.trials, job.candidates, job.search, mine,
                            job.reuse) for m in job.methods]
    return sum(c["episodes"] + c["steps"] / 45 for c in costs)


def reproduce(contours: list[Contour], out_dir, methods=METHODS, trials: int = 10,
              seed: int = 0, profile: str = DEFAULT_PROFILE, workers=None, executor: str = "local",
              ray_address=None, config: Config | None = None, quiet: bool = False,
              overwrite: bool = False, reuse=()) -> dict:
    """Run everything (resuming) and write the tables and figures; returns the summary.
    A contour's folder holding other settings is refused before any work, unless
    `overwrite` (then it starts over). With several local workers and at least as many
    contours, each worker runs whole contours, the longest first (every contour is seeded on
    its own, so the results are those of one process); otherwise the contours run one by one,
    each search's jobs spread over the workers (or Ray). A result that one of the `reuse`
    reproduction folders holds, made with settings that differ only in what its method
    ignores, is copied instead of run (`reused`)."""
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
                       BASELINE_CANDIDATES[profile], config, tuple(map(Path, reuse)))
            for c in contours]
    pool = workers or default_workers()
    if executor == "local" and 1 < pool <= len(jobs):
        first = sorted(jobs, key=_work, reverse=True)
        # in a worker: each method's line, but no progress bars
        done = dict(zip((j.contour.name for j in first), run_jobs(
            partial(run_contour, quiet=quiet, bars=False), first, workers=pool,
            desc="reproduce: contours", quiet=quiet)))
        results = {c.name: done[c.name] for c in contours}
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
