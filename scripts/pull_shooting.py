"""Is there a better pull than the policies find? Open-loop pull paths searched by the
cross-entropy method on a finalist's nominal episode, then cut on varied trials (mm²).

A path holds the gripper at a target offset from its grasp point that moves linearly between
`--knots` keyframes spread evenly over the episode's env steps (approached at the task's
`move_mm` per action, as a target-offset policy's actions are). Each round draws `--samples`
paths around the current mean and refits the mean and std to the best `--elite`; the first
round's mean holds still. Prints, per run folder (a search's `candidates/K_II/train` of a
target-offset profile), one JSON line: the nominal episode held still, with the run's policy
and with the best path found, and the same three on `--trials` varied selection trials.

Usage: python scripts/pull_shooting.py CONTOUR RUN [RUN ...] [--rounds 3 --samples 20]
"""

from __future__ import annotations

import argparse
import json
import time
from dataclasses import replace
from pathlib import Path

import numpy as np
from policy_offsets import task_of
from shapes import cli

from mdrlt.config import Config
from mdrlt.contours import load_contour
from mdrlt.envs.gym_env import PatternCuttingEnv
from mdrlt.errors import MdrltError
from mdrlt.registry import PathSearch
from mdrlt.search.jobs import cross_entropy_path
from mdrlt.train import load_policy

SELECTION_TRIAL = 10_000  # the searches' first selection trial (never an evaluation trial)


def cut(env: PatternCuttingEnv, act, variation=None) -> tuple[float, int]:
    """Score (mm²) and env steps of one episode; `act(obs, t)` gives the action."""
    obs, _ = env.reset(seed=0, options={"variation": variation} if variation else None)
    done, t, info = False, 0, {}
    while not done:
        obs, _, done, _, info = env.step(act(obs, t))
        t += 1
    return float(info["score_mm2"]), t


def path_actions(knots: np.ndarray, steps: int, offset_mm: float):
    """The open-loop action at env step t of a path through `knots` (k × 2, mm)."""
    at = np.linspace(0.0, steps - 1, len(knots))

    def act(_obs, t):
        xy = [np.interp(t, at, knots[:, i]) for i in range(2)]
        return np.clip(np.array(xy) / offset_mm, -1.0, 1.0)
    return act


def search(env, steps: int, offset_mm: float, args, rng) -> tuple[np.ndarray, float, int]:
    """The best path of a cross-entropy search from holding still (`cross_entropy_path`): its
    knots, nominal score and episodes cut."""
    settings = PathSearch(knots=args.knots, rounds=args.rounds, samples=args.samples,
                          elite=args.elite, std_mm=args.std_mm)
    best, scores = cross_entropy_path(lambda p: cut(env, path_actions(p, steps, offset_mm))[0],
                                      np.zeros((args.knots, 2)), settings, offset_mm, rng)
    return best, min(scores), len(scores)


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("contour", help="the contour the runs trained on (name or file)")
    ap.add_argument("runs", nargs="+", type=Path, help="target-offset training run folders")
    ap.add_argument("--knots", type=int, default=4, help="keyframes of a path")
    ap.add_argument("--rounds", type=int, default=3, help="cross-entropy rounds")
    ap.add_argument("--samples", type=int, default=20, help="paths per round")
    ap.add_argument("--elite", type=int, default=5, help="paths the next round is fitted to")
    ap.add_argument("--std-mm", type=float, default=4.0, help="the first round's std (mm)")
    ap.add_argument("--trials", type=int, default=5, help="varied selection trials")
    ap.add_argument("--seed", type=int, default=0)
    args = ap.parse_args()
    contour = load_contour(args.contour)
    for run in args.runs:
        if not (run / "config.json").is_file() or not (run / "policy.zip").is_file():
            raise MdrltError(f"{run}: not a training run folder (config.json, policy.zip)")
        t0 = time.process_time()
        task = replace(task_of(run), base_offset_mm=(0.0, 0.0))
        nominal = PatternCuttingEnv(contour, **vars(task))
        varied = PatternCuttingEnv(contour, **vars(replace(task, config=Config())))
        still = np.zeros(2)
        still_score, steps = cut(nominal, lambda o, t: still)
        model = load_policy(run / "policy.zip")
        trained_task = task_of(run)
        policy_env = PatternCuttingEnv(contour, **vars(trained_task))
        policy = lambda o, t: model.predict(o, deterministic=True)[0]  # noqa: E731
        knots, best, n = search(nominal, steps, task.offset_mm, args,
                                np.random.default_rng(args.seed))
        trials = [(args.seed, SELECTION_TRIAL + i) for i in range(args.trials)]
        policy_varied = PatternCuttingEnv(contour, **vars(replace(trained_task, config=Config())))
        row = dict(run=str(run), steps=steps, episodes=n,
                   nominal_still_mm2=round(still_score, 2),
                   nominal_policy_mm2=round(cut(policy_env, policy)[0], 2),
                   nominal_path_mm2=round(best, 2),
                   path_knots_mm=np.round(knots, 2).tolist(),
                   trials_still_mm2=round(np.mean([cut(varied, lambda o, t: still, v)[0]
                                                   for v in trials]), 2),
                   trials_policy_mm2=round(np.mean([cut(policy_varied, policy, v)[0]
                                                    for v in trials]), 2),
                   trials_path_mm2=round(np.mean([cut(varied, path_actions(
                       knots, steps, task.offset_mm), v)[0] for v in trials]), 2),
                   cpu_s=round(time.process_time() - t0, 1))
        print(json.dumps(row), flush=True)


if __name__ == "__main__":
    cli(main)
