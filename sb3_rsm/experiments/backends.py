"""Where jobs run: local worker processes (the default) or a Ray cluster.

Both backends keep a few jobs in flight per worker, write each result as soon as it arrives (the main
process does the writing, so Ray workers need no shared file system), and retry a failed job once. A job
that fails twice is recorded under ``failed/`` and listed in the report; it is never dropped silently.
An interrupted sweep loses at most the jobs in flight.

If a local worker process dies (segfault, out of memory), the pool breaks and every job in flight counts
one failed attempt; the pool is rebuilt and the sweep goes on.
"""

from __future__ import annotations

import os
import sys
import traceback
from collections import deque
from collections.abc import Callable, Iterable, Iterator
from concurrent.futures import FIRST_COMPLETED, Future, ProcessPoolExecutor, wait
from concurrent.futures.process import BrokenProcessPool
from dataclasses import dataclass, field
from typing import Any

from sb3_rsm.experiments.storage import Job, ResultStore

__all__ = ["BACKENDS", "MAX_ATTEMPTS", "SweepSummary", "execute_job", "run_jobs"]

BACKENDS = ("process", "ray")
MAX_ATTEMPTS = 2  # the first try and one retry
_IN_FLIGHT_PER_WORKER = 2  # keeps workers busy while the main process writes results
_SINGLE_THREADED = {"OMP_NUM_THREADS": "1", "MKL_NUM_THREADS": "1", "OPENBLAS_NUM_THREADS": "1"}


def execute_job(job: Job) -> dict[str, Any]:
    """Run one job in a worker (the default ``execute`` of :func:`run_jobs`)."""
    return job.execute()


@dataclass
class SweepSummary:
    """What a call of :func:`run_jobs` did.

    :param submitted: jobs that were not finished before (the others were skipped)
    :param skipped: jobs whose results were already on disk
    :param succeeded: jobs finished now
    :param retried: keys of jobs that failed once and were retried
    :param failed: keys of jobs that failed twice
    """

    submitted: int = 0
    skipped: int = 0
    succeeded: int = 0
    retried: list[str] = field(default_factory=list)
    failed: list[str] = field(default_factory=list)


def _warm_up() -> None:
    """The heavy imports a run triggers (the first torch optimizer pulls in torch._dynamo, about a second).

    Done once in the main process before the pool forks, so that no worker pays for them and per-run times
    measure the run itself."""
    import torch

    import envs  # noqa: F401
    import sb3_rsm  # noqa: F401

    torch.optim.SGD([torch.zeros(1, requires_grad=True)], lr=0.1)


def _init_worker() -> None:
    os.environ.update(_SINGLE_THREADED)
    import torch

    torch.set_num_threads(1)
    _warm_up()  # a no-op after a fork from a warmed-up parent


class _Attempts:
    """Book-keeping shared by the backends: results to disk, one retry, failures recorded."""

    def __init__(self, store: ResultStore, summary: SweepSummary, on_done: Callable[[], None]) -> None:
        self.store = store
        self.summary = summary
        self.on_done = on_done
        self.count: dict[str, int] = {}

    def success(self, job: Job, result: dict[str, Any]) -> None:
        attempts = self.count.get(job.key, 0) + 1
        if attempts > 1:
            result = {**result, "attempts": attempts}
        self.store.save(job, result)
        self.summary.succeeded += 1
        self.on_done()

    def failure(self, job: Job, error: str) -> bool:
        """Record a failed attempt; returns whether to retry."""
        attempts = self.count.get(job.key, 0) + 1
        self.count[job.key] = attempts
        if attempts < MAX_ATTEMPTS:
            self.summary.retried.append(job.key)
            return True
        self.store.save_failure(job, error, attempts)
        self.summary.failed.append(job.key)
        self.on_done()
        return False


def _format(exc: BaseException) -> str:
    return "".join(traceback.format_exception(type(exc), exc, exc.__traceback__))


def _drain(pool: ProcessPoolExecutor, jobs: deque[Job], attempts: _Attempts, workers: int, execute: Callable) -> bool:
    """Keep ``pool`` busy until ``jobs`` is empty; returns whether the pool broke (a worker died)."""
    in_flight: dict[Future[dict[str, Any]], Job] = {}
    broken = False
    while (jobs or in_flight) and not broken:
        while jobs and len(in_flight) < workers * _IN_FLIGHT_PER_WORKER:
            job = jobs.popleft()
            try:
                in_flight[pool.submit(execute, job)] = job
            except BrokenProcessPool:  # the pool died since the last wait: not this job's fault
                jobs.appendleft(job)
                broken = True
                break
        if not in_flight:
            break
        done, _ = wait(in_flight, return_when=FIRST_COMPLETED)
        for future in done:
            job = in_flight.pop(future)
            try:
                result = future.result()
            except BrokenProcessPool as exc:
                broken = True
                if attempts.failure(job, f"worker process died: {exc!r}"):
                    jobs.append(job)
            except Exception as exc:  # the job's own error: retry once
                if attempts.failure(job, _format(exc)):
                    jobs.append(job)
            else:
                attempts.success(job, result)
    for job in in_flight.values():  # only left over when the pool broke: they died with it
        if attempts.failure(job, "worker process died (pool broken)"):
            jobs.append(job)
    return broken


