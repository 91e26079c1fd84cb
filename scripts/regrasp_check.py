"""How much of MDRLT's gain needs a regrasp that takes no time? The finished MDRLT-1 and MDRLT-2
selections of `mdrlt reproduce` folders cut again on the same 10 trials, the sheet left unheld
for `regrasp_s` seconds each time the gripper moves to the next pinch point (`CutConfig.
regrasp_s`; fixed pins keep holding). The policies are those trained with an instant regrasp:
this measures what the selected plans lose, not what a search trained for it would choose.

SDRLT and the baselines keep one pinch point, so they never regrasp: their recorded trials are
the comparison. Prints markdown (gain over NTB per method and value, MDRLT-1 - SDRLT, shapes);
rows are kept in `--out` (JSON lines) and a rerun resumes.

`--arm` measures the time to take from our arm model instead: how long its regrasp leaves the
sheet unheld.

Usage: python scripts/regrasp_check.py runs/testbed_residual_a runs/testbed_residual_b \
    --regrasp 0.4 --out runs/regrasp/testbed.jsonl [--searched runs/anchors_regrasp]
       python scripts/regrasp_check.py --arm
"""

from __future__ import annotations

import argparse
import json
from dataclasses import replace
from pathlib import Path

import numpy as np
from shapes import JsonLines, cli, recorded_contour

from mdrlt.config import Config
from mdrlt.errors import MdrltError
from mdrlt.experiments import finished_methods, recorded_regrasp_s, search_path
from mdrlt.registry import LABELS, METHODS
from mdrlt.search.executors import run_jobs

REGRASPED = ("mdrlt1", "mdrlt2")  #: the methods whose pinch point changes between strokes
#: the Config of the recorded runs: the default but an instant regrasp (their time)
INSTANT = replace(Config(), cut=replace(Config().cut, regrasp_s=0.0))


def load(folders: list[Path]) -> dict:
    """{contour: (folder, settings, {method: result})} for contours with all six methods."""
    out = {}
    for f in folders:
        for name, res in finished_methods(f).items():
            if len(res) == len(METHODS):
                settings = json.loads((f / "contours" / name / "settings.json").read_text())
                out[name] = (f, settings, res)
    if not out:
        raise MdrltError("no contour with all six methods finished in " + ", ".join(map(str, folders)))
    return out


def cut_again(job: tuple) -> dict:
    """One method's selection on one contour, cut on the folder's trials with `regrasp_s`;
    the row is added to the JSON lines at `out` (if any) as soon as it is done."""
    from mdrlt.search.multipoint import cut_with_run
    folder, settings, method, regrasp_s, out = job
    config = INSTANT  # the default's with an instant regrasp (--regrasp-s 0)
    contour = recorded_contour(settings, config)
    cfg = replace(config, cut=replace(config.cut, regrasp_s=regrasp_s))
    run = cut_with_run(contour, search_path(folder, contour.name, method), method,
                       settings["trials"], settings["seed"], cfg).to_json()
    row = dict(shape=f"{contour.name}:{method}", contour=contour.name, method=method,
               mean_symmetric_difference_mm2=run["mean_symmetric_difference_mm2"],
               std_symmetric_difference_mm2=run["std_symmetric_difference_mm2"])
    JsonLines(out, dict(regrasp_s=regrasp_s)).add(row)
    return row


def measure(results: dict, values: list[float], out: Path | None, workers: int) -> dict:
    """{regrasp_s: {(contour, method): row}}, resuming from `out`."""
    stores = {v: JsonLines(out, dict(regrasp_s=v)) for v in values}
    todo = [(f, s, m, v, out) for v in values for name, (f, s, res) in results.items()
            for m in REGRASPED if res[m].get("same_as") is None
            and f"{name}:{m}" not in stores[v].done]
    rows = {v: dict(st.done) for v, st in stores.items()}
    for job, row in zip(todo, run_jobs(cut_again, todo, workers=workers, desc="regrasp: cuts")):
        rows[job[3]][row["shape"]] = row
    return {v: {(r["contour"], r["method"]): r for r in done.values()} for v, done in
            rows.items()}


