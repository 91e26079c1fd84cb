"""How good is a shared policy without fine-tuning? Its most likely actions against holding
still, task by task, on the nominal sheet: pretraining-like tasks (contour, pinch point, fixed
pins, segment) drawn with another seed than the pretraining's, on any contours (the held-out
anchor shapes by default). Prints one JSON line per task and a summary line.

Usage: python scripts/bench_shared.py [--policy FILE] [--contours anchors] [--seed 1]
"""

from __future__ import annotations

import argparse
import json

import numpy as np
from shapes import cli, contour_paths

from mdrlt.config import Config
from mdrlt.contours import load_contour
from mdrlt.envs.pool import TaskPoolEnv
from mdrlt.shared import pretrained_policy, pretraining_pool
from mdrlt.train import load_policy


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--policy", default=str(pretrained_policy()))
    ap.add_argument("--contours", nargs="+", default=["anchors"])
    ap.add_argument("--whole", type=int, default=1)
    ap.add_argument("--per-segment", type=int, default=1)
    ap.add_argument("--seed", type=int, default=1, help="draws the tasks (pretraining: 0)")
    args = ap.parse_args()
    policy = load_policy(args.policy)
    contours = [load_contour(p) for p in contour_paths(args.contours)]
    pool = pretraining_pool(contours, Config(), args.seed, args.whole, args.per_segment)
    env = TaskPoolEnv(pool.tasks, scale_rewards=False)
    ratios = []
    for i, (c, task) in enumerate(pool.tasks):
        hold = env.hold_still_score(i)
        e = env._env(i)  # noqa: SLF001
        obs, _ = e.reset(seed=0)
        done, info = False, {}
        while not done:
            obs, _, done, _, info = e.step(policy.predict(obs, deterministic=True)[0])
        ratios.append(info["score_mm2"] / max(hold, 1e-9))
        print(json.dumps(dict(contour=c.name, segment=task.segment, pins=len(task.fixed_pins_mm),
                              pinch_mm=list(task.pinch_mm), hold_mm2=round(hold, 3),
                              shared_mm2=round(info["score_mm2"], 3),
                              ratio=round(ratios[-1], 4))), flush=True)
    r = np.array(ratios)
    print(json.dumps(dict(summary=True, tasks=len(r), mean_ratio=round(float(r.mean()), 4),
                          median_ratio=round(float(np.median(r)), 4),
                          better=int((r < 1).sum()), worse_by_10pct=int((r > 1.1).sum()))))


if __name__ == "__main__":
    cli(main)
