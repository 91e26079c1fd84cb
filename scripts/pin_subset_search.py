"""MDRLT-2 with only some of its fixed pins: one search and its trials; prints one JSON line.

An experiment for docs/learning.md ("Where do the fixed pins hurt?"), not a method: the
setup phase's pins (`candidates.fixed_pins`, one per joint area, numbered by joint as
`pin_subsets.py` numbers them) are replaced by the chosen subset for this process; everything
else is the `residual` profile's search (`run_search`) and its seeded trials (`cut_with_run`).
The method this measured is the profile option `SearchProfile.choose_pins` (profile `pins`).

Usage: python scripts/pin_subset_search.py ../shared/anchor-contours/pts_7.npz 0,2,3 --out runs/pins/pts_7_023
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

from shapes import cli

import mdrlt.search.multipoint as multipoint
from mdrlt.contours import load_contour, split_segments
from mdrlt.contours.segments import joint_points
from mdrlt.errors import MdrltError


PROFILE = "residual"  #: every pin welded, as the setup phase welded them before the test


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("contour", help="a testbed name or a contour file")
    ap.add_argument("pins", help="the pins to keep, by joint number: 0,2,3")
    ap.add_argument("--out", type=Path, required=True, help="the search's folder (resumable)")
    ap.add_argument("--trials", type=int, default=10)
    ap.add_argument("--seed", type=int, default=0)
    args = ap.parse_args()
    contour = load_contour(args.contour)
    try:
        keep = [int(i) for i in args.pins.split(",")]
    except ValueError:
        raise MdrltError(f"pins must be joint numbers like 0,2,3, got {args.pins!r}") from None
    joints = len(joint_points(contour, split_segments(contour)))
    if not joints:
        raise MdrltError(f"{contour.name} has no joint areas, so MDRLT-2 has no fixed pins")
    if not keep or any(not 0 <= i < joints for i in keep) or len(set(keep)) < len(keep):
        raise MdrltError(f"{contour.name} has {joints} joint areas: choose distinct pins "
                         f"from 0 to {joints - 1}")
    every = multipoint.cands.fixed_pins
    multipoint.cands.fixed_pins = lambda *a, **k: [every(*a, **k)[i] for i in keep]
    sel = multipoint.run_search(contour, "mdrlt2", args.out, PROFILE, args.seed,
                                workers=1, quiet=False)
    res = multipoint.cut_with_run(contour, args.out, "mdrlt2", args.trials, args.seed).to_json()
    print(json.dumps(dict(contour=contour.name, pins=keep, fixed_pins=sel["fixed_pins"],
                          kept_pinch=sel.get("kept_pinch"),
                          mean=res["mean_symmetric_difference_mm2"],
                          std=res["std_symmetric_difference_mm2"])))


if __name__ == "__main__":
    cli(main)
