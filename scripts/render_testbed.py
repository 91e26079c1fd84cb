"""Render the testbed headless: per contour, NTB's and the best other method's episode (trial 0)
side by side in one MP4, plus a PNG of the last frame. Prints one JSON object per contour.

    MUJOCO_GL=egl python scripts/render_testbed.py --out renders [--contours A H] [--trials 3]

"Best" is the lowest mean symmetric difference over --trials seeded trials among --methods
(default sfp stp), which share NTB's cutting order. Takes about a minute per contour on a CPU.
"""

from __future__ import annotations

import argparse
import json
import os
from pathlib import Path

os.environ.setdefault("MUJOCO_GL", "egl")

from mdrlt.config import Config  # noqa: E402
from mdrlt.contours import get_testbed  # noqa: E402
from mdrlt.episode import Episode  # noqa: E402
from mdrlt.methods import DEFAULT_CANDIDATES, controller_for, run_baseline  # noqa: E402
from mdrlt.render import CAMERAS, check_gl, parse_size, record_side_by_side  # noqa: E402


def _mean_sd(run) -> float:
    return run.to_json()["mean_symmetric_difference_mm2"]


def render_contour(contour, out_dir: Path, methods, trials: int, seed: int, candidates: int,
                   camera: str, fps: float, size: tuple[int, int], config: Config) -> dict:
    """NTB and the best of `methods` on one contour, side by side."""
    ntb = run_baseline(contour, "ntb", trials, seed, config, candidates)
    others = [run_baseline(contour, m, trials, seed, config, candidates, plan=ntb.plan)
              for m in methods]
    best = min(others, key=_mean_sd)
    shown = [ntb, best]
    info = record_side_by_side(
        [Episode(contour, r.plan, config, seed=seed, trial=0) for r in shown],
        [controller_for(r.method) for r in shown], out_dir / f"{contour.name}.mp4", camera, fps,
        size, labels=[f"{r.method.upper()} {_mean_sd(r):.0f} mm2" for r in shown])
    return dict(contour=contour.name, video=info["path"], png=info["png"], frames=info["frames"],
                best=best.method, mean_symmetric_difference_mm2={
                    r.method: _mean_sd(r) for r in [ntb, *others]},
                rendered_trial0=dict(zip([r.method for r in shown], info["results"])))


def main(argv=None) -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--out", type=Path, default=Path("renders"))
    p.add_argument("--contours", nargs="+", default=list(get_testbed()))
    p.add_argument("--methods", nargs="+", default=["sfp", "stp"], choices=["sfp", "stp"])
    p.add_argument("--trials", type=int, default=3)
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--candidates", type=int, default=DEFAULT_CANDIDATES)
    p.add_argument("--camera", default="oblique", choices=[*CAMERAS, "both"])
    p.add_argument("--size", default="640x480", help="of one view")
    p.add_argument("--fps", type=float, default=30.0)
    args = p.parse_args(argv)
    check_gl()
    testbed, size = get_testbed(), parse_size(args.size)
    unknown = sorted(set(args.contours) - set(testbed))
    if unknown:
        p.error(f"unknown contours {unknown}; the testbed has {', '.join(testbed)}")
    args.out.mkdir(parents=True, exist_ok=True)
    for name in args.contours:
        print(json.dumps(render_contour(testbed[name], args.out, args.methods, args.trials,
                                        args.seed, args.candidates, args.camera, args.fps, size,
                                        Config())), flush=True)


if __name__ == "__main__":
    main()
