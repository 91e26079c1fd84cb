"""Benchmark the cutting simulator; prints one JSON object.

For the default 25 x 25 sheet and a 50 x 50 one (same 100 mm size), medians over repeats of:
- bare_steps_per_s: physics only, settled uncut sheet, no cutting;
- cut_steps_per_s: physics steps per second of wall time during an NTB cut of contour A
  (cutting lookups and element removal included);
- ntb_cut_wall_s: one full NTB cut of testbed contour A (settling included);
- cut_overhead_ratio: wall time per step while cutting / bare step time (this includes the
  physics being costlier on a moving, partly cut sheet);
- cut_mechanism_ratio: (cutting ops + physics) / physics, both timed during the same cut: the
  cost of the cutting mechanism alone.
`variants` times the 25 x 25 sheet cut with the gripper holding a pinch point (the SFP kind of
cut) per material (isotropic, woven; same E) and grasp (one vertex, the default jaw patch; and
the patch on stiff servos), repeats interleaved; `ratios` compares them (woven / isotropic,
patch / vertex, servo / kinematic patch).

Usage: python scripts/bench_sim.py [--repeats 5] [--contour A]
"""

from __future__ import annotations

import argparse
import json
import statistics
import time

from dataclasses import replace

from mdrlt.config import Config, SheetConfig
from mdrlt.contours import load_contour, split_segments
from mdrlt.episode import CutPlan, Episode
from mdrlt.sim.simulator import CuttingSim


def bench_sheet(n: int, contour, repeats: int, bare_steps: int = 300, cfg: Config | None = None,
                pinch=None) -> dict:
    cfg = cfg or Config(sheet=SheetConfig(vertices=(n, n)))
    sim = CuttingSim(cfg)
    plan = CutPlan(tuple(range(len(split_segments(contour)))), False).with_pinch(pinch)
    bare, cut_rate, wall, overhead, mech = [], [], [], [], []
    for _ in range(repeats):
        sim.reset()
        if pinch is not None:
            sim.grasp(pinch)
        sim.settle()
        t = time.perf_counter()
        sim.step(bare_steps)
        bare_dt = (time.perf_counter() - t) / bare_steps

        timers = {"cut": 0.0, "phys": 0.0, "steps": 0}
        cut_at, step = sim.cut_at, sim.step

        def timed_cut(*a, **k):
            t0 = time.perf_counter()
            r = cut_at(*a, **k)
            timers["cut"] += time.perf_counter() - t0
            return r

        def timed_step(n_steps=1):
            t0 = time.perf_counter()
            step(n_steps)
            timers["phys"] += time.perf_counter() - t0
            timers["steps"] += n_steps

        t = time.perf_counter()
        ep = Episode(contour, plan, cfg, sim=sim)  # resets and settles
        sim.cut_at, sim.step = timed_cut, timed_step
        timers.update(cut=0.0, phys=0.0, steps=0)
        ep.run()
        wall.append(time.perf_counter() - t)
        del sim.cut_at, sim.step
        per_step = (timers["cut"] + timers["phys"]) / timers["steps"]
        bare.append(1.0 / bare_dt)
        cut_rate.append(1.0 / per_step)
        overhead.append(per_step / bare_dt)
        mech.append((timers["cut"] + timers["phys"]) / timers["phys"])
    med = statistics.median
    return dict(vertices=[n, n], bare_steps_per_s=round(med(bare), 1),
                cut_steps_per_s=round(med(cut_rate), 1), ntb_cut_wall_s=round(med(wall), 3),
                cut_overhead_ratio=round(med(overhead), 3),
                cut_mechanism_ratio=round(med(mech), 3),
                trajectory_points=int(sum(len(s) for s in ep.trajectory)))


def bench_variants(contour, repeats: int) -> dict:
    """Material x grasp on the 25 x 25 sheet, gripper at the contour's centroid."""
    pinch = tuple(contour.ideal_region().representative_point().coords[0])
    base = Config()
    cfgs = {f"{mat}_{grip}": replace(base.with_sheet(material=mat),
                                     sim=replace(base.sim, jaw_radius_mm=r))
            for mat in ("isotropic", "woven") for grip, r in (("vertex", 0.0), ("patch", 6.0))}
    # the same patch held by stiff servos instead of kinematically (why kinematic is the default)
    cfgs["woven_patch_servo"] = replace(cfgs["woven_patch"],
                                        sim=replace(cfgs["woven_patch"].sim, pinch="servo"))
    runs = {k: [] for k in cfgs}
    for _ in range(repeats):  # interleaved, so that machine noise hits every variant alike
        for k, c in cfgs.items():
            runs[k].append(bench_sheet(25, contour, 1, cfg=c, pinch=pinch))
    med = {k: {f: statistics.median(r[f] for r in v) for f in ("cut_steps_per_s", "ntb_cut_wall_s")}
           for k, v in runs.items()}
    step = {k: 1.0 / m["cut_steps_per_s"] for k, m in med.items()}
    ratios = dict(
        woven_over_isotropic_step=round(step["woven_patch"] / step["isotropic_patch"], 3),
        woven_over_isotropic_step_vertex=round(step["woven_vertex"] / step["isotropic_vertex"], 3),
        patch_over_vertex_step=round(step["isotropic_patch"] / step["isotropic_vertex"], 3),
        patch_over_vertex_step_woven=round(step["woven_patch"] / step["woven_vertex"], 3),
        servo_over_kinematic_patch_step=round(step["woven_patch_servo"] / step["woven_patch"], 3))
    return dict(pinch_mm=[round(p, 3) for p in pinch],
                medians={k: {f: round(x, 3) for f, x in m.items()} for k, m in med.items()},
                ratios=ratios)


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeats", type=int, default=5)
    ap.add_argument("--contour", default="A")
    ap.add_argument("--variants-only", action="store_true", help="only the material x grasp table")
    args = ap.parse_args()
    contour = load_contour(args.contour)
    if args.variants_only:
        print(json.dumps(dict(contour=contour.name, repeats=args.repeats,
                              variants=bench_variants(contour, args.repeats))))
        return
    out = dict(contour=contour.name, repeats=args.repeats, timestep_s=Config().sim.timestep_s,
               sheet_25=bench_sheet(25, contour, args.repeats),
               sheet_50=bench_sheet(50, contour, max(1, args.repeats // 2)),
               variants=bench_variants(contour, args.repeats))
    print(json.dumps(out))


if __name__ == "__main__":
    main()
