"""Which way does the score fall at a final Dart1 plan, and could trials tell?

Run ``python benchmarks/valley_gradient.py OUT [--label fast:reinforce] [--trials 20000]`` on a ``peers.py --tasks
Dart1-v0 --final-episodes N`` output directory: it takes that configuration's worst, median and best final plans.

At each plan, N trials with the fast entry's exploration (0.01 rad per knot) give the gradient of the expected
score, REINFORCE's sum of (score - mean score) z / N per exploration std, and its standard error, in the valley
basis of ``valley_exploration.py``: one sharp axis along the gradient of the noise-free miss, along which a step
moves the mean miss (the bias), and eight flat axes across it, along which only the miss's spread changes. The
table gives the sharp component in standard errors, the flat part's chi-square against zero (8 degrees of freedom)
and what a batch of 12 trials would see: the sharp component, and the flat part's norm once its chi-square's
expected noise is taken off, at sqrt(N / 12) times the error.

It also measures how much of the signed miss the sensors explain: R^2 of a least-squares fit on the exploration z,
on z and the sensor encoding s, and on z, s and their products (the model in which the sensors could show how the
spread changes with the plan).
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

import numpy as np
from scipy import stats

sys.path.insert(0, str(Path(__file__).resolve().parent))
from valley_exploration import miss_gradient, valley_basis

from sb3_rsm.zoo import zoo_entry

EXPLORATION = float(zoo_entry("reinforce", "Dart1-v0", "fast")["exploration_std"])  # rad, 0.01
BATCH = 12
TRIAL_SEED = 40_000_000  # the trials' episodes, disjoint from every score's


def trials(plan: np.ndarray, n: int, seed: int = TRIAL_SEED) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """n Dart1 trials of plan + EXPLORATION z: z (n, 9), the scores (n,), the signed misses (n,), the sensors."""
    import gymnasium as gym

    import envs  # noqa: F401  (registers the tasks)

    env = gym.make("Dart1-v0")
    env.reset(seed=seed)
    z = np.random.default_rng(seed).standard_normal((n, plan.size))
    scores, miss, sensors = np.empty(n), np.empty(n), []
    for i in range(n):
        _, scores[i], _, _, info = env.step((plan + EXPLORATION * z[i]).astype(np.float32))
        miss[i] = info["miss"]
        sensors.append(info["sensors"])
        env.reset()
    return z, scores, miss, np.array(sensors)


def r_squared(features: np.ndarray, y: np.ndarray) -> float:
    x = np.column_stack([np.ones(len(y)), features])
    coef, *_ = np.linalg.lstsq(x, y, rcond=None)
    return float(1 - np.var(y - x @ coef) / np.var(y))


def measure(plan: np.ndarray, n: int) -> dict[str, float]:
    z, scores, miss, sensors = trials(plan, n)
    terms = (scores - scores.mean())[:, None] * z  # per-trial REINFORCE terms, per exploration std
    q = valley_basis(miss_gradient(plan))
    g, se = q.T @ terms.mean(axis=0), (terms @ q).std(axis=0, ddof=1) / np.sqrt(n)
    chi2 = float(np.sum((g[1:] / se[1:]) ** 2))
    s = sensors - sensors.mean(axis=0)
    products = (z[:, :, None] * s[:, None, :]).reshape(n, -1)
    return dict(
        score=float(scores.mean()),
        sharp_in_se=float(g[0] / se[0]),
        flat_chi2=chi2,
        flat_p=float(stats.chi2.sf(chi2, q.shape[1] - 1)),
        batch_sharp_in_se=float(g[0] / se[0] / np.sqrt(n / BATCH)),
        batch_flat_in_se=float(np.sqrt(max(chi2 - (q.shape[1] - 1), 0.0) / (n / BATCH))),  # the signal's share
        r2_z=r_squared(z, miss),
        r2_zs=r_squared(np.hstack([z, s]), miss),
        r2_zs_products=r_squared(np.hstack([z, s, products]), miss),
    )


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("out", type=Path, help="a peers.py --out directory with Dart1-v0 runs")
    parser.add_argument("--label", default="fast:reinforce")
    parser.add_argument("--trials", type=int, default=20_000)
    args = parser.parse_args(argv)
    raw = json.loads((args.out / "peers_raw.json").read_text())
    runs = sorted(
        (r for r in raw if r["task"] == "Dart1-v0" and r["label"] == args.label and r.get("final_theta") is not None),
        key=lambda r: r["final"],
    )
    if not runs:
        raise SystemExit(f"no Dart1-v0 run labelled {args.label!r} with a final plan in {args.out}")
    print(f"{args.label}, {args.trials} trials per plan at exploration {EXPLORATION} rad\n")
    print(
        "| plan | fresh-episode score | sharp component, SEs | flat part: chi^2 (8 dof), p | a batch of 12: sharp, "
        "flat (SEs) | R^2 of the miss on z / z + s / z + s + z s |"
    )
    print("|---|---|---|---|---|---|")
    for name, r in (("worst", runs[0]), ("median", runs[len(runs) // 2]), ("best", runs[-1])):
        m = measure(np.asarray(r["final_theta"], dtype=np.float64), args.trials)
        print(
            f"| {name} (seed {r['seed']}) | {r['final']:.5f} | {m['sharp_in_se']:+.1f} | {m['flat_chi2']:.1f}, "
            f"{m['flat_p']:.2g} | {m['batch_sharp_in_se']:+.2f}, {m['batch_flat_in_se']:.2f} | "
            f"{m['r2_z']:.2f} / {m['r2_zs']:.2f} / {m['r2_zs_products']:.2f} |"
        )


if __name__ == "__main__":
    main()
