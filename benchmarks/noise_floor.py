"""Is a fast entry held back by its budget or by a noise floor? Its final policy after 1, 2, ... K budgets.

Run ``python benchmarks/noise_floor.py --task Dart1-v0 --algo reinforce --seeds 100 104 --budgets 8``.

Each run trains the ``zoo_configs/fast/`` entry for its ``n_timesteps``, scores the policy mean on fresh episodes
(``peers.py``'s ``--final-episodes`` seeds), and goes on learning (``reset_num_timesteps=False``) for another budget,
K times. After the first budget it also scores the mean of the last 3, 5 and 10 iterates (Polyak-Ruppert averaging),
which would help if the final iterate jittered about a point it had reached. Overrides of the entry go in ``--set``
as JSON, e.g. ``--set '{"step_rule": "normalized", "learning_rate": 1.0, "step_rule_kwargs": null}'``.
"""

from __future__ import annotations

import argparse
import json
import sys
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path
from typing import Any

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
from peers import FINAL_SEED, Evaluator, _snapshot_callback

AVERAGED = (3, 5, 10)


def run(task: str, algo: str, seed: int, budgets: int, episodes: int, overrides: dict[str, Any]) -> dict[str, Any]:
    import torch as th

    from sb3_rsm.zoo import model_from_config

    th.set_num_threads(1)
    snaps: list[tuple[int, np.ndarray]] = []  # (steps so far, policy mean) at each rollout's start, as in peers.py
    iterates = _snapshot_callback(snaps, lambda m: m.policy.mean, lambda m: m.num_timesteps)
    model, n_timesteps = model_from_config(algo, task, "fast", seed=seed, verbose=0, **overrides)
    evaluate = Evaluator(task)
    start = model.policy.mean
    finals, averaged = [], {}
    for k in range(budgets):
        model.learn(n_timesteps, callback=iterates, reset_num_timesteps=k == 0)
        finals.append(evaluate(model.policy.mean, episodes, FINAL_SEED))
        if k == 0:
            means = [theta for _, theta in snaps[1:]] + [model.policy.mean]  # the iterates after each update
            averaged = {m: evaluate(np.mean(means[-m:], axis=0), episodes, FINAL_SEED) for m in AVERAGED}
    distance = float(np.linalg.norm((model.policy.mean - start) / model.policy.exploration_std))
    model.env.close()
    return dict(seed=seed, finals=finals, averaged=averaged, distance=distance)


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--task", default="Dart1-v0")
    parser.add_argument("--algo", default="reinforce")
    parser.add_argument("--seeds", nargs=2, type=int, default=[100, 104], metavar=("FIRST", "STOP"))
    parser.add_argument("--budgets", type=int, default=8, help="K: how many budgets each run learns for")
    parser.add_argument("--episodes", type=int, default=200, help="fresh episodes per score")
    parser.add_argument("--set", default="{}", help="JSON overrides of the fast entry")
    parser.add_argument("--workers", type=int, default=2)
    args = parser.parse_args(argv)
    seeds = range(*args.seeds)
    overrides = json.loads(args.set)
    jobs = [(args.task, args.algo, s, args.budgets, args.episodes, overrides) for s in seeds]
    with ProcessPoolExecutor(args.workers) as pool:
        rows = list(pool.map(run, *zip(*jobs, strict=True)))
    print(f"{args.task}, fast {args.algo} {overrides or ''}: final policy mean after 1..{args.budgets} budgets")
    print("| seed | " + " | ".join(f"x{k + 1}" for k in range(args.budgets)) + " | distance (stds) |")
    print("|---" * (args.budgets + 2) + "|")
    for r in rows:
        print(f"| {r['seed']} | " + " | ".join(f"{f:.5g}" for f in r["finals"]) + f" | {r['distance']:.1f} |")
    first = np.array([r["finals"][0] for r in rows])
    print(f"\nafter one budget: last iterate {first.mean():.5g}", end="")
    for m in AVERAGED:
        print(f"; mean of the last {m} {np.mean([r['averaged'][m] for r in rows]):.5g}", end="")
    print()


if __name__ == "__main__":
    main()
