"""How far a policy moves the gripper, and how much it explores (mm).

For a training run folder (`mdrlt train --out RUN`, or a search's `candidates/K_II/train`),
replays the first `--steps` states of its nominal episode holding still, then prints, per
checkpoint, the median over those states of the most likely offset and of the exploration
noise's std (gSDE: the last hidden layer times the noise matrix's std; else the policy's
std), both per action dimension and in mm (`offset_mm` of the run's task). That needs a
target-offset run.

With `--replay`, any run (discrete, increment or offset actions): cuts the nominal episode
with each checkpoint's most likely actions and prints the gripper's displacement from its
grasp point (mm, in the sheet's plane): after every action that changed it (`moves`:
[action, x, y], actions counted from 1), the largest, the median over the episode's actions
and the last, with the episode's score.

Usage: python scripts/policy_offsets.py RUN CONTOUR [CHECKPOINT ...] [--replay]
       (default checkpoints: iteration 0, the last iteration and policy.zip)
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

import numpy as np
from shapes import cli

from mdrlt.config import Config
from mdrlt.contours import load_contour
from mdrlt.envs.gym_env import PatternCuttingEnv
from mdrlt.envs.suite import TensionTaskConfig
from mdrlt.errors import MdrltError
from mdrlt.train import load_policy


def task_of(run: Path) -> TensionTaskConfig:
    """The run's task on its nominal sheet (a run of today's default sheet only)."""
    task = json.loads((run / "config.json").read_text()).get("task")
    if task is None:
        raise MdrltError(f"{run}: a pool's run (a shared policy or its fine-tune) has no one "
                         "task; give a single-task run")
    config = Config().nominal()
    if task.get("config") != json.loads(json.dumps(config.to_dict())):
        raise MdrltError(f"{run}: trained on another sheet than today's nominal default")
    return TensionTaskConfig(**{k: v for k, v in task.items() if k != "config"}, config=config)


def states(run: Path, contour: str, steps: int) -> tuple[np.ndarray, float]:
    """The first `steps` observations of the run's nominal episode held still, and the
    task's offset range (mm)."""
    cfg = task_of(run)
    if cfg.discrete or not cfg.offset_mm:
        raise MdrltError(f"{run}: not a target-offset run (discrete or increment actions); "
                         "--replay measures any run")
    env = PatternCuttingEnv(load_contour(contour), **vars(cfg))
    obs, _ = env.reset(seed=0)
    out = [obs]
    for _ in range(steps - 1):
        obs, _, done, _, _ = env.step(np.zeros(env.action_space.shape))
        if done:
            break
        out.append(obs)
    return np.array(out, np.float32), float(cfg.offset_mm)


def offsets(policy_path: Path, obs: np.ndarray, offset_mm: float) -> dict:
    import torch
    pol = load_policy(policy_path).policy
    with torch.no_grad():
        o = torch.as_tensor(obs)
        latent = pol.mlp_extractor.forward_actor(pol.extract_features(o, pol.pi_features_extractor))
        mean = pol.action_net(latent).clamp(-1, 1).numpy().astype(float)
        std = torch.exp(pol.log_std)
        noise = ((latent.unsqueeze(-1) ** 2 * std.unsqueeze(0) ** 2).sum(1).sqrt().numpy()
                 if pol.use_sde else np.broadcast_to(std.numpy(), mean.shape)).astype(float)
    return dict(checkpoint=policy_path.name,
                median_abs_offset_mm=np.round(offset_mm * np.median(np.abs(mean), 0), 3).tolist(),
                max_abs_offset_mm=round(float(offset_mm * np.abs(mean).max()), 3),
                median_noise_std_mm=np.round(offset_mm * np.median(noise, 0), 3).tolist())


def motion(policy_path: Path, run: Path, contour: str) -> dict:
    """The gripper's displacement (mm, in the sheet's plane) over the nominal episode cut
    with the policy's most likely actions."""
    env = PatternCuttingEnv(load_contour(contour), **vars(task_of(run)))
    model = load_policy(policy_path)
    obs, _ = env.reset(seed=0)
    xy, done, info = [], False, {}
    while not done:
        action, _ = model.predict(obs, deterministic=True)
        obs, _, done, _, info = env.step(action)
        xy.append(env.episode.gripper_displacement_mm()[:2])
    moved = np.linalg.norm(xy, axis=1).tolist()
    xy = np.round(xy, 3)
    return dict(checkpoint=policy_path.name, steps=len(moved),
                moves=[[i + 1, *xy[i].tolist()] for i in range(len(xy))
                       if i == 0 or (xy[i] != xy[i - 1]).any()],
                last_xy_mm=xy[-1].tolist(),
                max_mm=round(max(moved), 3), median_mm=round(float(np.median(moved)), 3),
                last_mm=round(moved[-1], 3), score_mm2=round(float(info["score_mm2"]), 3))


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("run", type=Path, help="a training run folder (config.json, checkpoints/)")
    ap.add_argument("contour", help="the contour it trained on (name or file)")
    ap.add_argument("checkpoints", nargs="*", type=Path)
    ap.add_argument("--steps", type=int, default=60, help="states of the nominal episode")
    ap.add_argument("--replay", action="store_true",
                    help="cut the nominal episode with each checkpoint; print how far it moves")
    args = ap.parse_intermixed_args()
    cps = sorted((args.run / "checkpoints").glob("iter_*.zip"))
    paths = args.checkpoints or [p for p in (cps[:1] + cps[-1:] + [args.run / "policy.zip"])
                                 if p.is_file()]
    if not paths or not (args.run / "config.json").is_file():
        raise MdrltError(f"{args.run}: not a training run folder (config.json and "
                         "checkpoints/ or policy.zip)")
    if args.replay:
        for p in paths:
            print(json.dumps(motion(p, args.run, args.contour)), flush=True)
        return
    obs, offset_mm = states(args.run, args.contour, args.steps)
    for p in paths:
        print(json.dumps(offsets(p, obs, offset_mm)), flush=True)


if __name__ == "__main__":
    cli(main)
