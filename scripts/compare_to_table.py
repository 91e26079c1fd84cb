"""Compare a `mdrlt reproduce` folder's mean scores with a per-contour table that
REPRODUCTION.md recorded (e.g. the same command on another machine, kept in git: `git show
REV:REPRODUCTION.md > old.md`). Prints one JSON object: how many (contour, method) means were
compared, how many equal the table's (both rounded to its 0.1 mm²), and each one that differs
(table → run, mm²), with the count per method.

Usage: python scripts/compare_to_table.py runs/anchors_pins_here --table old.md --section "Profile `pins` on the 14"
"""

from __future__ import annotations

import argparse
import json
import re
from collections import Counter
from pathlib import Path

from shapes import cli

from mdrlt.errors import MdrltError
from mdrlt.experiments import finished_methods
from mdrlt.registry import LABELS


def table_means(text: str, section: str) -> dict[str, dict[str, float]]:
    """{contour: {method: mean mm²}} of the per-contour table in the first `## ` section whose
    title contains `section`; MdrltError where there is none."""
    parts = [p for p in re.split(r"^## ", text, flags=re.M)[1:] if section in p.split("\n")[0]]
    if not parts:
        raise MdrltError(f"no section titled with {section!r} in the table file")
    by_label = {v: k for k, v in LABELS.items()}
    head, out = None, {}
    for line in parts[0].splitlines():
        cells = [c.strip() for c in line.strip().strip("|").split("|")]
        if cells[0] == "contour":
            head = [by_label.get(c) for c in cells[1:]]
        elif head and len(cells) == len(head) + 1 and not cells[0].startswith("-"):
            out[cells[0]] = {m: float(c.strip("*").split("±")[0]) for m, c in zip(head, cells[1:])
                             if m}
    if not out:
        raise MdrltError(f"section {section!r} has no per-contour table")
    return out


def compare(folder: Path, table: dict[str, dict[str, float]]) -> dict:
    run = finished_methods(folder)
    same, different = 0, []
    for contour, means in table.items():
        for m, recorded in means.items():
            if (res := run.get(contour, {}).get(m)) is None:
                continue
            mean = round(res["mean_symmetric_difference_mm2"], 1)
            if abs(mean - recorded) < 0.05:
                same += 1
            else:
                different.append(dict(contour=contour, method=m, table_mm2=recorded, run_mm2=mean))
    if not same + len(different):
        raise MdrltError(f"{folder}: no finished result of the table's contours")
    return dict(compared=same + len(different), same=same, different=different,
                different_by_method=dict(Counter(d["method"] for d in different)))


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("folder", type=Path)
    ap.add_argument("--table", type=Path, required=True, help="a REPRODUCTION.md")
    ap.add_argument("--section", required=True, help="text in the section's title")
    args = ap.parse_args()
    try:
        text = args.table.read_text()
    except (OSError, UnicodeDecodeError) as e:
        raise MdrltError(f"{args.table}: cannot read it ({e.__class__.__name__})") from None
    print(json.dumps(compare(args.folder, table_means(text, args.section)), indent=1))


if __name__ == "__main__":
    cli(main)
