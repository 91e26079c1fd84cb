"""Benchmark the tensioning environment; prints one JSON object.

- env_steps_per_s: Gymnasium env steps per second on one core (random actions, contour A,
  default sheet, 2 trajectory points per step), medians over repeats of one episode each;
- env_overhead_ratio: wall time per env step / the time of the episode steps it runs (cutting
  and physics): the cost of the MDP layer (observation, reward, dm_control, Gymnasium);
- physics_only_ratio: wall time per env step / the MuJoCo steps alone;
- vec_speedup_2: steps/s of 2 subprocess environments over 1 (SubprocVecEnv both);
- train_paper_s (with --train): one paper-setting TRPO policy (20 x 500 steps, 2 workers).

Usage: python scripts/bench_env.py [--repeats 3] [--train]
"""

from __future__ import annotations

import argparse
import json
import shutil
import statistics
import tempfile
import time

import numpy as np
import torch

from mdrlt.contours import load_contour
from mdrlt.envs import PatternCuttingEnv
from mdrlt.envs.suite import TensionTaskConfig
from mdrlt.train import TrainConfig, make_vec_env, train_policy

TASK = dict(pinch_mm=(50.0, 58.3))


def one_episode(env, rng) -> dict:
    sim = env.episode.sim
    timers = {"episode": 0.0, "mj": 0.0}
    ep_step, mj_step = env.episode.step, sim.step

    def timed_mj(n=1):
        t0 = time.perf_counter()
        mj_step(n)
        timers["mj"] += time.perf_counter() - t0

    def timed_ep():
        t0 = time.perf_counter()
        ep_step()
        timers["episode"] += time.perf_counter() - t0

    env.reset(seed=int(rng.integers(1 << 30)))
    sim.step, env.episode.step = timed_mj, timed_ep
    n, done = 0, False
    t = time.perf_counter()
    while not done:
        *_, done, _, _ = env.step(int(rng.integers(5)))
        n += 1
    wall = time.perf_counter() - t
    del sim.step, env.episode.step
    return dict(rate=n / wall, overhead=wall / timers["episode"], physics=wall / timers["mj"])


def vec_rate(contour, n_envs: int, steps: int) -> float:
    venv = make_vec_env(contour, TensionTaskConfig(**TASK), n_envs, seed=0)
    venv.reset()
    acts = np.zeros(n_envs, dtype=int)
    t = time.perf_counter()
    for _ in range(steps):
        venv.step(acts)
    rate = steps * n_envs / (time.perf_counter() - t)
    venv.close()
    return rate


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--contour", default="A")
    ap.add_argument("--train", action="store_true", help="also time a paper-setting training")
    args = ap.parse_args()
    torch.set_num_threads(1)
    contour = load_contour(args.contour)
    env = PatternCuttingEnv(contour, **TASK)
    rng = np.random.default_rng(0)
    runs = [one_episode(env, rng) for _ in range(args.repeats)]
    med = statistics.median
    out = dict(contour=contour.name, repeats=args.repeats,
               points_per_action=env.task.cfg.points_per_action,
               env_steps_per_s=round(med(r["rate"] for r in runs), 1),
               env_overhead_ratio=round(med(r["overhead"] for r in runs), 3),
               physics_only_ratio=round(med(r["physics"] for r in runs), 3))
    one = med(vec_rate(contour, 1, 150) for _ in range(args.repeats))
    two = med(vec_rate(contour, 2, 150) for _ in range(args.repeats))
    out.update(vec_steps_per_s_1=round(one, 1), vec_steps_per_s_2=round(two, 1),
               vec_speedup_2=round(two / one, 3))
    if args.train:
        tmp = tempfile.mkdtemp()
        t = time.perf_counter()
        s = train_policy(contour, TensionTaskConfig(**TASK), TrainConfig(n_envs=2), tmp, quiet=True)
        out.update(train_paper_s=round(time.perf_counter() - t, 1),
                   train_first_score_mm2=s["first_mean_score_mm2"],
                   train_last_score_mm2=s["last_mean_score_mm2"])
        shutil.rmtree(tmp, ignore_errors=True)
    print(json.dumps(out))


if __name__ == "__main__":
    main()
