"""What each stroke's policy adds to a multi-point search's whole cut: the chosen
combination's nominal cut (mm²) with every subset of its strokes' policies, the other strokes
held still at their pinch points (their base offsets and paths dropped too).

Usage: python scripts/stroke_ablation.py RUN CONTOUR [--variant mdrlt1]
       (RUN: a finished search folder, e.g. a reproduction's contours/pts_7/search_mdrlt1)
Prints one JSON line per subset: `policies` (1: the stroke's policy, 0: held still), `mm2`.
"""

from __future__ import annotations

import argparse
import itertools
import json
from dataclasses import replace
from pathlib import Path

from shapes import cli

from mdrlt.config import Config
from mdrlt.contours import load_contour
from mdrlt.search import multipoint
from mdrlt.search.jobs import _episode, load_policies, run_policies


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("run", type=Path)
    ap.add_argument("contour", help="the contour it searched (name or file)")
    ap.add_argument("--variant", default="mdrlt1", choices=["mdrlt1", "mdrlt2"])
    args = ap.parse_args()
    contour = load_contour(args.contour)
    _, tasks, dirs = multipoint.load_run(contour, args.run, args.variant, Config().nominal())
    policies = load_policies(dirs)
    for mask in itertools.product((0, 1), repeat=len(tasks)):
        ts = [t if m else replace(t, base_offset_mm=(0.0, 0.0), base_path_mm=())
              for t, m in zip(tasks, mask)]
        ep = _episode(contour, ts[0], 0, 0, [t.pinch_mm for t in ts])
        r = run_policies(ep, ts, [p if m else None for p, m in zip(policies, mask)])
        print(json.dumps(dict(policies=list(mask), mm2=round(r.symmetric_difference_mm2, 3))),
              flush=True)


if __name__ == "__main__":
    cli(main)
