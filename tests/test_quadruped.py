"""QuadrupedEnv (thesis 3.3): API checks, gait, determinism, noise, divergence, batching, rendering."""

import os

os.environ.setdefault("MUJOCO_GL", "egl")  # before mujoco is imported: offscreen rendering

import warnings

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env as gym_check_env
from stable_baselines3.common.env_checker import check_env as sb3_check_env
from stable_baselines3.common.env_util import make_vec_env
from stable_baselines3.common.vec_env import DummyVecEnv

import envs  # noqa: F401  (registers the ids)
from envs._mujoco.batched_vec_env import BatchedRolloutVecEnv
from envs.quadruped import QuadrupedEnv
from envs.quadruped.calibration import hill_climb, trial_scores
from envs.quadruped.gait import FAST_ACTION, GAIT_PERIOD, default_action, desired_angles, joint_coefficients
from envs.quadruped.model import JOINT_NAMES, thesis_state

IDS = [f"Quadruped{v}-v0" for v in range(4)]


def run_trial(env, action, seed):
    """Reset with ``seed`` and step ``action`` to the end; return rewards and the infos."""
    env.reset(seed=seed)
    rewards, infos, done = [], [], False
    while not done:
        _, reward, terminated, truncated, info = env.step(action)
        rewards.append(reward)
        infos.append(info)
        done = terminated or truncated
    return np.array(rewards), infos


@pytest.mark.parametrize("env_id", IDS)
def test_check_env(env_id):
    env = gym.make(env_id)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # unnormalised Box bounds: the action is the thesis's raw coefficients
        gym_check_env(env.unwrapped, skip_render_check=True)
        sb3_check_env(env.unwrapped, warn=False)
    env.close()


@pytest.mark.parametrize("variant", range(4))
def test_spaces_steps_and_score(variant):
    env = QuadrupedEnv(variant)
    obs, info = env.reset(seed=0)
    assert obs.shape == ((33,) if variant >= 2 else (45,)) and obs.dtype == np.float32
    assert env.action_space.shape == (24,)
    assert env.sensor_dim == (8 if variant >= 2 else 0) and info["sensors"].shape == (env.sensor_dim,)
    rewards, infos = run_trial(env, env.default_action, seed=0)
    assert len(rewards) == (10 if variant in (1, 3) else 1)
    assert "score" in infos[-1] and all("score" not in i for i in infos[:-1])
    assert infos[-1]["score"] == pytest.approx(rewards.sum())
    for i in infos:
        assert i["sensors"].dtype == np.float64 and i["sensors"].shape == (env.sensor_dim,)
        assert not i["diverged"] and np.isfinite(i["sensors"]).all()
    t = env.segment_steps
    assert infos[0]["joint_pos"].shape == (t + 1, 16) and infos[0]["foot_force"].shape == (t, 4)
    assert infos[0]["torque_cmd"].shape == (t, 16) and infos[0]["qpos"].shape == (t + 1, 23)
    env.close()


def test_thesis_state_is_45_dimensional():
    env = QuadrupedEnv(0)
    obs, _ = env.reset(seed=0)
    s = env.initial_state
    state = thesis_state(s[env.layout.time], s[env.layout.qpos], s[env.layout.qvel])
    assert state.shape == (45,)
    np.testing.assert_allclose(obs, state, rtol=1e-6, atol=1e-6)
    assert abs(state[3:6]).max() < 0.05  # starts nearly level, facing +x
    assert len(JOINT_NAMES) == 16


def test_gait_mirrors_right_side_half_a_period_later():
    rng = np.random.default_rng(0)
    action = rng.uniform(-0.5, 0.5, 24)
    t = np.linspace(0.0, 1.0, 50)
    big = np.full(16, 10.0)  # no clipping
    q = desired_angles(action, t, -big, big)
    q_later = desired_angles(action, t + GAIT_PERIOD / 2, -big, big)
    for left, right in ((slice(0, 4), slice(4, 8)), (slice(8, 12), slice(12, 16))):
        np.testing.assert_allclose(q[:, right], q_later[:, left], atol=1e-12)
    assert joint_coefficients(action).shape == (3, 16)


def test_default_walks_slowly_and_a_nearby_gait_is_faster():
    env = QuadrupedEnv(0, record_streams=False)
    default_score, fast_score = trial_scores(env, np.stack([default_action(), FAST_ACTION]))
    print(f"default {default_score:.3f} m ({default_score / 3:.3f} m/s), FAST_ACTION {fast_score:.3f} m")
    assert 0.3 < default_score < 0.8
    assert fast_score > 6 * default_score
    # A short finite-difference climb from the default already finds faster gaits.
    climb = hill_climb(default_action(), n_iter=3, n_pairs=8)
    print("hill climb scores", np.round(climb.scores, 3))
    assert climb.scores[-1] > 1.5 * climb.scores[0]


def test_single_and_multi_decision_agree_for_a_constant_action():
    scores = [run_trial(QuadrupedEnv(v), default_action(), seed=3)[1][-1]["score"] for v in (0, 1)]
    assert scores[0] == pytest.approx(scores[1], abs=1e-6)


