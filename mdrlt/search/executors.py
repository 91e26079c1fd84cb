"""Run independent jobs (candidate trainings, combination scores) on a local process pool or
on Ray. Jobs write their own results atomically, so a killed run loses only work in flight."""

from __future__ import annotations

import atexit
import multiprocessing
import os
import time
from concurrent.futures import FIRST_COMPLETED, ProcessPoolExecutor, wait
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
             ray_address: str | None = None, desc: str = "", quiet: bool = False,
             needs: Sequence[Sequence[int]] | None = None) -> list:
    """fn(job) for every job, results in job order. `workers` processes (default: the cores);
    one worker runs the jobs in this process. `needs[i]`: the indices of the jobs that job i
    waits for (not on Ray); a free worker then takes the first job in list order whose needs
    are done, so list the jobs in the order they should start."""
    workers = workers or default_workers()
    if executor not in EXECUTORS:
        raise MdrltError(f"unknown executor {executor!r}; choose from {', '.join(EXECUTORS)}")
    if needs is not None and executor == "ray":
        raise MdrltError("jobs that wait for others run on the local pool, not on Ray")
    needs = [set(n) for n in needs] if needs is not None else [set() for _ in jobs]
    bar = tqdm(total=len(jobs), desc=desc, disable=quiet or not jobs, unit="job")
    results: list = [None] * len(jobs)
    try:
        if executor == "ray":
            _run_ray(fn, jobs, workers, ray_address, results, bar)
        elif workers == 1 or len(jobs) <= 1:
            for i in _in_order(needs):
                results[i] = fn(jobs[i])
                bar.update()
        else:
            _run_pool(fn, jobs, workers, needs, results, bar)
    finally:
        bar.close()
    return results


def _in_order(needs: list[set[int]]) -> list[int]:
    """The job indices in list order, each after the jobs it needs."""
    done: set[int] = set()
    order: list[int] = []
    while len(order) < len(needs):
        i = next((i for i in range(len(needs)) if i not in done and needs[i] <= done), None)
        if i is None:
            raise MdrltError("jobs that need each other (or a job that is not there)")
        done.add(i)
        order.append(i)
    return order


def _run_pool(fn, jobs, workers, needs, results, bar):
    """At most `workers` jobs in flight, each started as soon as a worker is free and the
    jobs it needs are done (the first such in list order)."""
    _in_order(needs)  # refuse impossible needs before any work
    pool, waiting, done, running = _pool(workers), list(range(len(jobs))), set(), {}
    try:
        while waiting or running:
            while len(running) < workers:
                i = next((i for i in waiting if needs[i] <= done), None)
                if i is None:
                    break
                waiting.remove(i)
                running[pool.submit(_timed, fn, jobs[i])] = i
            finished, _ = wait(running, return_when=FIRST_COMPLETED)
            for fut in finished:
                i = running.pop(fut)
                results[i] = _collect(fut.result())
                done.add(i)
                bar.update()
    except BaseException:  # stopped, or a job failed: end the jobs in flight too
        _kill_pool(workers)
        raise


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
