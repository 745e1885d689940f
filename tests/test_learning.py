"""End-to-end learning: the thesis's cannon protocol, a multi-decision toy and a standard MuJoCo task.

Tolerances come from seeded sweeps (recorded next to each test) with a margin; every
run is deterministic, so a failure means the behaviour changed, not bad luck.
"""

from __future__ import annotations

import functools

import numpy as np
import pytest
from stable_baselines3.common.callbacks import BaseCallback
from stable_baselines3.common.env_util import make_vec_env
from stable_baselines3.common.evaluation import evaluate_policy
from stable_baselines3.common.vec_env import DummyVecEnv

import envs  # noqa: F401
from envs.cannon import SIGMA_E, expected_score, optimal_policy, total_noise_cov
from sb3_rsm import REINFORCE, RSM, NaturalPG
from tests.toy_envs import TargetChainEnv

INITIAL_POLICY = [35.0, 90.0]  # misses the 1000 m target by about 220 m
N_TRIALS, N_UPDATES = 5, 30  # the thesis's cannon protocol (section 4.2.1)


class _RecordMeans(BaseCallback):
    """Records theta at the start of every rollout, i.e. after each update."""

    def __init__(self):
        super().__init__()
        self.means: list[np.ndarray] = []

    def _on_rollout_start(self) -> None:
        self.means.append(self.model.policy.mean)

    def _on_step(self) -> bool:
        return True


@functools.lru_cache(maxsize=2)
def _optimum_value(variant: int) -> float:
    """V* of the variant at the thesis's exploration (one optimisation per test process)."""
    return optimal_policy(total_noise_cov(variant, SIGMA_E[variant])).value


def _learning_curve(cls, variant: int, estimator: str, learning_rate, seed: int) -> np.ndarray:
    """Exact V(theta)/V* after each of the 30 hill-climbing steps (>= 1; 1 is optimal)."""
    sigma_e = SIGMA_E[variant]
    cov = total_noise_cov(variant, sigma_e)
    v_star = _optimum_value(variant)
    model = cls("ConstantPolicy", f"Cannon{variant}-v0", estimator=estimator, n_trials=N_TRIALS,
                exploration_std=np.sqrt(np.diag(sigma_e)), learning_rate=learning_rate, step_rule="normalized",
                policy_kwargs=dict(initial_mean=INITIAL_POLICY), seed=seed)  # fmt: skip
    recorder = _RecordMeans()
    model.learn(N_TRIALS * N_UPDATES, callback=recorder)
    means = [*recorder.means[1:], model.policy.mean]
    return np.array([expected_score(theta, cov) for theta in means]) / v_star


# Cannon0: fixed steps of 0.25 exploration stds. Over 40 seeds the median final ratio was
# 1.04 (rsm), 1.05 (natural_rsm), 1.06 (baseline); the start is 31.6.
# natural_baseline needs longer steps (0.5 stds: median 1.10).
@pytest.mark.parametrize(
    ("cls", "estimator", "step"), [(RSM, "rsm", 0.25), (NaturalPG, "natural_rsm", 0.25), (NaturalPG, "natural_baseline", 0.5)]
)
def test_cannon0_reaches_the_exact_optimum(cls, estimator, step):
    final = np.array([_learning_curve(cls, 0, estimator, step, seed)[-1] for seed in range(20)])
    assert np.median(final) < 1.15, final


# Cannon1: exploration is small (Sigma_e = 0.1 Sigma_u), so steps start at 8 stds and decay linearly.
# Over 40 seeds the median final ratio was 1.41 (rsm), 1.59 (natural_rsm), 1.25 (both sensor
# methods, which coincide when n equals the number of regressors); the start is 28.8.
@pytest.mark.parametrize(
    ("cls", "estimator", "tolerance"),
    [(RSM, "rsm", 2.0), (NaturalPG, "natural_rsm", 2.2), (NaturalPG, "natural_sensor", 1.5), (RSM, "rsm_sensor", 1.5)],
)
def test_cannon1_reaches_the_exact_optimum(cls, estimator, tolerance):
    final = np.array([_learning_curve(cls, 1, estimator, lambda p: 8.0 * p, seed)[-1] for seed in range(20)])
    assert np.median(final) < tolerance, final


def test_rsm_beats_the_baseline_estimator_on_cannon0():
    """Paired over seeds: mean log(V/V*) over the 30 steps is lower with the response surface.

    Sweep (60 seeds): baseline 1.79, rsm 1.55, paired difference 0.24 +- 0.016 (SE).
    """
    seeds = range(30)
    baseline = np.array([np.log(_learning_curve(REINFORCE, 0, "baseline", 0.25, s)).mean() for s in seeds])
    rsm = np.array([np.log(_learning_curve(RSM, 0, "rsm", 0.25, s)).mean() for s in seeds])
    difference = baseline - rsm
    standard_error = difference.std(ddof=1) / np.sqrt(len(difference))
    assert difference.mean() > 4 * standard_error, (difference.mean(), standard_error)


@pytest.mark.parametrize(("cls", "estimator"), [(RSM, "rsm"), (NaturalPG, "natural_rsm")])
def test_time_variant_estimators_learn_a_multi_decision_task(cls, estimator):
    """Three decisions per trial, each drawn afresh; the best single plan is the mean target [2, 4], 4.47 from the start.

    A seed sweep (0-15) put the final plan at a distance of 0.22 +- 0.14 (rsm) and 0.20 +- 0.12 (natural_rsm) from
    it, at most 0.45: the limits are the mean distance over seeds 0-7 (SE 0.05) below 0.37 and every run below 0.75.
    """
    distances = []
    for seed in range(8):
        env = DummyVecEnv([lambda: TargetChainEnv(n_decisions=3, noise_std=0.5)] * 2)
        model = cls("ConstantPolicy", env, estimator=estimator, n_trials=6, resample="step", exploration_std=0.3,
                    learning_rate=lambda p: 1.0 * p, step_rule="normalized", seed=seed)  # fmt: skip
        model.learn(3 * 6 * 40)
        distances.append(np.linalg.norm(model.policy.mean - [2.0, 4.0]))
    print(f"\n{estimator}: distance to the best plan per seed {np.round(distances, 3)}")
    assert np.mean(distances) < 0.37 and max(distances) < 0.75, distances


def test_linear_policy_improves_swimmer():
    """A standard Gymnasium task with a linear policy over observations, as ARS uses it."""
    env = make_vec_env("Swimmer-v5", n_envs=4, seed=0)
    model = RSM("LinearPolicy", env, n_trials=8, exploration_std=0.1, learning_rate=1.0, seed=0)
    before, _ = evaluate_policy(model, env, n_eval_episodes=4)
    model.learn(1000 * 8 * 10)
    after, _ = evaluate_policy(model, env, n_eval_episodes=4)
    assert after > before + 20, (before, after)