def gain(ntb: float, score: float) -> float:
    return (ntb - score) / ntb


def variants(results: dict, rows: dict, searched: dict | None = None) -> dict:
    """{label: {(contour, method): mean mm²}} of MDRLT-1 and MDRLT-2: as recorded, cut again
    with each regrasp time (a pinless MDRLT-2 is its MDRLT-1), and searched with one."""
    out = {"0 (recorded)": {(n, m): r[2][m]["mean_symmetric_difference_mm2"]
                            for n, r in results.items() for m in REGRASPED}}
    for v, got in rows.items():
        out[f"{v:g} cut again"] = {
            (n, m): got[(n, r[2][m].get("same_as", m))]["mean_symmetric_difference_mm2"]
            for n, r in results.items() for m in REGRASPED}
    if searched:
        v, res = searched["regrasp_s"], searched["results"]
        out[f"{v:g} searched"] = {(n, m): res[n][m]["mean_symmetric_difference_mm2"]
                                  for n in results for m in REGRASPED}
    return out


def report(results: dict, columns: dict) -> list[str]:
    """Gains over NTB per method and variant, then MDRLT's scores shape by shape."""
    def score(name, m, label):
        if m in REGRASPED:
            return columns[label][(name, m)]
        return results[name][2][m]["mean_symmetric_difference_mm2"]

    names = list(results)
    lines = ["| regrasp (s) | " + " | ".join(LABELS[m] for m in ("sfp", "sdrlt", *REGRASPED))
             + " | MDRLT-1 − SDRLT | MDRLT-2 best on |", "| --- " * 7 + "|"]
    for label in columns:
        g = {m: np.mean([gain(results[n][2]["ntb"]["mean_symmetric_difference_mm2"],
                              score(n, m, label)) for n in names])
             for m in ("sfp", "sdrlt", *REGRASPED)}
        best = sum(score(n, "mdrlt2", label) <= min(score(n, m, label) for m in METHODS)
                   for n in names)
        lines.append(f"| {label} | " + " | ".join(f"{g[m]:+.3f}" for m in g) +
                     f" | {g['mdrlt1'] - g['sdrlt']:+.3f} | {best} of {len(names)} |")
    lines += ["", "| shape | closed | SDRLT mm² | " + " | ".join(
        f"{LABELS[m]}, {label}" for m in REGRASPED for label in columns) + " |",
        "| --- " * (3 + 2 * len(columns)) + "|"]
    for n in names:
        lines.append(f"| {n} | {'yes' if results[n][1]['closed'] else 'no'} | "
                     f"{score(n, 'sdrlt', None):.1f} | " + " | ".join(
                         f"{score(n, m, label):.1f}" for m in REGRASPED for label in columns)
                     + " |")
    return lines


def load_searched(folder: Path) -> dict:
    """A `mdrlt reproduce --methods mdrlt1 mdrlt2 --regrasp-s S` folder: its regrasp time and
    {contour: {method: result}} of the contours it finished."""
    res = {n: r for n, r in finished_methods(folder, ("ntb", *REGRASPED)).items()
           if len(r) == 1 + len(REGRASPED)}
    if not res:
        raise MdrltError(f"{folder}: no contour with NTB, MDRLT-1 and MDRLT-2 finished")
    name = next(iter(res))
    settings = json.loads((folder / "contours" / name / "settings.json").read_text())
    return dict(regrasp_s=recorded_regrasp_s(settings), results=res, settings=settings)


