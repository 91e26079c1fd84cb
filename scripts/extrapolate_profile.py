"""A profile's whole evaluation, extrapolated from `mdrlt reproduce` folders that ran some of
its contours; prints one JSON object.

Each measured folder gives a rate: its running time (`running_time.py`, from the epoch seconds
in `FOLDER.start`, as `date +%s > runs/x.start` writes them before the command), episodes and
order searches included, per policy its contours' dry run counts (`mdrlt reproduce
--dry-run`: an upper bound, direct neighbours among the drawn candidates not dropped; the
policies it really trained, `evaluation_time.py`'s count, are shown beside), by the segment
count of its contours (a folder's contours must share one). Every contour of `--contours` is
then priced at its own dry-run policies times its segment count's rate, the folders of one
count pooled, so a measured contour is priced at its measured time; a segment count no
folder measured is bracketed by the least and the most measured rate. `low_h` and `high_h`
bound the total, in hours of running time on the machine and workers that made the
folders.

Usage: python scripts/extrapolate_profile.py runs/paper_repro_open runs/paper_repro_pts7
       --contours ../shared/anchor-contours --profile paper
"""

from __future__ import annotations

import argparse
import json
import subprocess
import sys
from pathlib import Path

from evaluation_time import breakdown
from running_time import epoch, sittings
from shapes import cli

from mdrlt.errors import MdrltError
from mdrlt.experiments import finished_methods, resolve_contours


def dry_run(contours: list[str], profile: str, trials: int) -> dict:
    """`mdrlt reproduce --dry-run`'s JSON for `contours`."""
    cmd = [sys.executable, "-m", "mdrlt", "reproduce", "--contours", *contours, "--profile",
           profile, "--trials", str(trials), "--dry-run", "--out", "unused"]
    done = subprocess.run(cmd, capture_output=True, text=True)
    if done.returncode:
        raise MdrltError(f"the dry run failed: {done.stderr.strip().splitlines()[-1]}")
    return json.loads(done.stdout)


def measured(folder: Path, segments: dict[str, int], profile: str, trials: int) -> dict:
    """One folder's segment count, running seconds and policies trained; it must have run
    `profile` with `trials` (its `summary.json`)."""
    start = Path(f"{folder}.start")
    if not start.is_file():
        raise MdrltError(f"{folder}: no {start.name} beside it (date +%s > {start})")
    names = sorted(finished_methods(folder))
    unknown = [n for n in names if n not in segments]
    if unknown:
        raise MdrltError(f"{folder}: contours {', '.join(unknown)} are not among --contours")
    counts = {segments[n] for n in names}
    if len(counts) != 1:
        raise MdrltError(f"{folder}: its contours have {sorted(counts)} segments, not one count")
    run = sittings(folder, [epoch(str(start))])
    if not run["finished"]:
        raise MdrltError(f"{folder}: not finished (no summary.json)")
    ran = json.loads((Path(folder) / "summary.json").read_text()).get("settings", {})
    if (ran.get("profile"), ran.get("trials")) != (profile, trials):
        raise MdrltError(f"{folder}: ran profile {ran.get('profile')} with {ran.get('trials')} "
                         f"trials, not {profile} with {trials}")
    trained = sum(v["policies"] for v in breakdown([folder])["policy_s"].values())
    if not trained:
        raise MdrltError(f"{folder}: trained no policy to price one by")
    return dict(folder=str(folder), contours=names, segments=counts.pop(),
                running_s=run["running_s"], trained=trained)


def extrapolate(folders: list[Path], contours: list[str], profile: str, trials: int) -> dict:
    plan = dry_run(contours, profile, trials)["per_contour"]
    segments = {name: c["segments"] for name, c in plan.items()}
    runs = [measured(f, segments, profile, trials) for f in folders]
    rates = {}
    for n in sorted({r["segments"] for r in runs}):
        mine = [r for r in runs if r["segments"] == n]
        s = sum(r["running_s"] for r in mine)
        p = sum(plan[c]["policies"] for r in mine for c in r["contours"])
        if not p:
            raise MdrltError(f"{profile} trains no policy on {', '.join(r['folder'] for r in mine)}"
                             "'s contours: nothing to price a policy by")
        rates[n] = dict(folders=[r["folder"] for r in mine], running_s=s, policies=p,
                        trained=sum(r["trained"] for r in mine), s_per_policy=s / p)
    least = min(r["s_per_policy"] for r in rates.values())
    most = max(r["s_per_policy"] for r in rates.values())
    per, low, high = {}, 0.0, 0.0
    for name, c in plan.items():
        rate = rates.get(c["segments"])
        lo, hi = (rate["s_per_policy"],) * 2 if rate else (least, most)
        per[name] = dict(segments=c["segments"], policies=c["policies"],
                         low_s=round(lo * c["policies"]), high_s=round(hi * c["policies"]),
                         measured_rate=rate is not None)
        low, high = low + lo * c["policies"], high + hi * c["policies"]
    for r in rates.values():
        r["s_per_policy"] = round(r["s_per_policy"], 1)
    return dict(profile=profile, trials=trials, rates=rates, per_contour=per,
                policies=sum(c["policies"] for c in plan.values()),
                low_h=round(low / 3600, 2), high_h=round(high / 3600, 2))


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("folders", type=Path, nargs="+", help="finished reproduce folders")
    ap.add_argument("--contours", nargs="+", required=True, help="the whole evaluation's")
    ap.add_argument("--profile", default="paper")
    ap.add_argument("--trials", type=int, default=10)
    args = ap.parse_args()
    resolve_contours(args.contours)  # a clear error for a bad name, before the dry run
    print(json.dumps(extrapolate(args.folders, args.contours, args.profile, args.trials),
                     indent=1))


if __name__ == "__main__":
    cli(main)
