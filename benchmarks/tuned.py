"""Each method at the configuration it is best at on design seeds, scored on held-out seeds nobody tuned on.

Run ``python -m benchmarks.tuned [--tasks ...] [--methods ...] [--out DIR]``. The contract:

* **Screen, on design seeds.** For every task and every peer (``ars``, ``cma``, ``pgpe``, ``ppo``; ``bo`` opt-in),
  every configuration of that peer's grid in :mod:`benchmarks.peers.methods` (``ARS_GRID``, ``CMA_GRID``,
  ``PGPE_GRID``, ``PPO_GRID``, ``SWIMMER_*_GRID``, ``HOPPER_ARS_GRID``, ``bo_grid``; a peer runs on the tasks the
  peers benchmark runs it on, :func:`benchmarks.peers.runner.plan_jobs`) runs on the design seeds 0-9 (0-4 on the
  quadrupeds) at the thesis protocol's trial budget and is scored as the held-out runs are. The configuration with
  the best mean final score over the design seeds is chosen; a configuration with a failed or non-finite run ranks
  below every one without. sb3-rsm's ``fast:`` zoo entries, tuned on their own seeds (``docs/tuning.md``), run on
  the same design seeds, and the entry with the best mean is sb3-rsm's row: the same rule as the peers', over
  the task's fast entries.
* **Held-out.** Each chosen configuration runs on the held-out seeds of :mod:`benchmarks.untuned` (50000 on, 10 per
  cell and 40 on the noisy Dart1/2 and Quadruped2/3), scored as there: the final policy mean's score, exact on the
  cannon, else on ``--final-episodes`` (200) fresh episodes (seeds 20000 on) on the noisy and the linear-policy
  tasks (:class:`benchmarks.peers.protocol.Evaluator`).
* **Report** (OUT/tuned.md, and ``--report PATH``): per task one row of the held-out mean ± 95 % CI (t interval)
  of each method's chosen configuration, the configuration, how many were screened on which seeds, and the verdict
  (the best mean; whether its 95 % interval is apart from the runner-up's; Welch's t-test p); then per cell the
  mean, CI, median, worst run and seeds, and the screen: every configuration's design-seed mean.

Every run is kept in OUT/jobs as it finishes (:func:`benchmarks.untuned.job_path`, one JSON per run), so a stopped
benchmark resumes: a rerun with the same arguments runs only what is missing. The layout is the untuned
benchmark's: with ``--out`` its OUT, the held-out runs of the fast entries that ``benchmarks.untuned --with-tuned``
stored there are read, not run again. A peer's runs are kept under its configuration's label (``cma(sigma0=3)``),
apart from the untuned peers' (``cma``); BO's untuned run is its grid's first point, the same run as a chosen first
point here, and is shared. ``--screen-only`` stops after the screen; ``--report-only`` rewrites OUT/tuned.md from
OUT/tuned_raw.json. The report's command line leaves out ``--out``, ``--workers`` and ``--report``.

    python -m benchmarks.tuned --quick                     # Cannon1 and Dart0, 2 seeds, 2 batches: under a minute
    python -m benchmarks.tuned --workers 2                 # every task at the thesis's budgets (hours)
    python -m benchmarks.tuned --tasks Cannon0-v0 Cannon1-v0 Dart0-v0 --out DIR
    python -m benchmarks.tuned --report-only --out DIR --report docs/results/tuned.md
"""

from __future__ import annotations

import argparse
import json
import math
import os
import sys
from pathlib import Path
from typing import Any

import numpy as np

from benchmarks.common import ci95, recorded_command, share_log_folder
from benchmarks.peers.protocol import ALL_TASKS, NOISY, OPT_IN_TASKS, Job
from benchmarks.peers.runner import plan_jobs, run_job
from benchmarks.untuned import (
    FINAL_EPISODES,
    FIRST_SEED,
    NOISY_SEEDS,
    QUICK_BATCHES,
    SEEDS,
    checked_selection,
    fast_jobs,
    publish,
    run_missing,
    scored_on,
    stored_run,
    user_inputs,
)
from sb3_rsm.experiments.verdicts import mean_estimate

