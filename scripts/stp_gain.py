"""Measure the analytic tension baseline (STP) for several gains against SFP (gain 0).

For each testbed contour: nominal episodes, natural segment order, the best of `--candidates`
sampled pinch points per gain. Prints one JSON line per gain and a summary object.
Usage: python scripts/stp_gain.py [--gains 0 0.3 1 3] [--candidates 8] [--contours A H ...]
"""

from __future__ import annotations

import argparse
import json
import numpy as np

from mdrlt.config import Config
from mdrlt.contours import get_testbed, split_segments
from mdrlt.episode import CutPlan, Episode
from mdrlt.methods import select_pinch
from mdrlt.policies import AnalyticTension, hold_still
from mdrlt.sim.simulator import CuttingSim


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--gains", type=float, nargs="+", default=[0.0, 0.3, 1.0, 3.0])
    ap.add_argument("--candidates", type=int, default=8)
    ap.add_argument("--contours", nargs="+", default=None)
    args = ap.parse_args()
    cfg = Config().nominal()
    sim = CuttingSim(cfg)
    testbed = get_testbed()
    names = args.contours or list(testbed)
    ntb = {}
    for n in names:
        c = testbed[n]
        plan = CutPlan(tuple(range(len(split_segments(c)))), False)
        ntb[n] = (plan, Episode(c, plan, cfg, sim=sim).run().symmetric_difference_mm2)
    summary = {}
    for gain in args.gains:
        ctl = hold_still if gain == 0 else AnalyticTension(gain)
        rel = {}
        for n in names:
            plan, base = ntb[n]
            _, scored = select_pinch(testbed[n], plan, ctl, cfg, args.candidates, 0, sim)
            rel[n] = round(1 - min(s for _, s in scored) / base, 3)
        summary[f"{gain:g}"] = dict(mean_gain_vs_ntb=round(float(np.mean(list(rel.values()))), 3),
                                    contours=rel)
        print(json.dumps({"gain": gain, **summary[f"{gain:g}"]}), flush=True)
    print(json.dumps(summary))


if __name__ == "__main__":
    main()
