"""Benchmark the scalable cutting-order search against the exhaustive one; prints one JSON object.

`both`: contours with 3-4 segments (testbed and ../shared/anchor-contours/*.npz), each searched
exhaustively and by the beam search (every width in --widths) on the default sheet: whether the
beam finds the exhaustive optimum, its score ratio, simulated trajectory points and wall times.
`six`: 6-segment synthetic contours (an open zig-zag, a closed five-petal flower): the beam's
time and score on the default sheet; --six-vertices N adds beam vs exhaustive (1440 episodes) on
an N x N sheet (N = 9: about 2 minutes per contour), --exhaustive-six on the default sheet
(about 15-30 minutes per contour on 2 loaded cores). The default run takes about 10 minutes.
Usage: python scripts/bench_order_search.py [--widths 4 8] [--polish 3] [--contours B I ...]
       [--six-vertices 9] [--exhaustive-six]
"""

from __future__ import annotations

import argparse
import glob
import json
import os
import sys
import tempfile
import time

import numpy as np
from shapes import ANCHORS

from mdrlt.config import Config
from mdrlt.contours import Contour, get_testbed, load_contour, plan_path, split_segments
from mdrlt.contours.contour import resample_polyline
from mdrlt.episode import CutPlan, Episode
from mdrlt.methods import choose_order
from mdrlt.order_search import DEFAULT_BEAM_WIDTH, DEFAULT_POLISH, beam_search
from mdrlt.sim.simulator import CuttingSim


def zigzag(n: int, amplitude_mm: float = 30.0) -> Contour:
    """An open contour from the top edge to the bottom one with n x-monotone segments."""
    y = np.linspace(100.0, 0.0, n + 1)
    x = np.where(np.arange(n + 1) % 2 == 0, 50 - amplitude_mm / 2, 50 + amplitude_mm / 2)
    return Contour(f"zigzag{n}", np.column_stack([x, y]), closed=False)


def flower() -> Contour:
    """A closed five-petal loop with 6 x-monotone segments."""
    t = np.linspace(0, 2 * np.pi, 181)[:-1]
    r = 27 + 5 * np.cos(5 * (t - np.pi / 10))
    return Contour("flower5", np.column_stack([50 + r * np.cos(t), 50 + r * np.sin(t)]), True)


def both_contours(names) -> list[Contour]:
    """Testbed and anchor contours with 3-4 segments (or those named); says so on stderr
    where there are no anchors."""
    if not ANCHORS.is_dir():
        print(f"bench_order_search: no anchor contours at {ANCHORS} (set MDRLT_ANCHORS): "
              "the testbed's only", file=sys.stderr)
    cands = list(get_testbed().values()) + [load_contour(f) for f in
                                            sorted(glob.glob(str(ANCHORS / "*.npz")))]
    if names:
        return [c for c in cands if c.name in names]
    return [c for c in cands if 3 <= len(split_segments(c)) <= 4]


def plan_points(contour: Contour, plan, config: Config) -> int:
    """Trajectory points (physics steps' worth of cutting) of one whole episode."""
    strokes = plan_path(split_segments(contour), plan.order, plan.reverse)
    return sum(len(resample_polyline(s, config.cut.step_mm)) for s in strokes)


def exhaustive(contour, config, sim) -> dict:
    t = time.perf_counter()
    best, tried = choose_order(contour, config, sim, cache=False, search="exhaustive")
    wall = time.perf_counter() - t
    return dict(plan=[list(best.order), best.reverse], score=min(s for _, s in tried),
                episodes=len(tried), points=sum(plan_points(contour, p, config) for p, _ in tried),
                wall_s=round(wall, 2), scores=dict(tried))


def beam(contour, config, sim, width, polish) -> dict:
    t = time.perf_counter()
    tried, stats = beam_search(contour, config.nominal(), sim, width, polish=polish)
    wall = time.perf_counter() - t
    best, score = min(tried, key=lambda x: x[1])
    return dict(width=width, polish=polish, plan=[list(best.order), best.reverse], score=score,
                complete_plans=len(tried), strokes=stats.strokes, points=stats.points,
                wall_s=round(wall, 2), best=best)


