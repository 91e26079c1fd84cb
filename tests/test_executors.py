"""The local process pool returns results in job order and counts its workers' CPU time."""

import os
import time

import pytest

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


def fail_or_spin(job: tuple) -> float:
    """(0, _): fail at once; (seconds, pid_file): write this worker's pid there, then spin."""
    seconds, pid_file = job
    if seconds == 0:
        time.sleep(1.0)  # let the other job start
        raise ValueError("this job fails")
    pid_file.write_text(str(os.getpid()))
    return burn(seconds)


def test_a_failed_job_stops_the_jobs_in_flight_instead_of_leaving_them_to_run(tmp_path):
    pid_file = tmp_path / "pid"
    with pytest.raises(ValueError, match="this job fails"):
        executors.run_jobs(fail_or_spin, [(60.0, pid_file), (0, None)], workers=2, quiet=True)
    pid = int(pid_file.read_text())
    for _ in range(100):  # the 60 s job's worker is terminated, not waited for at exit
        try:
            os.kill(pid, 0)
        except ProcessLookupError:
            break
        time.sleep(0.1)
    else:
        pytest.fail("the job in flight is still running")
    assert executors.run_jobs(burn, [0.1, 0.1], workers=2, quiet=True) == [0.1, 0.1]  # a new pool
