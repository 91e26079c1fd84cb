"""kill -9 at random moments, then rerun: does the resumed run end exactly where an
uninterrupted one does? For `mdrlt train` (policy weights, bit for bit) and `mdrlt search`
(selection, every candidate's score, every policy's weights).

Each trial: start the command, SIGKILL it after a uniform random time within the reference
run's duration, rerun it to the end, compare with the reference. Prints one JSON line per
trial and a summary per command.

Usage: python scripts/bench_resume.py [--kills 5] [--seed 0] [--out runs/bench_resume]
"""

from __future__ import annotations

import argparse
import hashlib
import json
import os
import shutil
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
from shapes import cli

COMMANDS = {
    "train": ["train", "H", "--pinch", "50", "58.333", "--iterations", "4", "--batch", "250",
              "--workers", "1", "--json"],
    "search": ["search", "H", "--variant", "mdrlt2", "--profile", "quick", "--workers", "2",
               "--json"],
}


def run(cmd: list[str], out: Path, kill_after: float | None = None) -> float:
    t0 = time.perf_counter()
    p = subprocess.Popen([sys.executable, "-m", "mdrlt.cli", *cmd, "--out", str(out)],
                         stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
                         start_new_session=True)
    try:
        p.wait(timeout=kill_after)
    except subprocess.TimeoutExpired:
        os.killpg(p.pid, 9)  # the command and its workers, at once
        p.wait()
        return -1.0
    if p.returncode != 0:
        raise SystemExit(f"{' '.join(cmd)} exited {p.returncode}")
    return time.perf_counter() - t0


def fingerprint(out: Path) -> dict:
    """What must be equal: every policy's weights, the selection, the candidates' scores."""
    import torch
    fp = {}
    for z in sorted(out.rglob("policy.zip")):
        import zipfile
        with zipfile.ZipFile(z) as f:
            state = torch.load(f.open("policy.pth"), map_location="cpu", weights_only=True)
        h = hashlib.sha256(b"".join(v.numpy().tobytes() for _, v in sorted(state.items())))
        fp[str(z.relative_to(out))] = h.hexdigest()[:16]
    for name in ("selection.json", *sorted(str(p.relative_to(out))
                                           for p in out.glob("candidates/**/result.json"))):
        if (out / name).exists():
            res = json.loads((out / name).read_text())
            res.pop("resumed_candidates", None)
            res.pop("resumed", None)
            if "training" in res and res["training"]:
                res["training"] = {k: v for k, v in res["training"].items()
                                   if k not in ("wall_s", "resumed_from_iteration", "out",
                                                "policy")}
            fp[name] = res
    return fp


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--commands", nargs="+", default=list(COMMANDS), choices=list(COMMANDS))
    ap.add_argument("--kills", type=int, default=5)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--out", type=Path, default=Path("runs/bench_resume"))
    args = ap.parse_args()
    rng = np.random.default_rng(args.seed)
    for name in args.commands:
        cmd = COMMANDS[name]
        ref = args.out / name / "reference"
        shutil.rmtree(ref, ignore_errors=True)
        wall = run(cmd, ref)
        expect = fingerprint(ref)
        equal = 0
        for k in range(args.kills):
            out = args.out / name / f"kill_{k}"
            shutil.rmtree(out, ignore_errors=True)
            at = float(rng.uniform(0.05, 0.95) * wall)
            killed = run(cmd, out, kill_after=at) < 0
            run(cmd, out)
            same = fingerprint(out) == expect
            equal += same
            print(json.dumps(dict(command=name, trial=k, kill_after_s=round(at, 2),
                                  killed=killed, equal=same)), flush=True)
        print(json.dumps(dict(command=name, summary=True, reference_wall_s=round(wall, 1),
                              equal=equal, kills=args.kills, policies=sum(
                                  1 for key in expect if key.endswith(".zip")))), flush=True)


if __name__ == "__main__":
    cli(main)
