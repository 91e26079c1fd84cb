"""Cheaper physics at the same accuracy: MuJoCo option and timestep settings against today's
defaults, timed per `mj_step` and scored by NTB and SFP over the testbed (issue 11, part 3).

Each setting (SETTINGS below; `reference` = today's defaults) is measured three ways:
- check: one nominal SFP and one NTB cut of `--timing-contour` under the setting; whether it
  stays stable, the most constraint rows (`nefc`) seen after any physics call, and whether the
  final state and the cut are bit for bit the reference's (then the setting changes nothing in
  this scene and its testbed scores would be the reference's: they are not re-run unless
  `--score-identical`);
- timing: the SFP sheet of the check, mid-cut (half the trajectory done): from that state
  `--steps` physics steps (`CuttingSim.step`: pinch targets, `mj_step`) per repeat, settings
  interleaved (order reversed every other repeat), median over `--repeats` of the thread's CPU
  time per step (what a step costs; on a machine shared with other jobs the wall time also
  holds the time the thread waited for a core, reported next to it). A setting with another
  timestep covers another length of simulated time per step, so the speed-up is per simulated
  second (the scissor's speed and the settle time are the same in seconds for every setting);
- scores: NTB and SFP on every contour over `--trials` varied trials (seeds (seed, trial), the
  same sheets and trajectory noise for every setting), with the reference's plan: its cutting
  order and SFP's pinch point are chosen once (nominal sheet, best of `--candidates`) and reused
  by every setting, so no setting searches.

A setting is accepted when, for every contour and both methods, |mean - reference mean| is at
most the reference's trial std (population std, as `MethodRun` reports it). The settled-state
cache (`mdrlt.sim.settled.CACHE`) is keyed on `Config` only, so it is switched off once the
reference plans are chosen: every episode settles by stepping under its own setting.

One process, one thread (BLAS pinned to 1 thread). Results are appended to `--out` as JSON lines
(resumable: rows computed before under the same settings, plan and physics code are reused);
one JSON line per setting is printed at the end. `--markdown` prints the table from `--out`
without simulating.

Usage: python scripts/bench_physics_settings.py --out runs/physics_settings.jsonl \\
           [--contours A B] [--trials 5] [--settings reference tolerance-1e-3] [--markdown]
"""

from __future__ import annotations

import os

for _var in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_var, "1")  # one core: numpy's BLAS must not spin up threads

import argparse  # noqa: E402
import json  # noqa: E402
import statistics  # noqa: E402
import time  # noqa: E402
from dataclasses import dataclass, field, replace  # noqa: E402
from pathlib import Path  # noqa: E402

import mujoco  # noqa: E402
import numpy as np  # noqa: E402
from shapes import JsonLines, cli, contour_paths  # noqa: E402

from mdrlt.config import Config  # noqa: E402
from mdrlt.contours import load_contour  # noqa: E402
from mdrlt.contours.io import testbed_names  # noqa: E402
from mdrlt.episode import CutPlan, Episode  # noqa: E402
from mdrlt.fingerprint import code_fingerprint  # noqa: E402
from mdrlt.methods import choose_order, select_pinch  # noqa: E402
from mdrlt.policies import hold_still  # noqa: E402
from mdrlt.sim import settled  # noqa: E402
from mdrlt.sim.simulator import CuttingSim  # noqa: E402


@dataclass(frozen=True)
class Setting:
    """A physics setting: `mjOption` fields set on the sim's model after it is built (`flags`:
    disable or enable flag names, "-warmstart" / "+sleep"), Config changes (`sim` for
    SimConfig, `cut` for CutConfig fields), and `points_per_step` trajectory points per physics
    step (with `cut.steps_per_point = 0`; the episode loop below steps once every that many
    points, so a 20 ms step keeps 1 mm cut points at the same scissor speed)."""

    name: str
    group: str  #: reference | solver (same model, other numerics) | timestep | integrator
    what: str
    opt: dict = field(default_factory=dict)
    flags: tuple[str, ...] = ()
    sim: dict = field(default_factory=dict)
    cut: dict = field(default_factory=dict)
    points_per_step: int = 1
    wiring: str = ""  #: where it would be set in the code

    def key(self) -> dict:
        return dict(name=self.name, opt=self.opt, flags=list(self.flags), sim=self.sim,
                    cut=self.cut, points_per_step=self.points_per_step)


