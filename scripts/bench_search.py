"""Benchmark the MDRLT search; prints one JSON object.

Wall time of a fresh `quick`-profile MDRLT-2 search with 1 and with 2 workers (same seed, so
the same selection), and the speed-up. `--profile paper` times the seed's settings instead.
Usage: python scripts/bench_search.py [--contour H] [--profile quick] [--workers 1 2]
"""

from __future__ import annotations

import argparse
import json
import os
import shutil
import tempfile
import time

from mdrlt.config import Config
from mdrlt.contours import load_contour
from mdrlt.methods import choose_order
from mdrlt.search.multipoint import run_search


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--contour", default="H")
    ap.add_argument("--variant", default="mdrlt2")
    ap.add_argument("--profile", default="quick")
    ap.add_argument("--workers", type=int, nargs="+", default=[1, 2])
    args = ap.parse_args()
    contour = load_contour(args.contour)
    out = dict(contour=contour.name, variant=args.variant, profile=args.profile, runs={})
    cache = tempfile.mkdtemp()
    os.environ["MDRLT_CACHE"] = cache
    choose_order(contour, Config())  # the order search is cached: keep it out of the timings
    for w in args.workers:
        tmp = tempfile.mkdtemp()
        t = time.perf_counter()
        sel = run_search(contour, args.variant, tmp, args.profile, workers=w, quiet=True)
        out["runs"][str(w)] = dict(wall_s=round(time.perf_counter() - t, 2),
                                   candidates=sel["candidates_trained"],
                                   combinations=sel["combinations_evaluated"],
                                   pinch_points=sel["pinch_points"],
                                   best_symmetric_difference_mm2=sel["best_symmetric_difference_mm2"])
        shutil.rmtree(tmp, ignore_errors=True)
    walls = {w: r["wall_s"] for w, r in out["runs"].items()}
    if "1" in walls and "2" in walls:
        out["speedup_2_vs_1"] = round(walls["1"] / walls["2"], 3)
        out["same_selection"] = out["runs"]["1"]["pinch_points"] == out["runs"]["2"]["pinch_points"]
    shutil.rmtree(cache, ignore_errors=True)
    print(json.dumps(out))


if __name__ == "__main__":
    main()
