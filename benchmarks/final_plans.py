"""Where the final dart plans of a ``peers.py`` run lie, and what their scores are made of.

Run ``python benchmarks/final_plans.py OUT [OUT ...]`` on the output directories of ``peers.py --tasks Dart1-v0
--final-episodes N`` (or Dart2-v0): it reads each ``peers_raw.json``.

A dart's score is -E[d^2] = -(E d)^2 - Var d. Each run's final plan is thrown once more without noise (Dart0-v0:
the same arm and board), and its squared noise-free miss stands in for the first term, the bias; the rest of its
fresh-episode score is the noise's share. Per configuration the table gives the means of the score, of the two
shares and of the plan's distance from the initial plan, the noise share's spread over seeds, and the worst runs.
It tells a method that ends off target (bias) from one that ends on target in a part of the valley of good throws
where the noise scatters the dart more.
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
from valley_exploration import noise_free_miss

import envs  # noqa: F401  (registers the tasks)

DART_TASKS = ("Dart1-v0", "Dart2-v0")
INITIAL = np.array([0.32, 0.42, 0.44, 1.8, 1.77, 1.12, 0.58, 0.27, -0.23])  # every dart entry's initial_mean


def decompose(runs: list[dict[str, Any]]) -> dict[str, np.ndarray]:
    """Per run (in order): the fresh-episode score, the squared noise-free miss, the noise share (score + miss^2,
    negative) and the plan's distance from the initial plan (rad)."""
    env = gym.make("Dart0-v0")
    bias = np.array([noise_free_miss(env, np.asarray(r["final_theta"], dtype=np.float64)) ** 2 for r in runs])
    score = np.array([r["final"] for r in runs], dtype=np.float64)
    distance = np.array([np.linalg.norm(np.asarray(r["final_theta"]) - INITIAL) for r in runs])
    return dict(score=score, bias=bias, noise=score + bias, distance=distance)


def dart_runs(raw: list[dict[str, Any]]) -> dict[tuple[str, str], list[dict[str, Any]]]:
    """The finished dart runs scored on fresh episodes, by (task, label); a file without any is an error."""
    groups: dict[tuple[str, str], list[dict[str, Any]]] = {}
    for r in raw:
        if r["task"] in DART_TASKS and r.get("final_episodes") and r.get("final_theta") is not None:
            groups.setdefault((r["task"], r["label"]), []).append(r)
    if not groups:
        raise ValueError(f"no {' / '.join(DART_TASKS)} run with a final plan scored on fresh episodes (--final-episodes)")
    return groups


def table(groups: dict[tuple[str, str], list[dict[str, Any]]]) -> str:
    lines = [
        "| task | configuration | runs | score | noise-free miss^2 | noise share (sd) | distance, rad (range) "
        "| worst three: score = -miss^2 + noise |",
        "|---|---|---|---|---|---|---|---|",
    ]
    for (task, label), runs in sorted(groups.items()):
        p = decompose(sorted(runs, key=lambda r: r["seed"]))
        worst = np.argsort(p["score"])[:3]
        spread = f"{p['noise'].std(ddof=1):.2g}" if len(runs) > 1 else "-"
        shown = "; ".join(f"{p['score'][i]:.3g} = {-p['bias'][i]:.2g} {p['noise'][i]:+.3g}" for i in worst)
        lines.append(
            f"| {task} | {label} | {len(runs)} | {p['score'].mean():.4g} | {-p['bias'].mean():.3g} | "
            f"{p['noise'].mean():.4g} ({spread}) | {p['distance'].mean():.3f} "
            f"({p['distance'].min():.2f}-{p['distance'].max():.2f}) | {shown} |"
        )
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("out", nargs="+", type=Path, help="peers.py --out directories")
    args = parser.parse_args(argv)
    raw = [r for d in args.out for r in json.loads((d / "peers_raw.json").read_text())]
    print(table(dart_runs(raw)))


if __name__ == "__main__":
    main()
