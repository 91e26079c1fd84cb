"""How well SDRLT's gate chooses: each trained finalist of `mdrlt reproduce` folders' SDRLT
searches cut on the reproduction's evaluation trials with every option its gate chooses
among (its trained policy; its base, the searched path or offset held with no policy, where
it moved off holding still; holding still), against what the gate chose (`jobs.cuts_with`,
read as the search's profile reads it) and what simpler rules would have chosen from the
same stored scores: the best nominal episode, the best mean of the selection trials, always
the policy.

The evaluation trials never choose anything in a search (the selection trials are
disjoint); here they only measure the choices. The finalist the search chose cuts its option
exactly as the reproduction's SDRLT did: checked against its trials (`matches_reproduction`).
With `--more-selection N`, the gate also decides with N more selection trials of each option
(never an evaluation trial).

Prints one JSON line per finalist (resumable with `--out`), then a markdown table per rule:
the mean over finalists of the evaluation mean of the option it picks, how often that is the
best of the options (ties count: a policy no iterate improved is its start), and how often
it is worse than the best by more than the best's trial spread; then how well SDRLT's final
phase chose among the finalists so cut.

Usage: python scripts/gate_accuracy.py runs/anchors_pathstart [--workers 2] [--out F.jsonl]
       [--more-selection 5]
"""

from __future__ import annotations

import argparse
import json
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

import numpy as np
from shapes import JsonLines, cli, recorded_contour

from mdrlt.config import Config
from mdrlt.errors import MdrltError
from mdrlt.experiments import finished_methods, search_path
from mdrlt.registry import SELECTION_TRIAL0
from mdrlt.rundir import finished
from mdrlt.search.jobs import CandidateJob, HoldBase, candidate_score, still_start_pick
from mdrlt.search.multipoint import based, candidate_task, path_start_of
from mdrlt.train import load_policy

OPTIONS = ("trained", "base", "still")


def finalist_jobs(folder: Path) -> list[tuple[str, Path]]:
    """(contour, finalist folder) of every trained SDRLT finalist of a reproduction."""
    out = []
    for name, res in finished_methods(folder).items():
        if "sdrlt" in res:
            search = search_path(folder, name, "sdrlt")
            out += [(name, d.parent) for d in sorted(search.glob("candidates/*/train"))
                    if finished(d / "result.json") and finished(d.parent / "result.json")]
    return out


def options_of(trained: dict, held: dict, path_start: bool) -> dict:
    """A finalist's stored scores per option (nominal, selection mean; None: not scored) and
    the gate's choice among them."""
    base = "path_score_mm2" in trained
    scores = dict(trained=(trained["score_mm2"], trained.get("selection_mm2")),
                  base=(trained["path_score_mm2"], trained["path_selection_mm2"]) if base
                  else (None, None),
                  still=(held["score_mm2"], trained.get("untrained_selection_mm2")))
    return dict(scores=scores, gate=still_start_pick(trained, held, path_start))


def measure(item: tuple[str, str, str, int]) -> dict:
    """One finalist's row: its options' evaluation trials and its stored scores; with `more`
    > 0, also the gate's pick with that many more selection trials of each option."""
    folder, name, cand, more = item
    cand = Path(cand)
    search = cand.parent.parent
    path_start = path_start_of(search)
    manifest = json.loads((search / "manifest.json").read_text())
    config = Config()
    contour = recorded_contour(manifest, config)
    trained, held = finished(cand / "train" / "result.json"), finished(cand / "result.json")
    task = based(candidate_task(manifest, trained["pinch_mm"], None, config), trained)
    job = CandidateJob(contour, task, None, str(cand), manifest["seed"], trained["index"])
    moved = bool(task.base_path_mm) or any(task.base_offset_mm)
    policies = dict(trained=load_policy(cand / "train" / "policy.zip"),
                    base=HoldBase() if moved else None, still=None)
    chosen = finished(Path(folder) / "contours" / name / "sdrlt.json")  # (its trials: 0 on)
    evals = {k: [candidate_score(job, p, config, t)[0] for t in range(len(chosen["trials"]))]
             for k, p in policies.items() if k != "base" or moved}
    row = dict(shape=f"{Path(folder).name}/{name}/{cand.name}", contour=name,
               candidate=cand.name, evaluation_mm2=evals,
               **options_of(trained, held, path_start))
    if more:
        row["more_selection"] = _with_more_trials(job, policies, evals, trained, held, more,
                                                  path_start)
    if finished(search / "selection.json")["pinch_points"][0] == trained["pinch_mm"]:
        got = [r["symmetric_difference_mm2"] for r in chosen["trials"]]
        row["matches_reproduction"] = bool(np.allclose(evals[row["gate"]], got, atol=1e-3))
    return row


def _with_more_trials(job, policies, options, trained: dict, held: dict, more: int,
                      path_start: bool) -> dict:
    """The stored scores and the gate's pick (`options_of`) with `more` selection trials of
    each option after the stored ones (`SELECTION_TRIAL0` on, never an evaluation trial)."""
    n = len(trained["selection_trials_mm2"])
    extra = {k: [candidate_score(job, policies[k], job.task.config, SELECTION_TRIAL0 + n + t)[0]
                 for t in range(more)] for k in options}
    longer = dict(trained)
    for key, k in (("", "trained"), ("untrained_", "still"), ("path_", "base")):
        if f"{key}selection_trials_mm2" in trained and k in extra:
            longer[f"{key}selection_trials_mm2"] = trained[f"{key}selection_trials_mm2"] + extra[k]
            longer[f"{key}selection_mm2"] = float(np.mean(longer[f"{key}selection_trials_mm2"]))
    return dict(trials=n + more, **options_of(longer, held, path_start))