def _run_local(jobs: deque[Job], attempts: _Attempts, workers: int, execute: Callable[[Job], dict[str, Any]]) -> None:
    _warm_up()
    while jobs:  # a new pool after each break
        with ProcessPoolExecutor(max_workers=workers, initializer=_init_worker) as pool:
            try:
                _drain(pool, jobs, attempts, workers, execute)
            except BaseException:  # KeyboardInterrupt: keep what is written, drop what is in flight
                pool.shutdown(wait=False, cancel_futures=True)
                raise


def _run_ray(
    jobs: deque[Job], attempts: _Attempts, workers: int, execute: Callable[[Job], dict[str, Any]], address: str | None
) -> None:
    import ray  # only on this path: the default backend does not need Ray installed

    started = not ray.is_initialized()
    if started:
        if address:
            ray.init(address=address, runtime_env={"env_vars": _SINGLE_THREADED}, log_to_driver=False)
        else:
            ray.init(
                num_cpus=workers,
                include_dashboard=False,
                log_to_driver=False,
                runtime_env={"env_vars": _SINGLE_THREADED},
            )
    try:
        remote = ray.remote(num_cpus=1, max_retries=0)(execute)
        slots = max(int(ray.cluster_resources().get("CPU", workers)), 1) * _IN_FLIGHT_PER_WORKER
        in_flight: dict[Any, Job] = {}
        while jobs or in_flight:
            while jobs and len(in_flight) < slots:
                job = jobs.popleft()
                in_flight[remote.remote(job)] = job
            ready, _ = ray.wait(list(in_flight), num_returns=1)
            for ref in ready:
                job = in_flight.pop(ref)
                try:
                    result = ray.get(ref)
                except Exception as exc:  # RayTaskError wraps the job's error; WorkerCrashedError a dead worker
                    if attempts.failure(job, _format(exc)):
                        jobs.append(job)
                else:
                    attempts.success(job, result)
    finally:
        if started:
            ray.shutdown()


def _pending(jobs: Iterable[Job], store: ResultStore, summary: SweepSummary) -> Iterator[Job]:
    for job in jobs:
        if store.is_done(job):
            summary.skipped += 1
        else:
            yield job


def run_jobs(
    jobs: Iterable[Job],
    store: ResultStore,
    *,
    backend: str = "process",
    workers: int = 2,
    address: str | None = None,
    execute: Callable[[Job], dict[str, Any]] = execute_job,
    progress: bool = True,
    description: str = "runs",
) -> SweepSummary:
    """Run every job whose result is not on disk yet.

    :param jobs: the jobs (hill-climbing runs, gradient-quality jobs)
    :param store: where results are written
    :param backend: ``"process"`` (a local process pool) or ``"ray"``
    :param workers: local worker processes, or the CPUs of a local Ray runtime
    :param address: a Ray cluster's address (``"auto"``, ``"ray://host:10001"``); ``None`` starts a local runtime
    :param execute: the function a worker applies to a job (picklable; tests inject failures here)
    :param progress: show a tqdm progress bar
    :param description: the progress bar's label
    :return: what was skipped, run, retried and failed
    """
    if backend not in BACKENDS:
        raise ValueError(f"backend must be one of {BACKENDS}, got {backend!r}")
    if workers < 1:
        raise ValueError(f"workers must be >= 1, got {workers}")
    from tqdm.auto import tqdm

    summary = SweepSummary()
    pending = deque(_pending(jobs, store, summary))
    summary.submitted = len(pending)
    if not pending:
        return summary
    interval = 0.5 if sys.stderr.isatty() else 30.0  # a log file gets a line every 30 s, not every job
    with tqdm(
        total=len(pending), desc=description, unit="job", disable=not progress, dynamic_ncols=True, mininterval=interval
    ) as bar:

        def on_done() -> None:
            bar.update(1)
            if summary.failed:
                bar.set_postfix(failed=len(summary.failed))

        attempts = _Attempts(store, summary, on_done)
        if backend == "ray":
            _run_ray(pending, attempts, workers, execute, address)
        else:
            _run_local(pending, attempts, workers, execute)
    return summary
