"""The blade's lookup (`SheetCut.material_under`) on the states of a real cut; prints one JSON
object.

Cuts a contour holding a pinch point still (SFP's episode, nominal sheet), records every
lookup's inputs, then replays them `--repeats` times and reports the median seconds per call
and a digest of the results. Run it with the package of another commit on `PYTHONPATH` to
compare: the same digest means bit-identical lookups.

Usage: python scripts/bench_blade_lookup.py --contour A --pinch 50 58.3
"""

from __future__ import annotations

import argparse
import hashlib
import json
import time

import numpy as np
from shapes import cli

from mdrlt.config import Config
from mdrlt.contours import load_contour, split_segments
from mdrlt.episode import CutPlan, Episode
from mdrlt.policies.baselines import hold_still


def record(contour, pinch) -> tuple:
    """The episode's sheet-cut object and every lookup's inputs and cut state."""
    plan = CutPlan(tuple(range(len(split_segments(contour)))), False).with_pinch(pinch)
    ep = Episode(contour, plan, Config().nominal())
    cut, calls = ep.sim.cut, []
    lookup = cut.material_under

    def recorded(xpos, blade, reach, capture=0.0):
        calls.append((xpos.copy(), blade.copy(), reach, capture, cut.intact.copy(),
                      cut.cut_at.copy(), cut.clock))
        return lookup(xpos, blade, reach, capture)

    cut.material_under = recorded
    ep.run(hold_still)
    del cut.material_under
    return cut, calls


def replay(cut, calls) -> list:
    out = []
    for xpos, blade, reach, capture, intact, cut_at, clock in calls:
        cut.intact, cut.cut_at, cut.clock = intact, cut_at, clock
        out.append(cut.material_under(xpos, blade, reach, capture))
    return out


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--contour", default="A", help="a testbed name or a contour file")
    ap.add_argument("--pinch", type=float, nargs=2, default=(50.0, 58.3), metavar=("X", "Y"))
    ap.add_argument("--repeats", type=int, default=7)
    args = ap.parse_args()
    if args.repeats < 1:
        raise ValueError("--repeats must be at least 1")
    cut, calls = record(load_contour(args.contour), tuple(args.pinch))
    times = []
    for _ in range(args.repeats):
        t = time.perf_counter()
        results = replay(cut, calls)
        times.append((time.perf_counter() - t) / len(calls))
    digest = hashlib.sha256(b"".join(b"-" if r is None else np.asarray(r).tobytes()
                                     for r in results)).hexdigest()[:16]
    print(json.dumps(dict(contour=args.contour, calls=len(calls), repeats=args.repeats,
                          median_us_per_call=round(float(np.median(times)) * 1e6, 1),
                          min_us_per_call=round(min(times) * 1e6, 1),
                          found=sum(r is not None for r in results), digest=digest)))


if __name__ == "__main__":
    cli(main)
