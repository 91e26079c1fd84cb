"""Where a training run's time goes; prints one JSON object.

Trains one TRPO policy in the paper's setting (20 iterations x 500 env steps, one environment in
this process: no IPC) with timers around the parts, each time counted once (exclusively):
- physics: MuJoCo (`mj_step`, `mj_forward`) during env steps;
- cutting_lookups: `CuttingSim.cut_at` (material under the blade, removing elements);
- observation: `TensionTask.get_observation`;
- reward_and_scoring: `TensionTask.get_reward` (dense area, the final score);
- env_python: the rest of `PatternCuttingEnv.step` (dm_control, Gymnasium, the gripper move);
- resets: `PatternCuttingEnv.reset`, everything in it (settling or the settled-state cache);
- policy_inference: the policy's forward pass while collecting rollouts;
- sb3_update: `TRPO.train` (the value and policy update);
- vec_env_and_monitor: the rest of `DummyVecEnv.step_wait` (Monitor, buffers, auto-reset calls);
- checkpoints: saving the model after every iteration; setup: building the environment;
- sb3_setup: building the TRPO model (once; torch imports its compiler on the first optimizer);
- other: the rest of the wall time (SB3's rollout loop and buffer, callbacks, logging).
`--no-cache` settles every reset by stepping (the settled-state cache off). `--sb3-passes`
rolls out with SB3's own policy passes instead of `mdrlt.lean_policy`'s (the same results).

`--profile residual` trains with that profile's action model and `TrainConfig` (its iterations
and batch unless given): continuous target offsets, state-dependent exploration, keeping the
best checkpoint (its nominal episode after every iteration is `keep_best_nominal`); from
scratch around holding still, without a finalist's base offset (and without the shared
policy a `shared` finalist fine-tunes).

Usage: python scripts/profile_training.py [--iterations 20] [--contour A] [--no-cache]
       [--sb3-passes] [--profile residual] [--segment 1]
"""

from __future__ import annotations

import argparse
import collections
import contextlib
import functools
import json
import os
import shutil
import tempfile
import time

import mujoco

import mdrlt.train
from mdrlt.lean_policy import LeanMlpPolicy, sb3_passes
from mdrlt.config import Config
from mdrlt.contours import load_contour
from mdrlt.envs.gym_env import PatternCuttingEnv
from mdrlt.envs.suite import TensionTask, TensionTaskConfig
from mdrlt.registry import PROFILES
from mdrlt.sim import settled
from mdrlt.sim.simulator import CuttingSim
from mdrlt.train import TrainConfig


class Timers:
    """Exclusive wall time per label; inside an `absorb` label nothing else is counted."""

    def __init__(self):
        self.seconds: dict[str, float] = collections.defaultdict(float)
        self.calls: dict[str, int] = collections.defaultdict(int)
        self._stack: list[list] = []  # [label, seconds of timed callees]
        self._absorbing = 0

    def wrap(self, owner, name: str, label: str, absorb: bool = False):
        fn = getattr(owner, name)

        @functools.wraps(fn)
        def timed(*args, **kwargs):
            if self._absorbing:
                return fn(*args, **kwargs)
            frame = [label, 0.0]
            self._stack.append(frame)
            self._absorbing += absorb
            t = time.perf_counter()
            try:
                return fn(*args, **kwargs)
            finally:
                elapsed = time.perf_counter() - t
                self._absorbing -= absorb
                self._stack.pop()
                self.seconds[label] += elapsed - frame[1]
                self.calls[label] += 1
                if self._stack:
                    self._stack[-1][1] += elapsed

        setattr(owner, name, timed)


