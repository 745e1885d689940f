"""The whole reproduction: plan, run (skipping finished runs), aggregate, plot, judge, report."""

from __future__ import annotations

import datetime
import resource
import sys
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from sb3_rsm.experiments.aggregate import CellStats, cell_stats
from sb3_rsm.experiments.analytic import cannon_optima
from sb3_rsm.experiments.backends import SweepSummary, run_jobs
from sb3_rsm.experiments.cost import project_cost
from sb3_rsm.experiments.evaluate import evaluate_claim
from sb3_rsm.experiments.plots import plot_experiment
from sb3_rsm.experiments.registry import PROFILES, Cell, Experiment, Profile
from sb3_rsm.experiments.report import ReportInputs, write_report
from sb3_rsm.experiments.runner import make_env
from sb3_rsm.experiments.storage import ResultStore, read_json
from sb3_rsm.experiments.sweep import SweepPlan, plan_sweep

__all__ = ["Outcome", "reproduce"]


@dataclass
class Outcome:
    """What :func:`reproduce` produced.

    :param plan: the sweep's plan
    :param summary: what the backend ran
    :param report: the Markdown report's path
    :param figures: figure id -> PNG path
    :param claims: the judged claims
    :param seconds: wall time of the call
    """

    plan: SweepPlan
    summary: SweepSummary
    report: Path
    figures: dict[str, Path]
    claims: list[Any]
    seconds: float


def _cannon_optimum(plan: SweepPlan, cell: Cell) -> float:
    from envs.cannon import optimal_policy

    config = plan.cells[cell].config
    std = np.broadcast_to(np.asarray(config.kwargs["exploration_std"], dtype=float), (2,))
    env = make_env(cell.task.env_id, config.env_kwargs)
    cov = env.unwrapped.total_cov(np.diag(std**2))
    target = env.unwrapped.target_distance
    env.close()
    return float(optimal_policy(cov, target).value)


def _peak_memory_mb() -> tuple[float, float]:
    """Peak resident memory of this process and of its largest finished child (MB; Linux reports KB)."""
    scale = 1024.0 if sys.platform != "darwin" else 1024.0 * 1024.0
    own = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / scale
    children = resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss / scale
    return own, children


def reproduce(
    experiments: tuple[Experiment, ...],
    profile: Profile,
    out: Path,
    *,
    workers: int = 2,
    backend: str = "process",
    address: str | None = None,
    seed: int = 0,
    gradient: bool = True,
    run: bool = True,
    progress: bool = True,
    execute: Any = None,
    log: Any = print,
) -> Outcome:
    """Run the selected figures under ``profile`` into ``out`` and write the figures and the report.

    :param experiments: the figures
    :param profile: run counts
    :param out: output folder (results, PNGs, ``report.md``)
    :param workers: local worker processes (or a local Ray runtime's CPUs)
    :param backend: ``"process"`` or ``"ray"``
    :param address: Ray cluster address (``None``: start a local runtime)
    :param seed: seed of run 0
    :param gradient: include the gradient-quality study
    :param run: run the missing jobs (``False``: only aggregate what is on disk)
    :param progress: show a progress bar
    :param execute: override the worker function (tests inject failures)
    :param log: where to print progress messages
    """
    start = time.perf_counter()
    out = Path(out)
    store = ResultStore(out)
    plan = plan_sweep(experiments, profile, seed=seed, gradient=gradient)
    for key, why in plan.not_run.items():
        log(f"not run: {key}: {why}")
    for cp in plan.cells.values():
        store.write(f"runs/{cp.cell_id}/cell.json", cp.manifest())
    jobs = plan.all_jobs()
    summary = SweepSummary()
    if run:
        extra = {} if execute is None else {"execute": execute}
        log(f"{len(plan.cells)} curves, {len(jobs)} jobs ({profile.name} profile) into {out}")
        summary = run_jobs(jobs, store, backend=backend, workers=workers, address=address, progress=progress, **extra)
        retried, failed = len(summary.retried), len(summary.failed)
        log(f"ran {summary.succeeded}, skipped {summary.skipped} finished, retried {retried}, failed {failed}")

    stats: dict[Cell, CellStats] = {cell: cell_stats(cp, plan.runs(cell), store, seed) for cell, cp in plan.cells.items()}
    targets: dict[Cell, float] = {}
    optima: dict[Cell, float] = {}
    for cell in plan.cells:
        if not plan.is_available(cell.task):
            continue
        if cell.task.is_cannon:
            optima[cell] = _cannon_optimum(plan, cell)
            targets[cell] = 2.0 * optima[cell]  # E[d^2] within twice the optimum
        elif cell.task.target is not None:
            targets[cell] = cell.task.target
    unavailable_labels = {p.task.label for e in plan.experiments for p in e.panels if not plan.is_available(p.task)}
    figures = {
        e.figure: plot_experiment(e, stats, out / f"{e.slug}.png", optima, unavailable_labels) for e in plan.experiments
    }
    claims = [evaluate_claim(c, stats) for c in plan.claims]
    gradient_results = [r for r in (store.load(j) for j in plan.gradient_jobs) if r is not None]
    per_batch = {f"{g['label']}|{g['policy']}": g["seconds"] / g["n_batches"] for g in gradient_results}
    full = plan_sweep(experiments, PROFILES["full"], seed=seed, gradient=gradient, unavailable=plan.unavailable)
    cost = project_cost(full, stats, store, per_batch)
    own, children = _peak_memory_mb()
    # every invocation is logged, so a --report-only pass does not hide what the sweep itself cost
    history = read_json(out / "sweeps.json") or []
    history.append(
        {
            "date": datetime.datetime.now().isoformat(timespec="seconds"),
            "profile": profile.name,
            "figures": [e.figure for e in experiments],
            "backend": backend if run else "report only",
            "workers": workers,
            "jobs_run": summary.succeeded,
            "jobs_skipped": summary.skipped,
            "failed": len(summary.failed),
            "wall_seconds": round(time.perf_counter() - start, 1),
            "peak_memory_mb": [round(own), round(children)],
        }
    )
    store.write("sweeps.json", history)
    report = write_report(
        ReportInputs(
            plan=plan,
            stats=stats,
            claims=claims,
            targets=targets,
            figures=figures,
            optima=cannon_optima() if any(c.task.is_cannon for c in plan.cells) else [],
            gradient=gradient_results,
            failures=list(store.failures()),
            cost=cost,
            workers=workers,
            sweeps=history,
        ),
        out / "report.md",
    )
    elapsed = time.perf_counter() - start
    log(
        f"full profile projected: {cost.total_cpu_seconds / 3600:.2f} CPU-h "
        f"(~{cost.wall_hours(workers):.2f} h on {workers} workers), remaining {cost.remaining_cpu_seconds / 3600:.2f} CPU-h"
    )
    log(f"report: {report}")
    return Outcome(plan, summary, report, figures, claims, elapsed)
