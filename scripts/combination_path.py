"""Would a pull path searched on the whole contour help a multi-point search? For one stroke
of a finished search's chosen combination, replace its policy with a pull path (an action of
0 along it, no policy) found by the cross-entropy method on the whole contour's nominal cut,
the other strokes cutting with their own policies; then cut the selection trials with both.
The measurement that led to profile `refined`'s stroke paths (`mdrlt.search.stroke_paths`,
whose cuts this uses), seeded here by 0 alone.

Usage: python scripts/combination_path.py RUN CONTOUR STROKE [--variant mdrlt1]
Prints one JSON object (mm²): the combination's nominal cut, the stroke holding its base
offset, each round's best path, and the 5 selection trials' means with the combination and
with the best path.
"""

from __future__ import annotations

import argparse
import json
import time
from pathlib import Path

import numpy as np
from shapes import cli

from mdrlt.config import Config
from mdrlt.contours import load_contour
from mdrlt.errors import MdrltError
from mdrlt.registry import SELECTION_TRIAL0, PathSearch
from mdrlt.search import multipoint
from mdrlt.search.jobs import cross_entropy_path, load_policies
from mdrlt.search.stroke_paths import Combination, cut_along


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("run", type=Path, help="a finished multi-point search folder")
    ap.add_argument("contour", help="the contour it searched (name or file)")
    ap.add_argument("stroke", type=int, help="the stroke (in cutting order) to search a path for")
    ap.add_argument("--variant", default="mdrlt1", choices=["mdrlt1", "mdrlt2"])
    ap.add_argument("--trials", type=int, default=5)
    args = ap.parse_args()
    contour, k, search = load_contour(args.contour), args.stroke, PathSearch()
    _, tasks, dirs = multipoint.load_run(contour, args.run, args.variant, Config().nominal())
    if not 0 <= k < len(tasks):
        raise MdrltError(f"stroke {k}: the search has strokes 0..{len(tasks) - 1}")
    combo, policies = Combination(tasks, dirs), load_policies(dirs)

    def cut(knots, config=Config().nominal(), trial=0) -> float:
        return cut_along(contour, combo, policies, k, knots, 0, trial,
                         config).symmetric_difference_mm2

    t0 = time.process_time()
    start = np.tile(np.asarray(tasks[k].base_offset_mm, float), (search.knots, 1))
    best, scores = cross_entropy_path(cut, start, search, tasks[k].offset_mm,
                                      np.random.default_rng(0))
    rounds = np.reshape(scores[1:], (search.rounds, search.samples)).min(1)
    out = dict(combination_mm2=round(cut(None), 2), held_base_mm2=round(scores[0], 2),
               rounds=[round(float(r), 2) for r in rounds])
    trials = [SELECTION_TRIAL0 + t for t in range(args.trials)]
    on_trials = lambda knots: round(float(np.mean([cut(knots, Config(), t)  # noqa: E731
                                                   for t in trials])), 2)
    out.update(trials_combination_mm2=on_trials(None), trials_path_mm2=on_trials(best),
               cpu_s=round(time.process_time() - t0, 1))
    print(json.dumps(out))


if __name__ == "__main__":
    cli(main)
