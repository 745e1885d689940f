"""What the full profile would cost, projected from the per-run wall times measured so far.

Each finished run stores its wall time. The projection divides it by the run's trials (seconds per
trial of that task, environment keywords and estimator), multiplies by the trials of every run of the
``full`` profile that is not on disk yet, and adds the gradient-quality jobs scaled by their batch
counts. Wall time assumes the workers stay busy (the runs are many and short, so they do).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from sb3_rsm.experiments.aggregate import CellStats
from sb3_rsm.experiments.registry import Cell
from sb3_rsm.experiments.storage import ResultStore
from sb3_rsm.experiments.sweep import SweepPlan, task_key

__all__ = ["CostEstimate", "project_cost"]


@dataclass
class CostEstimate:
    """CPU seconds of a profile: in total, and still to run given what is on disk.

    :param profile: the projected profile's name
    :param total_cpu_seconds: every run and gradient job of the profile
    :param remaining_cpu_seconds: those whose results are not on disk
    :param runs: hill-climbing runs in the profile
    :param unmeasured: cells without any measured run (not counted)
    """

    profile: str
    total_cpu_seconds: float = 0.0
    remaining_cpu_seconds: float = 0.0
    runs: int = 0
    unmeasured: list[str] = field(default_factory=list)

    def wall_hours(self, workers: int, remaining: bool = False) -> float:
        seconds = self.remaining_cpu_seconds if remaining else self.total_cpu_seconds
        return seconds / max(workers, 1) / 3600.0


def _per_trial(stats: dict[Cell, CellStats]) -> dict[tuple[str, str], float]:
    rates: dict[tuple[str, str], list[float]] = {}
    for cell, s in stats.items():
        seconds = [x for x in s.seconds if math.isfinite(x)]
        if seconds:
            trials = s.cell.protocol.n_trials * s.cell.protocol.n_updates
            rates.setdefault((task_key(cell.task), cell.estimator), []).extend(x / trials for x in seconds)
    return {k: float(np.median(v)) for k, v in rates.items()}  # median: a worker's first run also pays for imports


def project_cost(
    full: SweepPlan, stats: dict[Cell, CellStats], store: ResultStore, gradient_seconds: dict[str, float]
) -> CostEstimate:
    """Project ``full``'s cost from ``stats`` (any profile's measurements).

    :param full: the plan of the profile to project (usually ``full``)
    :param stats: measured aggregates
    :param store: where finished runs are (they cost nothing more)
    :param gradient_seconds: measured seconds per batch of each gradient job, keyed by (label, policy) text
    """
    estimate = CostEstimate(full.profile.name)
    rates = _per_trial(stats)
    family_rates: dict[str, list[float]] = {}
    for (key, _), rate in rates.items():
        family_rates.setdefault(key, []).append(rate)
    for cell, plan in full.cells.items():
        if not full.is_available(cell.task):
            continue
        rate = rates.get((task_key(cell.task), cell.estimator))
        if rate is None and task_key(cell.task) in family_rates:  # same task, other estimator: close enough
            rate = float(np.mean(family_rates[task_key(cell.task)]))
        jobs = plan.jobs(full.runs(cell), full.seed)
        estimate.runs += len(jobs)
        if rate is None:
            estimate.unmeasured.append(plan.cell_id)
            continue
        per_run = rate * plan.cell.protocol.n_trials * plan.cell.protocol.n_updates
        estimate.total_cpu_seconds += per_run * len(jobs)
        estimate.remaining_cpu_seconds += per_run * sum(1 for job in jobs if not store.path(job).exists())
    for job in full.gradient_jobs:
        per_batch = gradient_seconds.get(f"{job.label}|{job.policy_label}")
        if per_batch is None:
            continue
        seconds = per_batch * job.n_batches
        estimate.total_cpu_seconds += seconds
        if not store.path(job).exists():
            estimate.remaining_cpu_seconds += seconds
    return estimate