_CG = int(mujoco.mjtSolver.mjSOL_CG)
_XML = "mdrlt/models/cutting/scene.xml <option>"
SETTINGS = [
    Setting("reference", "reference", "today: discrete, Newton, tolerance 1e-6, 10 ms"),
    Setting("tolerance-1e-4", "solver", "tolerance 1e-4", dict(tolerance=1e-4),
            wiring=f'{_XML} tolerance="1e-4"'),
    Setting("tolerance-1e-3", "solver", "tolerance 1e-3", dict(tolerance=1e-3),
            wiring=f'{_XML} tolerance="1e-3"'),
    Setting("tolerance-1e-2", "solver", "tolerance 1e-2", dict(tolerance=1e-2),
            wiring=f'{_XML} tolerance="1e-2"'),
    Setting("iterations-2", "solver", "iterations 2 (default 100)", dict(iterations=2),
            wiring=f'{_XML} iterations="2"'),
    Setting("cg", "solver", "solver CG", dict(solver=_CG), wiring=f'{_XML} solver="CG"'),
    Setting("cg-tolerance-1e-3", "solver", "solver CG, tolerance 1e-3",
            dict(solver=_CG, tolerance=1e-3), wiring=f'{_XML} solver="CG" tolerance="1e-3"'),
    Setting("ls-iterations-5", "solver", "ls_iterations 5 (default 50)", dict(ls_iterations=5),
            wiring=f'{_XML} ls_iterations="5"'),
    Setting("no-warmstart", "solver", "warm start off", flags=("-warmstart",),
            wiring=f'{_XML} <flag warmstart="disable"/>'),
    Setting("jacobian-dense", "solver", "jacobian dense (auto: sparse at this nv)",
            dict(jacobian=int(mujoco.mjtJacobian.mjJAC_DENSE)),
            wiring=f'{_XML} jacobian="dense"'),
    Setting("no-island", "solver", "island discovery off", flags=("-island",),
            wiring=f'{_XML} <flag island="disable"/>'),
    Setting("dt-20ms-step-2mm", "timestep", "timestep 20 ms, 2 mm trajectory points",
            sim=dict(timestep_s=0.02), cut=dict(step_mm=2.0),
            wiring="SimConfig.timestep_s = 0.02, CutConfig.step_mm = 2.0"),
    Setting("dt-20ms-2-points-per-step", "timestep",
            "timestep 20 ms, 1 mm points, 1 step per 2 points",
            sim=dict(timestep_s=0.02), cut=dict(steps_per_point=0), points_per_step=2,
            wiring="SimConfig.timestep_s = 0.02 and a new CutConfig field for points per step "
                   "(Episode.step steps the physics every 2nd point)"),
    Setting("dt-5ms-2-steps-per-point", "timestep",
            "timestep 5 ms, 2 steps per 1 mm point (finer: how far 10 ms is from converged)",
            sim=dict(timestep_s=0.005), cut=dict(steps_per_point=2),
            wiring="SimConfig.timestep_s = 0.005, CutConfig.steps_per_point = 2"),
    Setting("euler-dt-1ms", "integrator", "Euler, timestep 1 ms, 10 steps per point",
            dict(integrator=int(mujoco.mjtIntegrator.mjINT_EULER)),
            sim=dict(timestep_s=0.001), cut=dict(steps_per_point=10),
            wiring=f'{_XML} integrator="Euler", SimConfig.timestep_s = 0.001, '
                   'CutConfig.steps_per_point = 10'),
]
BY_NAME = {s.name: s for s in SETTINGS}
_FLAGS = {"-": ("disableflags", mujoco.mjtDisableBit, "mjDSBL_"),
          "+": ("enableflags", mujoco.mjtEnableBit, "mjENBL_")}


