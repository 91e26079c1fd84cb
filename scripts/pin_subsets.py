"""Would a setup-phase test have told where MDRLT-2's fixed pins hurt? Prints JSON lines.

For every contour of `mdrlt reproduce` folders with a finished MDRLT-2 search that has fixed
pins, cut the nominal sheet with every subset of those pins, two ways, each one episode in the
search's cutting order:
- `ntb`: no gripper;
- `hold`: the gripper holding SFP's chosen pinch point still.
Each line holds the contour, the pin count, the MDRLT-1 / MDRLT-2 / SFP / NTB trial means of
the folder (`m1`, `m2`, `sfp`, `ntb_trials`) and the subset scores, keyed like "ntb(0, 2)".
`--markdown FILE...` turns such lines into a table: MDRLT-1 against MDRLT-2 (did the pins
help?), each test's scores with no pins / all pins / its best subset, and how often a test
that keeps all pins or none agrees with the trials.

Usage: python scripts/pin_subsets.py runs/anchors_keep runs/testbed_keep > runs/pin_subsets.jsonl
       python scripts/pin_subsets.py --markdown runs/pin_subsets.jsonl
"""

from __future__ import annotations

import argparse
import ast
import json
from pathlib import Path

from shapes import cli, recorded_contour
from tqdm.auto import tqdm

from mdrlt.config import Config
from mdrlt.episode import CutPlan, Episode
from mdrlt.errors import MdrltError
from mdrlt.experiments import finished_methods, search_path
from mdrlt.methods import choose_pins
from mdrlt.policies import hold_still
from mdrlt.rundir import finished
from mdrlt.sim.simulator import CuttingSim

TESTS = ("ntb", "hold")
COMPARED = ("ntb", "sfp", "mdrlt1", "mdrlt2")  #: the folder's methods a row reads


def contour_row(folder: Path, name: str, results: dict, sim: CuttingSim, config: Config,
                quiet: bool = True) -> dict | None:
    """The subset scores of one contour, or None where MDRLT-2 has no fixed pins or a method
    it compares with has not finished."""
    man = finished(search_path(folder, name, "mdrlt2") / "manifest.json")
    if man is None or not man["fixed_pins"] or not set(COMPARED) <= set(results):
        return None
    contour = recorded_contour(man, config)
    pins = [tuple(p) for p in man["fixed_pins"]]
    mean = {m: results[m]["mean_symmetric_difference_mm2"] for m in COMPARED}
    row = dict(contour=name, folder=str(folder), pins=len(pins), m1=mean["mdrlt1"],
               m2=mean["mdrlt2"], sfp=mean["sfp"], ntb_trials=mean["ntb"])
    nominal, order = config.nominal(), CutPlan(tuple(man["order"]), man["reversed"])
    _, tried = choose_pins(contour, order, pins, config, sim, quiet)  # MDRLT-2's own test
    for sub, score in tqdm(tried, desc=f"{name}: pin subsets, held", disable=quiet, leave=False):
        row[f"ntb{sub}"] = round(score, 1)
        held = CutPlan(order.order, order.reverse, tuple(pins[i] for i in sub)).with_pinch(
            results["sfp"]["pinch_point"])
        row[f"hold{sub}"] = round(Episode(contour, held, nominal, sim=sim).run(hold_still)
                                  .symmetric_difference_mm2, 1)
    return row


def _subsets(row: dict, test: str) -> dict[tuple, float]:
    return {ast.literal_eval(k[len(test):]): v for k, v in row.items() if k.startswith(test + "(")}


def markdown(rows: list[dict]) -> str:
    lines = ["| contour | pins | MDRLT-1 | MDRLT-2 | pins helped | NTB: none / all / best subset "
             "| holding SFP's point: none / all / best subset |", "| --- " * 7 + "|"]
    agree = dict.fromkeys(TESTS, 0)
    for r in rows:
        if not {"contour", "pins", "m1", "m2", "ntb()", "hold()"} <= set(r):
            raise MdrltError("not a line that pin_subsets.py wrote: " + json.dumps(r)[:80])
        helped = r["m2"] < r["m1"]
        cells = []
        for test in TESTS:
            s = _subsets(r, test)
            best = min(s, key=lambda k: (s[k], -len(k)))  # ties keep more pins
            every = tuple(range(r["pins"]))
            cells.append(f"{s[()]:.1f} / {s[every]:.1f} / {best} {s[best]:.1f}")
            agree[test] += (s[every] < s[()]) == helped
        lines.append(f"| {r['contour']} | {r['pins']} | {r['m1']:.1f} | {r['m2']:.1f} | "
                     f"{'yes' if helped else '**no**'} | {cells[0]} | {cells[1]} |")
    lines.append("")
    lines.append(", ".join(f"{t}: all pins vs none agrees with the trials on {agree[t]} of "
                           f"{len(rows)}" for t in TESTS) +
                 f" ({sum(len(TESTS) * 2 ** r['pins'] for r in rows)} nominal cuts)")
    return "\n".join(lines)


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("folders", type=Path, nargs="+", help="reproduction folders, or with "
                    "--markdown the JSON-lines files this script wrote")
    ap.add_argument("--markdown", action="store_true", help="tabulate JSON lines")
    ap.add_argument("--contours", nargs="+", metavar="NAME", help="only these contours")
    args = ap.parse_args()
    if args.markdown:
        rows = [json.loads(line) for f in args.folders for line in f.read_text().splitlines()
                if line.strip()]
        print(markdown(rows))
        return
    methods = {f: finished_methods(f) for f in args.folders}
    for f, by_contour in methods.items():
        if not by_contour:
            raise MdrltError(f"{f}: no finished methods (not a `mdrlt reproduce` folder?)")
    unknown = set(args.contours or ()) - {c for by_contour in methods.values() for c in by_contour}
    if unknown:
        raise MdrltError(f"no contour {', '.join(sorted(unknown))} in {', '.join(map(str, args.folders))}")
    config = Config()
    sim = CuttingSim(config.nominal())
    for f, by_contour in methods.items():
        for name, results in by_contour.items():
            if args.contours and name not in args.contours:
                continue
            row = contour_row(f, name, results, sim, config, quiet=False)
            if row is not None:
                print(json.dumps(row), flush=True)


if __name__ == "__main__":
    cli(main)
