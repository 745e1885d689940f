"""How well a sensor encoding explains the noise (Lawrence 2009, section 5.3): R^2 statistics with standard errors.

A good encoding explains the score perturbations the environment's noise causes and is uncorrelated with the
exploration. :func:`collect_trials` runs many trials of one policy through :class:`BatchedRolloutVecEnv` (cheap: one
batched rollout per step for the whole batch); :func:`encoding_report` then measures

* ``score``: R^2 of a linear least-squares fit (with intercept) of the trial's score on ``info["sensors"]`` at the
  fixed policy (environment noise only),
* ``outcome``: the same for the task's natural outcome (the dart's miss, the quadruped's distance),
* ``chance``: the largest R^2, over the features, of one feature regressed on the exploration eligibilities
  ``Psi = (a - pi) / sigma^2`` of trials that explore (chance level: about ``d / N`` for ``d`` eligibility columns),

each with a bootstrap standard error over the trials.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any, NamedTuple

import gymnasium as gym
import numpy as np

from envs._mujoco.batched_vec_env import BatchedRolloutVecEnv

__all__ = ["Estimate", "Trials", "collect_trials", "encoding_report", "max_feature_r2", "r_squared"]


class Trials(NamedTuple):
    """Per-trial results of :func:`collect_trials` (``N`` trials)."""

    score: np.ndarray
    """``(N,)`` trial scores."""
    outcome: np.ndarray
    """``(N,)`` the natural outcome read from the terminal info."""
    sensors: np.ndarray
    """``(N, d_s)`` the terminal ``info["sensors"]``."""
    psi: np.ndarray
    """``(N, T * d)`` the eligibilities of every decision, stacked (zeros without exploration)."""
    infos: list[dict[str, Any]]
    """Terminal infos (only when ``keep_infos``; else empty)."""


class Estimate(NamedTuple):
    """A statistic and its bootstrap standard error."""

    value: float
    se: float

    def __str__(self) -> str:
        return f"{self.value:.3f} +- {self.se:.3f}"


def collect_trials(
    make_env: Callable[[], gym.Env],
    policy: np.ndarray,
    n_trials: int,
    exploration_std: float = 0.0,
    seed: int = 0,
    n_envs: int = 100,
    outcome_key: str = "score",
    keep_infos: bool = False,
) -> Trials:
    """Trials of ``policy`` with actions ``N(policy, exploration_std^2 I)``, a fresh draw at every decision.

    :param make_env: builds one environment (a ``SegmentMujocoEnv``).
    :param policy: the mean action.
    :param n_trials: number of trials (rounded up to a multiple of ``n_envs``).
    :param exploration_std: per-parameter exploration standard deviation (0: the fixed action).
    :param seed: seeds the environments (``seed + i``) and the exploration (``seed + 10**6``).
    :param n_envs: sub-environments stepped together.
    :param outcome_key: the terminal ``info`` entry that holds the natural outcome.
    :param keep_infos: keep the terminal infos (raw streams) for other encodings.
    """
    policy = np.asarray(policy, dtype=np.float64)
    n_envs = max(1, min(n_envs, n_trials))
    vec = BatchedRolloutVecEnv([make_env] * n_envs)
    vec.seed(seed)
    vec.reset()
    n_decisions = int(getattr(vec.tasks[0], "n_decisions", 1))
    rng = np.random.default_rng(seed + 10**6)
    rounds = -(-n_trials // n_envs)
    score, outcome, sensors, psi, infos = [], [], [], [], []
    for _ in range(rounds):
        eps = exploration_std * rng.standard_normal((n_decisions, n_envs, policy.size))
        for t in range(n_decisions):
            _, _, dones, step_infos = vec.step(policy + eps[t])
        if not dones.all():
            raise RuntimeError(f"trials did not end after {n_decisions} decisions")
        for info in step_infos:
            score.append(info["score"])
            outcome.append(info[outcome_key])
            sensors.append(info["sensors"])
            if keep_infos:
                infos.append(info)
        scale = exploration_std**2 if exploration_std > 0 else 1.0
        psi.append(np.swapaxes(eps, 0, 1).reshape(n_envs, -1) / scale)
    vec.close()
    return Trials(np.array(score), np.array(outcome), np.array(sensors), np.concatenate(psi), infos)


def r_squared(y: np.ndarray, x: np.ndarray) -> float:
    """R^2 of the least-squares fit of ``y`` on ``[1, x]``."""
    design = np.column_stack([np.ones(len(y)), x])
    coef = np.linalg.lstsq(design, y, rcond=None)[0]
    residual = y - design @ coef
    return float(1.0 - residual.var() / y.var())


def max_feature_r2(sensors: np.ndarray, psi: np.ndarray) -> float:
    """The largest R^2 of one sensor feature regressed on the eligibilities (one fit for all features)."""
    design = np.column_stack([np.ones(len(psi)), psi])
    coef = np.linalg.lstsq(design, sensors, rcond=None)[0]
    residual = sensors - design @ coef
    spread = sensors.var(axis=0)
    r2 = np.where(spread > 0, 1.0 - residual.var(axis=0) / np.where(spread > 0, spread, 1.0), 0.0)
    return float(r2.max())


def bootstrap(statistic: Callable[[np.ndarray], float], n: int, n_boot: int = 200, seed: int = 0) -> Estimate:
    """``statistic(arange(n))`` and the standard deviation of ``statistic`` over resampled index sets."""
    rng = np.random.default_rng(seed)
    value = statistic(np.arange(n))
    replicas = [statistic(rng.integers(0, n, n)) for _ in range(n_boot)]
    return Estimate(value, float(np.std(replicas, ddof=1)))


def encoding_report(fixed: Trials, exploring: Trials, n_boot: int = 200) -> dict[str, Estimate]:
    """``score``, ``outcome`` (R^2 on the sensors at the fixed policy) and ``chance`` (see the module docstring)."""
    s, e = fixed.sensors, exploring.sensors
    return {
        "score": bootstrap(lambda i: r_squared(fixed.score[i], s[i]), len(s), n_boot),
        "outcome": bootstrap(lambda i: r_squared(fixed.outcome[i], s[i]), len(s), n_boot),
        "chance": bootstrap(lambda i: max_feature_r2(e[i], exploring.psi[i]), len(e), n_boot),
    }
