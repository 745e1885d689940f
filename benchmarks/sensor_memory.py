"""Learning with the sensor memory: REINFORCE's baseline against the memory estimators, at equal trial budgets.

Run ``python -m benchmarks.sensor_memory [--tasks ...] [--seeds 100 110] [--workers 2] [--report PATH]``.

Every variant starts from a ``zoo_configs/fast/`` entry (its step rule, learning rate, exploration and
budget) and changes only the estimator and its options (the table's rows). A run's score is the score of its
final policy mean, as in ``benchmarks.peers`` (its :class:`Evaluator`: exact on the cannon, 20 fixed-seed
episodes on the noisy MuJoCo tasks). The table gives the mean and 95 % CI over seeds, the verdict of each
variant against the row ``baseline`` (Welch's t-test, two-sided 5 %) and the paired difference (every variant runs
on the same seeds) with its p-value. The fast profile was tuned on seeds 100-109 with this script;
``benchmarks.peers`` reports seeds 0-4.

``--episodes N --eval-seed S`` scores the final means on N episodes seeded S, S + 1, ... instead: a screen on a
block of seeds no benchmark reports on (the YAML notes' "400 episodes of a block no benchmark scores on" are
``--episodes 400 --eval-seed 5000000``). Hopper-v5 runs stop at its episode budget, as in ``python -m benchmarks.peers``.

``--report PATH`` also writes the tables as a Markdown page: a heading, the command line (without ``--workers`` and
``--report``, which do not change the results), the seeds and the run time, then one table per task. The docs
include such pages from ``docs/results/`` verbatim.
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path
from typing import Any

import numpy as np
from scipy import stats

from benchmarks.common import ci95, recorded_command, share_log_folder
from benchmarks.peers.protocol import EPISODE_BUDGETS, Evaluator, policy_snapshot, steps_per_trial

TASKS = ["Cannon1-v0", "Dart1-v0", "Dart2-v0", "Quadruped2-v0", "Quadruped3-v0"]
# (label, algo whose fast entry gives the step settings, overrides)
VARIANTS: list[tuple[str, str, dict[str, Any]]] = [
    ("baseline", "reinforce", {"estimator": "baseline"}),
    ("baseline + memory 10", "reinforce", {"estimator": "baseline", "sensor_memory": 10}),
    ("baseline + memory 10, 2x step", "reinforce", {"estimator": "baseline", "sensor_memory": 10, "step": 2.0}),
    (
        "rsm_sensor loo + memory 10",
        "rsm",
        {"estimator": "rsm_sensor", "ridge": "loo", "sensor_ridge": "loo", "sensor_penalty": 0.0, "sensor_memory": 10},
    ),
    (
        "natural_sensor loo + memory 10",
        "natural_pg",
        # (outcome_memory 0: the fast Dart2 entry's gradient through the miss would replace the estimator)
        {
            "estimator": "natural_sensor",
            "ridge": "loo",
            "sensor_ridge": 0.0,
            "sensor_penalty": 0.0,
            "sensor_memory": 10,
            "outcome_memory": 0,
        },
    ),
]


def run(
    task: str, label: str, algo: str, overrides: dict[str, Any], seed: int, episodes: int | None, eval_seed: int | None
) -> tuple[str, str, int, float, float, float]:
    """Final score of the policy mean, the run's learning-curve area (mean trial score) and its seconds."""
    import torch as th
    from stable_baselines3.common.callbacks import BaseCallback

    from sb3_rsm.config import learning_rate_from_config, model_from_config, zoo_entry

    stop_at = EPISODE_BUDGETS.get(task)  # episodes of varying length: stop at the episode budget, as benchmarks.peers does

    class TrialScores(BaseCallback):
        def _on_step(self) -> bool:
            return stop_at is None or self.model.num_trials < stop_at

        def _on_rollout_end(self) -> None:
            scores.extend(self.model.trial_buffer.scores)

    th.set_num_threads(1)
    start = time.perf_counter()
    overrides = dict(overrides)
    factor = overrides.pop("step", 1.0)  # a multiple of the entry's learning rate (a schedule keeps its shape)
    # a number or "lin_X", as in the YAML files
    rate: Any = learning_rate_from_config(overrides.get("learning_rate", zoo_entry(algo, task, "fast")["learning_rate"]))
    if factor != 1.0:
        rate = (lambda p, rate=rate: factor * rate(p)) if callable(rate) else factor * rate
    overrides["learning_rate"] = rate
    model, n_timesteps = model_from_config(algo, task, "fast", seed=seed, verbose=0, **overrides)
    scores: list[float] = []
    model.learn(10**12 if stop_at else n_timesteps, callback=TrialScores())
    mean, evaluate = policy_snapshot(model, task), Evaluator(task)
    score = evaluate(mean) if episodes is None else evaluate(mean, episodes, eval_seed)
    model.env.close()
    return task, label, seed, score, float(np.mean(scores)), time.perf_counter() - start


