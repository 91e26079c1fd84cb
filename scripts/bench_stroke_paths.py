"""Benchmark a stroke's path search with the strokes before it restored
(`jobs.combination_prefix`, `on`) against cut again for every path (`off`): one stored search
of a finished `refined` multi-point search replayed both ways; prints one JSON object.

Stroke K's search (`stroke_paths/K.json`) is replayed from the combination it started from
(its `start`): `equal_on` / `equal_off` whether the replay scores every path exactly as the
stored search did, `on_s` / `off_s` the replays' wall seconds (one each, `on` first),
`speedup` their ratio, and the share of the contour's cut length before the stroke
(`prefix_length`).

Usage: python scripts/bench_stroke_paths.py runs/anchors_refined/contours/pts_14/search_mdrlt2
       --stroke 3 --contour ../shared/anchor-contours/pts_14.npz
"""

from __future__ import annotations

import argparse
import json
import time
from dataclasses import replace
from pathlib import Path

import numpy as np
from shapes import cli, recorded_contour

from mdrlt.config import Config
from mdrlt.contours import load_contour, plan_path, split_segments
from mdrlt.errors import MdrltError
from mdrlt.registry import PathSearch
from mdrlt.rundir import finished
from mdrlt.search import multipoint
from mdrlt.search.stroke_paths import FOLDER, Combination, search_stroke_path


def start_of(search: Path, k: int, config: Config, contour=None):
    """The contour (`contour`, or the one the manifest records: `shapes.recorded_contour`),
    stroke k's stored search and the combination it started from."""
    manifest, sel = (finished(search / f) for f in ("manifest.json", "selection.json"))
    stored = finished(search / FOLDER / f"{k}.json")
    if manifest is None or sel is None or stored is None:
        raise MdrltError(f"{search}: no finished refined search with a stroke {k} "
                         f"({FOLDER}/{k}.json)")
    recorded = recorded_contour(manifest, config)
    if contour is not None and (contour.name != recorded.name or not np.allclose(
            contour.points, recorded.points, atol=1e-5)):
        raise MdrltError(f"{search}: was searched on {recorded.name}, not this {contour.name}")
    contour = contour or recorded
    _, tasks, _ = multipoint.load_run(contour, search, sel["variant"], config)
    start = stored["start"]
    if [list(t.pinch_mm) for t in tasks] != [r["pinch_mm"] for r in start]:
        raise MdrltError(f"{search}: stroke {k}'s start holds other pinch points")
    tasks = [replace(t, base_offset_mm=tuple(r["base_offset_mm"]),
                     base_path_mm=tuple(tuple(p) for p in r["base_path_mm"]))
             for t, r in zip(tasks, start)]
    dirs = [None if r["policy"] is None else search / r["policy"] for r in start]
    return contour, manifest, stored, Combination(tasks, dirs)


def replay(search_dir: Path, k: int, config: Config, contour=None) -> dict:
    """Stroke k's stored path search replayed on and off (the module's docstring)."""
    contour, manifest, stored, combo = start_of(search_dir, k, config, contour)
    search = PathSearch(**stored["search"])
    out = dict(contour=contour.name, stroke=k, strokes=len(combo.tasks),
               episodes=search.episodes())
    for mode in ("on", "off"):
        t = time.perf_counter()
        _, scores = search_stroke_path(contour, combo, k, search, manifest["seed"], config,
                                       restore_prefix=mode == "on")
        out[f"{mode}_s"] = round(time.perf_counter() - t, 2)
        out[f"equal_{mode}"] = scores == stored["scores_mm2"]
    out["speedup"] = round(out["off_s"] / out["on_s"], 3)
    strokes = plan_path(split_segments(contour), tuple(manifest["order"]), manifest["reversed"])
    length = [float(np.linalg.norm(np.diff(s, axis=0), axis=1).sum()) for s in strokes]
    out["prefix_length"] = round(sum(length[:k]) / sum(length), 3)
    return out


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("search", type=Path, help="a refined multi-point search's folder")
    ap.add_argument("--stroke", type=int, default=1, help="which stroke (from 0; default 1)")
    ap.add_argument("--contour", help="the contour searched (a file or a testbed name; "
                    "default: the testbed contour or anchor file the manifest's points name, "
                    "else those points, rounded to 1e-6 mm)")
    args = ap.parse_args()
    contour = None if args.contour is None else load_contour(args.contour)
    print(json.dumps(replay(args.search, args.stroke, Config(), contour)))


if __name__ == "__main__":
    cli(main)
