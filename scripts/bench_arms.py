"""Benchmark the PSM arms (SimConfig.tools = "arm") against the kinematic tools; prints one JSON.

- cost: CPU time (of this process: robust to other load) per physics step of a whole NTB cut
  (ep.run(): cutting, the arm's travel between strokes, its control and IK included; reset and
  settling excluded), arm vs kinematic, interleaved repeats, medians, and their ratio
  (target <= 1.5); the same for bare physics (settled uncut sheet, arms holding still);
- tracking: |commanded - actual scissor tip| at every cut point of every testbed contour
  (natural plan, NTB, seed 0): RMS and max per contour and overall (targets 0.5 / 1 mm), with
  the symmetric difference in both modes; and the same error for contour A with the servos'
  feed-forward switched off (plain position servos), for reference.

Usage: python scripts/bench_arms.py [--repeats 5] [--contour A]
"""

from __future__ import annotations

import argparse
import json
import statistics
import time
from dataclasses import replace

import numpy as np

from mdrlt.config import Config, SimConfig
from mdrlt.contours import get_testbed, split_segments
from mdrlt.episode import CutPlan, Episode
from mdrlt.sim.arms import ToolArm
from mdrlt.sim.simulator import CuttingSim

TOOLS = ("kinematic", "arm")


def plan_of(contour) -> CutPlan:
    return CutPlan(tuple(range(len(split_segments(contour)))), False)


def timed_run(ep: Episode) -> tuple[float, int, object]:
    """(CPU s, physics steps, result) of ep.run()."""
    t0, cpu = ep.sim.data.time, time.process_time()
    res = ep.run()
    cpu = time.process_time() - cpu
    return cpu, int(round((ep.sim.data.time - t0) / ep.sim.model.opt.timestep)), res


def bench_cost(contour, sims: dict, repeats: int, bare_steps: int = 100) -> dict:
    cost = {k: {t: [] for t in TOOLS} for k in ("cut", "bare")}
    steps = {}
    for _ in range(repeats):
        for t, sim in sims.items():
            cpu, n, _ = timed_run(Episode(contour, plan_of(contour), sim.config, sim=sim))
            cost["cut"][t].append(cpu / n)
            steps[t] = n
            sim.reset()
            sim.settle(0.2)
            cpu = time.process_time()
            sim.step(bare_steps)
            cost["bare"][t].append((time.process_time() - cpu) / bare_steps)
    med = statistics.median

    def summary(c: dict) -> dict:
        ratios = [a / k for a, k in zip(c["arm"], c["kinematic"])]
        return dict(ms_per_step={t: round(1e3 * med(v), 3) for t, v in c.items()},
                    ratio=round(med(ratios), 3))

    return dict(contour=contour.name, repeats=repeats, steps=steps, target_ratio=1.5,
                cutting=summary(cost["cut"]), bare_physics=summary(cost["bare"]))


def bench_tracking(sims: dict) -> dict:
    rows = {}
    for name, contour in get_testbed().items():
        scores = {}
        for t, sim in sims.items():
            _, _, res = timed_run(Episode(contour, plan_of(contour), sim.config, sim=sim))
            scores[t] = round(res.symmetric_difference_mm2, 2)
        e = sims["arm"].tool_tracking_error_mm()
        rows[name] = dict(rms_mm=round(e["rms"], 4), max_mm=round(e["max"], 4),
                          points=e["points"], symdiff_mm2=scores,
                          unstable=sims["arm"].unstable)
    n = sum(r["points"] for r in rows.values())
    rms = float(np.sqrt(sum(r["rms_mm"] ** 2 * r["points"] for r in rows.values()) / n))
    mx = max(r["max_mm"] for r in rows.values())
    worst_rms = max(r["rms_mm"] for r in rows.values())
    return dict(rms_mm=round(rms, 4), max_mm=round(mx, 4), worst_contour_rms_mm=worst_rms,
                meets_targets=bool(worst_rms <= 0.5 and mx <= 1.0), per_contour=rows)


def without_feedforward(contour, sim: CuttingSim) -> dict:
    ToolArm.feedforward = False
    try:
        timed_run(Episode(contour, plan_of(contour), sim.config, sim=sim))
    finally:
        ToolArm.feedforward = True
    e = sim.tool_tracking_error_mm()
    return dict(contour=contour.name, rms_mm=round(e["rms"], 3), max_mm=round(e["max"], 3))


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeats", type=int, default=5)
    ap.add_argument("--contour", default="A")
    args = ap.parse_args()
    sims = {t: CuttingSim(replace(Config(), sim=SimConfig(tools=t))) for t in TOOLS}
    contour = get_testbed()[args.contour]
    out = dict(timestep_s=Config().sim.timestep_s, cut_speed_mm_s=round(
        Config().cut.step_mm / (Config().cut.steps_per_point * Config().sim.timestep_s), 1),
        cost=bench_cost(contour, sims, args.repeats), tracking=bench_tracking(sims),
        tracking_without_feedforward=without_feedforward(contour, sims["arm"]))
    print(json.dumps(out))


if __name__ == "__main__":
    main()
