"""Claims against measured curves: effect sizes from paired runs, then :func:`~sb3_rsm.experiments.verdicts.judge`.

The effect of estimator A over B on a task is the paired per-run difference of the area under the
verdict curve (its mean over the steps), divided by the task's reference improvement: the baseline
estimator's mean gain over the run (final minus initial point of its mean verdict curve). An effect of
0.05 means A's curve lies, on average over the run, 5 % of the baseline's total improvement above B's.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from sb3_rsm.experiments.aggregate import CellStats
from sb3_rsm.experiments.claims import Claim, Compare, CompareGains
from sb3_rsm.experiments.registry import Cell
from sb3_rsm.experiments.verdicts import INCONCLUSIVE, Estimate, Verdict, combine, difference, judge, mean_estimate

__all__ = ["ClaimResult", "PartResult", "effect", "evaluate_claim", "reference_improvement"]

_NAN = Estimate(math.nan, math.nan, math.nan, 0)


@dataclass(frozen=True)
class PartResult:
    """One comparison of a claim: what was compared, the effect with CI, the verdict."""

    description: str
    effect: Estimate
    verdict: Verdict
    detail: str = ""


@dataclass(frozen=True)
class ClaimResult:
    """A claim's overall verdict and its parts."""

    claim: Claim
    verdict: Verdict
    parts: tuple[PartResult, ...]


def reference_improvement(stats: dict[Cell, CellStats], cell: Cell) -> float:
    """The baseline's mean gain over the run on ``cell``'s task (nan if it is missing or did not improve)."""
    baseline = stats.get(Cell(cell.task, cell.protocol, "baseline"))
    if baseline is None or baseline.n_runs == 0:
        return math.nan
    curve = baseline.verdict_curve.mean
    gain = float(curve[-1] - curve[0])
    return gain if gain > 0 else math.nan


def effect(stats: dict[Cell, CellStats], comparison: Compare) -> tuple[Estimate, str]:
    """Paired effect size of ``comparison.a`` over ``comparison.b`` and a short description of the raw numbers."""
    a, b = stats.get(comparison.a), stats.get(comparison.b)
    if a is None or b is None or a.n_runs == 0 or b.n_runs == 0:
        missing = [c.estimator for c, s in ((comparison.a, a), (comparison.b, b)) if s is None or s.n_runs == 0]
        return _NAN, f"no runs of {', '.join(missing)} on {comparison.a.task.label}"
    scale = reference_improvement(stats, comparison.a)
    if not math.isfinite(scale):
        return _NAN, f"the baseline did not improve on {comparison.a.task.label}: no effect-size unit"
    auc_a, auc_b = a.table.paired(b.table, "auc")
    estimate = mean_estimate((auc_a - auc_b) / scale)
    detail = f"AUC {a.estimate('auc').mean:.4g} vs {b.estimate('auc').mean:.4g} ({auc_a.size} paired runs)"
    return estimate, detail


def _part(stats: dict[Cell, CellStats], part: Compare | CompareGains) -> PartResult:
    if isinstance(part, Compare):
        estimate, detail = effect(stats, part)
        verdict = judge(estimate, part.expectation) if estimate.n else Verdict(INCONCLUSIVE, detail)
        return PartResult(part.describe(), estimate, verdict, detail)
    first, first_detail = effect(stats, part.first)
    second, second_detail = effect(stats, part.second)
    gap = difference(first, second)
    detail = f"effects {first} on {part.first.a.task.label} vs {second} on {part.second.a.task.label}"
    if not gap.n:
        return PartResult(part.describe(), gap, Verdict(INCONCLUSIVE, first_detail if not first.n else second_detail), detail)
    return PartResult(part.describe(), gap, judge(gap, "better"), detail)


def evaluate_claim(claim: Claim, stats: dict[Cell, CellStats]) -> ClaimResult:
    """Judge every comparison of ``claim`` and combine them."""
    parts = tuple(_part(stats, p) for p in claim.parts)
    return ClaimResult(claim, combine(p.verdict for p in parts), parts)
