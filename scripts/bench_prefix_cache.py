"""Benchmark the prefix cache (`mdrlt.branching.PREFIXES`): a later segment's episodes with the
strokes before it restored instead of cut again; prints one JSON object.

Per stroke k of the contour's cutting order, on the nominal sheet that training uses:
- `steps_per_s`: env steps per second over `--episodes` whole episodes of the stroke-k task
  (random actions, resets timed), the prefix cut every reset (`off`) and restored (`on`,
  after a first reset filled the cache), medians over `--repeats`, interleaved; `speedup`
  their ratio;
- with `--train N`: one policy of N env steps on the last stroke, trained as the default
  profile trains a finalist (`registry.PROFILES["ranked"]`: target offsets, gSDE, keep best),
  its wall time off and on (`train_s`, one run each) and whether both ended with the same
  weights (`same_policy`: the cache is exact, so the whole training is).

Usage: python scripts/bench_prefix_cache.py [--contour ../shared/anchor-contours/pts_14.npz]
       [--pinch X Y] [--episodes 2] [--repeats 3] [--train 500]
"""

from __future__ import annotations

import argparse
import json
import statistics
import sys
import tempfile
import time
from dataclasses import replace
from pathlib import Path

import numpy as np
import torch
from shapes import cli

from mdrlt import branching
from mdrlt.config import Config
from mdrlt.contours import load_contour
from mdrlt.envs import PatternCuttingEnv
from mdrlt.envs.suite import TensionTaskConfig
from mdrlt.errors import MdrltError
from mdrlt.methods import choose_order
from mdrlt.sim.settled import StateCache
from mdrlt.registry import PROFILES
from mdrlt.train import load_policy, train_policy


def rate(env, episodes: int, seed: int) -> float:
    """Env steps/s over whole episodes, resets included."""
    rng = np.random.default_rng(seed)
    n, t = 0, time.perf_counter()
    for _ in range(episodes):
        env.reset()
        done = False
        while not done:
            *_, done, _, _ = env.step(int(rng.integers(5)))
            n += 1
    return n / (time.perf_counter() - t)


def caches(size: int):
    branching.PREFIXES = StateCache(maxsize=size)


def train_time(contour, task: TensionTaskConfig, steps: int, size: int, out: Path):
    prof = PROFILES["ranked"]
    caches(size)
    t = time.perf_counter()
    train_policy(contour, replace(task, **prof.action_model()),
                 prof.train_config(0, iterations=max(1, steps // prof.batch)), out, quiet=True)
    return time.perf_counter() - t, load_policy(out / "policy.zip")


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--contour", default="B", help="a testbed name or a contour file")
    ap.add_argument("--pinch", type=float, nargs=2, default=None, metavar=("X", "Y"),
                    help="gripper pinch point (mm); default: the contour's centroid")
    ap.add_argument("--episodes", type=int, default=2, help="per repeat and setting")
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--train", type=int, default=0, metavar="STEPS",
                    help="also time one TRPO policy of STEPS env steps on the last stroke")
    args = ap.parse_args()
    if min(args.episodes, args.repeats) < 1 or args.train < 0:
        raise MdrltError("--episodes and --repeats must be at least 1, --train at least 0")
    torch.set_num_threads(1)
    contour = load_contour(args.contour)
    config = Config().nominal()
    plan, _ = choose_order(contour, config, quiet=True)
    pinch = tuple(args.pinch) if args.pinch else None  # None: the task's default
    base = TensionTaskConfig(pinch_mm=pinch, order=plan.order, reverse=plan.reverse,
                             config=config)
    out = dict(contour=contour.name, pinch_mm=pinch and list(pinch), order=list(plan.order),
               episodes=args.episodes, repeats=args.repeats, strokes=[])
    for k in range(len(plan.order)):
        env = PatternCuttingEnv(contour, **vars(replace(base, segment=k)))
        runs = {"off": [], "on": []}
        for r in range(args.repeats):
            for name, size in (("off", 0), ("on", 8)):
                caches(size)
                env.reset(seed=r)  # fills the cache (on)
                runs[name].append(rate(env, args.episodes, r))
        med = {n: statistics.median(v) for n, v in runs.items()}
        out["strokes"].append(dict(stroke=k, steps_per_s_off=round(med["off"], 1),
                                   steps_per_s_on=round(med["on"], 1),
                                   speedup=round(med["on"] / med["off"], 2)))
        print(json.dumps(out["strokes"][-1]), file=sys.stderr, flush=True)
    if args.train:
        last = replace(base, segment=len(plan.order) - 1)
        with tempfile.TemporaryDirectory() as tmp:
            off_s, off = train_time(contour, last, args.train, 0, Path(tmp) / "off")
            on_s, on = train_time(contour, last, args.train, 8, Path(tmp) / "on")
        same = all(torch.equal(a, b) for a, b in zip(off.policy.state_dict().values(),
                                                      on.policy.state_dict().values()))
        out.update(train_steps=args.train, train_s_off=round(off_s, 1), train_s_on=round(on_s, 1),
                   train_speedup=round(off_s / on_s, 2), same_policy=same)
    print(json.dumps(out))


if __name__ == "__main__":
    cli(main)