@pytest.mark.parametrize("variant", [1, 3])
def test_determinism(variant):
    rng = np.random.default_rng(1)
    actions = default_action() + 0.05 * rng.standard_normal((10, 24))
    runs = []
    for _ in range(2):
        env = QuadrupedEnv(variant)
        obs0, _ = env.reset(seed=7)
        out = [obs0]
        for a in actions:
            obs, reward, _, _, info = env.step(a)
            out += [obs, np.array([reward]), info["sensors"], info["joint_pos"]]
        runs.append(out)
    for a, b in zip(*runs, strict=True):
        np.testing.assert_array_equal(a, b)


def test_noise_belongs_to_the_noisy_variants():
    a = default_action()
    q0 = [run_trial(QuadrupedEnv(0), a, seed)[1][-1]["score"] for seed in (0, 1)]
    q2 = [run_trial(QuadrupedEnv(2), a, seed)[1][-1]["score"] for seed in (0, 1)]
    silent = run_trial(QuadrupedEnv(2, noise_scale=0.0), a, 0)[1][-1]["score"]
    assert q0[0] == q0[1]
    assert q2[0] != q2[1]
    assert silent == pytest.approx(q0[0], abs=1e-9)
    # Quadruped2/3 sense no absolute torso pose: the observation is joints and time only.
    obs, _ = QuadrupedEnv(2).reset(seed=0)
    assert obs.shape == (33,)


def test_streams_carry_the_actuator_noise_of_each_segment():
    """Quadruped3's ten segments record consecutive slices of the same noise paths a Quadruped2 trial with the same
    seed records whole; the noise-free variants record none."""
    a = default_action()
    whole = run_trial(QuadrupedEnv(2), a, 3)[1][-1]
    segments = run_trial(QuadrupedEnv(3), a, 3)[1]
    assert len(segments) == 10
    for key in ("zeta", "xi"):
        stacked = np.concatenate([info[key] for info in segments])
        assert stacked.shape == whole[key].shape == (len(whole["q_des"]), len(JOINT_NAMES))
        np.testing.assert_array_equal(stacked, whole[key])
        assert np.all(np.std(stacked, axis=0) > 0)
    assert "zeta" not in run_trial(QuadrupedEnv(0), a, 3)[1][-1]


@pytest.mark.parametrize("scale", [1.0, 1e3, 1e8])
def test_extreme_actions_stay_finite(scale):
    env = QuadrupedEnv(3)
    rng = np.random.default_rng(2)
    env.reset(seed=0)
    for _ in range(env.n_decisions):
        obs, reward, _, _, info = env.step(scale * rng.standard_normal(24))
        assert np.isfinite(obs).all() and np.isfinite(reward) and np.isfinite(info["sensors"]).all()
        assert not info["diverged"]
    assert np.isfinite(info["score"])


@pytest.mark.parametrize("bad", [np.nan, np.inf, -np.inf])
def test_non_finite_action_raises(bad):
    env = QuadrupedEnv(0)
    env.reset(seed=0)
    action = default_action()
    action[5] = bad
    with pytest.raises(ValueError, match="the action must be finite"):
        env.step(action)
    with pytest.raises(ValueError, match=r"shape \(24,\), got \(23,\)"):
        env.step(np.zeros(23))


def test_unstable_physics_is_flagged_with_a_finite_penalty():
    env = QuadrupedEnv(1)
    m = env.model
    m.jnt_actfrclimited[:] = 0  # no torque limits and absurd stiffness: explicit integration blows up
    m.actuator_gainprm[:16, 0] *= 1e7
    m.actuator_biasprm[:16, 1] *= 1e7
    m.actuator_gainprm[16:, 1] *= 1e7
    obs, _ = env.reset(seed=0)
    action = default_action() + 0.3
    obs, reward, terminated, truncated, info = env.step(action)
    assert info["diverged"] and terminated and not truncated
    assert reward == -1.0 and info["score"] == -1.0
    assert np.isfinite(obs).all() and info["sensors"].shape == (0,)


@pytest.mark.parametrize("variant", [2, 3])
def test_batched_vec_env_equals_dummy_vec_env(variant):
    n_envs = 3
    rng = np.random.default_rng(4)
    kwargs = {"variant": variant}
    actions = default_action() + 0.05 * rng.standard_normal((12, n_envs, 24))
    results = []
    for cls, extra in ((DummyVecEnv, {}), (BatchedRolloutVecEnv, {"nthread": 2})):
        venv = make_vec_env(QuadrupedEnv, n_envs=n_envs, seed=11, env_kwargs=kwargs, vec_env_cls=cls, vec_env_kwargs=extra)
        out = [venv.reset()]
        for a in actions:
            obs, rewards, dones, infos = venv.step(a)
            out += [obs, rewards, dones] + [i["sensors"] for i in infos] + [i.get("score", 0.0) for i in infos]
        results.append(out)
        venv.close()
    for a, b in zip(*results, strict=True):
        np.testing.assert_array_equal(a, b)


def test_render_rgb_array():
    env = QuadrupedEnv(0, render_mode="rgb_array", width=160, height=120)
    env.reset(seed=0)
    first = env.render()
    env.step(FAST_ACTION)
    last = env.render()
    assert first.shape == last.shape == (120, 160, 3) and first.dtype == np.uint8
    assert first.std() > 1.0 and np.abs(first.astype(int) - last.astype(int)).mean() > 0.5
    assert QuadrupedEnv(0).render() is None
    env.close()
