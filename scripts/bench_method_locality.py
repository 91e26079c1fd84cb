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
from mdrlt.experiments import method_path, resolve_contours, run_method
from mdrlt.registry import BASELINE_CANDIDATES, DEFAULT_PROFILE, METHODS, PROFILES


def run(contour_spec: str, methods: list[str], out: Path, trials: int) -> None:
    contour = resolve_contours([contour_spec])[0]
    for m in methods:
        run_method(contour, m, out, trials, 0, PROFILES[DEFAULT_PROFILE],
                   BASELINE_CANDIDATES[DEFAULT_PROFILE], 1, "local", None, Config(), True)


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--contour", required=True)
    ap.add_argument("--methods", nargs="+", default=[m for m in METHODS if m != "mdrlt2"],
                    choices=METHODS)
    ap.add_argument("--mode", choices=["together", "apart"], required=True)
    ap.add_argument("--trials", type=int, default=10)
    ap.add_argument("--out", type=Path, required=True)
    args = ap.parse_args()
    if args.mode == "together":
        run(args.contour, args.methods, args.out, args.trials)
    else:
        for m in args.methods:
            subprocess.run([sys.executable, __file__, "--contour", args.contour, "--methods", m,
                            "--mode", "together", "--trials", str(args.trials),
                            "--out", str(args.out)], check=True, stdout=subprocess.DEVNULL)
    name = resolve_contours([args.contour])[0].name
    cpu = {m: json.loads(method_path(args.out, name, m).read_text())["cpu_s"]
           for m in args.methods}
    print(json.dumps(dict(contour=name, mode=args.mode, cpu_s=cpu,
                          total_cpu_s=round(sum(cpu.values()), 1))))


if __name__ == "__main__":
    cli(main)
