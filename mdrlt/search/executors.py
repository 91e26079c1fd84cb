"""Run independent jobs (candidate trainings, combination scores) on a local process pool or
on Ray. Jobs write their own results atomically, so a killed run loses only work in flight."""

from __future__ import annotations

import atexit
import multiprocessing
import os
import time
from concurrent.futures import ProcessPoolExecutor, as_completed
from typing import Callable, Sequence

from tqdm.auto import tqdm

from mdrlt.errors import MdrltError

EXECUTORS = ("local", "ray")
_POOLS: dict[int, ProcessPoolExecutor] = {}
_WORKER_CPU_S = [0.0]  #: CPU seconds the jobs took in pool or Ray workers, this session


def worker_cpu_s() -> float:
    """CPU seconds (all threads) spent by jobs in worker processes so far (`run_jobs`); jobs
    run in this process count in its own `time.process_time()`."""
    return _WORKER_CPU_S[0]


def _timed(fn: Callable, job):
    """fn(job) in a worker, and the CPU seconds it took there."""
    t = time.process_time()
    return fn(job), time.process_time() - t


def _collect(timed) -> object:
    result, cpu = timed
    _WORKER_CPU_S[0] += cpu
    return result


def _warm_up():
    import mdrlt.search.jobs  # noqa: F401  (torch, MuJoCo, SB3: imported once per worker)


def _pool(workers: int) -> ProcessPoolExecutor:
    """A process pool kept for the session, so later phases find warm workers."""
    if workers not in _POOLS:
        ctx = multiprocessing.get_context("spawn")  # torch and MuJoCo dislike fork
        _POOLS[workers] = ProcessPoolExecutor(max_workers=workers, mp_context=ctx,
                                              initializer=_warm_up)
    return _POOLS[workers]


def _kill_pool(workers: int):
    """Stop a pool's queued and running jobs now (each writes its results atomically, so only
    the work in flight is lost), instead of waiting for them at exit."""
    pool = _POOLS.pop(workers, None)
    if pool is None:
        return
    procs = list((getattr(pool, "_processes", None) or {}).values())  # no public handle
    pool.shutdown(wait=False, cancel_futures=True)
    for proc in procs:
        proc.terminate()


@atexit.register
def _close_pools():
    for pool in _POOLS.values():
        pool.shutdown(cancel_futures=True)
    _POOLS.clear()


def default_workers() -> int:
    return max(1, os.cpu_count() or 1)


def run_jobs(fn: Callable, jobs: Sequence, executor: str = "local", workers: int | None = None,
             ray_address: str | None = None, desc: str = "", quiet: bool = False) -> list:
    """fn(job) for every job, results in job order. `workers` processes (default: the cores);
    one worker runs the jobs in this process."""
    workers = workers or default_workers()
    if executor not in EXECUTORS:
        raise MdrltError(f"unknown executor {executor!r}; choose from {', '.join(EXECUTORS)}")
    bar = tqdm(total=len(jobs), desc=desc, disable=quiet or not jobs, unit="job")
    results: list = [None] * len(jobs)
    try:
        if executor == "ray":
            _run_ray(fn, jobs, workers, ray_address, results, bar)
        elif workers == 1 or len(jobs) <= 1:
            for i, job in enumerate(jobs):
                results[i] = fn(job)
                bar.update()
        else:
            pool = _pool(workers)
            futures = {pool.submit(_timed, fn, job): i for i, job in enumerate(jobs)}
            try:
                for fut in as_completed(futures):
                    results[futures[fut]] = _collect(fut.result())
                    bar.update()
            except BaseException:  # stopped, or a job failed: end the jobs in flight too
                _kill_pool(workers)
                raise
    finally:
        bar.close()
    return results


def _run_ray(fn, jobs, workers, address, results, bar):
    try:
        import ray
    except ImportError:
        raise MdrltError("the Ray executor needs Ray: pip install 'mdrlt[ray]'") from None
    if not ray.is_initialized():
        kw = dict(address=address) if address else dict(num_cpus=workers)
        ray.init(include_dashboard=False, log_to_driver=False, ignore_reinit_error=True, **kw)
    remote = ray.remote(num_cpus=1)(_timed)
    pending = {remote.remote(fn, job): i for i, job in enumerate(jobs)}
    while pending:
        done, _ = ray.wait(list(pending), num_returns=1)
        for ref in done:
            results[pending.pop(ref)] = _collect(ray.get(ref))
            bar.update()
