"""Shared by the calibration scripts: which contours to run (`anchors` = the 14 Berkeley shapes
in ../shared/anchor-contours beside the checkout, or the folder $MDRLT_ANCHORS names: a
worktree elsewhere has none beside it), Berkeley's published per-shape gains, and resumable
JSON lines."""

from __future__ import annotations

import json
import os
import re
from pathlib import Path

ANCHORS = Path(os.environ.get("MDRLT_ANCHORS") or
               Path(__file__).resolve().parents[1].parent / "shared" / "anchor-contours")


def contour_paths(names: list[str]) -> list[str]:
    """Contour arguments as given, with `anchors` expanded to the anchor files and
    `anchors/NAME` to one of them."""
    out = []
    for name in names:
        if name.startswith("anchors/"):
            out.append(str(ANCHORS / f"{name.split('/', 1)[1]}.npz"))
            continue
        if name != "anchors":
            out.append(name)
            continue
        if not ANCHORS.is_dir():
            raise SystemExit(f"no anchor contours at {ANCHORS} (set MDRLT_ANCHORS)")
        out += sorted(map(str, ANCHORS.glob("*.npz")), key=lambda p: int(re.sub(r"\D", "", Path(p).stem)))
    return out


def berkeley_gains(folder: Path = ANCHORS) -> dict[str, dict]:
    """{shape: {kind, sfp, stp, sdrlt}} from the anchor README's table, if there is one."""
    readme = folder / "README.md"
    if not readme.exists():
        return {}
    rows = re.findall(r"^\| (pts_\d+) \| \d+ \| (\w+) \| ([-.\d]+) \| ([-.\d]+) \| ([-.\d]+) \|$",
                      readme.read_text(), flags=re.M)
    return {n: dict(kind=k, sfp=float(a), stp=float(b), sdrlt=float(c)) for n, k, a, b, c in rows}


def sfp_plan(contour, cfg, candidates: int, seed: int, sim=None):
    """The contour's best cutting order (NTB search) with SFP's pinch point (the best of
    `candidates` held still), both chosen on the nominal sheet (`sim`, if given)."""
    from mdrlt.methods import choose_order, select_pinch
    from mdrlt.policies import hold_still
    from mdrlt.sim.simulator import CuttingSim

    sim = sim or CuttingSim(cfg.nominal())
    plan, _ = choose_order(contour, cfg, sim)
    pinch, _ = select_pinch(contour, plan, hold_still, cfg, candidates, seed, sim)
    return plan.with_pinch(pinch)


class JsonLines:
    """Rows already computed under the same settings (by shape) and appending new ones."""

    def __init__(self, path: Path | None, settings: dict):
        settings = json.loads(json.dumps(settings))  # as read back: tuples become lists
        self.path, self.settings, self.done = path, settings, {}
        if path and path.exists():
            for line in path.read_text().splitlines():
                rec = json.loads(line)
                if rec.get("settings") == settings:
                    self.done[rec["row"]["shape"]] = rec["row"]

    def add(self, row: dict):
        if self.path and row["shape"] not in self.done:
            self.path.parent.mkdir(parents=True, exist_ok=True)
            with self.path.open("a") as f:
                f.write(json.dumps(dict(settings=self.settings, row=row)) + "\n")
        self.done[row["shape"]] = row


def add_physics_args(ap):
    """Options for the sheet's material and the blade (defaults: the default Config)."""
    from mdrlt.config import Config

    d = Config()
    ap.add_argument("--material", default=d.sheet.material, choices=["woven", "isotropic"])
    ap.add_argument("--young", type=float, default=d.sheet.young_pa, help="Pa (warp)")
    ap.add_argument("--shear-to-warp", type=float, default=d.sheet.shear_to_warp)
    ap.add_argument("--weft-to-warp", type=float, default=d.sheet.weft_to_warp)
    ap.add_argument("--reach-mm", type=float, default=d.cut.reach_mm)
    ap.add_argument("--capture-mm", type=float, default=d.cut.capture_mm)


def physics_config(args):
    from dataclasses import replace

    from mdrlt.config import Config

    cfg = Config().with_sheet(material=args.material, young_pa=args.young,
                              shear_to_warp=args.shear_to_warp, weft_to_warp=args.weft_to_warp)
    return replace(cfg, cut=replace(cfg.cut, reach_mm=args.reach_mm, capture_mm=args.capture_mm))


def run_rows(paths: list[str], store: JsonLines, compute) -> list[dict]:
    """`compute(path)` for each contour not yet in `store`; every row printed as JSON."""
    rows = []
    for path in paths:
        row = store.done.get(Path(path).stem) or compute(path)
        store.add(row)
        rows.append(row)
        print(json.dumps(row), flush=True)
    return rows


def recorded_contour(record: dict, config):
    """The contour a run recorded (a contour's `settings.json` or a search's manifest:
    `contour`, `contour_points`, `closed`), refusing a record made with another physics
    `config` than the one a script cuts with. A record rounds the points to 1e-6 mm, which
    can split a contour into other segments (a vertical edge gains extrema): where the
    testbed contour or the anchor file of its name has these points, that exact contour."""
    import numpy as np

    from mdrlt.contours import Contour, load_contour
    from mdrlt.errors import MdrltError
    if record["config"] != json.loads(json.dumps(config.to_dict())):
        raise MdrltError(f"{record['contour']} was run with other physics than this script "
                         "cuts with")
    points = np.array(record["contour_points"])
    for source in (record["contour"], ANCHORS / f"{record['contour']}.npz"):
        try:
            c = load_contour(source)
        except (MdrltError, OSError):
            continue
        if c.closed == record["closed"] and c.points.shape == points.shape and \
                np.allclose(c.points, points, atol=1e-5):
            return c
    return Contour(record["contour"], points, record["closed"])


def cli(main):
    """Run a script's `main`: a bad contour, file or setting exits 2 with one line."""
    import sys

    from mdrlt.errors import MdrltError

    try:
        main()
    except (MdrltError, ValueError, OSError) as e:
        print(f"{Path(sys.argv[0]).name}: error: {' '.join(str(e).split())}", file=sys.stderr)
        sys.exit(2)
