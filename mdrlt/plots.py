"""Static pictures (matplotlib, headless): contours with their segments, joint areas and pinch
points, and training curves."""

from __future__ import annotations

import csv
import json
import math
from pathlib import Path
from typing import Iterable, Mapping, Union

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from mdrlt.errors import MdrltError  # noqa: E402

SEGMENT_COLOURS = ["tab:blue", "tab:orange", "tab:green", "tab:red", "tab:purple", "tab:brown"]
#: column names (iteration, mean return) understood in a progress file, ours first, then SB3's
PROGRESS_COLUMNS = (("iteration", "mean_return"), ("time/iterations", "rollout/ep_rew_mean"))

Progress = Union[str, Path, Iterable[Mapping]]


def plot_contour(contour, segments, joints, path, order=None, candidates=None,
                 joint_radius_mm: float = 5.0, pinch=None, fixed_pins=()):
    """Draw the sheet, the contour's region, its segments (numbered in cutting order when
    `order` is given), joint areas, optional pinch-point candidates, the chosen gripper pinch
    point and fixed pins to a PNG."""
    w, h = contour.sheet_mm
    fig, ax = plt.subplots(figsize=(5, 5), dpi=120)
    ax.add_patch(plt.Rectangle((0, 0), w, h, fc="#f4f1e8", ec="0.3"))
    region = contour.ideal_region()
    for g in getattr(region, "geoms", [region]):
        if not g.is_empty:
            ax.fill(*g.exterior.xy, fc="#d9e6f2", ec="none")
    rank = {s: k for k, s in enumerate(order)} if order is not None else {}
    for s in segments:
        c = SEGMENT_COLOURS[s.index % len(SEGMENT_COLOURS)]
        ax.plot(s.points[:, 0], s.points[:, 1], color=c, lw=2.2)
        mid = s.points[len(s.points) // 2]
        label = f"{s.index}" + (f" (#{rank[s.index] + 1})" if s.index in rank else "")
        ax.annotate(label, mid, color=c, fontsize=8, xytext=(3, 3), textcoords="offset points")
    for k, (x, y) in enumerate(np.asarray(joints).reshape(-1, 2)):
        ax.add_patch(plt.Circle((x, y), joint_radius_mm, fc="none", ec="k", ls="--", lw=1,
                                label="joint areas" if k == 0 else None))
    markers = [(candidates, "x", "tab:purple", 5, "pinch candidates"),
               (fixed_pins, "s", "0.2", 5, "fixed pins"),
               (None if pinch is None else [pinch], "o", "tab:blue", 7, "gripper pinch point")]
    for pts, marker, colour, size, label in markers:
        if pts is not None and len(pts):
            p = np.asarray(pts, float).reshape(-1, 2)
            ax.plot(p[:, 0], p[:, 1], marker, color=colour, ms=size, ls="none", label=label)
    if ax.get_legend_handles_labels()[0]:
        ax.legend(loc="lower right", fontsize=7)
    ax.set_xlim(-2, w + 2)
    ax.set_ylim(-2, h + 2)
    ax.set_aspect("equal")
    ax.set_xlabel("x (mm)")
    ax.set_ylabel("y (mm)")
    ax.set_title(f"contour {contour.name} ({'closed' if contour.closed else 'open'}, "
                 f"{len(segments)} segments)", fontsize=9)
    fig.tight_layout()
    fig.savefig(path)
    plt.close(fig)


def show_contour(contour, path, order=None, candidates: int = 10, seed: int = 0,
                 config=None) -> dict:
    """`mdrlt contours show NAME --png`: the contour, segments, joint areas and `candidates`
    pinch-point candidates (sampled like the baselines' pinch selection) drawn to `path`;
    returns dict(png, candidates_mm)."""
    from mdrlt.config import Config
    from mdrlt.contours import joint_points, split_segments
    from mdrlt.policies import sample_pinch_candidates
    from mdrlt.sim.scene import compile_scene
    from mdrlt.sim.sheet import SheetMesh
    config = config or Config()
    segs = split_segments(contour)
    mesh = SheetMesh.from_model(compile_scene(config.sheet, config.sim), config.sheet.vertices)
    cands = sample_pinch_candidates(contour, mesh, candidates, np.random.default_rng(seed)) \
        if candidates > 0 else []
    plot_contour(contour, segs, joint_points(contour, segs), path, order=order, candidates=cands)
    return dict(png=str(path), candidates_mm=[[round(x, 2), round(y, 2)] for x, y in cands])


# ------------------------------------------------------------------ training
def _number(v) -> float:
    try:
        return float(v)
    except (TypeError, ValueError):
        return math.nan


def load_progress(source: Progress) -> tuple[np.ndarray, np.ndarray]:
    """(iterations, mean returns) from a list of dicts, a progress.csv (ours or SB3's), a JSON
    list of dicts, or a run directory holding progress.csv / progress.json. Rows without a
    mean return (SB3 logs some) are dropped."""
    rows = source
    if isinstance(source, (str, Path)):
        p = Path(source)
        if p.is_dir():
            found = [p / n for n in ("progress.csv", "progress.json") if (p / n).is_file()]
            if not found:
                raise MdrltError(f"{p}: no progress.csv or progress.json in this run directory")
            p = found[0]
        if not p.is_file():
            raise MdrltError(f"{p}: no such progress file")
        with p.open(newline="") as f:
            rows = json.load(f) if p.suffix == ".json" else list(csv.DictReader(f))
    rows = list(rows)
    keys = set().union(*(r.keys() for r in rows)) if rows else set()
    cols = next((c for c in PROGRESS_COLUMNS if set(c) <= keys), None)
    if cols is None:
        raise MdrltError("progress needs columns " + " or ".join(
            f"{a},{b}" for a, b in PROGRESS_COLUMNS) + f"; got {', '.join(sorted(keys)) or 'none'}")
    xy = np.array([[_number(r.get(cols[0])), _number(r.get(cols[1]))] for r in rows]).reshape(-1, 2)
    xy = xy[np.isfinite(xy).all(axis=1)]
    return xy[:, 0], xy[:, 1]


def plot_training(source: Progress | Mapping[str, Progress], path, title: str = "training") -> str:
    """Mean return over iterations to a PNG; `source` is one progress source (see
    `load_progress`) or {label: source} for several curves."""
    curves = source if isinstance(source, Mapping) else {None: source}
    fig, ax = plt.subplots(figsize=(6, 3.5), dpi=120)
    for label, src in curves.items():
        it, ret = load_progress(src)
        ax.plot(it, ret, marker="." if len(it) < 50 else None, lw=1.5, label=label)
    if any(label is not None for label in curves):
        ax.legend(fontsize=8)
    ax.set_xlabel("iteration")
    ax.set_ylabel("mean episode return")
    ax.set_title(title, fontsize=9)
    ax.grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(path)
    plt.close(fig)
    return str(path)
