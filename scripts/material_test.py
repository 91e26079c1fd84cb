"""Material tests on the simulated sheet: uniaxial stretch along warp and weft, picture-frame
shear; prints one JSON object per material (configured and measured moduli, their ratios).

Usage: python scripts/material_test.py [--vertices 25] [--young 2e4] [--shear-to-warp 0.05]
"""

from __future__ import annotations

import argparse
import json

from shapes import cli

from mdrlt.config import SheetConfig
from mdrlt.sim.material import measure


def main():
    d = SheetConfig()
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--vertices", type=int, default=d.vertices[0])
    ap.add_argument("--young", type=float, default=d.young_pa)
    ap.add_argument("--shear-to-warp", type=float, default=d.shear_to_warp)
    ap.add_argument("--weft-to-warp", type=float, default=d.weft_to_warp)
    args = ap.parse_args()
    for material in ("woven", "isotropic"):
        sheet = SheetConfig(vertices=(args.vertices,) * 2, material=material, young_pa=args.young,
                            shear_to_warp=args.shear_to_warp, weft_to_warp=args.weft_to_warp)
        print(json.dumps(measure(sheet)), flush=True)


if __name__ == "__main__":
    cli(main)
