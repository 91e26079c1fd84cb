"""Pretrain the shared, pinch-conditioned tensioning policy (mdrlt.shared) over a pool of
search-like tasks on the built-in testbed, and ship it.

Resumable (a training run directory under --out); prints progress. With --ship the final
policy is copied to mdrlt/policies/pretrained/ (a few tens of kB) with a JSON card of how it
was trained. The anchor shapes stay out of the pool: they are the held-out check.

The defaults are the shipped policy's recipe (its card, shared_offset8.json, and
docs/learning.md): from holding still, gSDE, 25 iterations x 4,000 steps in 2 threads, the best
checkpoint on the pool's nominal episodes.

Usage: python scripts/pretrain_shared.py [--contours A B ...] [--iterations 25 --batch 4000]
       [--no-still-start] [--sde-sample-freq 25] [--log-std-init -3] [--keep best|last]
       [--workers 2] [--out runs/shared] [--ship]
"""

from __future__ import annotations

import argparse
import json
import shutil
import time

from shapes import cli

from mdrlt.config import Config
from mdrlt.contours import load_contour, testbed_names
from mdrlt.shared import PRETRAINED, pretraining_pool
from mdrlt.train import TrainConfig, sha256, train_policy


def _at_least(lo: int):
    def check(text: str) -> int:
        v = int(text)
        if v < lo:
            raise argparse.ArgumentTypeError(f"must be at least {lo}, got {v}")
        return v
    return check


def _positive(text: str) -> float:
    v = float(text)
    if not v > 0:
        raise argparse.ArgumentTypeError(f"must be > 0, got {text}")
    return v


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--contours", nargs="+", default=list(testbed_names()))
    ap.add_argument("--whole", type=_at_least(0), default=2, help="SDRLT-like pinch points per contour")
    ap.add_argument("--per-segment", type=_at_least(0), default=1,
                    help="MDRLT-like pinch points per segment (with and without fixed pins)")
    ap.add_argument("--iterations", type=_at_least(1), default=25)
    ap.add_argument("--batch", type=_at_least(1), default=4000)
    ap.add_argument("--step-size", type=_positive, default=0.01)
    ap.add_argument("--log-std-init", type=float, default=-3.0)
    ap.add_argument("--still-start", action=argparse.BooleanOptionalAction, default=True,
                    help="start with the mean exactly at holding still")
    ap.add_argument("--sde-sample-freq", type=_at_least(-1), default=25,
                    help="state-dependent exploration redrawn every N steps (0: none; -1: once "
                         "per batch)")
    ap.add_argument("--keep", choices=("last", "best"), default="best",
                    help="best: the checkpoint whose most likely action cuts the pool's nominal "
                         "sheets best, in percent of holding still (the start included)")
    ap.add_argument("--workers", type=_at_least(1), default=2, help="environments, in threads")
    ap.add_argument("--seed", type=_at_least(0), default=0)
    ap.add_argument("--out", default="runs/shared")
    ap.add_argument("--ship", action="store_true", help="copy the policy into the package")
    args = ap.parse_args()
    pool = pretraining_pool([load_contour(c) for c in args.contours], Config(), args.seed,
                            args.whole, args.per_segment)
    cfg = TrainConfig(iterations=args.iterations, batch=args.batch, step_size=args.step_size,
                      log_std_init=args.log_std_init, seed=args.seed, n_envs=args.workers,
                      still_start=args.still_start, use_sde=args.sde_sample_freq != 0,
                      sde_sample_freq=args.sde_sample_freq or -1, keep=args.keep)
    print(json.dumps(dict(tasks=len(pool.tasks), contours=args.contours,
                          steps=cfg.iterations * cfg.batch)), flush=True)
    t0 = time.perf_counter()
    summary = train_policy(pool, None, cfg, args.out)
    print(json.dumps(dict(summary, session_wall_s=round(time.perf_counter() - t0, 1))))
    if args.ship:
        PRETRAINED.parent.mkdir(exist_ok=True)
        shutil.copyfile(summary["policy"], PRETRAINED)
        card = dict(file=PRETRAINED.name, sha256=sha256(PRETRAINED), contours=args.contours,
                    tasks=len(pool.tasks), whole=args.whole, per_segment=args.per_segment,
                    train=dict(algorithm="TRPO (sb3-contrib)", **{
                        k: getattr(cfg, k) for k in (
                            "iterations", "batch", "step_size", "log_std_init", "still_start",
                            "use_sde", "sde_sample_freq", "keep", "seed", "net_arch")}),
                    reward="percent of each task's hold-still score" + (
                        ", less the hold-still episode's reward at the same step"
                        if pool.relative else ""),
                    command="python scripts/pretrain_shared.py " + " ".join(
                        f"--{k.replace('_', '-')} {v}" for k, v in vars(args).items()
                        if k not in ("contours", "out", "ship", "still_start")) +
                    (" --still-start" if args.still_start else " --no-still-start") +
                    " --ship",
                    last_mean_score_mm2=summary["last_mean_score_mm2"],
                    wall_s=summary["wall_s"])
        PRETRAINED.with_suffix(".json").write_text(json.dumps(card, indent=1) + "\n")
        print(json.dumps(dict(shipped=str(PRETRAINED), bytes=PRETRAINED.stat().st_size)))


if __name__ == "__main__":
    cli(main)
