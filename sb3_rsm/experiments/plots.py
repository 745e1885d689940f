"""Figures in the thesis's style: mean score per hill-climbing step, one curve per estimator, 95 % bands.

One panel per task (or noise level), in the thesis's order. Cannon figures get a second row with the
exact expected squared miss E[d^2] = -V(theta) on a log scale against the exact optimum, the noise-free
version of the same curves.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from sb3_rsm.experiments.aggregate import CellStats
from sb3_rsm.experiments.registry import Cell, Experiment

__all__ = ["COLORS", "plot_experiment"]

#: one colour per estimator, the same in every figure
COLORS: dict[str, str] = {
    "baseline": "tab:blue",
    "rsm": "tab:orange",
    "rsm_sensor": "tab:red",
    "natural_baseline": "tab:green",
    "natural_rsm": "tab:purple",
    "natural_sensor": "tab:brown",
}


def _band(ax, x: np.ndarray, mean: np.ndarray, half: np.ndarray, color: str, label: str, style: str = "-") -> None:
    ax.plot(x, mean, style, color=color, label=label, linewidth=1.4)
    finite = np.isfinite(half)
    if finite.any():
        ax.fill_between(x[finite], (mean - half)[finite], (mean + half)[finite], color=color, alpha=0.2, linewidth=0)


def plot_experiment(
    experiment: Experiment,
    stats: dict[Cell, CellStats],
    path: Path,
    optima: dict[Cell, float] | None = None,
    unavailable: set[str] | None = None,
    title_suffix: str = "",
) -> Path:
    """Draw ``experiment``'s panels from the cells' aggregates and save a PNG.

    :param experiment: the figure
    :param stats: aggregates keyed by registry cell
    :param path: where to write the PNG
    :param optima: exact optimum V* per cannon cell (drawn as a dashed line in the E[d^2] row)
    :param unavailable: labels of tasks whose environment does not build (drawn as empty panels)
    :param title_suffix: appended to the figure's title (the step rule, when not the default)
    """
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.ticker import MaxNLocator

    panels = experiment.panels
    cannon = all(p.task.is_cannon for p in panels)
    rows = 2 if cannon else 1
    fig, axes = plt.subplots(rows, len(panels), figsize=(3.6 * len(panels), 3.2 * rows), squeeze=False, dpi=110)
    for col, panel in enumerate(panels):
        ax = axes[0, col]
        letter = chr(ord("a") + col)
        ax.set_title(f"({letter}) {panel.heading}", fontsize=10)
        if unavailable and panel.task.label in unavailable:
            ax.text(0.5, 0.5, "environment unavailable", ha="center", va="center", transform=ax.transAxes, color="0.4")
        runs = 0
        for estimator in panel.estimators:
            cell_stats = stats.get(panel.cell(estimator))
            if cell_stats is None or cell_stats.n_runs == 0:
                continue
            runs = max(runs, cell_stats.n_runs)
            color = COLORS.get(estimator, "k")
            steps = np.arange(1, cell_stats.scores.mean.size + 1)
            _band(ax, steps, cell_stats.scores.mean, cell_stats.scores.half_width, color, estimator)
            if cannon and cell_stats.values is not None:
                miss = -cell_stats.values.mean
                half = cell_stats.values.half_width
                x = np.arange(0, miss.size)
                ax2 = axes[1, col]
                _band(ax2, x, miss, half, color, estimator)
                optimum = (optima or {}).get(panel.cell(estimator))
                if optimum is not None and estimator == panel.estimators[0]:
                    ax2.axhline(-optimum, color="k", linestyle="--", linewidth=0.8, label="exact optimum")
        ax.set_xlabel(f"hill-climbing step ({panel.protocol.n_trials} trials each)", fontsize=8)
        if col == 0:
            ax.set_ylabel("mean score of the step's trials", fontsize=8)
        if runs:
            ax.text(0.98, 0.02, f"{runs} runs", ha="right", va="bottom", transform=ax.transAxes, fontsize=7, color="0.4")
            if col == 0 or len({p.estimators for p in panels}) > 1:  # one legend unless the panels differ
                ax.legend(fontsize=7, loc="lower right", bbox_to_anchor=(1.0, 0.08))
        ax.tick_params(labelsize=7)
        ax.xaxis.set_major_locator(MaxNLocator(integer=True))
        if cannon:
            ax2 = axes[1, col]
            ax2.set_yscale("log")
            ax2.set_xlabel("updates", fontsize=8)
            if col == 0:
                ax2.set_ylabel("exact E[d$^2$] = -V($\\theta$)  (m$^2$)", fontsize=8)
            ax2.tick_params(labelsize=7)
            ax2.xaxis.set_major_locator(MaxNLocator(integer=True))
            if runs and col == 0:
                ax2.legend(fontsize=7)
    fig.suptitle(f"Figure {experiment.figure}: {experiment.caption}{title_suffix}", fontsize=10)
    fig.tight_layout()
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path)
    plt.close(fig)
    return path
