"""The rollout's policy pass, SB3's against `mdrlt.lean_policy`'s; prints one JSON object.

A paper-setting policy (32 x 32 tanh MLP, 5 moves; `--kind gsde`: the default profile's
continuous offsets with gSDE, `gaussian`: without) on contour A. Each pass is timed
as a rollout makes it: right after the env step that produced its observation (passes made
back to back run on warm caches and cost far less). The two kinds
alternate in blocks of `--block` steps, `--blocks` blocks each, so both see the same load;
the medians of the blocks' means and their ratio are printed, with whether the two kinds gave
the same actions, values and log-probabilities from the same seed (`identical`), and, for
comparison, the medians of the same passes made back to back with no env step between.

Usage: python scripts/bench_policy_pass.py [--blocks 10] [--block 200] [--kind moves]
"""

from __future__ import annotations

import argparse
import json
import os
import time

import numpy as np
import torch
from sb3_contrib import TRPO
from shapes import cli
from stable_baselines3.common.vec_env import DummyVecEnv

from mdrlt.envs.gym_env import PatternCuttingEnv
from mdrlt.lean_policy import LeanMlpPolicy


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--blocks", type=int, default=10, help="blocks per kind")
    ap.add_argument("--block", type=int, default=200, help="env steps per block")
    ap.add_argument("--kind", choices=("moves", "gaussian", "gsde"), default="moves",
                    help="the action model (default: the paper's 5-way moves)")
    args = ap.parse_args()
    if args.blocks < 1 or args.block < 1:
        raise ValueError("--blocks and --block must be at least 1")
    torch.set_num_threads(1)
    moves = args.kind == "moves"
    venv = DummyVecEnv([lambda: PatternCuttingEnv("A", pinch_mm=(50.0, 58.3), discrete=moves,
                                                  **({} if moves else dict(offset_mm=8.0)))])
    kw = dict(n_steps=500, batch_size=500, seed=0, device="cpu", use_sde=args.kind == "gsde",
              policy_kwargs=dict(net_arch=[32, 32], activation_fn=torch.nn.Tanh))
    policies = {"sb3": TRPO("MlpPolicy", venv, **kw).policy,
                "lean": TRPO(LeanMlpPolicy, venv, **kw).policy}
    policies["lean"].load_state_dict(policies["sb3"].state_dict())
    if args.kind == "gsde":  # the noise matrix is the distribution's, not in the state
        policies["lean"].action_dist.exploration_mat = policies["sb3"].action_dist.exploration_mat

    obs = torch.as_tensor(venv.reset())
    outs = {}
    for name, policy in policies.items():
        torch.manual_seed(0)
        with torch.no_grad():
            outs[name] = [policy(obs) for _ in range(100)]
    identical = all(torch.equal(a, b) for x, y in zip(outs["sb3"], outs["lean"])
                    for a, b in zip(x, y))

    means: dict[str, list[float]] = {name: [] for name in policies}
    for _ in range(args.blocks):
        for name, policy in policies.items():
            spent = 0.0
            for _ in range(args.block):
                t = time.perf_counter()
                with torch.no_grad():
                    action, _, _ = policy(torch.as_tensor(obs))
                spent += time.perf_counter() - t
                obs, _, _, _ = venv.step(action.numpy() if moves else
                                         np.clip(action.numpy(), -1.0, 1.0))
            means[name].append(spent / args.block * 1e6)
    warm: dict[str, list[float]] = {name: [] for name in policies}
    for _ in range(args.blocks):  # the same passes back to back, with no env step between
        for name, policy in policies.items():
            t = time.perf_counter()
            for _ in range(args.block):
                with torch.no_grad():
                    policy(torch.as_tensor(obs))
            warm[name].append((time.perf_counter() - t) / args.block * 1e6)
    med = {name: float(np.median(m)) for name, m in means.items()}
    print(json.dumps(dict(
        contour="A", kind=args.kind, blocks=args.blocks, block=args.block, identical=identical,
        median_us_per_pass={k: round(v, 1) for k, v in med.items()},
        least_us_per_pass={k: round(min(m), 1) for k, m in means.items()},
        lean_over_sb3=round(med["lean"] / med["sb3"], 3),
        back_to_back_median_us_per_pass={k: round(float(np.median(m)), 1)
                                         for k, m in warm.items()},
        load_avg_1min=round(os.getloadavg()[0], 2))))


if __name__ == "__main__":
    cli(main)
