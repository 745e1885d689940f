"""Learning-curve statistics, computed by streaming over the run files of a cell.

Per step, the mean and 95 % CI of the mean trial score (and, on the cannon, of the exact V(theta)) come
from running (Welford) sums, so memory does not grow with the number of runs beyond a few scalars per
run (needed to pair runs across estimators). The *verdict curve* of a cell, on which areas under the
curve, effect sizes and verdicts are computed, is the exact V(theta) on the cannon (the same expectation
as the mean trial score, without the trial noise) and the mean trial score elsewhere.
"""

from __future__ import annotations

import math
from array import array
from dataclasses import dataclass, field

import numpy as np
from scipy import stats

from sb3_rsm.experiments.registry import Cell
from sb3_rsm.experiments.runner import CellPlan
from sb3_rsm.experiments.storage import ResultStore
from sb3_rsm.experiments.verdicts import Estimate, mean_estimate

__all__ = ["CellStats", "RunTable", "RunningCurve", "cell_stats"]


class RunningCurve:
    """Mean and variance per step of curves added one at a time (Welford's update)."""

    def __init__(self) -> None:
        self.n = 0
        self._mean: np.ndarray | None = None
        self._m2: np.ndarray | None = None

    def add(self, curve: np.ndarray) -> None:
        curve = np.asarray(curve, dtype=np.float64)
        if self._mean is None:
            self._mean, self._m2 = np.zeros_like(curve), np.zeros_like(curve)
        assert self._m2 is not None
        self.n += 1
        delta = curve - self._mean
        self._mean += delta / self.n
        self._m2 += delta * (curve - self._mean)

    @property
    def mean(self) -> np.ndarray:
        return np.array([]) if self._mean is None else self._mean.copy()

    @property
    def half_width(self) -> np.ndarray:
        """Half-width of the t-based 95 % CI of the mean, per step (inf for a single run)."""
        if self._m2 is None:
            return np.array([])
        if self.n < 2:
            return np.full_like(self._m2, np.inf)
        sd = np.sqrt(self._m2 / (self.n - 1))
        return stats.t.ppf(0.975, self.n - 1) * sd / math.sqrt(self.n)


class RunTable:
    """Per-run scalars in compact arrays (8 bytes per value), so pairing runs costs almost nothing."""

    COLUMNS = ("auc", "final", "initial", "final_score", "seconds", "skipped_updates")

    def __init__(self) -> None:
        self.runs = array("q")
        self.columns = {name: array("d") for name in self.COLUMNS}

    def add(self, run: int, **values: float) -> None:
        self.runs.append(run)
        for name in self.COLUMNS:
            self.columns[name].append(values[name])

    def __len__(self) -> int:
        return len(self.runs)

    def values(self, name: str) -> np.ndarray:
        return np.frombuffer(self.columns[name], dtype=np.float64) if len(self) else np.zeros(0)

    def paired(self, other: RunTable, name: str) -> tuple[np.ndarray, np.ndarray]:
        """``name`` of the runs both tables have, in the same run order."""
        index = {run: i for i, run in enumerate(other.runs)}
        mine = [i for i, run in enumerate(self.runs) if run in index]
        theirs = [index[self.runs[i]] for i in mine]
        return self.values(name)[mine], other.values(name)[theirs]


@dataclass
class CellStats:
    """Aggregates of one cell.

    :param plan: the cell's plan
    :param scores: mean trial score per hill-climbing step
    :param values: exact V(theta) before every step and after the last (cannon only)
    :param table: per run, the verdict curve's mean (``auc``), last (``final``) and first (``initial``) point,
        the last step's mean trial score (``final_score``), the wall time (``seconds``) and the number of updates
        skipped for a non-finite step (``skipped_updates``; NaN for a run file that does not say)
    """

    plan: CellPlan
    scores: RunningCurve = field(default_factory=RunningCurve)
    values: RunningCurve | None = None
    table: RunTable = field(default_factory=RunTable)

    @property
    def cell(self) -> Cell:
        return self.plan.cell

    @property
    def n_runs(self) -> int:
        return self.scores.n

    @property
    def seconds(self) -> np.ndarray:
        return self.table.values("seconds")

    @property
    def finite_seconds(self) -> np.ndarray:
        """The measured run times (a run file without ``seconds`` is stored as NaN)."""
        seconds = self.seconds
        return seconds[np.isfinite(seconds)]

    @property
    def skipped_updates(self) -> tuple[int, int, int]:
        """Updates skipped for a non-finite step in all runs, the runs with any, and the runs that say."""
        skipped = self.table.values("skipped_updates")
        known = skipped[np.isfinite(skipped)]
        return int(known.sum()), int(np.count_nonzero(known)), int(known.size)

    @property
    def verdict_curve(self) -> RunningCurve:
        return self.values if self.values is not None else self.scores

    def estimate(self, which: str) -> Estimate:
        """Mean and CI over runs of ``"auc"``, ``"final"``, ``"initial"`` or ``"final_score"``."""
        return mean_estimate(self.table.values(which))

    def trials_to(self, target: float) -> int | None:
        """Trials spent before the mean verdict curve first reaches ``target`` (None: never)."""
        curve = self.verdict_curve.mean
        hits = np.flatnonzero(curve >= target)
        return int(hits[0]) * self.cell.protocol.n_trials if hits.size else None

    def fraction_reaching(self, target: float) -> float:
        final = self.table.values("final")
        return float(np.mean(final >= target)) if final.size else math.nan


def cell_stats(plan: CellPlan, runs: int, store: ResultStore, seed: int = 0) -> CellStats:
    """Stream over the first ``runs`` run files of ``plan`` (missing or corrupt ones are skipped)."""
    result = CellStats(plan, values=RunningCurve() if plan.cell.task.is_cannon else None)
    for run in range(runs):
        job = plan.job(run, seed)
        data = store.load(job)
        if data is None:
            continue
        scores = np.asarray(data["scores"], dtype=np.float64)
        result.scores.add(scores)
        curve = scores
        if result.values is not None:
            curve = np.asarray(data["values"], dtype=np.float64)
            result.values.add(curve)
        result.table.add(
            run,
            auc=float(curve.mean()),
            final=float(curve[-1]),
            initial=float(curve[0]),
            final_score=float(scores[-1]),
            seconds=float(data.get("seconds", math.nan)),
            skipped_updates=float(data.get("skipped_updates", math.nan)),
        )
    return result
