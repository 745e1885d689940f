"""Checks behind the numbers in :class:`~envs.quadruped.env.QuadrupedEnv`'s docstring.

* :func:`hill_climb`: finite-difference hill climbing from a gait, showing that faster gaits lie nearby
  (how :data:`~envs.quadruped.gait.FAST_ACTION` was found).
* :func:`exploration_spread` / :func:`noise_spread`: how much exploration noise and the Quadruped2/3 noise
  perturb the score around a policy, for the calibration table.

Run ``python -m envs.quadruped.calibration`` to print the table (about a minute on one core).
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from envs.quadruped.env import EXPLORATION_STD, QuadrupedEnv

__all__ = ["ClimbResult", "calibration_table", "exploration_spread", "hill_climb", "noise_spread", "trial_scores"]


def trial_scores(env: QuadrupedEnv, actions: np.ndarray, seeds: np.ndarray | None = None) -> np.ndarray:
    """The score of one trial per action (each trial reset with its seed), holding the action fixed all trial.

    :param env: a quadruped environment (any variant).
    :param actions: ``(n, 24)`` gait parameters.
    :param seeds: ``(n,)`` reset seeds (default ``0 .. n-1``).
    :return: ``(n,)`` scores (m).
    """
    actions = np.atleast_2d(actions)
    seeds = np.arange(len(actions)) if seeds is None else np.asarray(seeds)
    scores = np.empty(len(actions))
    for i, (action, seed) in enumerate(zip(actions, seeds, strict=True)):
        env.reset(seed=int(seed))
        done = False
        while not done:
            _, _, terminated, truncated, info = env.step(action)
            done = terminated or truncated
        scores[i] = info["score"]
    return scores


class ClimbResult(NamedTuple):
    """Policies and noise-free scores along a hill climb (``policies[0]`` is the start)."""

    policies: np.ndarray
    scores: np.ndarray


def hill_climb(
    start: np.ndarray, n_iter: int = 20, n_pairs: int = 24, sigma: float = 0.05, step: float = 0.1, seed: int = 0
) -> ClimbResult:
    """Antithetic finite-difference hill climbing on ``Quadruped0``.

    Each iteration scores ``pi +- sigma eps`` for ``n_pairs`` Gaussian directions, estimates the gradient by
    ``sum (f+ - f-) eps`` and moves ``step`` (rad, Euclidean) along it.

    :param start: the starting gait parameters.
    :param n_iter: iterations.
    :param n_pairs: antithetic pairs per iteration.
    :param sigma: perturbation size (rad).
    :param step: step length (rad).
    :param seed: seed of the directions.
    """
    env = QuadrupedEnv(variant=0, record_streams=False)
    rng = np.random.default_rng(seed)
    pi = np.asarray(start, dtype=np.float64).copy()
    policies, scores = [pi.copy()], [trial_scores(env, pi)[0]]
    for _ in range(n_iter):
        eps = rng.standard_normal((n_pairs, pi.size))
        f = trial_scores(env, np.concatenate([pi + sigma * eps, pi - sigma * eps]))
        grad = (f[:n_pairs] - f[n_pairs:]) @ eps
        pi = pi + step * grad / max(np.linalg.norm(grad), 1e-12)
        policies.append(pi.copy())
        scores.append(trial_scores(env, pi)[0])
    env.close()
    return ClimbResult(np.array(policies), np.array(scores))


def exploration_spread(policy: np.ndarray, sigma_e: float = EXPLORATION_STD, n: int = 200, seed: int = 0) -> float:
    """Standard deviation of noise-free (``Quadruped0``) scores of actions drawn from ``N(policy, sigma_e^2 I)``."""
    env = QuadrupedEnv(variant=0, record_streams=False)
    rng = np.random.default_rng(seed)
    actions = policy + sigma_e * rng.standard_normal((n, len(policy)))
    spread = float(trial_scores(env, actions).std())
    env.close()
    return spread


def noise_spread(policy: np.ndarray, n: int = 200, seed: int = 0, noise_scale: float = 1.0) -> tuple[float, float]:
    """Mean and standard deviation of ``Quadruped2`` scores of the fixed ``policy`` (environment noise only)."""
    env = QuadrupedEnv(variant=2, noise_scale=noise_scale, record_streams=False)
    scores = trial_scores(env, np.tile(policy, (n, 1)), seed + np.arange(n))
    env.close()
    return float(scores.mean()), float(scores.std())


def calibration_table(policies: dict[str, np.ndarray], sigma_e: float = EXPLORATION_STD, n: int = 200) -> str:
    """The calibration table of the environment's docstring, as Markdown."""
    env = QuadrupedEnv(variant=0, record_streams=False)
    lines = [
        f"| policy | noise-free score | std, exploration sigma_e = {sigma_e:g} | Quadruped2 mean | Quadruped2 std |",
        "|---|---|---|---|---|",
    ]
    for name, policy in policies.items():
        f0 = trial_scores(env, policy)[0]
        mean, std = noise_spread(policy, n)
        lines.append(f"| {name} | {f0:.2f} | {exploration_spread(policy, sigma_e, n):.3f} | {mean:.2f} | {std:.3f} |")
    env.close()
    return "\n".join(lines)


if __name__ == "__main__":
    from envs.quadruped.gait import FAST_ACTION, default_action

    d = default_action()
    print(calibration_table({"default": d, "halfway to FAST_ACTION": 0.5 * (d + FAST_ACTION), "FAST_ACTION": FAST_ACTION}))
