"""Plain learning-rate steps against fixed-length steps in exploration-std units, on Cannon0-v0.

For REINFORCE's optimal baseline and for RSM, each step rule runs a small grid of step sizes from the
same initial policy over the same seeds (the thesis's protocol: 5 trials per step, 30 steps, the thesis's
exploration held fixed), and the table gives the mean excess expected squared miss E[d^2] - E[d^2]* after
the last step (exact, by quadrature). The last lines compare the best plain step size with the best
normalised and the best adaptive one (``step_rule="adaptive"`` with its default rate and target, and
``scale_exploration=False``: every rule optimises the same objective at the same exploration).

Usage: ``python -m benchmarks.step_rules [--seeds N] [--initial ANGLE SPEED ...] [--workers W] [--report PATH]``.
``--initial`` may be given more than once (one block of rows per start). ``--report PATH`` also writes the
summary as a Markdown page headed by the command that produced it (without ``--workers`` and ``--report``).
"""

from __future__ import annotations

import argparse
import functools
import sys
import time
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

import numpy as np

import envs  # noqa: F401  (registers the tasks)
from benchmarks.common import recorded_command, share_log_folder
from envs.cannon import SIGMA_E, expected_score, optimal_policy, total_noise_cov
from sb3_rsm import REINFORCE, RSM

GRIDS = {
    "sgd": [1e-5, 3e-5, 1e-4, 2e-4, 3e-4, 5e-4],
    "normalized": [0.1, 0.25, 0.5, 1.0],
    "adaptive": [0.5, 1.0, 2.0, 3.0],
}
ESTIMATORS = {"baseline": REINFORCE, "rsm": RSM}
# every rule keeps the thesis's exploration: no std adaptation, and the adaptive rule's multiplier moves the mean only
FIXED_EXPLORATION = {"sgd": {}, "normalized": {}, "adaptive": {"step_rule_kwargs": {"scale_exploration": False}}}

COV = total_noise_cov(0, SIGMA_E[0])  # Cannon0's objective with the thesis's exploration


@functools.cache
def _best() -> float:
    return -optimal_policy(COV).value


def final_excess(cls: type, estimator: str, rule: str, lr: float, initial: list[float], seeds: int) -> float:
    cov, best = COV, _best()
    excess = []
    for seed in range(seeds):
        model = cls("ConstantPolicy", "Cannon0-v0", estimator=estimator, n_trials=5, exploration_std=[1.0, 2.0],
                    learning_rate=lr, step_rule=rule, std_learning_rate=0.0, policy_kwargs=dict(initial_mean=initial),
                    seed=seed, **FIXED_EXPLORATION[rule])  # fmt: skip
        model.learn(5 * 30)
        excess.append(-expected_score(model.policy.mean, cov) - best)
    return float(np.mean(excess))


def _cell(key: tuple[str, str, float, tuple[float, float], int]) -> float:
    estimator, rule, lr, initial, seeds = key
    share_log_folder()
    return final_excess(ESTIMATORS[estimator], estimator, rule, lr, list(initial), seeds)


Results = dict[tuple[tuple[float, float], str], dict[str, dict[float, float]]]


def run_grid(initials: list[tuple[float, float]], seeds: int, workers: int) -> Results:
    """Per (start, estimator), per rule, the mean final excess at every point of the rule's grid."""
    grid_points = [(rule, lr) for rule, grid in GRIDS.items() for lr in grid]
    keys = [(e, rule, lr, start, seeds) for start in initials for e in ESTIMATORS for rule, lr in grid_points]
    if workers > 1:
        with ProcessPoolExecutor(workers) as pool:
            values = list(pool.map(_cell, keys))
    else:
        values = [_cell(key) for key in keys]
    results: Results = {}
    for (estimator, rule, lr, start, _), value in zip(keys, values, strict=True):
        results.setdefault((start, estimator), {}).setdefault(rule, {})[lr] = value
    return results


def best_point(row: dict[float, float]) -> tuple[float, float]:
    """(step size, excess) of the grid point with the least excess."""
    return min(row.items(), key=lambda item: item[1])


def report_text(results: Results, command: str, seeds: int, seconds: float) -> str:
    """The Markdown page: per start and estimator each rule's best grid point, and the plain / fixed-length ratios."""
    lines = [
        "## Fixed-length against plain steps on Cannon0",
        "",
        f"`{command}`",
        "",
        f"Mean excess E[d^2] - E[d^2]* (m^2) after 30 steps of 5 trials, over seeds 0-{seeds - 1}, the thesis's "
        "exploration held fixed; each rule at the best point of its grid (in parentheses: the learning rate of plain "
        f"`sgd`, the step in exploration stds of the others); {seconds / 60:.1f} min of run time. The last two columns "
        "divide the best plain excess by the best fixed-length one (above 1: the fixed-length step leaves less error).",
        "",
        "| start, estimator | plain `sgd` | `normalized` | `adaptive` | plain / normalized | plain / adaptive |",
        "|---|---|---|---|---|---|",
    ]
    for (start, estimator), rules in results.items():
        best = {rule: best_point(row) for rule, row in rules.items()}
        least = min(value for _, value in best.values())
        cells = []
        for rule in GRIDS:
            lr, value = best[rule]
            shown = f"{value:.0f}"
            cells.append(f"**{shown}** ({lr:g})" if value == least else f"{shown} ({lr:g})")
        ratios = [f"{best['sgd'][1] / best[rule][1]:.2f}" for rule in ("normalized", "adaptive")]
        label = f"({start[0]:g} deg, {start[1]:g} m/s), {estimator}"
        lines.append(f"| {label} | " + " | ".join(cells + ratios) + " |")
    return "\n".join(lines) + "\n"


def main(argv: list[str] | None = None) -> None:
    share_log_folder()
    argv = list(sys.argv[1:] if argv is None else argv)
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seeds", type=int, default=40)
    parser.add_argument("--initial", type=float, nargs=2, action="append", metavar=("ANGLE", "SPEED"),
                        help="initial (angle, speed); repeat for several starts (default: 35 90)")  # fmt: skip
    parser.add_argument("--workers", type=int, default=1, help="processes for the grid's cells")
    parser.add_argument("--report", type=Path, default=None, help="also write the summary as a Markdown page here")
    args = parser.parse_args(argv)
    initials = [tuple(start) for start in args.initial or [[35.0, 90.0]]]
    begin = time.perf_counter()
    results = run_grid(initials, args.seeds, args.workers)
    for start in initials:
        print(f"Cannon0-v0 from {list(start)}, 5 trials x 30 steps, {args.seeds} seeds: mean excess E[d^2] (m^2)")
        for estimator in ESTIMATORS:
            rules = results[start, estimator]
            for rule, row in rules.items():
                cells = "  ".join(f"{lr:g}: {value:8.0f}" for lr, value in row.items())
                print(f"  {estimator:8s} {rule:10s} {cells}")
            for rule in ("normalized", "adaptive"):
                ratio = best_point(rules["sgd"])[1] / best_point(rules[rule])[1]
                print(f"  {estimator:8s} best plain / best {rule} excess: {ratio:.2f}")
    if args.report is not None:
        command = recorded_command("benchmarks.step_rules", argv)
        args.report.parent.mkdir(parents=True, exist_ok=True)
        args.report.write_text(report_text(results, command, args.seeds, time.perf_counter() - begin))


if __name__ == "__main__":
    main()
