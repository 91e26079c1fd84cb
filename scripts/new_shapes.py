"""Write two contours unlike the testbed's and the anchors' (JSON, sheet mm) into a folder:
`wave5`, an open sine wave from the top edge to the bottom one (two periods: four x-extrema,
five x-monotone segments, more than any testbed or anchor shape), and `trefoil`, a closed
three-lobed loop (four segments). A check of a profile on shapes nobody tuned it on.

Usage: python scripts/new_shapes.py OUT_DIR    (prints the files written, as JSON)
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

import numpy as np

from mdrlt.contours import Contour
from mdrlt.contours.io import save_contour_json


def new_shapes() -> list[Contour]:
    t = np.linspace(0.0, 1.0, 41)
    wave = np.column_stack([50 + 25 * np.sin(4 * np.pi * t), 100 - 100 * t])
    a = np.linspace(0.0, 2 * np.pi, 61)
    r = 25 + 8 * np.cos(3 * a)
    loop = np.column_stack([50 + r * np.cos(a), 50 + r * np.sin(a)])
    loop[-1] = loop[0]
    return [Contour("wave5", wave.round(2), False), Contour("trefoil", loop.round(2), True)]


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("out", type=Path)
    args = ap.parse_args()
    args.out.mkdir(parents=True, exist_ok=True)
    written = [str(save_contour_json(c, args.out / f"{c.name}.json")) for c in new_shapes()]
    print(json.dumps(dict(written=written)))


if __name__ == "__main__":
    from shapes import cli
    cli(main)
