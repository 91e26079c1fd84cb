"""Does a reproduction's method run faster after the contour's earlier methods in the same
process (their settled sheets and cut prefixes in the process-wide caches)? Prints one JSON
object.

Runs the methods of one contour as `mdrlt reproduce` does (the default profile, its trials and
seed) into a fresh folder, either all in this process in the reproduction's order (`--mode
together`) or each in a process of its own (`--mode apart`), and reports each method's CPU
seconds (its result's `cpu_s`). Run the two modes side by side, so that both share the machine
alike.

Usage: python scripts/bench_method_locality.py --contour ../shared/anchor-contours/pts_21.npz
       --mode together --out runs/locality_together
"""

from __future__ import annotations

import argparse
import json
import subprocess
import sys
from pathlib import Path

from shapes import cli

from mdrlt.config import Config
from mdrlt.errors import MdrltError
from mdrlt.experiments import method_path, resolve_contours, run_method
from mdrlt.registry import DEFAULT_PROFILE, METHODS, PROFILES, baseline_candidates


def run(contour, methods: list[str], out: Path, trials: int) -> None:
    for m in methods:
        run_method(contour, m, out, trials, 0, PROFILES[DEFAULT_PROFILE],
                   baseline_candidates(DEFAULT_PROFILE), 1, "local", None, Config(), True)


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--contour", required=True)
    ap.add_argument("--methods", nargs="+", default=[m for m in METHODS if m != "mdrlt2"],
                    choices=METHODS)
    ap.add_argument("--mode", choices=["together", "apart"], required=True)
    ap.add_argument("--trials", type=int, default=10)
    ap.add_argument("--out", type=Path, required=True, help="a new folder")
    ap.add_argument("--child", action="store_true", help=argparse.SUPPRESS)
    args = ap.parse_args()
    if args.trials < 1:
        raise MdrltError(f"--trials {args.trials}: at least 1")
    contour = resolve_contours([args.contour])[0]
    if not args.child and args.out.exists() and any(args.out.iterdir()):
        # a finished result would be resumed, and its seconds would be an earlier run's
        raise MdrltError(f"--out {args.out}: not empty; give a new folder")
    if args.mode == "together":
        run(contour, args.methods, args.out, args.trials)
    else:
        for m in args.methods:
            rc = subprocess.run([sys.executable, __file__, "--contour", args.contour,
                                 "--methods", m, "--mode", "together", "--child",
                                 "--trials", str(args.trials), "--out", str(args.out)],
                                stdout=subprocess.DEVNULL).returncode
            if rc:  # the child printed its one-line error
                sys.exit(rc)
    if args.child:
        return
    cpu = {m: json.loads(method_path(args.out, contour.name, m).read_text())["cpu_s"]
           for m in args.methods}
    print(json.dumps(dict(contour=contour.name, mode=args.mode, cpu_s=cpu,
                          total_cpu_s=round(sum(cpu.values()), 1))))


if __name__ == "__main__":
    cli(main)
