"""Oracle benchmark: what tension can gain at SFP's pinch point (run it first on any new material).

Per contour: the cutting order (NTB search) and SFP's pinch point (best of `--candidates`,
nominal sheet); then at that point, on the nominal sheet, the best constant gripper offset on a
`--grid` x `--grid` grid of +-`--radius-mm` (ramped in over `--ramp` trajectory points) and the
best per-stroke offsets (coordinate search from the best constant one), and STP. Each of NTB,
holding still (SFP), the best constant offset, the best per-stroke offsets and STP is then cut
over `--trials` varied trials. Gains are 1 - mean(x) / mean(reference) on the symmetric
difference. One JSON line per shape (appended to `--out`: resumable), then a summary object.

Usage: python scripts/bench_tension_oracle.py --contours anchors [--trials 10] [--out FILE]
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

import numpy as np
from shapes import (JsonLines, add_physics_args, cli, contour_paths, physics_config,
                    run_rows, sfp_plan)

from mdrlt.config import Config
from mdrlt.contours import load_contour
from mdrlt.methods import evaluate
from mdrlt.policies import AnalyticTension, hold_still
from mdrlt.policies.oracle import (OffsetSchedule, best_constant_offset, best_stroke_offsets,
                                   offset_grid)
from mdrlt.sim.simulator import CuttingSim


def shape_row(path: str, cfg: Config, args) -> dict:
    c = load_contour(path)
    nominal = cfg.nominal()
    sim = CuttingSim(nominal)
    plan = sfp_plan(c, cfg, args.candidates, args.seed, sim)
    grid = offset_grid(args.radius_mm, args.grid)
    const, table = best_constant_offset(c, plan, nominal, grid, sim, args.ramp)
    seq, seq_score, runs = best_stroke_offsets(c, plan, nominal, grid, sim, const, args.ramp)
    controllers = dict(ntb=None, hold=hold_still,
                       constant=OffsetSchedule((const,) * len(plan.order), args.ramp),
                       per_stroke=OffsetSchedule(seq, args.ramp), stp=AnalyticTension())
    trials = {}
    for name, ctrl in controllers.items():
        p = plan.with_pinch(None) if name == "ntb" else plan
        res = evaluate(c, p, ctrl, cfg, args.trials, args.seed, sim)
        trials[name] = [round(r.symmetric_difference_mm2, 3) for r in res]
    mean = {k: float(np.mean(v)) for k, v in trials.items()}
    return dict(shape=c.name, closed=c.closed, strokes=len(plan.order),
                pinch_mm=[round(x, 3) for x in plan.pinch_for(0)], constant_offset_mm=list(const),
                per_stroke_offsets_mm=[list(o) for o in seq],
                nominal_mm2=dict(hold=round(table[(0.0, 0.0)], 3) if (0.0, 0.0) in table else None,
                                 constant=round(table[const], 3), per_stroke=round(seq_score, 3)),
                mean_mm2={k: round(v, 3) for k, v in mean.items()},
                std_mm2={k: round(float(np.std(v)), 3) for k, v in trials.items()},
                gain_vs_hold={k: round(1 - mean[k] / mean["hold"], 3)
                              for k in ("constant", "per_stroke", "stp")},
                gain_vs_ntb={k: round(1 - mean[k] / mean["ntb"], 3)
                             for k in ("hold", "constant", "per_stroke", "stp")},
                episodes=len(grid) + runs + args.candidates + len(controllers) * args.trials)


def summarize(rows: list[dict]) -> dict:
    g = {k: np.array([r["gain_vs_ntb"][k] for r in rows]) for k in rows[0]["gain_vs_ntb"]}
    h = np.array([r["gain_vs_hold"]["per_stroke"] for r in rows])
    oracle = np.maximum(g["per_stroke"], g["hold"])  # the oracle may always choose to hold still
    return dict(n=len(rows), per_stroke_beats_hold_by_10pct=int((h >= 0.10).sum()),
                mean_gain_vs_ntb={k: round(float(v.mean()), 3) for k, v in g.items()},
                mean_oracle_gain_vs_ntb=round(float(oracle.mean()), 3),
                oracle_minus_sfp=round(float(oracle.mean() - g["hold"].mean()), 3))


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--contours", nargs="+", default=["anchors"])
    ap.add_argument("--candidates", type=int, default=10)
    ap.add_argument("--trials", type=int, default=10)
    ap.add_argument("--grid", type=int, default=5)
    ap.add_argument("--radius-mm", type=float, default=8.0)
    ap.add_argument("--ramp", type=int, default=20, help="trajectory points to ramp an offset in")
    ap.add_argument("--seed", type=int, default=0)
    add_physics_args(ap)
    ap.add_argument("--out", type=Path, default=None, help="JSON lines; reruns skip done shapes")
    args = ap.parse_args()
    cfg = physics_config(args)
    settings = dict(config=cfg.to_dict(), **{k: v for k, v in vars(args).items()
                                             if k not in ("contours", "out")})
    store = JsonLines(args.out, settings)
    rows = run_rows(contour_paths(args.contours), store, lambda p: shape_row(p, cfg, args))
    print(json.dumps(dict(settings=settings, summary=summarize(rows))))


if __name__ == "__main__":
    cli(main)
