"""The learned-tensioning issue's targets, measured from `mdrlt reproduce` folders.

Per shape: SDRLT against SFP (where SDRLT's selected pinch point is SFP's, the learned pull
at SFP's point against holding it still; ratio of mean scores, and whether it is worse by
more than SFP's trial spread), the constant offset SDRLT's finalist searched (its pull's
base; how often it kept holding still; "–" where none was searched), and where SDRLT trained
a policy for SFP's own pinch point (`paper`: every candidate), that policy's nominal score.
Then the method targets: SDRLT's gain over SFP's, MDRLT-2's gain and how often it is best
(ties count for each tied method), the learned methods' spreads, MDRLT-1 against SDRLT.
Last, the gate trial by trial: how many of its selection trials each trained finalist won
against its untrained start, for the policies kept and those refused. Prints markdown;
folders' contours are pooled (e.g. two halves of one evaluation run side by side). A folder
run with some of the methods (`reproduce --methods`; NTB, SFP and SDRLT at least) gives the
rows and targets those methods measure; the others are "not measured".

Usage: python scripts/learning_targets.py runs/anchors_a runs/anchors_b [--contours pts_3 pts_7]
"""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np
from shapes import cli

from mdrlt.errors import MdrltError
from mdrlt.experiments import finished_methods, search_path
from mdrlt.registry import LEARNED, METHODS
from mdrlt.rundir import finished
from mdrlt.search.jobs import cuts_with, gate_view
from mdrlt.search.multipoint import path_start_of


NEEDED = ("ntb", "sfp", "sdrlt")  #: the methods every target needs a contour to have


def load(folders: list[Path]) -> dict:
    """{contour: {method: result}} for every contour with NTB, SFP and SDRLT finished (and
    whichever other methods finished there); each learned method's result gets its finalists'
    `gate` (`gate`)."""
    out = {}
    for f in folders:
        for name, res in finished_methods(f).items():
            search = search_path(f, name, "sdrlt")
            sel = finished(search / "selection.json")
            if all(m in res for m in NEEDED) and sel is not None:
                res["sdrlt"]["policies"] = sel["policies"]
                searched = any(search.glob("candidates/**/train_base.json"))
                res["sdrlt"]["base_offsets_mm"] = sel.get("base_offsets_mm") if searched else None
                res["sdrlt"]["at_sfp_mm2"] = trained_at(search, res["sfp"]["pinch_point"])
                res["sdrlt"]["base_paths_mm"] = sel.get("base_paths_mm")
                for m in LEARNED:
                    if m in res:
                        res[m]["gate"] = gate(search_path(f, name, res[m].get("same_as", m)))
                out[name] = res
    return out


def trained_at(search: Path, pinch_mm) -> float | None:
    """The nominal score (mm²) of the policy a search trained for its candidate at `pinch_mm`
    itself (`paper` trains every candidate), or None where it trained none there."""
    for p in sorted(search.glob("candidates/*/result.json")):
        r = finished(p)
        if r and r.get("training") and np.allclose(r["pinch_mm"], pinch_mm, atol=1e-6):
            return r["score_mm2"]
    return None


def methods_of(results: dict) -> list[str]:
    """The methods every contour of `results` has, in `METHODS` order."""
    return [m for m in METHODS if all(m in r for r in results.values())]


def gate(search_dir: Path) -> list[dict]:
    """Each trained finalist of a search: whether the gate kept its policy (`cuts_with`), how
    many of its selection trials it won (cut better than its untrained start on the same
    trial), whether it was fine-tuned from the shared policy (`finetune/`; else trained from a
    still start: `train/`, `still/train/` in a `shared` search) and, refused, held still
    where its start was the shared policy or its path (`held_still`)."""
    out = []
    root, path_start = search_dir / "candidates", path_start_of(search_dir)
    for d in sorted(d for g in ("*/train", "*/still/train", "*/finetune") for d in root.glob(g)):
        trained, start = finished(d / "result.json"), finished(d.parent / "result.json")
        if trained is None or start is None or "selection_trials_mm2" not in trained:
            continue  # not finished, or a run from before the selection trials were kept
        trained = gate_view(trained, path_start)  # a path start: won against the path
        pairs = zip(trained["selection_trials_mm2"], trained["untrained_selection_trials_mm2"])
        cuts = cuts_with(trained, start)
        out.append(dict(candidate=d.relative_to(root).parts[0], kept=cuts == "trained",
                        won=sum(a < b for a, b in pairs),
                        trials=len(trained["selection_trials_mm2"]),
                        fine_tuned=d.name == "finetune", held_still=cuts == "still"))
    return out


