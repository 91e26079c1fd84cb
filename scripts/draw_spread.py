"""How far the multi-point results move with the local draw alone: `mdrlt reproduce` folders of
the same contours, baselines and SDRLT, whose multi-point searches drew other candidates
(profiles `pathstart`, `draw1`, `draw2`: `SearchProfile.draw_seed`).

Per shape: MDRLT-1's and MDRLT-2's mean score (mm²) per folder, MDRLT-2's range over the folders
against its mean trial std, and in how many folders MDRLT-2 is best (ties count, as in
`learning_targets.py`), over the contours every folder finished (the others are named). Per
folder: each multi-point method's gain over NTB and its best-on count. Prints markdown; the
first folder is the reference whose single-point results the others must equal (else an
error).

Usage: python scripts/draw_spread.py runs/anchors_pathstart runs/anchors_draw1 runs/anchors_draw2
"""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np
from shapes import cli

from mdrlt.errors import MdrltError
from mdrlt.experiments import finished_methods
from mdrlt.registry import METHODS

MULTI = ("mdrlt1", "mdrlt2")
SINGLE = tuple(m for m in METHODS if m not in MULTI)


def mean(res: dict) -> float:
    return res["mean_symmetric_difference_mm2"]


def load(folders: list[Path]) -> dict[str, list[dict]]:
    """{contour: [its results per folder]} for the contours every folder finished all six
    methods of; MdrltError where a folder's single-point results differ from the first's."""
    runs = [finished_methods(f) for f in folders]
    names = [n for n in runs[0] if all(set(METHODS) <= set(r.get(n, {})) for r in runs)]
    if not names:
        raise MdrltError("no contour has all six methods finished in every folder")
    for f, r in zip(folders[1:], runs[1:]):
        for n in names:
            if any(mean(r[n][m]) != mean(runs[0][n][m]) for m in SINGLE):
                raise MdrltError(f"{f}: {n}'s baselines or SDRLT differ from {folders[0]}'s: "
                                 "not the same evaluation with another draw")
    return {n: [r[n] for r in runs] for n in names}


def best(res: dict, method: str) -> bool:
    return mean(res[method]) == min(mean(res[m]) for m in METHODS)


def gain(results: list[dict], method: str) -> float:
    return float(np.mean([(mean(r["ntb"]) - mean(r[method])) / mean(r["ntb"]) for r in results]))


def _each(values) -> str:
    return " / ".join(f"{v:.1f}" for v in values)


def tables(by_shape: dict[str, list[dict]], folders: list[Path]) -> list[str]:
    k = len(folders)
    left = sorted(set().union(*(finished_methods(f) for f in folders)) - set(by_shape))
    lines = [f"Folders: {', '.join(map(str, folders))}.", "",
             *([f"Left out, not finished in every folder: {', '.join(left)}.", ""]
               if left else []),
             "| shape | SDRLT | MDRLT-1 per folder | MDRLT-2 per folder | MDRLT-2 range | "
             "its mean trial std | MDRLT-2 best in |", "| --- | --- | --- | --- | --- | --- | --- |"]
    always = never = 0
    for n, rs in by_shape.items():
        m1, m2 = ([mean(r[m]) for r in rs] for m in MULTI)
        std = np.mean([r["mdrlt2"]["std_symmetric_difference_mm2"] for r in rs])
        wins = sum(best(r, "mdrlt2") for r in rs)
        always += wins == k
        never += wins == 0
        lines.append(f"| {n} | {mean(rs[0]['sdrlt']):.1f} | {_each(m1)} | {_each(m2)} | "
                     f"{max(m2) - min(m2):.1f} | {std:.1f} | {wins} of {k} |")
    n = len(by_shape)
    lines += ["", f"MDRLT-2 is best in every folder on {always} of {n} shapes, in none on "
              f"{never}.", "", "| folder | MDRLT-1 gain over NTB | MDRLT-2 gain | "
              "MDRLT-1 best on | MDRLT-2 best on |", "| --- | --- | --- | --- | --- |"]
    for i, f in enumerate(folders):
        rs = [v[i] for v in by_shape.values()]
        lines.append(f"| {f} | {gain(rs, 'mdrlt1'):+.3f} | {gain(rs, 'mdrlt2'):+.3f} | "
                     f"{sum(best(r, 'mdrlt1') for r in rs)} of {n} | "
                     f"{sum(best(r, 'mdrlt2') for r in rs)} of {n} |")
    return lines


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("folders", type=Path, nargs="+")
    args = ap.parse_args()
    print("\n".join(tables(load(args.folders), args.folders)))


if __name__ == "__main__":
    cli(main)