def check_searched(searched: dict, recorded: dict) -> None:
    """Refuse a searched folder that differs from the recorded run in more than the regrasp
    time (profile, trials, seed, the rest of the Config)."""
    from mdrlt.rundir import CONTOUR_KEYS, differences
    diff = [d for d in differences(recorded, searched["settings"])
            if d != "config.cut.regrasp_s" and d.split(".")[0] not in CONTOUR_KEYS]
    if diff:
        raise MdrltError(f"--searched: made with other settings than the recorded run: "
                         f"{', '.join(diff)}")


def arm_regrasp_s(pairs=(((30, 50), (70, 50)), ((50, 30), (50, 70)), ((40, 40), (60, 60)))):
    """Seconds our dVRK-like arm model (`--tools arm`) leaves the sheet unheld when the gripper
    moves from one pinch point (mm) to the next, on contour A: {"a -> b": s}."""
    from mdrlt.contours import load_contour, split_segments
    from mdrlt.episode import CutPlan, Episode
    from mdrlt.sim import simulator
    config = Config()
    config = replace(config, sim=replace(config.sim, tools="arm"))
    contour = load_contour("A")
    order = tuple(range(len(split_segments(contour))))
    grasp, times = simulator.CuttingSim._arm_grasp, []

    def timed(sim, v):  # from letting go to holding the next vertex, in simulated time
        t = sim.data.time
        grasp(sim, v)
        times.append(sim.data.time - t)

    simulator.CuttingSim._arm_grasp = timed
    try:
        out = {}
        for a, b in pairs:
            times.clear()
            Episode(contour, CutPlan(order, False, (), (a, b)), config).run()
            out[f"{a} -> {b}"] = round(times[-1], 3)  # the first grasp is the set-up's
        return out
    finally:
        simulator.CuttingSim._arm_grasp = grasp


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("folders", type=Path, nargs="*", help="`mdrlt reproduce` folders")
    ap.add_argument("--regrasp", type=float, nargs="+", default=[0.4], metavar="S",
                    help="seconds unheld per regrasp (default 0.4, our arm model's)")
    ap.add_argument("--searched", type=Path, metavar="FOLDER",
                    help="also MDRLT-1 and MDRLT-2 searched and trained with a regrasp time "
                         "(`mdrlt reproduce --methods mdrlt1 mdrlt2 --regrasp-s S`); only the "
                         "contours it finished are reported")
    ap.add_argument("--contours", nargs="+", metavar="NAME", help="only these contours")
    ap.add_argument("--arm", action="store_true",
                    help="only measure how long the arm model's regrasp leaves the sheet "
                         "unheld (prints JSON; the folders are not read)")
    ap.add_argument("--out", type=Path, help="JSON lines to keep the rows in (resumes)")
    ap.add_argument("--workers", type=int, default=None, help="processes (default: the cores)")
    args = ap.parse_args()
    if args.arm:
        print(json.dumps(dict(arm_regrasp_s=arm_regrasp_s())))
        return
    if not args.folders:
        raise MdrltError("name the `mdrlt reproduce` folders to check (or --arm)")
    if any(v <= 0 for v in args.regrasp):
        raise MdrltError("--regrasp: seconds > 0 (0 is the recorded run)")
    results = load(args.folders)
    if args.contours:
        results = {k: v for k, v in results.items() if k in args.contours}
    searched = load_searched(args.searched) if args.searched else None
    if searched:
        results = {k: v for k, v in results.items() if k in searched["results"]}
        if not results:
            raise MdrltError(f"{args.searched}: no contour in common with the recorded folders")
        check_searched(searched, next(iter(results.values()))[1])
        same = sum(searched["results"][k]["ntb"]["trials"] == v[2]["ntb"]["trials"]
                   for k, v in results.items())
        print(f"{args.searched}: NTB's trials as recorded on {same} of {len(results)} contours")
    rows = measure(results, args.regrasp, args.out, args.workers)
    print("\n".join([f"{len(results)} contours: {', '.join(results)}", ""] +
                    report(results, variants(results, rows, searched))))


if __name__ == "__main__":
    cli(main)
