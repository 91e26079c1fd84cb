"""How far a target-offset policy moves the gripper, and how much it explores (mm).

For a training run folder (`mdrlt train --out RUN`, or a search's `candidates/K_II/train`),
replays the first `--steps` states of its nominal episode holding still, then prints, per
checkpoint, the median over those states of the most likely offset and of the exploration
noise's std (gSDE: the last hidden layer times the noise matrix's std; else the policy's
std), both per action dimension and in mm (`offset_mm` of the run's task).

Usage: python scripts/policy_offsets.py RUN CONTOUR [CHECKPOINT ...]
       (default checkpoints: iteration 0, the last iteration and policy.zip)
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

import numpy as np
from shapes import cli

from mdrlt.contours import load_contour
from mdrlt.envs.gym_env import PatternCuttingEnv
from mdrlt.envs.suite import TensionTaskConfig
from mdrlt.errors import MdrltError
from mdrlt.train import load_policy


def states(run: Path, contour: str, steps: int) -> tuple[np.ndarray, float]:
    """The first `steps` observations of the run's nominal episode held still, and the
    task's offset range (mm)."""
    task = json.loads((run / "config.json").read_text())["task"]
    cfg = TensionTaskConfig(**{k: v for k, v in task.items() if k != "config"})
    if cfg.discrete or not cfg.offset_mm:
        raise MdrltError(f"{run}: not a target-offset run (discrete or increment actions)")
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


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("run", type=Path, help="a training run folder (config.json, checkpoints/)")
    ap.add_argument("contour", help="the contour it trained on (name or file)")
    ap.add_argument("checkpoints", nargs="*", type=Path)
    ap.add_argument("--steps", type=int, default=60, help="states of the nominal episode")
    args = ap.parse_args()
    cps = sorted((args.run / "checkpoints").glob("iter_*.zip"))
    paths = args.checkpoints or [p for p in (cps[:1] + cps[-1:] + [args.run / "policy.zip"])
                                 if p.is_file()]
    obs, offset_mm = states(args.run, args.contour, args.steps)
    for p in paths:
        print(json.dumps(offsets(p, obs, offset_mm)), flush=True)


if __name__ == "__main__":
    cli(main)
