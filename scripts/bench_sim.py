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

Usage: python scripts/bench_sim.py [--repeats 5] [--contour A]
"""

from __future__ import annotations

import argparse
import json
import statistics
import time

from mdrlt.config import Config, SheetConfig
from mdrlt.contours import load_contour, split_segments
from mdrlt.episode import CutPlan, Episode
from mdrlt.sim.simulator import CuttingSim


def bench_sheet(n: int, contour, repeats: int, bare_steps: int = 300) -> dict:
    cfg = Config(sheet=SheetConfig(vertices=(n, n)))
    sim = CuttingSim(cfg)
    plan = CutPlan(tuple(range(len(split_segments(contour)))), False)
    bare, cut_rate, wall, overhead, mech = [], [], [], [], []
    for _ in range(repeats):
        sim.reset()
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


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeats", type=int, default=5)
    ap.add_argument("--contour", default="A")
    args = ap.parse_args()
    contour = load_contour(args.contour)
    out = dict(contour=contour.name, repeats=args.repeats, timestep_s=Config().sim.timestep_s,
               sheet_25=bench_sheet(25, contour, args.repeats),
               sheet_50=bench_sheet(50, contour, max(1, args.repeats // 2)))
    print(json.dumps(out))


if __name__ == "__main__":
    main()
