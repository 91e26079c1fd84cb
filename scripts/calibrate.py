"""Calibration of the default sheet: NTB vs SFP over the testbed for some membrane stiffnesses.

Nominal episodes (no trial variation), each contour cut in its own segment order, SFP with the
best of `--candidates` sampled pinch points. Prints one JSON object; see docs/calibration.md.

Usage: python scripts/calibrate.py [--young 1e5 3e4] [--candidates 8] [--contours A B ...]
"""

from __future__ import annotations

import argparse
import json
import numpy as np

from mdrlt.config import Config
from mdrlt.contours import get_testbed, split_segments
from mdrlt.episode import CutPlan, Episode
from mdrlt.methods import select_pinch
from mdrlt.policies import hold_still
from mdrlt.sim.simulator import CuttingSim


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--young", type=float, nargs="+", default=[Config().sheet.young_pa])
    ap.add_argument("--candidates", type=int, default=8)
    ap.add_argument("--contours", nargs="+", default=None)
    ap.add_argument("--seed", type=int, default=0)
    args = ap.parse_args()
    testbed = get_testbed()
    names = args.contours or list(testbed)
    out = {}
    for young in args.young:
        cfg = Config().with_sheet(young_pa=young).nominal()
        sim = CuttingSim(cfg)
        sim.settle()
        z = sim.vertex_positions_mm()[:, 2]
        sag = dict(max_mm=round(float(-z.min()), 2), mean_mm=round(float(-z.mean()), 2))
        rows = {}
        for name in names:
            c = testbed[name]
            plan = CutPlan(tuple(range(len(split_segments(c)))), False)
            ntb = Episode(c, plan, cfg, sim=sim).run()
            best, scored = select_pinch(c, plan, hold_still, cfg, args.candidates, args.seed, sim)
            sfp = [s for _, s in scored]
            rows[name] = dict(closed=c.closed, ntb_mm2=round(ntb.symmetric_difference_mm2, 1),
                              ntb_pieces=ntb.pieces, sfp_best_mm2=round(min(sfp), 1),
                              sfp_median_mm2=round(float(np.median(sfp)), 1),
                              gain_best=round(1 - min(sfp) / ntb.symmetric_difference_mm2, 3),
                              gain_median=round(1 - float(np.median(sfp)) /
                                                ntb.symmetric_difference_mm2, 3))
            print(json.dumps({"young_pa": young, name: rows[name]}), flush=True)
        gains = [r["gain_best"] for r in rows.values()]
        out[f"{young:g}"] = dict(
            settled_sag=sag, contours=rows, mean_gain_best=round(float(np.mean(gains)), 3),
            mean_gain_median=round(float(np.mean([r["gain_median"] for r in rows.values()])), 3),
            sfp_better=int(sum(g > 0 for g in gains)), n=len(gains))
    print(json.dumps(out))


if __name__ == "__main__":
    main()
