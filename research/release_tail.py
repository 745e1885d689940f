"""Where does a final Dart2 plan's expected score come from? Its share by release time.

Run ``python -m research.release_tail OUT [OUT ...] [--label fast:natural_pg] [--plans 5] [--episodes 10000]`` on
``python -m benchmarks.peers --tasks Dart2-v0 --final-episodes N`` output directories.

Dart2 releases the dart at 0.2 s plus N(0, 0.01^2) s (truncated at 4 standard deviations), and the agent only
senses the offset. The script throws each of ``--plans`` final plans (evenly spread over the ranked final scores)
``--episodes`` times without exploration, on a block of seeds no other benchmark uses, and splits the mean score by
the standardised release offset r = (t_release - 0.2 s) / 0.01 s. The first row gives each bin's probability and
how many of a run's trials fall in it; then per plan the share of its mean score that each bin contributes. When
rare bins carry much of the mean, a run sees few trials of what decides its score, and a short evaluation (the
learning curves' 20 episodes) sees fewer still.
"""

from __future__ import annotations

import argparse
import itertools
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

import numpy as np

from envs.dart.arm import NOMINAL_RELEASE_TIME, RELEASE_TIME_STD
from research.smoothed_scores import spread_plans
from research.valley_gradient import labelled_runs

TAIL_SEED = 7_000_000  # the episodes' block, disjoint from every score's and trial's
EDGES = (-np.inf, -3.0, -2.0, -1.0, 1.0, 2.0, 3.0, np.inf)


def offsets_and_scores(plan: np.ndarray, episodes: int, task: str = "Dart2-v0") -> tuple[np.ndarray, np.ndarray]:
    """The standardised release offsets and the scores of ``episodes`` throws of ``plan``."""
    import gymnasium as gym

    import envs  # noqa: F401  (registers the tasks)

    env = gym.make(task)
    offsets, scores = np.empty(episodes), np.empty(episodes)
    for i in range(episodes):
        env.reset(seed=TAIL_SEED + i)
        _, scores[i], _, _, info = env.step(plan.astype(np.float32))
        offsets[i] = (info["release_time"] - NOMINAL_RELEASE_TIME) / RELEASE_TIME_STD
    env.close()
    return offsets, scores


def shares(offsets: np.ndarray, scores: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Per bin of :data:`EDGES`: its frequency, and its share of the mean score (the shares sum to 1)."""
    bins = np.digitize(offsets, EDGES[1:-1])
    frequency = np.bincount(bins, minlength=len(EDGES) - 1) / len(offsets)
    part = np.bincount(bins, weights=scores, minlength=len(EDGES) - 1) / len(offsets)
    return frequency, part / scores.mean()


def table(picked: list[dict], results: list[tuple[np.ndarray, np.ndarray]], budget: int) -> str:
    labels = [f"[{lo:g}, {hi:g})" for lo, hi in itertools.pairwise(EDGES)]
    frequency = np.mean([shares(*r)[0] for r in results], axis=0)
    lines = [
        "| plan | recorded final | mean here | " + " | ".join(f"r in {b}" for b in labels) + " |",
        "|---" * (len(labels) + 3) + "|",
        f"| probability (trials of {budget}) | | | " + " | ".join(f"{p:.3f} ({p * budget:.0f})" for p in frequency) + " |",
    ]
    for r, (offsets, scores) in zip(picked, results, strict=True):
        share = shares(offsets, scores)[1]
        lines.append(
            f"| seed {r['seed']} | {r['final']:.4f} | {scores.mean():.4f} | "
            + " | ".join(f"{100 * s + 0.0:.0f} %" for s in share)  # + 0.0: no "-0 %"
            + " |"
        )
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("out", nargs="+", type=Path, help="python -m benchmarks.peers --out directories with Dart2-v0 runs")
    parser.add_argument("--label", default="fast:natural_pg")
    parser.add_argument("--plans", type=int, default=5)
    parser.add_argument("--episodes", type=int, default=10_000)
    parser.add_argument("--budget", type=int, default=360, help="a run's trials, for the expected counts per bin")
    parser.add_argument("--workers", type=int, default=2)
    args = parser.parse_args(argv)
    runs = labelled_runs(args.out, "Dart2-v0", args.label)
    if not runs:
        raise SystemExit(f"no Dart2-v0 run labelled {args.label!r} with a final plan in {args.out}")
    picked = spread_plans(runs, args.plans)
    plans = [np.asarray(r["final_theta"], dtype=np.float64) for r in picked]
    with ProcessPoolExecutor(args.workers) as pool:
        results = list(pool.map(offsets_and_scores, plans, [args.episodes] * len(plans)))
    print(f"Dart2-v0 {args.label}: {len(picked)} of {len(runs)} final plans, {args.episodes} throws each\n")
    print(table(picked, results, args.budget))


if __name__ == "__main__":
    main()
