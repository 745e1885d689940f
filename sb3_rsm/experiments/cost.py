"""What the full profile would cost, projected from the per-run wall times measured so far.

Each finished run stores its wall time. A cell measured under the same protocol (``quick`` and ``full``
share it) costs its median run time per run; otherwise (``tiny`` shortens the protocol) the median time
per trial of that task and estimator is scaled to the full protocol, which overestimates because a run's
fixed set-up cost is then counted per trial. Gradient-quality jobs scale with their batch counts. Wall
time assumes the workers stay busy (the runs are many and short, so they do).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from sb3_rsm.experiments.aggregate import CellStats
from sb3_rsm.experiments.registry import Cell
from sb3_rsm.experiments.runner import CellPlan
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
    :param scaled: cells projected per trial from a shorter protocol (``tiny``): an overestimate
    """

    profile: str
    total_cpu_seconds: float = 0.0
    remaining_cpu_seconds: float = 0.0
    runs: int = 0
    unmeasured: list[str] = field(default_factory=list)
    scaled: list[str] = field(default_factory=list)

    def wall_hours(self, workers: int, remaining: bool = False) -> float:
        seconds = self.remaining_cpu_seconds if remaining else self.total_cpu_seconds
        return seconds / max(workers, 1) / 3600.0


def _per_trial(stats: dict[Cell, CellStats]) -> dict[tuple[str, str], float]:
    rates: dict[tuple[str, str], list[float]] = {}
    for cell, s in stats.items():
        seconds = s.finite_seconds
        if seconds.size:
            trials = s.cell.protocol.n_trials * s.cell.protocol.n_updates
            rates.setdefault((task_key(cell.task), cell.estimator), []).extend(x / trials for x in seconds)
    return {k: float(np.median(v)) for k, v in rates.items()}  # median: a worker's first run also pays for imports


def _per_run(
    cell_id: str,
    key: str,
    estimator: str,
    plan: CellPlan,
    same_protocol: dict[str, float],
    rates: dict[tuple[str, str], float],
    family_rates: dict[str, list[float]],
) -> float | None:
    """Seconds per run: measured at the same protocol, else per-trial rate (this estimator, else this task)."""
    if cell_id in same_protocol:
        return same_protocol[cell_id]
    rate = rates.get((key, estimator))
    if rate is None and key in family_rates:
        rate = float(np.mean(family_rates[key]))
    if rate is None:
        return None
    return rate * plan.cell.protocol.n_trials * plan.cell.protocol.n_updates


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
    same_protocol = {s.plan.cell_id: float(np.median(v)) for s in stats.values() if (v := s.finite_seconds).size}
    rates = _per_trial(stats)
    family_rates: dict[str, list[float]] = {}
    for (key, _), rate in rates.items():
        family_rates.setdefault(key, []).append(rate)
    for cell, plan in full.cells.items():
        if not full.is_available(cell.task):
            continue
        runs = full.runs(cell)
        estimate.runs += runs
        per_run = _per_run(plan.cell_id, task_key(cell.task), cell.estimator, plan, same_protocol, rates, family_rates)
        if per_run is None:
            estimate.unmeasured.append(plan.cell_id)
            continue
        if plan.cell_id not in same_protocol:
            estimate.scaled.append(plan.cell_id)
        estimate.total_cpu_seconds += per_run * runs
        missing = sum(1 for run in range(runs) if not store.path(plan.job(run, full.seed)).exists())
        estimate.remaining_cpu_seconds += per_run * missing
    for job in full.gradient_jobs:
        per_batch = gradient_seconds.get(f"{job.label}|{job.policy_label}")
        if per_batch is None:
            continue
        seconds = per_batch * job.n_batches
        estimate.total_cpu_seconds += seconds
        if not store.path(job).exists():
            estimate.remaining_cpu_seconds += seconds
    return estimate
