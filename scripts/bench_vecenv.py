"""Benchmark vectorised tensioning environments; prints one JSON object.

Env steps per second (all envs together, auto-resets included, random actions) for one env
(DummyVecEnv), 2 envs stepped in threads (ThreadedVecEnv), 2 in subprocesses (SubprocVecEnv)
and 2 one after the other (DummyVecEnv); medians over repeats, measured interleaved so that
load from other processes hits every kind alike. `physics_2_threads_speedup` (bare mj_step
on 2 sheets in 2 threads over 1) is the ceiling the machine offered during the run: on a
shared machine it drops well below 2 when others use the cores; `physics_2_processes_speedup`
is the same in 2 forked processes, so the two kinds' ceilings can be told apart. The task is the training default: the
nominal sheet (so resets come from the settled-state cache), contour A, one pinch point.

Usage: python scripts/bench_vecenv.py [--steps 300] [--repeats 3] [--contour A]
"""

from __future__ import annotations

import argparse
import json
import multiprocessing
import os
import statistics
import threading
import time

import mujoco
import numpy as np

from mdrlt.config import Config
from mdrlt.contours import load_contour
from mdrlt.envs.suite import TensionTaskConfig
from mdrlt.sim.simulator import CuttingSim
from mdrlt.train import make_vec_env

KINDS = {"1_env": (1, "dummy"), "2_threads": (2, "threads"), "2_subproc": (2, "subproc"),
         "2_sequential": (2, "dummy")}


def rate(contour, task, n_envs: int, kind: str, steps: int, seed: int) -> float:
    """Env steps/s over `steps` vector steps (after a first reset, which is not timed)."""
    venv = make_vec_env(contour, task, n_envs, seed=seed, vec_env=kind)
    rng = np.random.default_rng(seed)
    actions = rng.integers(venv.action_space.n, size=(steps, n_envs))
    venv.reset()
    t = time.perf_counter()
    for a in actions:
        venv.step(a)
    r = steps * n_envs / (time.perf_counter() - t)
    venv.close()
    return r


_CHILD_TIMEOUT_S = 600.0  #: a forked sheet that has not reported by then has failed


def _settled_sheet() -> CuttingSim:
    sim = CuttingSim(Config().nominal())
    sim.grasp((50.0, 58.3))
    sim.settle()
    return sim


def _run(sim: CuttingSim, steps: int):
    for _ in range(steps):
        mujoco.mj_step(sim.model, sim.data)


def _forked(go, queue, steps: int):
    sim = _settled_sheet()
    queue.put("ready")
    go.wait()
    _run(sim, steps)
    queue.put("done")


def physics_speedup(steps: int = 600) -> tuple[float, float]:
    """mj_step/s of 2 settled sheets in 2 threads, and in 2 forked processes, over 1 sheet in
    this thread."""
    sims = [_settled_sheet() for _ in range(2)]
    t = time.perf_counter()
    _run(sims[0], steps)
    one = time.perf_counter() - t
    threads = [threading.Thread(target=_run, args=(sim, steps)) for sim in sims]
    t = time.perf_counter()
    for th in threads:
        th.start()
    for th in threads:
        th.join()
    in_threads = 2 * one / (time.perf_counter() - t)
    ctx = multiprocessing.get_context("fork")
    go, queue = ctx.Event(), ctx.Queue()
    procs = [ctx.Process(target=_forked, args=(go, queue, steps)) for _ in range(2)]
    for p in procs:
        p.start()
    try:
        for _ in procs:
            queue.get(timeout=_CHILD_TIMEOUT_S)  # built and settled
        t = time.perf_counter()
        go.set()
        for _ in procs:
            queue.get(timeout=_CHILD_TIMEOUT_S)
        in_processes = 2 * one / (time.perf_counter() - t)
    except BaseException:  # a child that failed (or Ctrl-C) leaves no process behind
        for p in procs:
            p.terminate()
        raise
    finally:
        for p in procs:
            p.join()
    return in_threads, in_processes


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--steps", type=int, default=300, help="vector steps per measurement")
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--contour", default="A")
    args = ap.parse_args()
    import torch
    torch.set_num_threads(1)
    contour = load_contour(args.contour)
    task = TensionTaskConfig(pinch_mm=(50.0, 58.3), config=Config().nominal())
    runs = {k: [] for k in KINDS}
    ceiling, ceiling_procs = [], []
    for r in range(args.repeats):
        in_threads, in_processes = physics_speedup()
        ceiling.append(in_threads)
        ceiling_procs.append(in_processes)
        for name, (n, kind) in KINDS.items():
            runs[name].append(rate(contour, task, n, kind, args.steps, seed=r))
    med = {k: statistics.median(v) for k, v in runs.items()}
    one = med["1_env"]
    out = dict(contour=contour.name, steps=args.steps, repeats=args.repeats,
               cpus=os.cpu_count(), load_avg_1min=round(os.getloadavg()[0], 2),
               env_steps_per_s={k: round(v, 1) for k, v in med.items()},
               speedup_over_1_env={k: round(v / one, 3) for k, v in med.items() if k != "1_env"},
               physics_2_threads_speedup=round(statistics.median(ceiling), 3),
               physics_2_processes_speedup=round(statistics.median(ceiling_procs), 3),
               all_runs={k: [round(x, 1) for x in v] for k, v in runs.items()})
    print(json.dumps(out))


if __name__ == "__main__":
    main()