def instrument(timers: Timers):
    from sb3_contrib import TRPO
    from stable_baselines3.common.policies import ActorCriticPolicy
    from stable_baselines3.common.vec_env import DummyVecEnv
    timers.wrap(mujoco, "mj_step", "physics")
    timers.wrap(mujoco, "mj_forward", "physics")
    timers.wrap(CuttingSim, "cut_at", "cutting_lookups")
    timers.wrap(TensionTask, "get_observation", "observation")
    timers.wrap(TensionTask, "get_reward", "reward_and_scoring")
    timers.wrap(PatternCuttingEnv, "step", "env_python")
    timers.wrap(PatternCuttingEnv, "reset", "resets", absorb=True)
    timers.wrap(ActorCriticPolicy, "forward", "policy_inference", absorb=True)
    timers.wrap(LeanMlpPolicy, "forward", "policy_inference", absorb=True)
    timers.wrap(TRPO, "train", "sb3_update", absorb=True)
    timers.wrap(DummyVecEnv, "step_wait", "vec_env_and_monitor")
    timers.wrap(TRPO, "save", "checkpoints", absorb=True)
    timers.wrap(TRPO, "_setup_model", "sb3_setup", absorb=True)
    timers.wrap(mdrlt.train, "make_vec_env", "setup", absorb=True)
    timers.wrap(mdrlt.train._NominalScorer, "score", "keep_best_nominal", absorb=True)
    timers.wrap(mdrlt.train._NominalScorer, "__init__", "setup", absorb=True)


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--iterations", type=int, help="default: the profile's, else 20")
    ap.add_argument("--batch", type=int, help="default: the profile's, else 500")
    ap.add_argument("--contour", default="A")
    ap.add_argument("--pinch", type=float, nargs=2, default=(50.0, 58.3), metavar=("X", "Y"))
    ap.add_argument("--no-cache", action="store_true", help="settle every reset by stepping")
    ap.add_argument("--profile", choices=list(PROFILES),
                    help="train as this search profile's finalists do (its action model and "
                         "TrainConfig; --iterations and --batch still apply; no base offset)")
    ap.add_argument("--segment", type=int, help="a segment task (MDRLT's per-stroke policies)")
    ap.add_argument("--sb3-passes", action="store_true",
                    help="roll out with SB3's own policy passes (torch.distributions), not "
                         "mdrlt.lean_policy's (the same results, bit for bit)")
    args = ap.parse_args()
    if args.no_cache:
        settled.CACHE = settled.StateCache(maxsize=0)
    timers = Timers()
    instrument(timers)
    contour = load_contour(args.contour)
    prof = PROFILES[args.profile] if args.profile else None
    task = TensionTaskConfig(pinch_mm=tuple(args.pinch), config=Config().nominal(),
                             segment=args.segment, **(prof.action_model() if prof else {}))
    args.iterations = args.iterations or (prof.iterations if prof else 20)
    args.batch = args.batch or (prof.batch if prof else 500)
    sizes = dict(iterations=args.iterations, batch=args.batch, n_envs=1)
    cfg = prof.train_config(**sizes) if prof else TrainConfig(**sizes)
    out = tempfile.mkdtemp()
    passes = sb3_passes() if args.sb3_passes else contextlib.nullcontext()
    try:
        with passes:
            t = time.perf_counter()
            summary = mdrlt.train.train_policy(contour, task, cfg, out, quiet=True)
            wall = time.perf_counter() - t
    finally:
        shutil.rmtree(out, ignore_errors=True)
    seconds = dict(timers.seconds)
    seconds["other"] = wall - sum(seconds.values())
    steps = args.iterations * args.batch
    print(json.dumps(dict(
        contour=contour.name, profile=args.profile, segment=args.segment,
        iterations=args.iterations, batch=args.batch, env_steps=steps,
        settled_cache=not args.no_cache, lean_passes=not args.sb3_passes, wall_s=round(wall, 2),
        env_steps_per_s=round(steps / wall, 1), load_avg_1min=round(os.getloadavg()[0], 2),
        shares={k: round(v / wall, 4) for k, v in sorted(seconds.items(), key=lambda kv: -kv[1])},
        seconds={k: round(v, 3) for k, v in seconds.items()},
        resets=timers.calls["resets"], physics_calls=timers.calls["physics"],
        last_mean_score_mm2=summary["last_mean_score_mm2"])))


if __name__ == "__main__":
    main()
