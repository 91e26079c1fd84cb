"""Headless TRPO training of tensioning policies, and the check "a trained policy beats SFP at
the same pinch point on the contour it was trained on".

For each contour: the SFP pinch point (best of `--candidates`, nominal episodes), a policy
trained there with the seed's settings (nominal sheet), then SFP and the policy on the same
`--trials` varied trials. Prints one JSON line per contour and a summary; resumable (each
contour's run directory under `--out`).

Usage: python scripts/train_tensioning.py [--contours A B ...] [--iterations 20 --batch 500]
       [--trials 10] [--out runs/train_tensioning]
"""

from __future__ import annotations

import argparse
import json
from dataclasses import replace
from pathlib import Path

import numpy as np

from mdrlt.config import Config
from mdrlt.contours import get_testbed, load_contour
from mdrlt.envs.suite import TensionTaskConfig
from mdrlt.methods import choose_order, evaluate, select_pinch
from mdrlt.policies import hold_still
from mdrlt.search.jobs import evaluate_run
from mdrlt.train import TrainConfig, train_policy


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--contours", nargs="+", default=list(get_testbed()))
    ap.add_argument("--iterations", type=int, default=20)
    ap.add_argument("--batch", type=int, default=500)
    ap.add_argument("--candidates", type=int, default=10)
    ap.add_argument("--trials", type=int, default=10)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--out", type=Path, default=Path("runs/train_tensioning"))
    args = ap.parse_args()
    config = Config()
    nominal = config.nominal()
    rows = {}
    for name in args.contours:
        c = load_contour(name)
        plan, _ = choose_order(c, config)
        pinch, _ = select_pinch(c, plan, hold_still, config, args.candidates, args.seed)
        task = TensionTaskConfig(pinch_mm=pinch, order=plan.order, reverse=plan.reverse,
                                 config=nominal)
        run = args.out / c.name
        summary = train_policy(c, task, TrainConfig(iterations=args.iterations,
                                                    batch=args.batch, seed=args.seed), run)
        sfp = evaluate(c, plan.with_pinch(pinch), hold_still, config, args.trials, args.seed)
        n = len(plan.order)
        learned = evaluate_run(c, [replace(task, config=config)] * n, [run] * n, args.trials,
                               args.seed)
        s, l_ = ([r.symmetric_difference_mm2 for r in rs] for rs in (sfp, learned))
        rows[c.name] = dict(pinch_mm=list(pinch), sfp_mean_mm2=round(float(np.mean(s)), 2),
                            learned_mean_mm2=round(float(np.mean(l_)), 2),
                            learned_beats_sfp=bool(np.mean(l_) < np.mean(s)),
                            train_wall_s=summary["wall_s"],
                            train_first_score_mm2=summary["first_mean_score_mm2"],
                            train_last_score_mm2=summary["last_mean_score_mm2"])
        print(json.dumps({c.name: rows[c.name]}), flush=True)
    print(json.dumps(dict(contours=rows, learned_beats_sfp=sum(r["learned_beats_sfp"]
                                                               for r in rows.values()),
                          n=len(rows))))


if __name__ == "__main__":
    main()
