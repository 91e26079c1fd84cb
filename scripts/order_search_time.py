"""Time the cutting-order searches a reproduction runs first (cached afterwards, so the
methods' `wall_s` never include them): every contour's search on the default sheet, from an
empty cache, spread over `--workers` processes. Prints one JSON object.

Usage: python scripts/order_search_time.py ../shared/anchor-contours [--workers 2]
"""

from __future__ import annotations

import argparse
import json
import os
import tempfile
import time

from shapes import cli

from mdrlt.config import Config
from mdrlt.experiments import resolve_contours
from mdrlt.methods import choose_order
from mdrlt.search.executors import run_jobs


def search(contour) -> tuple[str, float]:
    t = time.perf_counter()
    choose_order(contour, Config(), quiet=True)
    return contour.name, round(time.perf_counter() - t, 1)


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("contours", nargs="+", help="`testbed`, a folder of contour files, or names")
    ap.add_argument("--workers", type=int, default=2)
    args = ap.parse_args()
    contours = resolve_contours(args.contours)
    with tempfile.TemporaryDirectory() as cache:
        os.environ["MDRLT_CACHE"] = cache  # the spawned workers inherit it
        t = time.perf_counter()
        per = dict(run_jobs(search, contours, workers=args.workers, quiet=True))
        wall = round(time.perf_counter() - t, 1)
    print(json.dumps(dict(contours=len(contours), workers=args.workers, wall_s=wall,
                          load_avg_1min=round(os.getloadavg()[0], 2), per_contour_s=per)))


if __name__ == "__main__":
    cli(main)
