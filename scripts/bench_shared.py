"""How good is a shared policy without fine-tuning? Its most likely actions against holding
still, task by task, on the nominal sheet: pretraining-like tasks (contour, pinch point, fixed
pins, segment) drawn with another seed than the pretraining's, on any contours (the held-out
anchor shapes by default). `--constant R [R ...]` instead holds constant target offsets in the
blade's frame (R x 8 mm away from the blade; negative: towards it): is there one pull that helps
everywhere? Prints one JSON line per task and a summary line per controller.

Usage: python scripts/bench_shared.py [--policy FILE | --constant 0.15 -0.15] [--contours anchors] [--seed 1]
"""

from __future__ import annotations

import argparse
import json
from dataclasses import replace

import numpy as np
from shapes import cli, contour_paths

from mdrlt.config import Config
from mdrlt.contours import load_contour
from mdrlt.envs.pool import TaskPoolEnv
from mdrlt.errors import MdrltError
from mdrlt.shared import pretrained_policy, pretraining_pool
from mdrlt.train import load_policy


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--policy", default=str(pretrained_policy()))
    ap.add_argument("--constant", type=float, nargs="+", metavar="R",
                    help="constant blade-frame target offsets (fractions of 8 mm) instead")
    ap.add_argument("--contours", nargs="+", default=["anchors"])
    ap.add_argument("--whole", type=int, default=1)
    ap.add_argument("--per-segment", type=int, default=1)
    ap.add_argument("--seed", type=int, default=1, help="draws the tasks (pretraining: 0)")
    args = ap.parse_args()
    if args.constant and any(not -1 <= r <= 1 for r in args.constant):
        raise MdrltError("--constant offsets must be in [-1, 1]")
    contours = [load_contour(p) for p in contour_paths(args.contours)]
    pool = pretraining_pool(contours, Config(), args.seed, args.whole, args.per_segment)
    if args.constant:
        tasks = [(c, replace(t, offset_frame="blade")) for c, t in pool.tasks]
        acts = {f"pull {r:+g}": (lambda obs, a=np.array([r, 0.0]): a) for r in args.constant}
    else:
        policy = load_policy(args.policy)
        tasks = pool.tasks
        acts = {"shared": lambda obs: policy.predict(obs, deterministic=True)[0]}
    env = TaskPoolEnv(tasks, scale_rewards=False)
    ratios = {name: [] for name in acts}
    kinds = []  # SDRLT-like (the whole contour), MDRLT-1-like, MDRLT-2-like (fixed pins)
    for i, (c, task) in enumerate(tasks):
        kinds.append("whole" if task.segment is None else
                     "segment, pins" if task.fixed_pins_mm else "segment")
        hold = env.hold_still_score(i)
        row = dict(contour=c.name, segment=task.segment, pins=len(task.fixed_pins_mm),
                   pinch_mm=[round(v, 3) for v in task.pinch_mm], hold_mm2=round(hold, 3))
        for name, act in acts.items():
            ratios[name].append(env.score(i, act) / max(hold, 1e-9))
            row[name] = round(ratios[name][-1], 4)
        print(json.dumps(row), flush=True)
    for name, r in ratios.items():
        r = np.array(r)
        for kind in ("all", *dict.fromkeys(kinds)):
            k = r if kind == "all" else r[np.array(kinds) == kind]
            print(json.dumps(dict(summary=name, kind=kind, tasks=len(k),
                                  mean_ratio=round(float(k.mean()), 4),
                                  median_ratio=round(float(np.median(k)), 4),
                                  better=int((k < 1).sum()), worse_by_10pct=int((k > 1.1).sum()))))


if __name__ == "__main__":
    cli(main)
