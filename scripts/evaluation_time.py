"""Where a `mdrlt reproduce` evaluation's time went, from its folders' files; prints one JSON
object per folder and one for all of them together.

- `methods_wall_s`: the sum of the methods' own `wall_s` (a method resumed part-way counts only
  what was left); `methods_cpu_s`: the same for `cpu_s`, where recorded (since 04a9a81),
  and `cpu_s_by_method` per method;
- `training_s`: the learned methods' training runs (their `progress.csv` seconds, keep-best
  nominal episodes included): the finalists', fine-tunes of the shared policy among them, and
  in a profile that trains every candidate (`paper`) each candidate's;
- `policy_s`: per learned method, how many policies those runs trained and the median, least
  and most seconds of one;
- `base_search_s`, `path_search_s`, `selection_s`: a finalist's offset search (from the end
  of the job before it to its `train_base.json`), its pull-path search (`paths`: from there
  to its `train_path.json`) and its nominal and selection episodes after training (from
  `nominal_scores.json` to its `result.json`), by the files' times, which is right for runs of
  one worker (finalists one after another); a gap over 1,000 s (the run was stopped there)
  or below 0 (finalists ran side by side) is left out, counted in `finalists_skipped`;
- `stroke_paths_s`: a multi-point search's stroke paths (`refined`: from its last combination
  file to its last `stroke_paths/K.json`), left out where over 1,000 s;
- `other_s`: the rest (baselines, candidates ranked holding still, combinations, trials;
  a method resumed part-way makes it too small: its training counts in full; so does a
  method whose policies trained side by side on several workers, below 0 where they
  overlapped most of its wall time);
- `base_search_descent_s`: `base_search_s` scaled, finalist by finalist, by the share of its
  grid that `lattice_descent` scores (`scripts/base_search_replay.py`): what the descent would
  have taken;
- `mdrlt2_without_pins_s`: MDRLT-2's seconds on contours where it has no fixed pin (where the
  reproduction now repeats MDRLT-1's result instead).

A result copied by `mdrlt reproduce --reuse` keeps the seconds of the run that made it: time
the folders that made them, not the reusing one.

Usage: python scripts/evaluation_time.py runs/anchors_residual_a runs/anchors_residual_b
"""

from __future__ import annotations

import argparse
from collections import Counter
import json
from pathlib import Path

import numpy as np
from base_search_replay import replay
from shapes import cli

from mdrlt.experiments import finished_methods, search_path
from mdrlt.registry import LEARNED
from mdrlt.rundir import finished
from mdrlt.train import read_progress

GAP_S = 1000.0  #: a phase this long between two files means the run was stopped there


def finalists(search: Path) -> list[dict]:
    """Each finalist's phases (s), in the order they ran: trained from a still start after
    its offset search (`train/`, beside `train_base.json`; `still/train/` in a `shared`
    search) or fine-tuned from the shared policy (`finetune/`, no offset search)."""
    ranked = [p.stat().st_mtime for g in ("candidates/*/result.json",
                                          "candidates/*/still/result.json")
              for p in search.glob(g)]
    if not ranked:
        return []
    runs = [d for g in ("candidates/*/train", "candidates/*/still/train", "candidates/*/finetune")
            for d in search.glob(g)
            if (d / "result.json").is_file() and (d / "nominal_scores.json").is_file()]
    out, prev = [], max(ranked)
    for train in sorted(runs, key=lambda d: (d / "result.json").stat().st_mtime):
        base = train.with_name("train_base.json")
        t_nominal = (train / "nominal_scores.json").stat().st_mtime
        t_done = (train / "result.json").stat().st_mtime
        training = sum(float(r["wall_s"]) for r in read_progress(train))
        searched = train.name == "train" and base.is_file()
        walk = train.with_name("train_path.json")
        walked = searched and walk.is_file()
        r = replay(base) if searched else None
        out.append(dict(base=base.stat().st_mtime - prev if searched else 0.0,
                        path=walk.stat().st_mtime - base.stat().st_mtime if walked else 0.0,
                        selection=t_done - t_nominal, training=training,
                        descent_share=r["scored"] / r["grid"] if r else 1.0))
        prev = t_done
    return out


def candidate_policies(search: Path) -> list[float]:
    """Training seconds of each candidate that finished training in its own folder (`paper`:
    every candidate, no finalists)."""
    return [sum(float(r["wall_s"]) for r in read_progress(d))
            for d in sorted(search.glob("candidates/*"))
            if (d / "progress.csv").is_file() and (d / "result.json").is_file()]


def stroke_paths(search: Path) -> float | None:
    """Seconds of a multi-point search's stroke paths, from its last combination file to its
    last `stroke_paths/K.json` (None: none, or a gap over `GAP_S`)."""
    combos = [p.stat().st_mtime for p in search.glob("combinations/*.json")]
    strokes = [p.stat().st_mtime for p in search.glob("stroke_paths/*.json")]
    if not (combos and strokes) or not 0 <= max(strokes) - max(combos) <= GAP_S:
        return None
    return max(strokes) - max(combos)


def breakdown(folders: list[Path]) -> dict:
    wall = cpu = base = path = descent = selection = no_pins = strokes = 0.0
    skipped, by_method, policies = 0, Counter(), {}
    for f in folders:
        for name, res in finished_methods(f).items():
            wall += sum(r.get("wall_s", 0.0) for r in res.values())
            cpu += sum(r.get("cpu_s", 0.0) for r in res.values())
            by_method.update({m: r.get("cpu_s", 0.0) for m, r in res.items()})
            man = finished(search_path(f, name, "mdrlt2") / "manifest.json")
            if "mdrlt2" in res and (res["mdrlt2"].get("same_as") or
                                    (man is not None and not man["fixed_pins"])):
                no_pins += res["mdrlt2"].get("wall_s", 0.0)
            for m in LEARNED:
                strokes += stroke_paths(search_path(f, name, m)) or 0.0
                seconds = policies.setdefault(m, [])
                seconds += candidate_policies(search_path(f, name, m))
                for ph in finalists(search_path(f, name, m)):
                    seconds.append(ph["training"])
                    if not all(0 <= ph[k] <= GAP_S for k in ("base", "path", "selection")):
                        skipped += 1
                        continue
                    base += ph["base"]
                    path += ph["path"]
                    descent += ph["base"] * ph["descent_share"]
                    selection += ph["selection"]
    training = sum(sum(v) for v in policies.values())
    r = lambda v: round(v, 1)  # noqa: E731
    spread = {m: dict(policies=len(v), median=r(float(np.median(v))), least=r(min(v)),
                      most=r(max(v))) for m, v in policies.items() if v}
    return dict(methods_wall_s=r(wall), methods_cpu_s=r(cpu),
                cpu_s_by_method={m: r(v) for m, v in by_method.items()}, training_s=r(training),
                policy_s=spread,
                base_search_s=r(base), path_search_s=r(path), selection_s=r(selection),
                stroke_paths_s=r(strokes),
                other_s=r(wall - training - base - path - selection - strokes),
                finalists_skipped=skipped,
                base_search_descent_s=r(descent), mdrlt2_without_pins_s=r(no_pins))


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("folders", type=Path, nargs="+")
    args = ap.parse_args()
    out = {str(f): breakdown([f]) for f in args.folders}
    if len(args.folders) > 1:
        out["all"] = breakdown(args.folders)
    print(json.dumps(out, indent=1))


if __name__ == "__main__":
    cli(main)
