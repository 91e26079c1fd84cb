"""Write the built-in testbed A-N as JSON contour files (assets/testbed/ by default).

The files are examples of the JSON format and a snapshot for other tools; the package builds
the testbed itself (mdrlt/contours/testbed.py), and tests keep the two in sync.
Usage: python scripts/export_testbed.py [OUT_DIR]
"""

import sys
from pathlib import Path

from mdrlt.contours import get_testbed, save_contour_json

out = Path(sys.argv[1] if len(sys.argv) > 1 else Path(__file__).parents[1] / "assets" / "testbed")
out.mkdir(parents=True, exist_ok=True)
for name, contour in get_testbed().items():
    print(save_contour_json(contour, out / f"{name}.json"))