def gate_lines(results: dict) -> list[str]:
    """Selection trials won by the kept and the refused finalists, per method."""
    lines = ["| method | finalists | fine-tuned | kept | trials won by the kept | by the refused "
             "| refused for holding still (a fine-tune or a base start) |",
             "| --- | --- | --- | --- | --- | --- | --- |"]
    learned = [m for m in LEARNED if m in methods_of(results)]
    for m in learned:
        seen = {}  # a pinless MDRLT-2 repeats MDRLT-1's search: count each search once
        for name, r in results.items():
            seen[(name, r[m].get("same_as", m))] = r[m]["gate"]
        fins = [g for gs in seen.values() for g in gs]
        won = {k: sorted(g["won"] for g in fins if g["kept"] == k) for k in (True, False)}
        n = {g["trials"] for g in fins}
        tuned = sum(g.get("fine_tuned", False) for g in fins)
        still = sum(g.get("held_still", False) for g in fins)
        lines.append(f"| {m} | {len(fins)} | {tuned} | {len(won[True])} | {_counts(won[True])} | "
                     f"{_counts(won[False])} | {still} |"
                     + ("" if len(n) <= 1 else " (mixed trials)"))
    n = sorted({g["trials"] for r in results.values() for m in learned for g in r[m]["gate"]})
    return lines + ["", f"Won: of {'/'.join(map(str, n)) or 'no'} selection trials per finalist, "
                    "as many finalists (count × wins)."]


def _counts(wins: list[int]) -> str:
    return ", ".join(f"{wins.count(w)} × {w}" for w in sorted(set(wins), reverse=True)) or "–"


def per_shape(results: dict) -> tuple[list[str], dict]:
    lines = ["| shape | SFP mm² (± std) | SDRLT mm² | ratio | at SFP's pinch point | "
             "policy kept | base offset (mm) | a policy trained at SFP's point, nominal mm² |",
             "| --- | --- | --- | --- | --- | --- | --- | --- |"]
    better, worse, ratios, same, still, searched = 0, [], [], 0, 0, 0
    for name, r in results.items():
        sfp, sd = r["sfp"], r["sdrlt"]
        ratio = sd["mean_symmetric_difference_mm2"] / sfp["mean_symmetric_difference_mm2"]
        at = sd["pinch_point"] == sfp["pinch_point"]
        kept = "yes" if sd["policies"] != [None] else \
            "no (its path)" if (sd.get("base_paths_mm") or [[]])[0] else "no (holds still)"
        same += at
        base = (sd.get("base_offsets_mm") or [None])[0]  # SDRLT: one stroke
        trained = sd.get("at_sfp_mm2")
        searched += base is not None
        still += base is not None and not any(base)
        ratios.append(ratio)
        better += ratio < 1
        if sd["mean_symmetric_difference_mm2"] - sfp["mean_symmetric_difference_mm2"] > \
                sfp["std_symmetric_difference_mm2"]:
            worse.append(name)
        lines.append(f"| {name} | {sfp['mean_symmetric_difference_mm2']:.1f} ± "
                     f"{sfp['std_symmetric_difference_mm2']:.1f} | "
                     f"{sd['mean_symmetric_difference_mm2']:.1f} | {ratio:.3f} | "
                     f"{'yes' if at else 'no'} | {kept} | "
                     f"{'–' if base is None else ', '.join(f'{x:g}' for x in base)} | "
                     f"{'–' if trained is None else f'{trained:.1f}'} |")
    lines += ["", f"SDRLT better than SFP on {better} of {len(results)} shapes (at SFP's pinch "
              f"point on {same}), mean ratio {np.mean(ratios):.3f}; worse by more than SFP's "
              f"trial spread on {len(worse)}: {', '.join(worse) or 'none'}."]
    if searched:
        lines += ["", f"SDRLT's finalist's base-offset search kept holding still (0, 0) on "
                  f"{still} of {searched} shapes."]
    return lines, dict(better=better, worse=worse, held_still=still)


