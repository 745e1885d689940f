"""The algorithms on the MuJoCo tasks: learning on Dart0, the sensor estimators on Dart1/2, T = 10 on Quadruped1/3."""

from __future__ import annotations

import numpy as np
import pytest
from stable_baselines3.common.env_util import make_vec_env

import envs  # noqa: F401
from envs._mujoco import BatchedRolloutVecEnv
from envs.dart import DEFAULT_KNOTS, EXPLORATION_STD, DartEnv
from envs.quadruped import QuadrupedEnv
from envs.quadruped.env import EXPLORATION_STD as QUADRUPED_STD
from envs.quadruped.gait import default_action
from sb3_rsm import RSM, NaturalPG


def _noise_free_miss(knots: np.ndarray) -> float:
    env = DartEnv(0)
    env.reset(seed=0)
    _, _, _, _, info = env.step(knots)
    return abs(info["miss"])


def test_rsm_improves_dart0_markedly_within_a_short_budget():
    """The thesis budget (12 trials x 30 steps) with the zoo config's step rule: the miss shrinks tenfold."""
    venv = make_vec_env("Dart0-v0", n_envs=12, seed=0, vec_env_cls=BatchedRolloutVecEnv)
    model = RSM("ConstantPolicy", venv, n_trials=12, exploration_std=EXPLORATION_STD, learning_rate=lambda p: 1.0 * p,
                policy_kwargs=dict(initial_mean=DEFAULT_KNOTS), seed=0)  # fmt: skip
    model.learn(12 * 30)
    before, after = _noise_free_miss(DEFAULT_KNOTS), _noise_free_miss(model.policy.mean)
    print(f"\nDart0, RSM, 30 steps of 12 trials: miss {100 * before:.1f} cm -> {100 * after:.2f} cm")
    assert before > 0.2 and after < 0.1 * before
    venv.close()


@pytest.mark.parametrize("env_id", ["Dart1-v0", "Dart2-v0"])
@pytest.mark.parametrize(
    ("cls", "kwargs"),
    [(RSM, dict(estimator="rsm_sensor", sensor_penalty=1.0)),
     (NaturalPG, dict(estimator="natural_sensor", sensor_ridge=1e-9, sensor_penalty=3e-5))],
)  # fmt: skip
def test_sensor_estimators_run_on_the_noisy_darts(env_id, cls, kwargs):
    venv = make_vec_env(env_id, n_envs=12, seed=1, vec_env_cls=BatchedRolloutVecEnv)
    model = cls("ConstantPolicy", venv, n_trials=12, exploration_std=EXPLORATION_STD, learning_rate=0.5,
                policy_kwargs=dict(initial_mean=DEFAULT_KNOTS), seed=0, **kwargs)  # fmt: skip
    assert model.sensor_dim == venv.get_attr("sensor_dim")[0] > 0
    model.learn(12 * 3)
    _, _, sensors = model.trial_buffer.arrays()
    assert sensors.shape == (12, model.sensor_dim) and np.all(np.isfinite(sensors))
    assert np.all(np.isfinite(model.policy.mean)) and not np.allclose(model.policy.mean, DEFAULT_KNOTS)
    venv.close()


@pytest.mark.parametrize("variant", [1, 3])
@pytest.mark.parametrize(("cls", "estimator"), [(RSM, "rsm"), (NaturalPG, "natural_rsm")])
def test_time_variant_estimators_run_on_the_multi_decision_quadrupeds(variant, cls, estimator):
    venv = make_vec_env(QuadrupedEnv, n_envs=4, seed=0, env_kwargs={"variant": variant, "record_streams": False},
                        vec_env_cls=BatchedRolloutVecEnv)  # fmt: skip
    model = cls("ConstantPolicy", venv, estimator=estimator, n_trials=4, resample="step", exploration_std=QUADRUPED_STD,
                learning_rate=5.0, policy_kwargs=dict(initial_mean=default_action()), seed=0)  # fmt: skip
    model.learn(4 * 10 * 2)
    psi, rewards, _ = model.trial_buffer.arrays()
    assert psi.shape == (4, 10, 24) and rewards.shape == (4, 10)  # T = 10 decisions, each with its own draw
    assert np.all(np.linalg.norm(psi, axis=2) > 0)
    assert model.num_timesteps == 80 and np.all(np.isfinite(model.policy.mean))
    assert not np.allclose(model.policy.mean, default_action())
    venv.close()
