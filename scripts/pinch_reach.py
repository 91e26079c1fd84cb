"""Where the chosen pinch points lie against MDRLT's local-search radius, from `mdrlt reproduce`
folders: could the multi-point searches have drawn SDRLT's point?

Per contour: the radius d (the multi-point search's `d_frac` x the sheet side, mm), SDRLT's
pinch point's distance to the nearest segment (every stroke's candidates lie within d of its
own segment, so a point farther than d from every segment is out of their reach) and whether
MDRLT-1 drew it for a stroke (M drawn at random among the eligible vertices within d, whose
number per stroke `pool` gives, on the default sheet), each MDRLT-1 stroke's pinch
point's distance to its segment (beyond d where a stroke kept the pinch point before it), and
the three methods' mean scores.
Then, over the contours where SDRLT beats MDRLT-2: how many have SDRLT's point out of reach.
Prints one JSON line per contour and a summary line.

Usage: python scripts/pinch_reach.py runs/anchors_refined [--contours pts_12 pts_19]
"""

from __future__ import annotations

import argparse
import functools
import json
from pathlib import Path

import numpy as np
import shapely
from shapes import cli, recorded_contour

from mdrlt.config import Config
from mdrlt.contours import split_segments
from mdrlt.errors import MdrltError
from mdrlt.experiments import finished_methods, search_path
from mdrlt.rundir import finished
from mdrlt.search.candidates import eligible

METHODS = ("sdrlt", "mdrlt1", "mdrlt2")


@functools.cache
def sheet_mesh():
    """The default sheet's mesh (the candidates' vertices)."""
    from mdrlt.sim.simulator import CuttingSim
    return CuttingSim(Config().nominal()).mesh


def reach(folder: Path, name: str, results: dict) -> dict:
    """One contour's row (see the module's docstring)."""
    manifest = finished(search_path(folder, name, "mdrlt1") / "manifest.json")
    selections = {m: finished(search_path(folder, name, results[m].get("same_as", m))
                              / "selection.json") for m in ("sdrlt", "mdrlt1")}
    if manifest is None or None in selections.values():
        raise MdrltError(f"{folder}/{name}: SDRLT's or MDRLT-1's search is not finished")
    contour = recorded_contour(manifest, Config())  # (the default sheet, or an error)
    segments = split_segments(contour)
    strokes = [shapely.LineString(segments[i].points) for i in manifest["order"]]
    d = manifest["profile"]["d_frac"] * min(contour.sheet_mm)
    mesh = sheet_mesh()
    ok = eligible(contour, mesh)
    pool = [int((ok & (shapely.distance(s, shapely.points(mesh.rest_mm)) < d)).sum())
            for s in strokes]
    dist = lambda p, line: round(float(line.distance(shapely.Point(p))), 1)  # noqa: E731
    point = selections["sdrlt"]["pinch_points"][0]
    sdrlt = min(dist(point, s) for s in strokes)
    drawn = any(np.allclose(point, q, atol=1e-4) for stroke in manifest["drawn"] for q in stroke)
    mdrlt1 = [dist(p, s) for p, s in zip(selections["mdrlt1"]["pinch_points"], strokes)]
    return dict(contour=name, segments=len(segments), d_mm=round(d, 1),
                sdrlt_to_segment_mm=sdrlt, sdrlt_in_reach=sdrlt < d,
                sdrlt_drawn=drawn, pool=pool, mdrlt1_to_segment_mm=mdrlt1,
                **{f"{m}_mm2": results[m]["mean_symmetric_difference_mm2"] for m in METHODS})


def summary(rows: list[dict]) -> dict:
    """Contours where SDRLT beats MDRLT-2, and how many of them have SDRLT's point out of the
    multi-point searches' reach or not drawn by MDRLT-1."""
    lost = [r for r in rows if r["sdrlt_mm2"] < r["mdrlt2_mm2"]]
    return dict(contours=len(rows), sdrlt_beats_mdrlt2=[r["contour"] for r in lost],
                out_of_reach=[r["contour"] for r in lost if not r["sdrlt_in_reach"]],
                not_drawn=[r["contour"] for r in lost if not r["sdrlt_drawn"]],
                out_of_reach_anywhere=sum(not r["sdrlt_in_reach"] for r in rows))


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("folders", nargs="+", type=Path, help="`mdrlt reproduce` folders")
    ap.add_argument("--contours", nargs="*", help="only these contours (default: all)")
    args = ap.parse_args()
    rows = []
    for folder in args.folders:
        for name, res in finished_methods(folder).items():
            if (args.contours and name not in args.contours) or \
                    not all(m in res for m in METHODS):
                continue
            rows.append(reach(folder, name, res))
            print(json.dumps(rows[-1]), flush=True)
    if not rows:
        raise MdrltError("no contour with SDRLT, MDRLT-1 and MDRLT-2 finished")
    print(json.dumps(summary(rows)))


if __name__ == "__main__":
    cli(main)