def verdict(x: np.ndarray, base: np.ndarray) -> str:
    p = stats.ttest_ind(x, base, equal_var=False).pvalue
    return ("better" if x.mean() > base.mean() else "worse") if p < 0.05 else f"no difference (p={p:.2f})"


def main(argv: list[str] | None = None) -> None:
    share_log_folder()
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--tasks", nargs="+", default=TASKS)
    parser.add_argument("--seeds", nargs=2, type=int, default=[100, 110], metavar=("FIRST", "STOP"))
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--variants", nargs="+", default=None, help="labels of VARIANTS to run (default: all)")
    parser.add_argument(
        "--extra",
        nargs="+",
        default=[],
        metavar="LABEL|ALGO|JSON",
        help="more variants, e.g. 'natural lr 20|natural_pg|{\"learning_rate\": 20.0}' (overrides of ALGO's fast entry; "
        "learning_rate may be 'lin_X', and 'step' multiplies the learning rate)",
    )
    parser.add_argument("--reference", default="baseline", help="label the verdicts compare against")
    parser.add_argument("--episodes", type=int, default=None, help="score on this many episodes (with --eval-seed)")
    parser.add_argument("--eval-seed", type=int, default=5_000_000, help="first seed of --episodes' episodes")
    parser.add_argument("--report", type=Path, default=None, help="also write the tables as a Markdown page here")
    args = parser.parse_args(argv)
    command = recorded_command("benchmarks.sensor_memory", argv if argv is not None else sys.argv[1:])
    variants = [v for v in VARIANTS if args.variants is None or v[0] in args.variants]
    for text in args.extra:
        label, algo, overrides = text.split("|", 2)
        variants.append((label, algo, json.loads(overrides)))
    if args.reference not in [label for label, _, _ in variants]:
        parser.error(f"--reference {args.reference!r} is not among the variants run")
    seeds = range(*args.seeds)
    jobs = [
        (t, label, algo, o, s, args.episodes, args.eval_seed) for t in args.tasks for label, algo, o in variants for s in seeds
    ]
    results: dict[tuple[str, str], dict[int, float]] = {}
    areas: dict[tuple[str, str], dict[int, float]] = {}
    seconds = 0.0
    with ProcessPoolExecutor(args.workers) as pool:
        for task, label, seed, score, area, took in pool.map(run, *zip(*jobs, strict=True)):
            results.setdefault((task, label), {})[seed] = score
            areas.setdefault((task, label), {})[seed] = area
            seconds += took
            print(
                f"{task} | {label} | seed {seed} | final {score:.5g} | AUC {area:.5g} | {took:.0f} s",
                file=sys.stderr,
                flush=True,
            )
    scored = "the Evaluator's episodes" if args.episodes is None else f"{args.episodes} episodes from seed {args.eval_seed}"
    lines = [
        f"## Learning with the sensor memory: {', '.join(args.tasks)}",
        "",
        f"`{command}`",
        "",
        f"Seeds {args.seeds[0]}-{args.seeds[1] - 1}, final policy means scored on {scored}; "
        f"{seconds / 60:.1f} min of run time.",
    ]
    for task in args.tasks:
        if task in EPISODE_BUDGETS:
            budget = f"a budget of {EPISODE_BUDGETS[task]} episodes"
        else:
            budget = f"{steps_per_trial(task)} env steps per trial"
        lines += ["", f"### {task} ({budget})", ""]
        ref = args.reference
        lines.append(
            f"| variant | final score, mean ± 95 % CI | median | vs {ref} | paired difference (p) "
            f"| AUC (mean trial score) | vs {ref} |"
        )
        lines.append("|---|---|---|---|---|---|---|")
        for label, _, _ in variants:
            cells = [label]
            for table in (results, areas):
                x, base = (np.array([table[(task, name)][s] for s in seeds]) for name in (label, ref))
                _, half = ci95(x)
                cells.append(f"{x.mean():.4g} ± {half:.2g}")
                if table is results:
                    cells.append(f"{np.median(x):.4g}")
                cells.append(verdict(x, base) if label != ref else "-")
                if table is results:
                    paired = f"{(x - base).mean():+.3g} (p={stats.ttest_rel(x, base).pvalue:.3f})" if label != ref else "-"
                    cells.append(paired)
            lines.append("| " + " | ".join(cells) + " |")
    lines += ["", f"Verdicts against `{args.reference}`: Welch's t-test, two-sided 5 %; the paired difference is "
              "over the same seeds, with its paired t-test p. AUC: the mean trial score of the run."]  # fmt: skip
    text = "\n".join(lines) + "\n"
    print(text)
    if args.report is not None:
        args.report.write_text(text)


if __name__ == "__main__":
    main(sys.argv[1:])
