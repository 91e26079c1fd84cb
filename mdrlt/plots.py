"""Static pictures (matplotlib, headless): contours with their segments and joint areas."""

from __future__ import annotations

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

SEGMENT_COLOURS = ["tab:blue", "tab:orange", "tab:green", "tab:red", "tab:purple", "tab:brown"]


def plot_contour(contour, segments, joints, path, order=None, candidates=None,
                 joint_radius_mm: float = 5.0):
    """Draw the sheet, the contour's region, its segments (numbered in cutting order when
    `order` is given), joint areas and optional pinch-point candidates to a PNG."""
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
    for x, y in np.asarray(joints).reshape(-1, 2):
        ax.add_patch(plt.Circle((x, y), joint_radius_mm, fc="none", ec="k", ls="--", lw=1))
    if candidates is not None and len(candidates):
        cand = np.asarray(candidates)
        ax.plot(cand[:, 0], cand[:, 1], "x", color="tab:purple", ms=5, label="pinch candidates")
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