DEFAULT_TASKS = ALL_TASKS  # the thesis's nine and Swimmer-v5, the tasks the peers' grids are made for
QUICK_TASKS = ("Cannon1-v0", "Dart0-v0")
QUICK_GRID = 2  # --quick: the first two configurations of each grid
METHODS = ("fast", "ars", "cma", "pgpe", "ppo", "bo")
DEFAULT_METHODS = METHODS[:-1]  # bo is opt-in: its GP refits take minutes per run
NAMES = {"fast": "sb3-rsm", "ars": "ARS", "cma": "CMA-ES", "pgpe": "PGPE", "ppo": "PPO", "bo": "BO"}
# Design seeds 0 .. DESIGN_SEEDS - 1, and 0 .. QUADRUPED_DESIGN_SEEDS - 1 on the quadrupeds (10-60 s per run), as
# the peers benchmark chose its configurations (docs/peers.md, "The two-stage tuning"); held-out from FIRST_SEED
DESIGN_SEEDS, QUADRUPED_DESIGN_SEEDS = 10, 5
QUICK_SEEDS = 2
FAST_SCREENED = "fast entry (docs/tuning.md)"


def family(method: str) -> str:
    """The method a run belongs to: ``fast`` for every sb3-rsm fast entry (``fast:<algo>``), else the peer."""
    return "fast" if method.startswith("fast:") else method


def design_seeds(task: str, quick: bool = False) -> range:
    """The seeds the configurations are chosen on.

    :param task: the task
    :param quick: the ``--quick`` run's two seeds
    """
    return range(QUICK_SEEDS if quick else QUADRUPED_DESIGN_SEEDS if task.startswith("Quadruped") else DESIGN_SEEDS)


def held_out_seeds(task: str, quick: bool = False) -> range:
    """The seeds the chosen configurations are scored on: the untuned benchmark's.

    :param task: the task
    :param quick: the ``--quick`` run's two seeds
    """
    n = QUICK_SEEDS if quick else NOISY_SEEDS if task in NOISY else SEEDS
    return range(FIRST_SEED, FIRST_SEED + n)


def run_settings(task: str, final_episodes: int, quick: bool) -> tuple[int, int]:
    """(trials per run, fresh episodes of a final score) on ``task``, as the untuned benchmark sets them: the
    thesis budget (``--quick``: two batches of n trials); the episodes on the noisy and linear-policy tasks only."""
    u = user_inputs(task)
    trials = QUICK_BATCHES * u.n if quick else u.budget
    return trials, (final_episodes if task in NOISY or u.linear else 0)


def grid(task: str, method: str, quick: bool = False) -> list[dict[str, Any]]:
    """The peer's configurations on the task, from the peers benchmark's grids (empty where it does not run).

    :param task: the task
    :param method: a peer (``ars``, ``cma``, ``pgpe``, ``ppo``, ``bo``)
    :param quick: only the first :data:`QUICK_GRID` configurations
    """
    configs = [j.config for j in plan_jobs([task], 1, [method])]
    return configs[:QUICK_GRID] if quick else configs


def _slow_first(jobs: list[Job]) -> list[Job]:
    slow = ("Hopper", "Swimmer", "Quadruped")
    return sorted(jobs, key=lambda j: (j.task.startswith(slow), j.task.startswith("Dart")), reverse=True)


def screen_plan(tasks: list[str], methods: list[str], final_episodes: int, quick: bool = False) -> list[Job]:
    """Every configuration of every method's grid on every task, on the design seeds.

    :param tasks: the tasks
    :param methods: ``fast`` (sb3-rsm's fast entries) and peers
    :param final_episodes: fresh episodes of a final score (applied as :func:`run_settings` says)
    :param quick: the ``--quick`` plan (two seeds, two batches, the grids' first points)
    """
    jobs = []
    for task in tasks:
        trials, episodes = run_settings(task, final_episodes, quick)
        seeds = design_seeds(task, quick)
        if "fast" in methods:
            jobs += fast_jobs(task, len(seeds), seeds.start, final_episodes, trials)
        for method in methods:
            if method != "fast":
                jobs += [Job(task, method, c, s, trials, episodes) for c in grid(task, method, quick) for s in seeds]
    return _slow_first(jobs)


def _design_score(finals: list[float]) -> float:
    """The mean that ranks a configuration: -inf with any non-finite run (it ranks below every one without)."""
    x = np.asarray(finals, dtype=np.float64)
    return float(x.mean()) if x.size and np.all(np.isfinite(x)) else -math.inf


def screen_table(screen: list[dict[str, Any]]) -> dict[str, dict[str, dict[str, dict[str, Any]]]]:
    """task -> method -> label -> {method, config, finals, seeds} of the screen's runs, in the plan's order."""
    out: dict[str, dict[str, dict[str, dict[str, Any]]]] = {}
    for r in screen:
        cell = out.setdefault(r["task"], {}).setdefault(family(r["method"]), {})
        entry = cell.setdefault(r["label"], dict(method=r["method"], config=r["config"], finals=[], seeds=[]))
        entry["finals"].append(r["final"])
        entry["seeds"].append(r["seed"])
    return out


