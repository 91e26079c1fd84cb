"""Is there a better pull than the policies find? The `paths` profile's pull-path search
(`jobs.best_base_path`) from holding still on a finalist's nominal episode, then cut on
varied selection trials (mm²).

For each run folder (a search's `candidates/K_II/train` of a target-offset profile), one JSON
line: the nominal episode and the mean of `--trials` selection trials (numbered from
`SELECTION_TRIAL0`, as the searches' are), each held still, with the run's policy and along
the best path found (an action of 0 along `TensionTaskConfig.base_path_mm`, as a `paths`
finalist's untrained start), and the path's knots.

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
from mdrlt.errors import MdrltError
from mdrlt.registry import SELECTION_TRIAL0, PathSearch
from mdrlt.search.jobs import CandidateJob, HoldBase, best_base_path, candidate_score
from mdrlt.train import load_policy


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
    search = PathSearch(knots=args.knots, rounds=args.rounds, samples=args.samples,
                        elite=args.elite, std_mm=args.std_mm)
    for run in args.runs:
        if not (run / "config.json").is_file() or not (run / "policy.zip").is_file():
            raise MdrltError(f"{run}: not a training run folder (config.json, policy.zip)")
        t0 = time.process_time()
        trained = CandidateJob(contour, task_of(run), None, str(run), args.seed, 0)
        still = replace(trained, task=replace(trained.task, base_offset_mm=(0.0, 0.0)))
        knots, scores = best_base_path(still, search, trained.task.config)
        walk = replace(still, task=replace(still.task, base_path_mm=knots))
        policy = load_policy(run / "policy.zip")
        cuts = dict(still=(still, None), policy=(trained, policy), path=(walk, HoldBase()))

        def score(name, trial):
            job, pol = cuts[name]
            return candidate_score(job, pol, Config() if trial else job.task.config, trial)[0]

        trials = [SELECTION_TRIAL0 + t for t in range(args.trials)]
        row = dict(run=str(run), episodes=len(scores),
                   **{f"nominal_{k}_mm2": round(score(k, 0), 2) for k in cuts},
                   path_knots_mm=np.round(knots, 2).tolist(),
                   **{f"trials_{k}_mm2": round(float(np.mean([score(k, t) for t in trials])), 2)
                      for k in cuts},
                   cpu_s=round(time.process_time() - t0, 1))
        print(json.dumps(row), flush=True)


if __name__ == "__main__":
    cli(main)
