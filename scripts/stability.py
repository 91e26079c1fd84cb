"""Stability check: random-action episodes over the testbed and the anchor shapes, on varied
sheets; counts unstable episodes (MuJoCo warnings) and non-finite states. Prints JSON.

Each episode: a contour (in turn), a random pinch point away from it, the gripper moved by a
random 1 mm step (stay, +-x, +-y) every 2 trajectory points, capped at the usual 10 mm.

Usage: python scripts/stability.py [--episodes 1000] [--seed 0]
"""

from __future__ import annotations

import argparse
import json
import time

import numpy as np
from shapes import ANCHORS, cli, contour_paths

from mdrlt.config import Config
from mdrlt.contours import get_testbed, load_contour, split_segments
from mdrlt.episode import CutPlan, Episode
from mdrlt.policies import sample_pinch_candidates
from mdrlt.sim.simulator import CuttingSim

MOVES = np.array([[0, 0], [1, 0], [-1, 0], [0, 1], [0, -1]], float)


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--episodes", type=int, default=1000)
    ap.add_argument("--seed", type=int, default=0)
    args = ap.parse_args()
    cfg = Config()
    contours = list(get_testbed().values())
    if ANCHORS.is_dir():
        contours += [load_contour(p) for p in contour_paths(["anchors"])]
    sim = CuttingSim(cfg)
    rng = np.random.default_rng(args.seed)
    unstable, nonfinite, t0 = [], [], time.perf_counter()
    for i in range(args.episodes):
        c = contours[i % len(contours)]
        pinch = sample_pinch_candidates(c, sim.mesh, 1, rng)[0]
        plan = CutPlan(tuple(range(len(split_segments(c)))), False).with_pinch(pinch)
        ep = Episode(c, plan, cfg, seed=args.seed, trial=i, sim=sim)
        state = {"d": np.zeros(2)}

        def walk(e):
            if e.index % 2 == 0:
                state["d"] = state["d"] + MOVES[rng.integers(5)]
            return state["d"]

        r = ep.run(walk)
        if r.unstable:
            unstable.append(f"{c.name}#{i}")
        if not np.isfinite(sim.data.qpos).all():
            nonfinite.append(f"{c.name}#{i}")
    print(json.dumps(dict(episodes=args.episodes, contours=len(contours), unstable=len(unstable),
                          nonfinite=len(nonfinite), examples=(unstable + nonfinite)[:10],
                          wall_s=round(time.perf_counter() - t0, 1))))


if __name__ == "__main__":
    cli(main)
