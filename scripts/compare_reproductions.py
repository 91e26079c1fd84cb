"""Compare two `mdrlt reproduce` evaluations of the same settings: is every trial's score the
same, and how long did each take? Prints one JSON object.

- `identical` / `different`: (contour, method) pairs finished in both whose trial scores are
  equal / differ (with the largest difference, mm²); `only_old`, `only_new`: how many
  finished in one side only;
- `span_s` per side: from the earliest `settings.json` (written when a reproduction claims its
  folders, before any work) to the last method result, over that side's folders; a side
  stopped and resumed counts the pause too;
- `wall_s` per side and method: the sum of the methods' own `wall_s` (recorded since the
  prefix cache landed; absent in older folders).

A side's folders are pooled (e.g. two halves of one evaluation run side by side).
Usage: python scripts/compare_reproductions.py --old runs/a runs/b --new runs/c runs/d
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

METHODS = ("ntb", "sfp", "stp", "sdrlt", "mdrlt1", "mdrlt2")


def load(folders: list[Path]) -> tuple[dict, dict]:
    """({(contour, method): result}, {folder: span_s})."""
    results, spans = {}, {}
    for f in folders:
        if not (f / "contours").is_dir():
            raise SystemExit(f"{f}: not a `mdrlt reproduce` folder (no contours/)")
        starts, ends = [], []
        for d in sorted((f / "contours").iterdir()):
            if (d / "settings.json").is_file():
                starts.append((d / "settings.json").stat().st_mtime)
            for m in METHODS:
                p = d / f"{m}.json"
                if p.is_file():
                    results[d.name, m] = json.loads(p.read_text())
                    ends.append(p.stat().st_mtime)
        if starts and ends:
            spans[str(f)] = round(max(ends) - min(starts), 1)
    return results, spans


def scores(result: dict) -> list[float]:
    return [t["symmetric_difference_mm2"] for t in result["trials"]]


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--old", type=Path, nargs="+", required=True)
    ap.add_argument("--new", type=Path, nargs="+", required=True)
    args = ap.parse_args()
    (old, old_span), (new, new_span) = load(args.old), load(args.new)
    both = sorted(set(old) & set(new))
    different = []
    for key in both:
        a, b = scores(old[key]), scores(new[key])
        if a != b:
            gap = max(abs(x - y) for x, y in zip(a, b)) if len(a) == len(b) else None
            different.append(dict(contour=key[0], method=key[1], max_difference_mm2=gap))
    wall = {side: {m: round(sum(r["wall_s"] for (c, k), r in res.items()
                                if k == m and "wall_s" in r), 1) for m in METHODS}
            for side, res in (("old", old), ("new", new))}
    print(json.dumps(dict(
        compared=len(both), identical=len(both) - len(different), different=different,
        only_old=len(set(old) - set(new)), only_new=len(set(new) - set(old)),
        span_s=dict(old=old_span, new=new_span), wall_s=wall), indent=1))


if __name__ == "__main__":
    main()