def config_for(s: Setting) -> Config:
    base = Config()
    return replace(base, sim=replace(base.sim, **s.sim), cut=replace(base.cut, **s.cut))


def make_sim(s: Setting, config: Config) -> CuttingSim:
    """A sim of `config` with the setting's options on its own model copy."""
    sim = CuttingSim(config)
    opt = sim.model.opt
    for k, v in s.opt.items():
        setattr(opt, k, v)
    for flag in s.flags:
        attr, enum, prefix = _FLAGS[flag[0]]
        setattr(opt, attr, getattr(opt, attr) | int(getattr(enum, prefix + flag[1:].upper())))
    sim.reset()  # the sleep flag acts at reset (mj_resetData)
    return sim


def run_episode(ep: Episode, controller, points_per_step: int, until: int | None = None):
    """`Episode.run`, but with one physics step every `points_per_step` points where that is
    more than 1; stops after `until` points if given (returns None then)."""
    n = 0
    while not ep.done and (until is None or n < until):
        if controller is not None:
            d = controller(ep)
            if d is not None:
                ep.move_gripper(d)
        ep.step()
        n += 1
        if points_per_step > 1 and n % points_per_step == 0:
            ep.sim.step(1)
    return ep.result() if ep.done else None


# ------------------------------------------------------------------------------- plans
def plan_row(path: str, seed: int, candidates: int) -> dict:
    """The reference's NTB order and SFP pinch point for a contour (nominal sheet)."""
    c = load_contour(path)
    cfg = Config()
    sim = CuttingSim(cfg.nominal())
    t = time.perf_counter()
    plan, _ = choose_order(c, cfg, sim)
    pinch, _ = select_pinch(c, plan, hold_still, cfg, candidates, seed, sim)
    return dict(shape=c.name, order=list(plan.order), reverse=plan.reverse,
                pinch_mm=[round(float(x), 6) for x in pinch],
                wall_s=round(time.perf_counter() - t, 2))


def plan_of(row: dict) -> CutPlan:
    return CutPlan(tuple(row["order"]), bool(row["reverse"])).with_pinch(tuple(row["pinch_mm"]))


