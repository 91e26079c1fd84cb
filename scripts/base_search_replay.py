"""Replay recorded base-offset searches: would `lattice_descent` have picked what scoring the
whole grid picked, and with how many episodes? Prints one JSON object.

Reads every finalist's `train_base.json` that scored its whole grid (profile `base_search`
"grid") under the given folders (searches or `mdrlt reproduce` folders), and replays the
descent on the recorded scores, so nothing is simulated:
- `same`: finalists whose descent picks the grid's offset (then their training is the same);
- `scored_mean`: offsets the descent scores, against `grid_size` for the grid;
- `still_best`: finalists where holding still is the grid's best;
- `gain_lost`: per finalist, (descent's score − grid's best) / (holding still − grid's best),
  over those where the grid beats holding still: mean, median, max.

Usage: python scripts/base_search_replay.py runs/anchors_residual_a runs/anchors_residual_b
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

import numpy as np
from shapes import cli

from mdrlt.errors import MdrltError
from mdrlt.rundir import finished
from mdrlt.search.jobs import grid_best, lattice_descent


def replay(path: Path) -> dict | None:
    """One recorded grid search replayed by descent (None: not a whole-grid record)."""
    res = finished(path)
    if res is None or res.get("search", "grid") != "grid" or None in res["scores_mm2"]:
        return None
    grid = [tuple(map(float, o)) for o in res["grid"]]
    scores = dict(zip(grid, res["scores_mm2"]))
    seen = lattice_descent(grid, scores.__getitem__)
    pick = grid_best(seen, grid)
    best, still = tuple(res["base_offset_mm"]), scores[(0.0, 0.0)]
    gain = still - scores[best]
    return dict(same=pick == best, scored=len(seen), grid=len(grid), still_best=gain <= 0,
                lost=(scores[pick] - scores[best]) / gain if gain > 0 else None)


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("folders", type=Path, nargs="+")
    args = ap.parse_args()
    rows = [r for f in args.folders for p in sorted(f.rglob("*_base.json"))
            if (r := replay(p)) is not None]
    if not rows:
        raise MdrltError("no whole-grid base searches (*_base.json) under " +
                         ", ".join(map(str, args.folders)))
    lost = [r["lost"] for r in rows if r["lost"] is not None]
    print(json.dumps(dict(
        finalists=len(rows), same=sum(r["same"] for r in rows),
        grid_size=sorted({r["grid"] for r in rows}),
        scored_mean=round(float(np.mean([r["scored"] for r in rows])), 2),
        scored_max=max(r["scored"] for r in rows),
        still_best=sum(r["still_best"] for r in rows),
        gain_lost=dict(mean=round(float(np.mean(lost)), 4), median=round(float(np.median(lost)), 4),
                       max=round(float(np.max(lost)), 4), over=len(lost)) if lost else None)))


if __name__ == "__main__":
    cli(main)
