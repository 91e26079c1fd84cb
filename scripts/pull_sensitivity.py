"""How smooth is the cut's score in the pull? The landscape a tensioning policy climbs.

Per shape: its best cutting order and SFP's pinch point (best of `--candidates`, nominal
sheet, as `ablate_learning.py` chooses them); then the whole cut held at constant gripper
offsets (`mdrlt.policies.oracle.OffsetSchedule`) of each radius in `--radii-mm`, in 4
directions (+x, -x, +y, -y), on the nominal sheet and, with `--trials`, averaged over that many
varied trials (the evaluation's trials 0, 1, ...). A policy's gradient step moves its mean
offset by a fraction of a millimetre: where the score changes by more between neighbouring
small offsets than the gain that is there to find, the returns TRPO sees are noise.

One JSON line per shape is appended to `--out` (resumable), then a summary per radius: the
lowest and highest of the 4 directions' scores relative to holding still.

Usage: python scripts/pull_sensitivity.py --contours anchors/pts_9 anchors/pts_10 \\
           [--radii-mm 0.25 0.5 1 2 4] [--trials 3] [--out runs/pull/sensitivity.jsonl]
       (add --markdown to print the table of what --out holds)
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

import numpy as np
from shapes import JsonLines, cli, contour_paths, sfp_plan

from mdrlt.config import Config
from mdrlt.contours import load_contour
from mdrlt.episode import Episode
from mdrlt.policies.oracle import OffsetSchedule
from mdrlt.sim.simulator import CuttingSim

DIRECTIONS = ((1.0, 0.0), (-1.0, 0.0), (0.0, 1.0), (0.0, -1.0))


def cut(c, plan, offset, trial: int | None, sims: dict) -> float:
    """The score (mm²) of the whole cut with the gripper held at `offset` (mm) on every
    stroke; trial None: the nominal sheet, else the evaluation's varied trial (seed 0)."""
    controller = OffsetSchedule((tuple(offset),) * len(plan.order))
    sim = sims["nominal" if trial is None else "varied"]
    return Episode(c, plan, sim.config, seed=0, trial=trial or 0,
                   sim=sim).run(controller).symmetric_difference_mm2


def measure(path: str, cfg: Config, args) -> dict:
    c = load_contour(path)
    sims = dict(nominal=CuttingSim(cfg.nominal()), varied=CuttingSim(cfg))
    plan = sfp_plan(c, cfg, args.candidates, 0, sims["nominal"])
    sheets = [None] + list(range(args.trials))
    scores = {}
    for r in [0.0] + list(args.radii_mm):
        for d in (DIRECTIONS[:1] if r == 0 else DIRECTIONS):
            off = (r * d[0], r * d[1])
            s = [cut(c, plan, off, t, sims) for t in sheets]
            scores[f"{off[0]:g},{off[1]:g}"] = dict(nominal=round(s[0], 3),
                                                    varied=round(float(np.mean(s[1:])), 3)
                                                    if args.trials else None)
    return dict(shape=c.name, closed=c.closed, pinch_mm=list(plan.pinch_for(0)), scores=scores)


def summarize(row: dict, radii) -> list[dict]:
    """Per radius: the 4 directions' scores relative to holding still (nominal, varied)."""
    out = []
    hold = row["scores"]["0,0"]
    for r in radii:
        cells = [row["scores"][f"{r * d[0]:g},{r * d[1]:g}"] for d in DIRECTIONS]
        rec = dict(shape=row["shape"], radius_mm=r)
        for k in ("nominal", "varied"):
            if hold[k] is None:
                continue
            rel = np.array([cell[k] for cell in cells]) / hold[k]
            rec[f"{k}_rel_min"] = round(float(rel.min()), 3)
            rec[f"{k}_rel_max"] = round(float(rel.max()), 3)
        out.append(rec)
    return out


def markdown(rows: list[dict], radii) -> str:
    """Per shape and radius: the range of the 4 directions' scores relative to holding still,
    nominal sheet / mean of the varied trials."""
    head = "| shape | hold, nominal / varied (mm²) | " + " | ".join(f"{r:g} mm" for r in radii) + " |"
    lines = [head, "|" + " --- |" * (len(radii) + 2)]
    for row in rows:
        hold = row["scores"]["0,0"]
        cells = []
        for rec in summarize(row, radii):
            cells.append(" / ".join(f"{rec[f'{k}_rel_min']:.2f}–{rec[f'{k}_rel_max']:.2f}"
                                    for k in ("nominal", "varied") if f"{k}_rel_min" in rec))
        lines.append(f"| {row['shape']} | {hold['nominal']:.1f} / {hold['varied'] or 0:.1f} | "
                     + " | ".join(cells) + " |")
    return "\n".join(lines)


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--contours", nargs="+", required=True,
                    help="testbed names, files, or anchors/NAME")
    ap.add_argument("--radii-mm", nargs="+", type=float, default=[0.25, 0.5, 1.0, 2.0, 4.0])
    ap.add_argument("--trials", type=int, default=3, help="varied trials per offset (0: none)")
    ap.add_argument("--candidates", type=int, default=10, help="SFP's pinch candidates")
    ap.add_argument("--out", type=Path)
    ap.add_argument("--markdown", action="store_true",
                    help="only print the table of the shapes already in --out")
    args = ap.parse_args()
    cfg = Config()
    settings = dict(radii_mm=args.radii_mm, trials=args.trials, candidates=args.candidates,
                    config=cfg.to_dict())
    lines = JsonLines(args.out, settings)
    if args.markdown:
        print(markdown([lines.done[Path(p).stem] for p in contour_paths(args.contours)
                        if Path(p).stem in lines.done], args.radii_mm))
        return
    for path in contour_paths(args.contours):
        name = Path(path).stem
        row = lines.done.get(name) or measure(path, cfg, args)
        lines.add(row)
        for rec in summarize(row, args.radii_mm):
            print(json.dumps(rec), flush=True)


if __name__ == "__main__":
    cli(main)