# ------------------------------------------------------------------ check and timing
def check(s: Setting, contour, plan: CutPlan) -> tuple[dict, CuttingSim, np.ndarray]:
    """Nominal SFP and NTB cuts under `s`: stability, most constraint rows, final states; and
    the SFP sheet's mid-cut state (returned with its sim, for timing)."""
    cfg = config_for(s).nominal()
    sim = make_sim(s, cfg)
    most_nefc = [0]
    step = sim.step

    def counting_step(n: int = 1):
        step(n)
        most_nefc[0] = max(most_nefc[0], int(sim.data.nefc))

    sim.step = counting_step
    out = {}
    for method, p, ctrl in (("sfp", plan, hold_still), ("ntb", plan.with_pinch(None), None)):
        r = run_episode(Episode(contour, p, cfg, sim=sim), ctrl, s.points_per_step)
        out[method] = dict(score=r.symmetric_difference_mm2, unstable=bool(r.unstable),
                           qpos=sim.data.qpos.copy(), path=r.material_path.copy())
    del sim.step
    ep = Episode(contour, plan, cfg, sim=sim)  # the SFP sheet again, cut to the middle
    run_episode(ep, hold_still, s.points_per_step, until=sum(len(t) for t in ep.trajectory) // 2)
    stype = mujoco.mjtState.mjSTATE_INTEGRATION
    mid = np.empty(mujoco.mj_stateSize(sim.model, stype))
    mujoco.mj_getState(sim.model, sim.data, mid, stype)
    return dict(out=out, most_nefc=most_nefc[0]), sim, mid


def same_as(a: dict, b: dict) -> bool:
    return all(np.array_equal(a[m]["qpos"], b[m]["qpos"], equal_nan=True) and
               np.array_equal(a[m]["path"], b[m]["path"], equal_nan=True) for m in ("sfp", "ntb"))


def timing_rows(settings: list[Setting], contour, plan: CutPlan, steps: int,
                repeats: int) -> list[dict]:
    checks, sims = {}, {}
    for s in settings:
        checks[s.name], sim, mid = check(s, contour, plan)
        sims[s.name] = (sim, mid)
    ref = checks["reference"]["out"]
    stype = mujoco.mjtState.mjSTATE_INTEGRATION
    cpu = {s.name: [] for s in settings}
    wall = {s.name: [] for s in settings}
    load = os.getloadavg()[0]
    for k in range(repeats):  # interleaved, order reversed every other repeat
        for s in settings if k % 2 == 0 else settings[::-1]:
            sim, mid = sims[s.name]
            mujoco.mj_setState(sim.model, sim.data, mid, stype)
            c0, w0 = time.thread_time(), time.perf_counter()
            sim.step(steps)
            cpu[s.name].append((time.thread_time() - c0) / steps)
            wall[s.name].append((time.perf_counter() - w0) / steps)
    load = max(load, os.getloadavg()[0])
    rows = []
    for s in settings:
        sim = sims[s.name][0]
        dt = float(sim.model.opt.timestep)
        step_s = statistics.median(cpu[s.name])
        c = checks[s.name]
        rows.append(dict(
            shape=s.name, timestep_s=dt, step_ms=round(step_s * 1e3, 4),
            step_ms_quartiles=[round(q * 1e3, 4) for q in np.percentile(cpu[s.name], [25, 75])],
            wall_step_ms=round(statistics.median(wall[s.name]) * 1e3, 4),
            ms_per_simulated_s=round(step_s * 1e3 / dt, 2),
            unstable=c["out"]["sfp"]["unstable"] or c["out"]["ntb"]["unstable"] or sim.unstable,
            most_nefc=c["most_nefc"], identical_to_reference=same_as(c["out"], ref),
            nominal_scores={m: round(c["out"][m]["score"], 4) for m in ("ntb", "sfp")},
            load_avg_1min=round(load, 2)))
    return rows


# ------------------------------------------------------------------------------ scores
def score_row(s: Setting, path: str, plan: CutPlan, trials: int, seed: int) -> dict:
    contour = load_contour(path)
    cfg = config_for(s)
    sim = make_sim(s, cfg)
    t = time.perf_counter()
    row = dict(shape=contour.name)
    for method, p, ctrl in (("ntb", plan.with_pinch(None), None), ("sfp", plan, hold_still)):
        res = [run_episode(Episode(contour, p, cfg, seed=seed, trial=k, sim=sim), ctrl,
                           s.points_per_step) for k in range(trials)]
        row[method] = [round(r.symmetric_difference_mm2, 4) for r in res]
        row[f"{method}_unstable"] = sum(r.unstable for r in res)
    row["wall_s"] = round(time.perf_counter() - t, 2)
    return row


def compare(rows: dict, ref: dict) -> dict:
    """Per contour and method: (mean - ref mean) / ref std and / ref mean; the worst of each."""
    per, worst_std, worst_rel, unstable = {}, 0.0, 0.0, 0
    for shape, r0 in ref.items():
        r = rows[shape]
        per[shape] = {}
        for m in ("ntb", "sfp"):
            a, b = np.array(r[m]), np.array(r0[m])
            d = float(a.mean() - b.mean())
            sd = float(b.std())
            z = abs(d) / sd if sd > 0 else (0.0 if d == 0 else float("inf"))
            rel = abs(d) / float(b.mean()) if b.mean() else 0.0
            per[shape][m] = dict(delta_mm2=round(d, 4), ref_std_mm2=round(sd, 4),
                                 delta_over_std=round(z, 3), rel_delta=round(rel, 4))
            worst_std, worst_rel = max(worst_std, z), max(worst_rel, rel)
            unstable += r[f"{m}_unstable"]
    return dict(per_contour=per, max_delta_over_std=round(worst_std, 3),
                max_rel_delta=round(worst_rel, 4), unstable_trials=unstable,
                accepted=bool(worst_std <= 1.0 and unstable == 0))


# -------------------------------------------------------------------------------- main
def markdown(summaries: list[dict]) -> str:
    lines = ["| setting | group | change | dt (ms) | step, CPU (ms) | step, wall (ms) "
             "| CPU ms per simulated s | speed-up, CPU | speed-up, wall "
             "| max \\|Δmean\\|/std | max \\|Δmean\\|/mean | accepted |",
             "| --- | --- | --- | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: | --- |"]
    for s in summaries:
        if s["name"] == "reference":
            dev, rel, acc = "0", "0", "(reference)"
        elif s["unstable"]:
            dev, rel, acc = "-", "-", "no (unstable)"
        elif s["max_delta_over_std"] is not None:
            dev = f"{s['max_delta_over_std']:.2f}"
            rel = f"{100 * s['max_rel_delta']:.1f} %"
            acc = "yes" if s["accepted"] else "no"
        elif s["identical_to_reference"]:
            dev, rel, acc = "0 (identical)", "0", "yes (bit for bit the reference)"
        else:
            dev, rel, acc = "-", "-", "not scored"
        lines.append(f"| `{s['name']}` | {s['group']} | {s['what']} | {1e3 * s['timestep_s']:g} | "
                     f"{s['step_ms']:.3f} | {s['wall_step_ms']:.3f} | "
                     f"{s['ms_per_simulated_s']:.1f} | "
                     f"{s['speedup']:.3f}x | {s['speedup_wall']:.3f}x | "
                     f"{dev} | {rel} | {acc} |")
    return "\n".join(lines)


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--contours", nargs="+", default=testbed_names(),
                    help="testbed names or contour files (default: the testbed A-N)")
    ap.add_argument("--settings", nargs="+", default=[s.name for s in SETTINGS],
                    choices=[s.name for s in SETTINGS], metavar="SETTING",
                    help=f"default: all of {', '.join(BY_NAME)}")
    ap.add_argument("--trials", type=int, default=5)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--candidates", type=int, default=10,  # as docs/physics-settings.md ran
                    help="SFP pinch candidates (reference, once per contour; default 10)")
    ap.add_argument("--timing-contour", default="A")
    ap.add_argument("--steps", type=int, default=100, help="physics steps per timing repeat")
    ap.add_argument("--repeats", type=int, default=31)
    ap.add_argument("--score-identical", action="store_true",
                    help="score settings that are bit for bit the reference on the check too")
    ap.add_argument("--out", type=Path, default=None, help="resumable JSON-lines file")
    ap.add_argument("--markdown", action="store_true",
                    help="only print the table from --out (nothing is simulated); rows of the "
                         "current physics code, else of the code that last wrote plans there")
    ap.add_argument("--code", default=None, metavar="FINGERPRINT",
                    help="take rows recorded under this `code_fingerprint()` as this code's "
                         "(only where the physics is known to be unchanged; default: current)")
    args = ap.parse_args()
    if args.markdown and not (args.out and args.out.exists()):
        raise ValueError("--markdown needs an existing --out file")
    names = ["reference"] + [n for n in args.settings if n != "reference"]
    settings = [BY_NAME[n] for n in names]
    paths = contour_paths(args.contours)
    code = args.code or code_fingerprint()
    if args.markdown and args.code is None:
        recorded = [json.loads(line)["settings"] for line in args.out.read_text().splitlines()]
        codes = [r["code"] for r in recorded if r.get("kind") == "plan"]
        if codes and code not in codes:
            code = codes[-1]
    common = dict(code=code, mujoco=mujoco.__version__, seed=args.seed, candidates=args.candidates)

    def need(store: JsonLines, key: str, what: str):
        if args.markdown and key not in store.done:
            raise ValueError(f"{args.out} has no {what} for {key} under these settings")

    plans_store = JsonLines(args.out, dict(kind="plan", **common))
    plans = {}
    for p in paths:
        name = load_contour(p).name
        need(plans_store, name, "plan")
        row = plans_store.done.get(name) or plan_row(p, args.seed, args.candidates)
        plans_store.add(row)
        plans[name] = plan_of(row)
    # from here on every sim may carry options its Config does not show: no settled cache
    settled.CACHE.clear()
    settled.CACHE.maxsize = 0

    timing_contour = load_contour(args.timing_contour)
    if timing_contour.name not in plans:
        plans_store.add(plan_row(args.timing_contour, args.seed, args.candidates))
        plans[timing_contour.name] = plan_of(plans_store.done[timing_contour.name])
    tkey = dict(kind="timing", clock="thread cpu + wall", contour=timing_contour.name,
                steps=args.steps,
                repeats=args.repeats, settings=[s.key() for s in settings],
                plan=plans_store.done[timing_contour.name], **common)
    tstore = JsonLines(args.out, tkey)
    if not all(s.name in tstore.done for s in settings):
        for s in settings:
            need(tstore, s.name, "timing")
        for row in timing_rows(settings, timing_contour, plans[timing_contour.name],
                               args.steps, args.repeats):
            tstore.add(row)
    timing = {s.name: tstore.done[s.name] for s in settings}

    scores = {}
    for s in settings:
        t = timing[s.name]
        if s.name != "reference" and (t["unstable"] or
                                      (t["identical_to_reference"] and not args.score_identical)):
            continue
        store = JsonLines(args.out, dict(kind="scores", setting=s.key(), trials=args.trials,
                                         **common))
        rows = {}
        for p in paths:
            name = load_contour(p).name
            need(store, name, f"{s.name} scores")
            row = store.done.get(name) or score_row(s, p, plans[name], args.trials, args.seed)
            row_plan = plans_store.done[name]
            store.add(row)
            rows[name] = row
            if not args.markdown:
                print(json.dumps(dict(setting=s.name, plan=row_plan, **row)), flush=True)
        scores[s.name] = rows

    ref_t = timing["reference"]
    summaries = []
    for s in settings:
        t = timing[s.name]
        out = dict(name=s.name, group=s.group, what=s.what, wiring=s.wiring,
                   **{k: v for k, v in t.items() if k != "shape"},
                   speedup=round(ref_t["ms_per_simulated_s"] / t["ms_per_simulated_s"], 3),
                   speedup_wall=round(ref_t["wall_step_ms"] / ref_t["timestep_s"] /
                                      (t["wall_step_ms"] / t["timestep_s"]), 3),
                   contours=len(paths), trials=args.trials,
                   max_delta_over_std=None, max_rel_delta=None,
                   accepted=bool(t["identical_to_reference"] and not t["unstable"]))
        if s.name in scores:
            out.update(compare(scores[s.name], scores["reference"]))
            out["score_wall_s"] = round(sum(r["wall_s"] for r in scores[s.name].values()), 1)
        summaries.append(out)
    if args.markdown:
        print(markdown(summaries))
        print(f"\n(physics code {code}, MuJoCo {mujoco.__version__}; current code "
              f"{code_fingerprint()})")
        return
    for out in summaries:
        print(json.dumps(out), flush=True)


if __name__ == "__main__":
    cli(main)
