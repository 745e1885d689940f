"""Learning with the sensor memory: REINFORCE's baseline against the memory estimators, at equal trial budgets.

Run ``python benchmarks/sensor_memory.py [--tasks ...] [--seeds 100 110] [--workers 2]``.

Every variant starts from a ``zoo_configs/fast/`` entry (its step rule, learning rate, exploration and
budget) and changes only the estimator and its options (the table's rows). A run's score is the score of its
final policy mean, as in ``benchmarks/peers.py`` (its :class:`Evaluator`: exact on the cannon, 20 fixed-seed
episodes on the noisy MuJoCo tasks). The table gives the mean and 95 % CI over seeds, and the verdict of each
variant against the row ``baseline`` (Welch's t-test, two-sided 5 %). The fast profile was tuned on seeds
100-109 with this script; ``benchmarks/peers.py`` reports seeds 0-4.
"""

from __future__ import annotations

import argparse
import sys
import time
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path
from typing import Any

import numpy as np
from scipy import stats

sys.path.insert(0, str(Path(__file__).resolve().parent))
from peers import Evaluator, steps_per_trial

TASKS = ["Cannon1-v0", "Dart1-v0", "Dart2-v0", "Quadruped2-v0", "Quadruped3-v0"]
# (label, algo whose fast entry gives the step settings, overrides)
VARIANTS: list[tuple[str, str, dict[str, Any]]] = [
    ("baseline", "reinforce", {"estimator": "baseline"}),
    ("baseline + memory 10", "reinforce", {"estimator": "baseline", "sensor_memory": 10}),
    (
        "rsm_sensor loo + memory 10",
        "rsm",
        {"estimator": "rsm_sensor", "ridge": "loo", "sensor_ridge": "loo", "sensor_penalty": 0.0, "sensor_memory": 10},
    ),
    (
        "natural_sensor loo + memory 10",
        "natural_pg",
        {"estimator": "natural_sensor", "ridge": "loo", "sensor_ridge": 0.0, "sensor_penalty": 0.0, "sensor_memory": 10},
    ),
]


def run(task: str, label: str, algo: str, overrides: dict[str, Any], seed: int) -> tuple[str, str, int, float, float]:
    import torch as th

    from sb3_rsm.zoo import model_from_config

    th.set_num_threads(1)
    start = time.perf_counter()
    model, n_timesteps = model_from_config(algo, task, "fast", seed=seed, verbose=0, **overrides)
    model.learn(n_timesteps)
    score = Evaluator(task)(model.policy.mean)
    model.env.close()
    return task, label, seed, score, time.perf_counter() - start


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--tasks", nargs="+", default=TASKS)
    parser.add_argument("--seeds", nargs=2, type=int, default=[100, 110], metavar=("FIRST", "STOP"))
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--variants", nargs="+", default=None, help="labels of VARIANTS to run (default: all)")
    args = parser.parse_args(argv)
    variants = [v for v in VARIANTS if args.variants is None or v[0] in args.variants]
    jobs = [(t, label, algo, o, s) for t in args.tasks for label, algo, o in variants for s in range(*args.seeds)]
    results: dict[tuple[str, str], list[float]] = {}
    seconds = 0.0
    with ProcessPoolExecutor(args.workers) as pool:
        for task, label, _, score, took in pool.map(run, *zip(*jobs, strict=True)):
            results.setdefault((task, label), []).append(score)
            seconds += took
    print(f"seeds {args.seeds[0]}-{args.seeds[1] - 1}; {seconds / 60:.1f} min of run time")
    for task in args.tasks:
        print(f"\n### {task} ({steps_per_trial(task)} env steps per trial)\n")
        print("| variant | final score, mean ± 95 % CI | median | vs baseline |")
        print("|---|---|---|---|")
        base = np.array(results[(task, "baseline")])
        for label, _, _ in variants:
            x = np.array(results[(task, label)])
            half = stats.t.ppf(0.975, x.size - 1) * x.std(ddof=1) / np.sqrt(x.size)
            verdict = "-"
            if label != "baseline":
                p = stats.ttest_ind(x, base, equal_var=False).pvalue
                verdict = ("better" if x.mean() > base.mean() else "worse") if p < 0.05 else f"no difference (p={p:.2f})"
            print(f"| {label} | {x.mean():.4g} ± {half:.2g} | {np.median(x):.4g} | {verdict} |")


if __name__ == "__main__":
    main(sys.argv[1:])
