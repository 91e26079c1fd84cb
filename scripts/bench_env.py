"""Benchmark the tensioning environment; prints one JSON object.

- env_steps_per_s: Gymnasium env steps per second on one core (random actions, contour A,
  default sheet, 2 trajectory points per step), medians over repeats of one episode each,
  resets not timed;
- env_overhead_ratio: wall time per env step / the time of the episode steps it runs (cutting
  and physics): the cost of the MDP layer (observation, reward, dm_control, Gymnasium);
- physics_only_ratio: wall time per env step / the MuJoCo steps alone;
- env_steps_per_s_with_resets: the same over `--episodes` whole episodes, resets timed, on the
  nominal sheet that training uses (resets come from the settled-state cache, `mdrlt.sim.settled`)
  and on `_varied` sheets (every reset a new trial: settled by stepping); `reset_s`: medians;
- train_paper_s (with --train): one paper-setting TRPO policy (20 x 500 steps, `--workers`).

Vectorised environments (threads, subprocesses): scripts/bench_vecenv.py.
Usage: python scripts/bench_env.py [--repeats 3] [--episodes 3] [--contour A] [--train]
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

from mdrlt.config import Config
from mdrlt.contours import load_contour
from mdrlt.envs import PatternCuttingEnv
from mdrlt.envs.suite import TensionTaskConfig
from mdrlt.train import TrainConfig, train_policy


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


def with_resets(env, rng, episodes: int) -> dict:
    """Env steps/s over whole episodes, resets included; and the median reset time (s)."""
    env.reset(seed=int(rng.integers(1 << 30)))  # a first reset fills the cache
    n, resets = 0, []
    t = time.perf_counter()
    for _ in range(episodes):
        t0 = time.perf_counter()
        env.reset()  # next seed from the task's generator: a new trial on a varied sheet
        resets.append(time.perf_counter() - t0)
        done = False
        while not done:
            *_, done, _, _ = env.step(int(rng.integers(5)))
            n += 1
    return dict(rate=n / (time.perf_counter() - t), reset=statistics.median(resets))


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--episodes", type=int, default=3, help="per repeat, resets timed")
    ap.add_argument("--contour", default="A", help="a testbed name or a contour file")
    ap.add_argument("--pinch", type=float, nargs=2, default=(50.0, 58.3), metavar=("X", "Y"))
    ap.add_argument("--train", action="store_true", help="also time a paper-setting training")
    ap.add_argument("--workers", type=int, default=2, help="environments for --train")
    args = ap.parse_args()
    torch.set_num_threads(1)
    contour = load_contour(args.contour)
    task = dict(pinch_mm=tuple(args.pinch))
    env = PatternCuttingEnv(contour, **task)
    rng = np.random.default_rng(0)
    runs = [one_episode(env, rng) for _ in range(args.repeats)]
    med = statistics.median
    out = dict(contour=contour.name, repeats=args.repeats,
               points_per_action=env.task.cfg.points_per_action,
               env_steps_per_s=round(med(r["rate"] for r in runs), 1),
               env_overhead_ratio=round(med(r["overhead"] for r in runs), 3),
               physics_only_ratio=round(med(r["physics"] for r in runs), 3))
    nominal = PatternCuttingEnv(contour, config=Config().nominal(), **task)
    for name, e in (("", nominal), ("_varied", env)):
        rs = [with_resets(e, rng, args.episodes) for _ in range(args.repeats)]
        out[f"env_steps_per_s_with_resets{name}"] = round(med(r["rate"] for r in rs), 1)
        out[f"reset_s{name}"] = round(med(r["reset"] for r in rs), 4)
    if args.train:
        tmp = tempfile.mkdtemp()
        t = time.perf_counter()
        s = train_policy(contour, TensionTaskConfig(**task), TrainConfig(n_envs=args.workers),
                         tmp, quiet=True)
        out.update(train_paper_s=round(time.perf_counter() - t, 1),
                   train_first_score_mm2=s["first_mean_score_mm2"],
                   train_last_score_mm2=s["last_mean_score_mm2"])
        shutil.rmtree(tmp, ignore_errors=True)
    print(json.dumps(out))


if __name__ == "__main__":
    main()
