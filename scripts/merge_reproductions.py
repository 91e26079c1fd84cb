"""Pool finished `mdrlt reproduce` folders of the same settings (e.g. two halves of one
evaluation run side by side) into one folder with the table, figures and summary.json that one
`reproduce` of all their contours writes (its results are the same: every contour is seeded on
its own), for `scripts/write_reproduction.py`. Folders of other settings, or not finished, are
refused in one line (exit 2).

Usage: python scripts/merge_reproductions.py runs/anchors_a runs/anchors_b --out runs/anchors
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

from shapes import cli

from mdrlt.errors import MdrltError
from mdrlt.experiments import finished_methods, summarize, write_outputs
from mdrlt.rundir import finished


def merge(folders: list[Path]) -> dict:
    """The summary of the folders' contours together (`merged_from` names the folders)."""
    results, closed, settings, methods = {}, {}, None, None
    for f in folders:
        s = finished(f / "summary.json")
        if s is None:
            raise MdrltError(f"{f}: not a finished reproduction (no readable summary.json)")
        if settings not in (None, s["settings"]) or methods not in (None, s["methods"]):
            raise MdrltError(f"{f}: other settings or methods than {folders[0]}")
        settings, methods = s["settings"], s["methods"]
        done = finished_methods(f, methods)
        for name in s["contours"]:
            if name in results:
                raise MdrltError(f"{f}: contour {name} is in two folders")
            results[name] = done.get(name, {})
            if len(results[name]) != len(methods):
                raise MdrltError(f"{f}: contour {name} has unreadable method results")
            closed[name] = s["closed"].get(name)
    return summarize(results, methods, dict(settings, merged_from=[str(f) for f in folders]),
                     closed)


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("folders", type=Path, nargs="+")
    ap.add_argument("--out", type=Path, required=True)
    args = ap.parse_args()
    summary = merge(args.folders)
    write_outputs(summary, args.out)
    print(json.dumps(dict(out=str(args.out), contours=len(summary["contours"]),
                          overall={m: o["mean_improvement_over_ntb"]
                                   for m, o in summary["overall"].items()})))


if __name__ == "__main__":
    cli(main)