def targets(results: dict) -> list[str]:
    """The method table and the issue's targets, of the methods every contour has (best-method
    counts among them); a target that needs another method is "not measured"."""
    methods = methods_of(results)
    gain, spread, best = {}, {}, {m: 0 for m in methods}
    for m in methods:
        g = [(r["ntb"]["mean_symmetric_difference_mm2"] - r[m]["mean_symmetric_difference_mm2"])
             / r["ntb"]["mean_symmetric_difference_mm2"] for r in results.values()]
        gain[m] = float(np.mean(g))
        spread[m] = float(np.mean([r[m]["std_symmetric_difference_mm2"]
                                   for r in results.values()]))
    for r in results.values():
        low = min(r[m]["mean_symmetric_difference_mm2"] for m in methods)
        for m in methods:
            best[m] += r[m]["mean_symmetric_difference_mm2"] == low
    n = len(results)
    lines = ["| method | gain over NTB | best on | mean spread (mm²) |", "| --- | --- | --- | --- |"]
    lines += [f"| {m} | {gain[m]:+.3f} | {best[m]} of {n} | {spread[m]:.1f} |" for m in methods]
    lowest = min((m for m in LEARNED if m in methods), key=spread.get)
    checks = [  # (target, the methods it needs beside NEEDED, () -> (measured, met))
        ("SDRLT ≥ SFP + .05", (), lambda: (f"{gain['sdrlt']:+.3f} vs {gain['sfp']:+.3f}",
                                           gain["sdrlt"] >= gain["sfp"] + 0.05)),
        ("MDRLT-2 ≥ .55", ("mdrlt2",), lambda: (f"{gain['mdrlt2']:+.3f}",
                                                gain["mdrlt2"] >= 0.55)),
        ("MDRLT-2 best on ≥ 10 of 14" + ("" if n == 14 else f" (here: ≥ {10 * n / 14:.1f} of {n})"),
         METHODS, lambda: (f"{best['mdrlt2']} of {n}", best["mdrlt2"] >= 10 * n / 14)),
        ("MDRLT-2 lowest spread of the learned methods", LEARNED,
         lambda: (f"lowest: {lowest}", lowest == "mdrlt2")),
        ("MDRLT-1 not above SDRLT by more than .05", ("mdrlt1",),
         lambda: (f"{gain['mdrlt1'] - gain['sdrlt']:+.3f}",
                  gain["mdrlt1"] - gain["sdrlt"] <= 0.05))]
    lines += ["", "| target | measured | met? |", "| --- | --- | --- |"]
    for t, need, measure in checks:
        if all(m in methods for m in need):
            v, ok = measure()
            lines.append(f"| {t} | {v} | {'met' if ok else 'missed'} |")
        else:
            lines.append(f"| {t} | – | not measured (not every method ran) |")
    return lines


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("folders", type=Path, nargs="+")
    ap.add_argument("--contours", nargs="+", metavar="NAME",
                    help="only these contours (e.g. those another evaluation has finished)")
    args = ap.parse_args()
    results = load(args.folders)
    if args.contours:
        results = {k: v for k, v in results.items() if k in args.contours}
    if not results:
        raise MdrltError("no contour with NTB, SFP and SDRLT finished in " +
                         ", ".join(map(str, args.folders)))
    shape_lines, _ = per_shape(results)
    print("\n".join([f"{len(results)} contours: {', '.join(results)}", ""] + shape_lines
                    + [""] + targets(results) + [""] + gate_lines(results)))


if __name__ == "__main__":
    cli(main)