def summary(rows: list[dict]) -> list[str]:
    """Per rule: the mean evaluation score of its picks, how often it picks the best option,
    and how often it is worse than the best by more than the best's trial spread."""
    rules = dict(gate=lambda r: r["gate"],
                 nominal=lambda r: _best(r, 0),
                 selection=lambda r: _best(r, 1),
                 trained=lambda r: "trained")
    if rows and all("more_selection" in r for r in rows):
        n = rows[0]["more_selection"]["trials"]
        rules[f"gate, {n} selection trials"] = lambda r: r["more_selection"]["gate"]
    lines = ["| rule | mean evaluation score of its picks (mm²) | picks the best | worse than "
             "the best by more than its spread |", "| --- | --- | --- | --- |"]
    for rule, pick in {**rules, "best (the evaluation trials)": lambda r: _oracle(r)}.items():
        means, best, worse = [], 0, 0
        for r in rows:
            k, o = pick(r), _oracle(r)
            ev = r["evaluation_mm2"]
            means.append(np.mean(ev[k]))
            best += np.mean(ev[k]) <= np.mean(ev[o])  # (a tie: the same cut, often)
            worse += np.mean(ev[k]) - np.mean(ev[o]) > np.std(ev[o])
        lines.append(f"| {rule} | {np.mean(means):.2f} | {best} of {len(rows)} | {worse} |")
    return lines


def final_phase(rows: list[dict]) -> str:
    """SDRLT's final phase, per contour whose chosen finalist was measured: how often the
    chosen finalist (cut with its gate's pick) is the best finalist so cut, and the mean
    excess (mm²) over that best and over the best option of any finalist."""
    by = {}
    for r in rows:
        by.setdefault(r["shape"].rsplit("/", 1)[0], []).append(r)
    picked = lambda r: float(np.mean(r["evaluation_mm2"][r["gate"]]))  # noqa: E731
    best, over, over_any = 0, [], []
    for rs in by.values():
        chosen = [r for r in rs if "matches_reproduction" in r]
        if not chosen:
            continue
        top = min(map(picked, rs))
        best += picked(chosen[0]) <= top
        over.append(picked(chosen[0]) - top)
        over_any.append(picked(chosen[0]) - min(float(np.mean(v)) for r in rs
                                                for v in r["evaluation_mm2"].values()))
    return (f"The final phase chose the best finalist (each cut with its gate's pick) on {best} "
            f"of {len(over)} contours; the chosen one cut {np.mean(over):.2f} mm² above that "
            f"best on average, and {np.mean(over_any):.2f} above the best option of any "
            "finalist.") if over else "No contour's chosen finalist was measured."


def _best(row: dict, which: int) -> str:
    """The option with the lowest stored score (0: nominal, 1: selection mean)."""
    scored = {k: v[which] for k, v in row["scores"].items()
              if v[which] is not None and k in row["evaluation_mm2"]}
    return min(scored, key=lambda k: (scored[k], OPTIONS.index(k)))


def _oracle(row: dict) -> str:
    ev = row["evaluation_mm2"]
    return min(ev, key=lambda k: (np.mean(ev[k]), OPTIONS.index(k)))


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("folders", nargs="+", type=Path)
    ap.add_argument("--workers", type=int, default=1)
    ap.add_argument("--out", type=Path, help="JSON lines to resume from and append to")
    ap.add_argument("--more-selection", type=int, default=0, metavar="N",
                    help="also gate with N more selection trials of each option")
    args = ap.parse_args()
    if args.more_selection < 0:
        raise MdrltError("--more-selection must be at least 0")
    items = [(str(f), n, str(c), args.more_selection) for f in args.folders
             for n, c in finalist_jobs(f)]
    if not items:
        raise MdrltError("no trained SDRLT finalist in " + ", ".join(map(str, args.folders)))
    store = JsonLines(args.out, dict(options=OPTIONS, **(
        dict(more_selection=args.more_selection) if args.more_selection else {})))
    key = lambda i: f"{Path(i[0]).name}/{i[1]}/{Path(i[2]).name}"  # noqa: E731
    todo = [i for i in items if key(i) not in store.done]
    rows = [store.done[key(i)] for i in items if key(i) in store.done]
    with ProcessPoolExecutor(args.workers) as pool:
        for row in pool.map(measure, todo):
            store.add(row)
            rows.append(row)
            print(json.dumps(row), flush=True)
    print("\n".join(["", *summary(rows), "", final_phase(rows)]))
    checked = [r["matches_reproduction"] for r in rows if "matches_reproduction" in r]
    print(f"\n{len(rows)} finalists; the chosen finalist's option cut as the reproduction did on "
          f"{sum(checked)} of {len(checked)} searches.")


if __name__ == "__main__":
    cli(main)