def compare(b: dict, ex: dict) -> dict:
    scores = sorted(ex["scores"].values())
    out = {k: v for k, v in b.items() if k != "best"}
    out.update(found_optimum=b["score"] <= ex["score"], score_ratio=round(b["score"] / ex["score"], 4),
               rank=1 + scores.index(ex["scores"][b["best"]]),
               points_ratio=round(b["points"] / ex["points"], 4),
               wall_ratio=round(b["wall_s"] / ex["wall_s"], 4))
    return out


def warm_sim(config: Config, contour: Contour) -> CuttingSim:
    """A nominal sim whose settled state is cached already (kept out of the timings)."""
    sim = CuttingSim(config.nominal())
    Episode(contour, CutPlan(tuple(range(len(split_segments(contour)))), False),
            config.nominal(), sim=sim)
    return sim


def run_pair(contour, config, widths, polish, with_exhaustive=True) -> dict:
    sim = warm_sim(config, contour)
    row = dict(contour=contour.name, closed=contour.closed, segments=len(split_segments(contour)),
               vertices=list(config.sheet.vertices))
    ex = exhaustive(contour, config, sim) if with_exhaustive else None
    beams = [beam(contour, config, sim, w, polish) for w in widths]
    if ex:
        row["exhaustive"] = {k: v for k, v in ex.items() if k != "scores"}
        row["beam"] = [compare(b, ex) for b in beams]
    else:
        row["beam"] = [{k: v for k, v in b.items() if k != "best"} for b in beams]
    return row


def summary(rows, widths) -> dict:
    out = {}
    for i, w in enumerate(widths):
        bs = [r["beam"][i] for r in rows if "exhaustive" in r]
        if not bs:
            continue
        out[f"width_{w}"] = dict(
            contours=len(bs), found_optimum=sum(b["found_optimum"] for b in bs),
            mean_score_ratio=round(float(np.mean([b["score_ratio"] for b in bs])), 4),
            max_score_ratio=max(b["score_ratio"] for b in bs),
            points_ratio=round(sum(b["points"] for b in bs) /
                               sum(r["exhaustive"]["points"] for r in rows if "exhaustive" in r), 4),
            wall_s=round(sum(b["wall_s"] for b in bs), 2))
    out["exhaustive_wall_s"] = round(sum(r["exhaustive"]["wall_s"] for r in rows
                                         if "exhaustive" in r), 2)
    return out


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--widths", type=int, nargs="+", default=[DEFAULT_BEAM_WIDTH])
    ap.add_argument("--polish", type=int, default=DEFAULT_POLISH, help="hill-climbing passes")
    ap.add_argument("--contours", nargs="*", help="names (default: every 3-4 segment one)")
    ap.add_argument("--vertices", type=int, default=25, help="the main sheet's grid")
    ap.add_argument("--six-vertices", type=int,
                    help="also compare on 6 segments exhaustively on this N x N sheet")
    ap.add_argument("--exhaustive-six", action="store_true",
                    help="also search 6-segment contours exhaustively on the default sheet")
    ap.add_argument("--no-both", action="store_true", help="only the 6-segment part")
    args = ap.parse_args()
    os.environ["MDRLT_CACHE"] = tempfile.mkdtemp()  # nothing cached is timed
    config = Config().with_sheet(vertices=(args.vertices, args.vertices))
    t0 = time.perf_counter()
    rows = [] if args.no_both else [run_pair(c, config, args.widths, args.polish)
                                     for c in both_contours(args.contours)]
    six = []
    for c in (zigzag(6), flower()):
        six.append(run_pair(c, config, args.widths, args.polish, args.exhaustive_six))
        if args.six_vertices:
            small = config.with_sheet(vertices=(args.six_vertices, args.six_vertices))
            six.append(run_pair(c, small, args.widths, args.polish))
    print(json.dumps(dict(widths=args.widths, anchors=str(ANCHORS) if ANCHORS.is_dir() else None,
                          both=rows, summary=summary(rows, args.widths),
                          six=six, six_summary=summary(six, args.widths),
                          six_beam_wall_s={f"{r['contour']}@{r['vertices'][0]}": [
                              b["wall_s"] for b in r["beam"]] for r in six},
                          total_wall_s=round(time.perf_counter() - t0, 1))))


if __name__ == "__main__":
    main()
