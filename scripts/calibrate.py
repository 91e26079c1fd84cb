"""Calibration of the default sheet: NTB vs SFP per shape, against the Berkeley simulator's gains.

For each contour (testbed names, contour files, or `anchors`: the 14 Berkeley shapes in
../shared/anchor-contours), NTB and SFP (best of `--candidates` pinch points, chosen on the
nominal sheet) are cut over `--trials` varied trials, each in the contour's best cutting order.
Per-shape gain = 1 - mean(SFP) / mean(NTB), on the symmetric difference and on the lattice score.
Where the anchor folder's README lists Berkeley's published per-shape gains, prints the Spearman
rank correlation with them. One JSON line per shape as it finishes (appended to `--out`, which
makes the run resumable), then one summary object.

Usage: python scripts/calibrate.py --contours anchors --material woven --shear-to-warp 0.05 \\
           [--young 1e5] [--candidates 30] [--trials 10] [--out runs/calib/woven.jsonl]
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

import numpy as np
from scipy.stats import spearmanr
from shapes import (ANCHORS, JsonLines, add_physics_args, berkeley_gains, cli, contour_paths,
                    physics_config, run_rows)

from mdrlt.config import Config
from mdrlt.contours import load_contour
from mdrlt.methods import run_baseline

def shape_row(path: str, cfg: Config, args) -> dict:
    c = load_contour(path)
    ntb = run_baseline(c, "ntb", args.trials, args.seed, cfg)
    sfp = run_baseline(c, "sfp", args.trials, args.seed, cfg, candidates=args.candidates)

    def mean(run, key):
        return float(np.mean([getattr(t, key) for t in run.trials]))

    def gain(key):
        n = mean(ntb, key)
        return round(1 - mean(sfp, key) / n, 3) if n else 0.0

    return dict(shape=c.name, closed=c.closed, ntb_mm2=round(mean(ntb, "symmetric_difference_mm2"), 2),
                sfp_mm2=round(mean(sfp, "symmetric_difference_mm2"), 2),
                ntb_pieces=[t.pieces for t in ntb.trials], ntb_gap_mm=round(mean(ntb, "gap_mm"), 2),
                gain=gain("symmetric_difference_mm2"), gain_lattice=gain("lattice_score"),
                pinch_mm=[round(p, 3) for p in sfp.plan.pinch_for(0)])


def summarize(rows: list[dict], reference: dict) -> dict:
    g = np.array([r["gain"] for r in rows])
    closed = np.array([r["closed"] for r in rows])
    out = dict(n=len(rows), mean_gain=round(float(g.mean()), 3),
               mean_gain_closed=round(float(g[closed].mean()), 3) if closed.any() else None,
               mean_gain_open=round(float(g[~closed].mean()), 3) if (~closed).any() else None,
               sfp_better=int((g > 0).sum()),
               ntb_frees_closed=sum(p >= 2 for r in rows if r["closed"] for p in r["ntb_pieces"]))
    ref = [r for r in rows if r["shape"] in reference]
    if len(ref) >= 3:
        for ours, theirs in (("gain", "sfp"), ("gain_lattice", "sfp"), ("gain", "sdrlt")):
            rho = spearmanr([r[ours] for r in ref], [reference[r["shape"]][theirs] for r in ref])[0]
            out[f"spearman_{ours}_vs_berkeley_{theirs}"] = round(float(rho), 3)
    return out


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--contours", nargs="+", default=["anchors"])
    add_physics_args(ap)
    ap.add_argument("--candidates", type=int, default=30)
    ap.add_argument("--trials", type=int, default=10)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--out", type=Path, default=None, help="JSON lines; reruns skip done shapes")
    args = ap.parse_args()
    cfg = physics_config(args)
    settings = dict(sheet=cfg.to_dict()["sheet"], cut=cfg.to_dict()["cut"],
                    candidates=args.candidates, trials=args.trials, seed=args.seed)
    store = JsonLines(args.out, settings)
    rows = run_rows(contour_paths(args.contours), store, lambda p: shape_row(p, cfg, args))
    print(json.dumps(dict(settings=settings, summary=summarize(rows, berkeley_gains(ANCHORS)))))


if __name__ == "__main__":
    cli(main)
