"""Run independent jobs (candidate trainings, combination scores) on a local process pool or
on Ray. Jobs write their own results atomically, so a killed run loses only work in flight."""

from __future__ import annotations

import atexit
import multiprocessing
import os
from concurrent.futures import ProcessPoolExecutor, as_completed
from typing import Callable, Sequence

from tqdm.auto import tqdm

from mdrlt.errors import MdrltError

EXECUTORS = ("local", "ray")
_POOLS: dict[int, ProcessPoolExecutor] = {}


def _warm_up():
    import mdrlt.search.jobs  # noqa: F401  (torch, MuJoCo, SB3: imported once per worker)


def _pool(workers: int) -> ProcessPoolExecutor:
    """A process pool kept for the session, so later phases find warm workers."""
    if workers not in _POOLS:
        ctx = multiprocessing.get_context("spawn")  # torch and MuJoCo dislike fork
        _POOLS[workers] = ProcessPoolExecutor(max_workers=workers, mp_context=ctx,
                                              initializer=_warm_up)
    return _POOLS[workers]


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
            futures = {pool.submit(fn, job): i for i, job in enumerate(jobs)}
            try:
                for fut in as_completed(futures):
                    results[futures[fut]] = fut.result()
                    bar.update()
            except BaseException:
                for fut in futures:
                    fut.cancel()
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
    remote = ray.remote(num_cpus=1)(fn)
    pending = {remote.remote(job): i for i, job in enumerate(jobs)}
    while pending:
        done, _ = ray.wait(list(pending), num_returns=1)
        for ref in done:
            results[pending.pop(ref)] = ray.get(ref)
            bar.update()