def choose(screen: list[dict[str, Any]]) -> dict[str, dict[str, dict[str, Any]]]:
    """task -> method -> the configuration with the best design-seed mean final score: {label, method, config,
    score (that mean), screened (the number of configurations), seeds (the design seeds)}; ties go to the first.

    :param screen: the screen's runs (dicts of :func:`benchmarks.peers.runner.run_job`)
    """
    out: dict[str, dict[str, dict[str, Any]]] = {}
    for task, methods in screen_table(screen).items():
        for method, labels in methods.items():
            best = max(labels, key=lambda label: _design_score(labels[label]["finals"]))
            seeds = sorted({s for entry in labels.values() for s in entry["seeds"]})
            out.setdefault(task, {})[method] = dict(
                label=best,
                method=labels[best]["method"],
                config=labels[best]["config"],
                score=_design_score(labels[best]["finals"]),
                screened=len(labels),
                seeds=seeds,
            )
    return out


def held_out_plan(
    choices: dict[str, dict[str, dict[str, Any]]], tasks: list[str], final_episodes: int, quick: bool = False
) -> list[Job]:
    """The chosen configuration of every (task, method) on the held-out seeds; sb3-rsm's as the untuned benchmark's
    ``--with-tuned`` runs (:func:`benchmarks.untuned.fast_jobs`), so that they share their stored results.

    :param choices: :func:`choose`'s
    :param tasks: the tasks
    :param final_episodes: fresh episodes of a final score (applied as :func:`run_settings` says)
    :param quick: the ``--quick`` plan
    """
    jobs = []
    for task in tasks:
        trials, episodes = run_settings(task, final_episodes, quick)
        seeds = held_out_seeds(task, quick)
        for method, chosen in choices.get(task, {}).items():
            if method == "fast":
                fast = fast_jobs(task, len(seeds), seeds.start, final_episodes, trials)
                jobs += [j for j in fast if j.label == chosen["label"]]
                continue
            planned = [Job(task, chosen["method"], dict(chosen["config"]), s, trials, episodes) for s in seeds]
            if planned and planned[0].label != chosen["label"]:
                raise ValueError(f"{task}: the configuration {chosen['config']} is not labelled {chosen['label']}")
            jobs += planned
    return _slow_first(jobs)


def run_tuned(job: Job) -> dict[str, Any]:
    """One run with the peers benchmark's adapters (:func:`benchmarks.peers.runner.run_job`; sb3-rsm's zoo entries)."""
    return run_job(job)


def run_stored(item: tuple[Job, str]) -> dict[str, Any]:
    """Run one job with :func:`run_tuned` and store its result (:func:`benchmarks.untuned.stored_run`)."""
    return stored_run(item, run_tuned)


# ---------------------------------------------------------------------------------------------------------------------
# Report
# ---------------------------------------------------------------------------------------------------------------------
def _num(x: float) -> str:
    return f"{x:.4g}" if math.isfinite(x) else "n/a"


def _mean_ci(finals: np.ndarray) -> str:
    mean, half = ci95(finals)
    return f"{_num(mean)} ± {half:.2g}" if math.isfinite(half) else _num(mean)


def _seeds(seeds: list[int]) -> str:
    if not seeds:
        return "none"
    return f"{seeds[0]}-{seeds[-1]}" if seeds == list(range(seeds[0], seeds[-1] + 1)) else ", ".join(map(str, seeds))


def _held_out_cells(runs: list[dict[str, Any]], choices: dict[str, dict[str, dict[str, Any]]]) -> dict:
    """task -> method -> finals (array, in seed order) of the chosen configuration's held-out runs."""
    out: dict[str, dict[str, list[tuple[int, float]]]] = {}
    for r in runs:
        chosen = choices.get(r["task"], {}).get(family(r["method"]))
        if chosen is not None and chosen["label"] == r["label"]:
            out.setdefault(r["task"], {}).setdefault(family(r["method"]), []).append((r["seed"], r["final"]))
    return {t: {m: np.array([f for _, f in sorted(v)], dtype=np.float64) for m, v in c.items()} for t, c in out.items()}


