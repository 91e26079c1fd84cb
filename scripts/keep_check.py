"""What `keep_pinch` did in a `mdrlt reproduce` folder of MDRLT searches; prints one JSON object.

- `combinations`: per learned multi-point method, the combinations its searches cut (sum of
  `combinations_evaluated`);
- `kept`: per method, contour -> its strokes, "k" where the selection keeps the pinch point
  before it, "." where it takes its own (only contours with a kept stroke);
- with `--against OLD` (a folder of the same searches without keeping): `same_combinations`
  / `different_combinations`, the combinations cut in both (no kept stroke) whose nominal
  scores are equal / differ, and `only_here`, those cut here only.

Usage: python scripts/keep_check.py runs/testbed_keep --against runs/testbed_one
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

from shapes import cli

from mdrlt.errors import MdrltError
from mdrlt.experiments import search_path
from mdrlt.rundir import finished

MULTIPOINT = ("mdrlt1", "mdrlt2")


def searches(folder: Path) -> dict[tuple[str, str], Path]:
    """{(contour, method): search directory} of the folder's finished MDRLT searches."""
    if not (folder / "contours").is_dir():
        raise MdrltError(f"{folder}: not a `mdrlt reproduce` folder (no contours/)")
    return {(d.name, m): search_path(folder, d.name, m)
            for d in sorted((folder / "contours").iterdir()) for m in MULTIPOINT
            if finished(search_path(folder, d.name, m) / "selection.json")}


def check(folder: Path, against: Path | None = None) -> dict:
    runs = searches(folder)
    out = dict(combinations={m: 0 for m in MULTIPOINT}, kept={m: {} for m in MULTIPOINT})
    same = different = only = 0
    for (contour, m), run in runs.items():
        sel = finished(run / "selection.json")
        out["combinations"][m] += sel["combinations_evaluated"]
        kept = sel.get("kept_pinch", [])
        if any(kept):
            out["kept"][m][contour] = "".join("k" if k else "." for k in kept)
        if against is None:
            continue
        for f in sorted((run / "combinations").glob("*.json")):
            old = finished(search_path(against, contour, m) / "combinations" / f.name)
            if old is None:
                only += 1
            elif old["symmetric_difference_mm2"] == finished(f)["symmetric_difference_mm2"]:
                same += 1
            else:
                different += 1
    if against is not None:
        out.update(same_combinations=same, different_combinations=different, only_here=only)
    return out


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("folder", type=Path)
    ap.add_argument("--against", type=Path, help="the same searches without keeping")
    args = ap.parse_args()
    if args.against is not None:
        searches(args.against)  # a clear error for a wrong folder
    print(json.dumps(check(args.folder, args.against), indent=1))


if __name__ == "__main__":
    cli(main)
