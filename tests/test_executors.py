"""The local process pool returns results in job order and counts its workers' CPU time."""

import time

from mdrlt.search import executors


def burn(seconds: float) -> float:
    """Spin for `seconds` of CPU time; returns them."""
    t = time.process_time()
    while time.process_time() - t < seconds:
        pass
    return seconds


def test_pool_results_in_job_order_and_worker_cpu_counted():
    before, own = executors.worker_cpu_s(), time.process_time()
    jobs = [0.4, 0.1, 0.3]
    assert executors.run_jobs(burn, jobs, workers=2, quiet=True) == jobs
    assert executors.worker_cpu_s() - before >= 0.8 * sum(jobs)
    assert time.process_time() - own < 0.5 * sum(jobs)  # the jobs did not run here


def test_one_worker_runs_the_jobs_in_this_process():
    before, own = executors.worker_cpu_s(), time.process_time()
    assert executors.run_jobs(burn, [0.2, 0.2], workers=1, quiet=True) == [0.2, 0.2]
    assert executors.worker_cpu_s() == before
    assert time.process_time() - own >= 0.35