def verdict(cells: dict[str, np.ndarray]) -> str:
    """The best method by held-out mean (over the finite runs); whether its 95 % interval is apart from the
    runner-up's; Welch's t-test p of the two.

    :param cells: method -> its held-out final scores
    """
    from scipy import stats

    means = {m: mean_estimate(f) for m, f in cells.items() if np.isfinite(f).any()}
    if not means:
        return "n/a"
    ranked = sorted(means, key=lambda m: means[m].mean, reverse=True)
    best = ranked[0]
    if len(ranked) == 1:
        return f"{NAMES[best]} (alone)"
    second = ranked[1]
    apart = means[best].low > means[second].high
    a, b = (cells[m][np.isfinite(cells[m])] for m in (best, second))
    p = float(stats.ttest_ind(a, b, equal_var=False).pvalue) if min(a.size, b.size) > 1 else math.nan
    p_text = f"p = {p:.2g}" if math.isfinite(p) else "p n/a"
    return f"{NAMES[best]}; {'apart from' if apart else 'overlaps'} {NAMES[second]} ({p_text})"


def summary_table(
    tasks: list[str], choices: dict[str, dict[str, dict[str, Any]]], held: dict[str, dict[str, np.ndarray]]
) -> list[str]:
    """The short table (the README quotes its rows): per task sb3-rsm's chosen entry, the best peer's chosen
    configuration, each as held-out mean ± 95 % CI, and the verdict.

    :param tasks: the tasks, in the report's order
    :param choices: task -> method -> the chosen configuration (:func:`choose`)
    :param held: task -> method -> held-out final scores of the chosen configuration
    """
    lines = ["| task | sb3-rsm (entry) | best peer (configuration, screened) | verdict |", "|---|---|---|---|"]
    for task in tasks:
        cells = {m: f for m, f in held.get(task, {}).items() if np.isfinite(f).any()}
        peers = [m for m in cells if m != "fast"]
        if "fast" not in cells or not peers:
            continue
        best_peer = max(peers, key=lambda m: ci95(cells[m])[0])
        ours, theirs = choices[task]["fast"], choices[task][best_peer]
        lines.append(
            f"| {task} | {_mean_ci(cells['fast'])} (`{ours['label']}`) | {NAMES[best_peer]} {_mean_ci(cells[best_peer])} "
            f"(`{theirs['label']}`, {theirs['screened']}) | {verdict({'fast': cells['fast'], best_peer: cells[best_peer]})} |"
        )
    return lines


def report_text(raw: dict[str, Any], header: str) -> str:
    """The Markdown report of a raw results file (OUT/tuned_raw.json: the screen's and the held-out runs).

    :param raw: ``tasks``, ``screen`` and ``held_out`` (lists of runs)
    :param header: the report's first lines (its heading and command)
    """
    choices = choose(raw["screen"])
    held = _held_out_cells(raw["held_out"], choices)
    table = screen_table(raw["screen"])
    tasks = [t for t in raw["tasks"] if t in choices]
    methods = [m for m in METHODS if any(m in choices[t] for t in tasks)]
    lines = [header, "", *summary_table(tasks, choices, held), ""]
    lines += ["| task | design seeds | " + " | ".join(NAMES[m] for m in methods) + " | verdict |",
             "|---|---|" + "---|" * (len(methods) + 1)]  # fmt: skip
    for task in tasks:
        cells = held.get(task, {})
        means = {m: ci95(f)[0] for m, f in cells.items() if np.isfinite(f).any()}
        best = max(means, key=means.__getitem__) if means else None
        row = []
        for m in methods:
            if m not in choices[task]:
                row.append("n/a")
                continue
            chosen = choices[task][m]
            score = _mean_ci(cells[m]) if m in cells else "n/a"
            score = f"**{score}**" if m == best else score
            screened = FAST_SCREENED if m == "fast" else f"{chosen['screened']} screened"
            row.append(f"{score} (`{chosen['label']}`; {screened})")
        design = _seeds(sorted({s for c in choices[task].values() for s in c["seeds"]}))
        lines.append(f"| {task} | {design} | " + " | ".join(row) + f" | {verdict(cells)} |")
    lines += ["", "Held-out final score of each method's chosen configuration, mean ± 95 % CI over seeds (t interval; "
              "the best in bold), the configuration and how many were screened on the design seeds. sb3-rsm's is "
              "the one of its fast entries with the best design-seed mean. Verdict: the best method; whether its "
              "95 % interval is apart from the runner-up's; Welch's t-test p.", ""]  # fmt: skip
    lines += ["| task | method | configuration | mean | 95 % CI | median | worst | seeds | failed |",
              "|---|---|---|---|---|---|---|---|---|"]  # fmt: skip
    for task in tasks:
        for m in methods:
            if m not in held.get(task, {}):
                continue
            finals = held[task][m]
            e = mean_estimate(finals)
            finite = finals[np.isfinite(finals)]
            median = float(np.median(finite)) if finite.size else math.nan
            worst = float(finite.min()) if finite.size else math.nan
            n_failed = int(finals.size - finite.size)
            lines.append(f"| {task} | {NAMES[m]} | `{choices[task][m]['label']}` | {_num(e.mean)} | "
                         f"[{_num(e.low)}, {_num(e.high)}] | {_num(median)} | {_num(worst)} | {finals.size} | "
                         f"{n_failed} |")  # fmt: skip
    lines += ["", "The screen: each configuration's final score on the design seeds, mean ± 95 % CI (a configuration "
              "with a failed run ranks last); the chosen one per method in bold.", ""]  # fmt: skip
    lines += ["| task | method | configuration | design-seed mean | seeds | failed |", "|---|---|---|---|---|---|"]
    for task in tasks:
        for m in methods:
            for label, entry in table[task].get(m, {}).items():
                finals = np.asarray(entry["finals"], dtype=np.float64)
                name = f"**`{label}`**" if label == choices[task][m]["label"] else f"`{label}`"
                n_failed = int(np.sum(~np.isfinite(finals)))
                lines.append(f"| {task} | {NAMES[m]} | {name} | {_mean_ci(finals)} | {_seeds(sorted(entry['seeds']))} | "
                             f"{n_failed} |")  # fmt: skip
    return "\n".join(lines) + "\n"


