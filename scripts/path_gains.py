"""Where a `paths` search's gain comes from: per trained finalist, its nominal episode held
still, at its base offset, along its searched pull path, and with its trained residual
policy (mm²), and whether the gate kept the policy (refused, a finalist of a `pathstart`
search may cut along its path); for a multi-point search's finalists whose offset search
moved off holding still, the same without a path (refused, a finalist of a `basestart`
search may hold its offset); and, for a `refined` multi-point search, what its stroke paths
did to the chosen combination.

Reads the finalists of every search of `mdrlt reproduce` folders (`candidates/S_NN/train` with
its `train_base.json` and `train_path.json`); prints markdown: one row per (contour, method),
then the medians over all finalists of each score as a fraction of holding still; the
offset finalists alike. Then one
row per refined search (`selection.json`'s `stroke_paths`): the strokes kept, the nominal
score and the selection trials' mean before the first stroke and after the last, and the
median ratio after / before over the searches. Then, for a `pathresidual` search
(`selection.json`'s `stroke_residuals`), one row per residual trained around a kept stroke
path: the whole contour's nominal score and selection mean along the path and with the
residual, and whether it was kept.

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
from mdrlt.search.jobs import still_start_pick
from mdrlt.search.multipoint import path_start_of


#: a refused finalist's mark: what it cuts with instead (`jobs.cuts_with`)
REFUSED = dict(still=" (refused)", path=" (refused: its path)",
               offset=" (refused: its offset)")


def finalists(search: Path, paths: bool = True) -> list[dict]:
    """Each finalist of a search that searched a pull path (`paths`) or, else, only an offset
    off holding still: its nominal scores (mm²) and the gate."""
    out, path_start = [], path_start_of(search)
    for cand in sorted(p.parent for p in search.glob("candidates/*/train")):
        held, trained, offsets, walk = (finished(cand / f) for f in (
            "result.json", "train/result.json", "train_base.json", "train_path.json"))
        if None in (held, trained, walk if paths else offsets) or \
                not (paths or (walk is None and any(trained["base_offset_mm"]))):
            continue
        cuts = still_start_pick(trained, held, path_start)
        if cuts == "base":
            cuts = "path" if paths else "offset"
        offset = walk["scores_mm2"][0] if paths else \
            offsets["scores_mm2"][offsets["grid"].index(trained["base_offset_mm"])]
        out.append(dict(still=held["score_mm2"], offset=offset,  # (the path search's start)
                        path=min(walk["scores_mm2"]) if paths else None,
                        trained=trained["score_mm2"], kept=cuts == "trained", cuts=cuts))
    return out


def stroke_paths(search: Path) -> dict | None:
    """A refined search's stroke paths: strokes kept, and the combination's nominal and
    selection-trial scores (mm²) before the first stroke and after the last (None: none)."""
    recs = (finished(search / "selection.json") or {}).get("stroke_paths")
    if not recs:
        return None
    kept = [r for r in recs if r["kept"]]
    last = kept[-1] if kept else dict(nominal_mm2=recs[0]["before_nominal_mm2"],
                                      selection_mm2=recs[0]["before_selection_mm2"])
    return dict(strokes=len(recs), kept=len(kept), first_kept=recs[0]["kept"],
                nominal=recs[0]["before_nominal_mm2"],
                refined=last["nominal_mm2"], selection=recs[0]["before_selection_mm2"],
                refined_selection=last["selection_mm2"])


def stroke_residuals(search: Path) -> list[dict]:
    """A `pathresidual` search's residuals around its kept stroke paths (`selection.json`'s
    records; none without)."""
    return (finished(search / "selection.json") or {}).get("stroke_residuals", [])


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("folders", nargs="+", type=Path)
    args = ap.parse_args()
    rows, every, refined, residuals = {True: [], False: []}, {True: [], False: []}, [], []
    for folder in args.folders:
        for name, res in sorted(finished_methods(folder).items()):
            for m in LEARNED:
                if m not in res or res[m].get("same_as"):
                    continue
                for paths in (True, False):
                    fins = finalists(search_path(folder, name, m), paths)
                    every[paths] += fins
                    rows[paths] += [f"| {name} | {LABELS[m]} | " + "; ".join(
                        " / ".join(f"{f[k]:.1f}" for k in _SCORES[paths]) +
                        ("" if f["kept"] else REFUSED[f["cuts"]]) for f in fins) + " |"] \
                        if fins else []
                if (r := stroke_paths(search_path(folder, name, m))) is not None:
                    refined.append((name, m, r))
                residuals += [(name, m, r) for r in stroke_residuals(search_path(folder, name, m))]
    if not (every[True] or refined):
        raise MdrltError("no finished search with pull paths in " +
                         ", ".join(map(str, args.folders)))
    if every[True]:
        _finalist_lines(rows[True], every[True])
    if every[False]:
        _finalist_lines(rows[False], every[False], paths=False)
    if refined:
        _stroke_lines(refined)
    if residuals:
        _residual_lines(residuals)


#: a finalist's nominal scores in its row: with a path, and with an offset only
_SCORES = {True: ("still", "offset", "path", "trained"), False: ("still", "offset", "trained")}


def _stroke_lines(refined: list):
    print("\n| contour | method | strokes kept | nominal: chosen → refined | selection trials: "
          "chosen → refined (mm²) |\n| --- | --- | --- | --- | --- |")
    for name, m, r in refined:
        print(f"| {name} | {LABELS[m]} | {r['kept']} of {r['strokes']} | {r['nominal']:.1f} → "
              f"{r['refined']:.1f} | {r['selection']:.1f} → {r['refined_selection']:.1f} |")
    ratio = lambda a, b: float(np.median([r[a] / r[b] for *_, r in refined]))  # noqa: E731
    print(f"\n{len(refined)} refined searches; {sum(r['kept'] for *_, r in refined)} of "
          f"{sum(r['strokes'] for *_, r in refined)} strokes kept a path (the first stroke: "
          f"{sum(r['first_kept'] for *_, r in refined)} of {len(refined)}); medians of refined / "
          f"chosen: nominal {ratio('refined', 'nominal'):.3f}, selection trials "
          f"{ratio('refined_selection', 'selection'):.3f}.")


def _residual_lines(residuals: list):
    """One row per residual trained around a kept stroke path, and a summary line."""
    print("\n| contour | method | stroke | nominal: path → residual | selection trials: path → "
          "residual (mm²) | kept |\n| --- | --- | --- | --- | --- | --- |")
    for name, m, r in residuals:
        print(f"| {name} | {LABELS[m]} | {r['stroke'] + 1} | {r['before_nominal_mm2']:.1f} → "
              f"{r['nominal_mm2']:.1f} | {r['before_selection_mm2']:.1f} → "
              f"{r['selection_mm2']:.1f} | {'yes' if r['kept'] else 'no'} |")
    rs = [r for *_, r in residuals]
    ratio = lambda a, b: float(np.median([r[a] / r[b] for r in rs]))  # noqa: E731
    print(f"\n{len(rs)} residuals around stroke paths; better than the path on the nominal "
          f"episode {sum(r['nominal_mm2'] < r['before_nominal_mm2'] for r in rs)}, on the "
          f"selection trials {sum(r['selection_mm2'] < r['before_selection_mm2'] for r in rs)}, "
          f"kept {sum(r['kept'] for r in rs)}; medians of residual / path: nominal "
          f"{ratio('nominal_mm2', 'before_nominal_mm2'):.3f}, selection trials "
          f"{ratio('selection_mm2', 'before_selection_mm2'):.3f}.")
    for what, part in (("first strokes", [r for r in rs if r["stroke"] == 0]),
                       ("later strokes", [r for r in rs if r["stroke"] > 0])):
        worse = sum(r["nominal_mm2"] > 1.2 * r["before_nominal_mm2"] for r in part)
        print(f"- {what}: {len(part)}, better on the nominal episode "
              f"{sum(r['nominal_mm2'] < r['before_nominal_mm2'] for r in part)}, kept "
              f"{sum(r['kept'] for r in part)}, over 20 % worse on it {worse}")


def _finalist_lines(rows: list, every: list, paths: bool = True):
    """The finalists' table and its summary line: with a path (`paths`), or an offset only."""
    kind = "finalists: still / best offset / path / trained" if paths else \
        "offset finalists: still / offset / trained"
    print(("" if paths else "\n") + f"| contour | method | {kind} (mm², nominal) |")
    print("| --- | --- | --- |")
    print("\n".join(rows))
    ratio = lambda k: float(np.median([f[k] / f["still"] for f in every]))  # noqa: E731
    medians = ", ".join(f"{'best offset' if paths and k == 'offset' else k} {ratio(k):.3f}"
                        for k in _SCORES[paths][1:])
    than = "path" if paths else "offset"
    kept = sum(f["kept"] for f in every)
    print(f"\n{len(every)} {'finalists' if paths else 'multi-point finalists off holding still'}"
          f"; medians of the nominal score over holding still: {medians}; the residual policy "
          f"cut better than its {than} on {sum(f['trained'] < f[than] - 1e-9 for f in every)}" +
          (f", and the gate kept {kept}." if paths else
           f"; the gate kept {kept}, and refused, "
           f"{sum(f['cuts'] == 'offset' for f in every)} hold their offset."))


if __name__ == "__main__":
    cli(main)
