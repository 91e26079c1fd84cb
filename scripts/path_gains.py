"""Where a `paths` search's gain comes from: per trained finalist, its nominal episode held
still, at its base offset, along its searched pull path, and with its trained residual
policy (mm²), and whether the gate kept the policy.

Reads the finalists of every search of `mdrlt reproduce` folders (`candidates/S_NN/train` with
its `train_base.json` and `train_path.json`); prints markdown: one row per (contour, method),
then the medians over all finalists of each score as a fraction of holding still.

Usage: python scripts/path_gains.py runs/anchors_paths [runs/testbed_paths ...]
"""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np
from shapes import cli

from mdrlt.errors import MdrltError
from mdrlt.experiments import finished_methods, search_path
from mdrlt.registry import LABELS, LEARNED
from mdrlt.rundir import finished
from mdrlt.search.jobs import cuts_with


def finalists(search: Path) -> list[dict]:
    """Each finalist of a search that searched a pull path: its scores (mm²) and the gate."""
    out = []
    for path in sorted(search.glob("candidates/*/train_path.json")):
        cand = path.parent
        held, trained, walk = (finished(cand / f) for f in
                               ("result.json", "train/result.json", "train_path.json"))
        if None in (held, trained, walk):
            continue
        out.append(dict(still=held["score_mm2"],
                        offset=walk["scores_mm2"][0],  # the path search's start
                        path=min(walk["scores_mm2"]), trained=trained["score_mm2"],
                        kept=cuts_with(trained, held) == "trained"))
    return out


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("folders", nargs="+", type=Path)
    args = ap.parse_args()
    rows, every = [], []
    for folder in args.folders:
        for name, res in sorted(finished_methods(folder).items()):
            for m in LEARNED:
                if m not in res or res[m].get("same_as"):
                    continue
                fins = finalists(search_path(folder, name, m))
                every += fins
                rows += [f"| {name} | {LABELS[m]} | " + "; ".join(
                    f"{f['still']:.1f} / {f['offset']:.1f} / {f['path']:.1f} / {f['trained']:.1f}"
                    f"{'' if f['kept'] else ' (refused)'}" for f in fins) + " |"]
    if not every:
        raise MdrltError("no finished search with pull paths in " +
                         ", ".join(map(str, args.folders)))
    print("| contour | method | finalists: still / best offset / path / trained (mm², nominal) |")
    print("| --- | --- | --- |")
    print("\n".join(rows))
    ratio = lambda k: float(np.median([f[k] / f["still"] for f in every]))  # noqa: E731
    print(f"\n{len(every)} finalists; medians of the nominal score over holding still: best "
          f"offset {ratio('offset'):.3f}, path {ratio('path'):.3f}, trained {ratio('trained'):.3f}; "
          f"the residual policy cut better than its path on "
          f"{sum(f['trained'] < f['path'] - 1e-9 for f in every)}, and the gate kept "
          f"{sum(f['kept'] for f in every)}.")


if __name__ == "__main__":
    cli(main)