def _cpu_hours(runs: list[dict[str, Any]]) -> float:
    return sum(r["seconds"] for r in runs if r and "seconds" in r) / 3600


def main(argv: list[str] | None = None) -> None:
    """The command line (see the module docstring).

    :param argv: the arguments (default: ``sys.argv[1:]``)
    """
    share_log_folder()
    parser = argparse.ArgumentParser(prog="python -m benchmarks.tuned", description=__doc__.splitlines()[0])
    parser.add_argument("--tasks", nargs="+", default=None, help=f"default: {DEFAULT_TASKS}; opt-in: {OPT_IN_TASKS}")
    parser.add_argument("--methods", nargs="+", choices=METHODS, default=None, help="fast: sb3-rsm; default: all but bo")
    parser.add_argument("--final-episodes", type=int, default=FINAL_EPISODES, help="fresh episodes of a final score")
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--quick", action="store_true", help=f"{QUICK_TASKS}, {QUICK_SEEDS} seeds, {QUICK_BATCHES} batches")
    parser.add_argument("--out", type=Path, default=Path(os.environ.get("SB3_RSM_TUNED", "/tmp/sb3_rsm_tuned")))
    parser.add_argument("--screen-only", action="store_true", help="stop after the screen on the design seeds")
    parser.add_argument("--report-only", action="store_true", help="rewrite OUT/tuned.md from OUT/tuned_raw.json")
    parser.add_argument("--report", type=Path, default=None, help="also write the Markdown report here")
    args = parser.parse_args(argv)
    command = recorded_command("benchmarks.tuned", argv if argv is not None else sys.argv[1:])
    raw_path = args.out / "tuned_raw.json"
    if args.report_only:
        raw = json.loads(raw_path.read_text())
    else:
        if args.final_episodes < 1:
            parser.error(f"--final-episodes must be >= 1, got {args.final_episodes}")
        known, defaults = (*DEFAULT_TASKS, *OPT_IN_TASKS), QUICK_TASKS if args.quick else DEFAULT_TASKS
        tasks, methods = checked_selection(parser, args.tasks, args.methods, known, defaults, DEFAULT_METHODS)
        episodes = min(args.final_episodes, 10) if args.quick else args.final_episodes
        args.out.mkdir(parents=True, exist_ok=True)
        print("screen on the design seeds:")
        screen = run_missing(screen_plan(tasks, methods, episodes, args.quick), args.out, args.workers, run_stored)
        held: list[dict[str, Any]] = []
        if not args.screen_only:
            print("the chosen configurations on the held-out seeds:")
            jobs = held_out_plan(choose(screen), tasks, episodes, args.quick)
            held = run_missing(jobs, args.out, args.workers, run_stored)
        wall = f"{_cpu_hours(screen):.1f} CPU-hours of screen runs, {_cpu_hours(held):.1f} of held-out runs"
        raw = dict(command=command, wall=wall, tasks=tasks, screen=screen, held_out=held)
        raw_path.write_text(json.dumps(raw))
    header = f"## Tuned: each method's configuration chosen on design seeds\n\n`{raw['command'].strip()}` ({raw['wall']})"
    header += scored_on(raw["held_out"], "held-out seeds", raw["held_out"] + raw["screen"])
    publish(report_text(raw, header), args.out / "tuned.md", args.report)


if __name__ == "__main__":
    main(sys.argv[1:])
