"""Compare two `mdrlt reproduce` evaluations of the same settings: is every trial's score the
same, and how long did each take? Prints one JSON object.

- `identical` / `different`: (contour, method) pairs finished in both whose trial scores are
  equal / differ (with the largest difference, mm²); `only_old`, `only_new`: how many
  finished in one side only;
- `span_s` per side: from the earliest `settings.json` (written when a reproduction claims its
  folders, before any work) to the last method result, over that side's folders; a side
  stopped and resumed counts the pause too;
- `folder_wall_s`: per folder, the sum of its methods' own `wall_s` (one process's time;
  a method resumed part-way counts only what was left); `folder_cpu_s`: the same for their
  CPU seconds `cpu_s` (this process and its workers; recorded since 04a9a81, absent before);
- `wall_s` per side and method: the sum of the methods' own `wall_s` (recorded since the
  prefix cache landed; absent in older folders), over the contours that side finished all six
  methods of;
- `method_s`: each method's seconds from the result files' times (since the method before it
  in the contour's order finished; NTB has no such mark), for the pairs finished in both;
  clock times of whatever else shared the machine;
- `beyond_spread`: per method, the pairs finished in both whose mean moved by more than the
  old side's trial std (the acceptance rule of docs/physics-settings.md: a cheaper physics
  keeps every baseline's mean within the reference's spread), and `largest_shift_std`, the
  largest |Δmean| / std per method;
- `lower` / `higher`: per method, how many pairs finished in both have a lower / higher mean
  on the new side (the rest are equal);
- `--markdown`: instead, the table of mean scores (mm²) old → new of the contours both sides
  finished.

A side's folders are pooled (e.g. two halves of one evaluation run side by side).
Usage: python scripts/compare_reproductions.py --old runs/a runs/b --new runs/c runs/d [--markdown]
"""

from __future__ import annotations

import argparse
import json
import math
from pathlib import Path

from shapes import cli

from mdrlt.experiments import finished_methods, method_path
from mdrlt.registry import METHODS


def load(folders: list[Path]) -> tuple[dict, dict, dict, dict, dict]:
    """({(contour, method): result}, {folder: span_s}, {(contour, method): method_s},
    {folder: wall_s}, {folder: cpu_s})."""
    results, spans, times, walls, cpus = {}, {}, {}, {}, {}
    for f in folders:
        starts, ends = [], []
        for name, res in finished_methods(f).items():
            if (settings := f / "contours" / name / "settings.json").is_file():
                starts.append(settings.stat().st_mtime)
            done = {m: method_path(f, name, m).stat().st_mtime for m in res}
            for m, r in res.items():
                results[name, m] = r
                walls[str(f)] = round(walls.get(str(f), 0.0) + r.get("wall_s", 0.0), 1)
                if "cpu_s" in r:
                    cpus[str(f)] = round(cpus.get(str(f), 0.0) + r["cpu_s"], 1)
            ends += done.values()
            for prev, m in zip(METHODS, METHODS[1:]):
                if prev in done and m in done:
                    times[name, m] = round(done[m] - done[prev], 1)
        if starts and ends:
            spans[str(f)] = round(max(ends) - min(starts), 1)
    return results, spans, times, walls, cpus


def complete(results: dict) -> set[str]:
    """The contours with all six methods finished."""
    return {c for c, _ in results if all((c, m) in results for m in METHODS)}


def markdown(old: dict, new: dict) -> str:
    mean = "mean_symmetric_difference_mm2"
    lines = ["| contour | " + " | ".join(METHODS) + " |", "|" + " --- |" * (len(METHODS) + 1)]
    for c in sorted(complete(old) & complete(new), key=lambda c: (len(c), c)):
        lines.append(f"| {c} | " + " | ".join(
            f"{old[c, m][mean]:.1f} → {new[c, m][mean]:.1f}" for m in METHODS) + " |")
    return "\n".join(lines)


def scores(result: dict) -> list[float]:
    return [t["symmetric_difference_mm2"] for t in result["trials"]]


def shift_in_std(old: dict, new: dict) -> float:
    """|Δ mean| over the old side's trial std (0 where both agree, inf where the std is 0)."""
    gap = abs(new["mean_symmetric_difference_mm2"] - old["mean_symmetric_difference_mm2"])
    std = old["std_symmetric_difference_mm2"]
    return gap / std if std > 0 else (0.0 if gap == 0 else float("inf"))


def spread(old: dict, new: dict, both: list) -> tuple[dict, dict]:
    """({method: [contours beyond one old std]}, {method: largest shift in stds, None where a
    mean moved from a zero std}) (None, not inf: the output stays JSON)."""
    beyond, largest = {}, {}
    for c, m in both:
        k = shift_in_std(old[c, m], new[c, m])
        largest[m] = max(largest.get(m, 0.0), k)
        if k > 1:
            beyond.setdefault(m, []).append(c)
    return beyond, {m: round(k, 3) if math.isfinite(k) else None for m, k in largest.items()}


def moved(old: dict, new: dict, both: list) -> tuple[dict, dict]:
    """({method: pairs whose new mean is lower}, {method: ... higher}), every method of `both`
    counted (0 where none)."""
    lower, higher = {}, {}
    for c, m in both:
        a, b = (side[c, m]["mean_symmetric_difference_mm2"] for side in (old, new))
        lower[m] = lower.get(m, 0) + (b < a)
        higher[m] = higher.get(m, 0) + (b > a)
    return lower, higher


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--old", type=Path, nargs="+", required=True)
    ap.add_argument("--new", type=Path, nargs="+", required=True)
    ap.add_argument("--markdown", action="store_true", help="only the table of mean scores")
    ap.add_argument("--contours", nargs="+", metavar="NAME",
                    help="compare only these contours (`wall_s` then sums the same set on "
                         "both sides; `span_s` and the folder sums stay whole)")
    args = ap.parse_args()
    (old, old_span, old_t, old_w, old_c), (new, new_span, new_t, new_w, new_c) = \
        load(args.old), load(args.new)
    if args.contours:
        old, new = ({k: v for k, v in side.items() if k[0] in args.contours}
                    for side in (old, new))
    if args.markdown:
        print(markdown(old, new))
        return
    both = sorted(set(old) & set(new))
    different = []
    for key in both:
        a, b = scores(old[key]), scores(new[key])
        if a != b:
            gap = max(abs(x - y) for x, y in zip(a, b)) if len(a) == len(b) else None
            different.append(dict(contour=key[0], method=key[1], max_difference_mm2=gap))
    wall = {side: {m: round(sum(r["wall_s"] for (c, k), r in res.items()
                                if k == m and "wall_s" in r and c in complete(res)), 1)
                   for m in METHODS} for side, res in (("old", old), ("new", new))}
    method_s = {side: {f"{c}/{m}": t[c, m] for c, m in both if (c, m) in old_t and
                       (c, m) in new_t} for side, t in (("old", old_t), ("new", new_t))}
    beyond, largest = spread(old, new, both)
    lower, higher = moved(old, new, both)
    print(json.dumps(dict(
        compared=len(both), identical=len(both) - len(different), different=different,
        beyond_spread=beyond, largest_shift_std=largest, lower=lower, higher=higher,
        only_old=len(set(old) - set(new)), only_new=len(set(new) - set(old)),
        span_s=dict(old=old_span, new=new_span), folder_wall_s=dict(old=old_w, new=new_w),
        folder_cpu_s=dict(old=old_c, new=new_c),
        wall_s=wall, method_s=method_s), indent=1))


if __name__ == "__main__":
    cli(main)
