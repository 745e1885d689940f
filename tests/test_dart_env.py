"""Tests of the dart thrower (thesis section 3.2): the environment contract, physics, policies and robustness."""

import pickle
import warnings

import gymnasium as gym
import mujoco
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env as gym_check_env
from scipy.optimize import brentq
from stable_baselines3.common.env_checker import check_env as sb3_check_env

import envs  # noqa: F401  (registers the ids)
from envs.dart import DEFAULT_KNOTS, GOOD_KNOTS, DartEnv
from envs.dart.arm import COCKED_POSTURE, KNOT_TIMES, NOMINAL_RELEASE_TIME
from envs.dart.dart_env import BOARD_CENTRE_HEIGHT, BOARD_DISTANCE, MISS_CAP
from envs.dart.flight import fly_to_board
from envs.dart.path import SplinePath

IDS = ("Dart0-v0", "Dart1-v0", "Dart2-v0")
SENSOR_DIMS = {"Dart0-v0": 0, "Dart1-v0": 9, "Dart2-v0": 3}


def one_trial(env: gym.Env, action: np.ndarray) -> tuple[np.ndarray, float, dict]:
    env.reset()
    obs, reward, terminated, truncated, info = env.step(action)
    assert terminated and not truncated
    return obs, float(reward), info


# --------------------------------------------------------------------------------------------------- contract
@pytest.mark.parametrize("env_id", IDS)
def test_checkers_pass(env_id: str) -> None:
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # recommendations about unbounded / unnormalised boxes
        gym_check_env(gym.make(env_id).unwrapped)
        sb3_check_env(gym.make(env_id).unwrapped, warn=False)


@pytest.mark.parametrize("env_id", IDS)
def test_info_contract(env_id: str) -> None:
    env = gym.make(env_id)
    assert env.unwrapped.sensor_dim == SENSOR_DIMS[env_id]
    env.reset(seed=0)
    for action in (DEFAULT_KNOTS, GOOD_KNOTS, env.action_space.sample()):
        obs, reward, info = one_trial(env, action)
        assert env.observation_space.contains(obs)
        assert info["sensors"].dtype == np.float64 and info["sensors"].shape == (SENSOR_DIMS[env_id],)
        assert info["score"] == pytest.approx(reward) and -(MISS_CAP**2) <= reward <= 0.0
        assert info["diverged"] is False
        if env_id != "Dart0-v0":
            n = len(info["sensed_qpos"])
            assert info["sensed_qpos"].shape == info["commanded_torque"].shape == (n, 3)
            assert n == int(np.floor(info["release_time"] * 1000 + 1e-6)) + 1


def test_pickle_roundtrip() -> None:
    env = pickle.loads(pickle.dumps(DartEnv(2, n_rbf=2, sensor_encoding="release+vpe")))
    assert env.variant == 2 and env.sensor_dim == 7 and env.sensor_encoding == "release+vpe"


@pytest.mark.parametrize("env_id", IDS)
def test_seeding_determinism(env_id: str) -> None:
    def run(seed: int) -> list:
        env = gym.make(env_id)
        env.reset(seed=seed)
        out = []
        for _ in range(3):
            obs, reward, info = one_trial(env, GOOD_KNOTS)
            out.append((obs, reward, info["sensors"], info["release_time"]))
        return out

    a, b, c = run(5), run(5), run(6)
    for x, y in zip(a, b, strict=True):
        for u, v in zip(x, y, strict=True):
            np.testing.assert_array_equal(u, v)
    if env_id == "Dart0-v0":
        assert all(x[1] == y[1] for x, y in zip(a, c, strict=True))  # nothing random in Dart0
    else:
        assert any(x[1] != y[1] for x, y in zip(a, c, strict=True))


# ------------------------------------------------------------------------------------------------ the model
def test_model_geometry_and_masses() -> None:
    env = DartEnv(0)
    m = env.model
    masses = [m.body(b).mass[0] for b in ("upper_arm", "forearm", "hand")]
    np.testing.assert_allclose(masses, [2.1, 1.2, 0.45])
    assert m.body("upper_arm").pos[2] == pytest.approx(1.45)
    np.testing.assert_allclose(m.body("forearm").pos[0], 0.30)
    np.testing.assert_allclose(m.body("hand").pos[0], 0.27)
    np.testing.assert_allclose(m.site("tip").pos[0], 0.19)
    board = m.geom("board")
    assert board.pos[0] == pytest.approx(BOARD_DISTANCE, abs=0.02) and board.pos[2] == pytest.approx(BOARD_CENTRE_HEIGHT)
    np.testing.assert_allclose(env.pd.torque_high, [80.0, 50.0, 10.0])


def test_spline_path_is_linear_in_knots_and_block_diagonal() -> None:
    times = np.linspace(0.0, 0.24, 25)
    path = SplinePath(COCKED_POSTURE, KNOT_TIMES, times)
    q = path.desired(DEFAULT_KNOTS)
    np.testing.assert_allclose(q[0], COCKED_POSTURE)  # starts at the posture
    at_knots = SplinePath(COCKED_POSTURE, KNOT_TIMES, KNOT_TIMES).desired(DEFAULT_KNOTS)
    np.testing.assert_allclose(at_knots.T, DEFAULT_KNOTS.reshape(3, 3), atol=1e-12)  # passes through the knots
    for t in (0.05, 0.13, 0.2, 0.23):  # q_des(t) = phi_0(t) q0 + Phi_t a with block-diagonal Phi_t
        phi = path.phi_matrix(t)
        assert phi.shape == (3, 9)
        assert np.count_nonzero(phi[0, 3:]) == np.count_nonzero(phi[1, [0, 1, 2, 6, 7, 8]]) == 0
        expected = path.basis_functions(t)[0] * COCKED_POSTURE + phi @ DEFAULT_KNOTS
        np.testing.assert_allclose(expected, SplinePath(COCKED_POSTURE, KNOT_TIMES, np.array([t])).desired(DEFAULT_KNOTS)[0])
    # clamped start (at rest) and a straight continuation after the last knot
    eps = 1e-6
    start = SplinePath(COCKED_POSTURE, KNOT_TIMES, np.array([0.0, eps])).desired(DEFAULT_KNOTS)
    np.testing.assert_allclose((start[1] - start[0]) / eps, 0.0, atol=1e-3)  # vs ~10 rad/s at the release
    late = SplinePath(COCKED_POSTURE, KNOT_TIMES, np.array([0.21, 0.22, 0.23])).desired(DEFAULT_KNOTS)
    np.testing.assert_allclose(late[2] - late[1], late[1] - late[0], atol=1e-12)


def test_flight_closed_form() -> None:
    f = fly_to_board(np.array([0.0, 0.0, 2.0]), np.array([5.0, 0.0, 1.0]), 2.5, 1.73, 9.81)
    t = 0.5
    assert f.reached and f.flight_time == pytest.approx(t)
    assert f.hit_height == pytest.approx(2.0 + 1.0 * t - 0.5 * 9.81 * t * t) and f.miss == pytest.approx(f.hit_height - 1.73)
    assert not fly_to_board(np.array([0.0, 0, 2.0]), np.array([-1.0, 0, 1.0]), 2.5, 1.73, 9.81).reached  # backwards
    assert not fly_to_board(np.array([0.0, 0, 2.0]), np.array([1.0, 0, 0.0]), 2.5, 1.73, 9.81).reached  # floor first


def test_release_follows_the_tip_and_the_flight() -> None:
    env = DartEnv(0)
    env.reset(seed=0)
    obs, _, info = one_trial(env, GOOD_KNOTS)
    assert obs[-1] == pytest.approx(NOMINAL_RELEASE_TIME)
    # recompute the tip state independently from the released joint state
    d = mujoco.MjData(env.model)
    d.qpos[:], d.qvel[:] = obs[:3], obs[3:6]
    mujoco.mj_forward(env.model, d)
    np.testing.assert_allclose(info["release_position"], d.site_xpos[env.model.site("tip").id], atol=1e-5)
    p, v = info["release_position"], info["release_velocity"]
    t = (BOARD_DISTANCE - p[0]) / v[0]
    assert info["miss"] == pytest.approx(p[2] + v[2] * t - 0.5 * 9.81 * t * t - BOARD_CENTRE_HEIGHT, abs=1e-9)


def test_default_policy_misses_by_tens_of_centimetres() -> None:
    env = DartEnv(0)
    env.reset(seed=0)
    _, reward, info = one_trial(env, DEFAULT_KNOTS)
    print(f"default policy: miss {info['miss']:+.3f} m, score {reward:.4f}")
    assert 0.1 < abs(info["miss"]) < 0.9


def test_a_noise_free_policy_hits_within_a_centimetre() -> None:
    """Find it: a root search on the miss along its gradient, starting at the default policy."""
    env = DartEnv(0)
    env.reset(seed=0)

    def miss(action: np.ndarray) -> float:
        return one_trial(env, action)[2]["miss"]

    h = 1e-5
    grad = np.array([(miss(DEFAULT_KNOTS + h * e) - miss(DEFAULT_KNOTS - h * e)) / (2 * h) for e in np.eye(9)])
    direction = -np.sign(miss(DEFAULT_KNOTS)) * grad / np.linalg.norm(grad)
    step = brentq(lambda s: miss(DEFAULT_KNOTS + s * direction), 0.0, 0.2, xtol=1e-8)
    found = DEFAULT_KNOTS + step * direction
    print(f"found policy {np.round(found, 4)} misses by {miss(found):+.2e} m; GOOD_KNOTS by {miss(GOOD_KNOTS):+.2e} m")
    assert abs(miss(found)) < 0.01
    assert abs(miss(GOOD_KNOTS)) < 0.001


def test_release_time_noise_only_in_dart2() -> None:
    for variant, expect_noise in ((0, False), (1, False), (2, True)):
        env = DartEnv(variant)
        env.reset(seed=1)
        times = np.array([one_trial(env, GOOD_KNOTS)[2]["release_time"] for _ in range(200)])
        if expect_noise:
            assert 0.008 < times.std() < 0.012 and abs(times.mean() - 0.2) < 0.003 and np.ptp(times) <= 0.08 + 1e-12
            assert env.sensor_dim == 3
        else:
            assert np.all(times == NOMINAL_RELEASE_TIME)


# ------------------------------------------------------------------------------------------------ robustness
@pytest.mark.parametrize("variant", [0, 1, 2])
def test_extreme_actions_stay_finite(variant: int) -> None:
    env = DartEnv(variant)
    env.reset(seed=0)
    big = np.finfo(np.float64).max
    for value in (1e3, -1e3, 1e300, -1e300, big, -big):
        for action in (np.full(9, value), np.where(np.arange(9) % 2 == 0, value, -value)):
            obs, reward, info = one_trial(env, action)
            assert np.isfinite(obs).all() and np.isfinite(reward) and -(MISS_CAP**2) <= reward <= 0.0
            assert np.isfinite(info["sensors"]).all()
            for value_ in info.values():
                if isinstance(value_, (float, np.ndarray)):
                    assert np.isfinite(value_).all()


@pytest.mark.parametrize("bad", [np.nan, np.inf, -np.inf])
def test_non_finite_actions_raise(bad: float) -> None:
    env = DartEnv(1)
    env.reset(seed=0)
    action = GOOD_KNOTS.copy()
    action[4] = bad
    with pytest.raises(ValueError, match="the action must be finite"):
        env.step(action)


def test_unstable_physics_is_flagged_with_a_finite_penalty() -> None:
    env = DartEnv(2, sensor_encoding="release+vpe")  # the velocity errors of a diverged trial are replaced too
    m = env.model  # make the PD loop violently unstable: huge gains, no torque limits
    m.jnt_actfrclimited[:] = 0
    m.actuator_gainprm[:3, 0] *= 1e6
    m.actuator_biasprm[:3, 1:3] *= 1e6
    m.actuator_gainprm[3:, 1:3] *= 1e6
    env.reset(seed=0)
    obs, reward, info = one_trial(env, GOOD_KNOTS)
    assert info["diverged"] is True and reward == -(MISS_CAP**2)
    assert np.isfinite(obs).all() and np.isfinite(info["sensors"]).all() and info["sensors"].shape == (10,)


def test_render_rgb_array() -> None:
    env = gym.make("Dart1-v0", render_mode="rgb_array", width=160, height=120)
    env.reset(seed=0)
    first = env.render()
    env.step(GOOD_KNOTS)
    after = env.render()
    env.close()
    assert first.shape == after.shape == (120, 160, 3) and first.dtype == np.uint8
    assert first.std() > 0 and np.abs(first.astype(int) - after.astype(int)).sum() > 0  # the arm moved


def test_film_last_trial_draws_throw_and_flight() -> None:
    env = DartEnv(0, width=96, height=72)
    env.reset(seed=0)
    with pytest.raises(RuntimeError, match="no trial to film yet"):
        env.film_last_trial()
    env.step(GOOD_KNOTS)
    frames = env.film_last_trial(n_arm=3, n_flight=2)
    env.close()
    assert len(frames) == 5 and all(f.shape == (72, 96, 3) for f in frames)
    assert np.abs(frames[0].astype(int) - frames[2].astype(int)).sum() > 0  # the arm moved
    assert np.abs(frames[3].astype(int) - frames[4].astype(int)).sum() > 0  # the dart flew


def test_sensor_encoding_options() -> None:
    """Dart2 senses powers of the standardised release offset by default; the v0 combination stays an option."""
    env = DartEnv(2)
    env.reset(seed=4)
    _, _, info = one_trial(env, GOOD_KNOTS)
    r = (info["release_time"] - NOMINAL_RELEASE_TIME) / 0.01
    np.testing.assert_allclose(info["sensors"], [r, r**2, r**3], rtol=1e-12)
    assert "sensed_qpos" in info and "commanded_torque" in info  # the raw streams stay in info
    legacy = DartEnv(2, sensor_encoding="release+vpe")
    legacy.reset(seed=4)
    _, _, info_legacy = one_trial(legacy, GOOD_KNOTS)
    assert info_legacy["sensors"][0] == pytest.approx(info["release_time"] - NOMINAL_RELEASE_TIME)
    assert legacy.sensor_dim == 10 and DartEnv(2, sensor_encoding="vpe").sensor_dim == 9
    assert DartEnv(2, release_degree=5).sensor_dim == 5 and DartEnv(0, sensor_encoding="vpe").sensor_dim == 0
    with pytest.raises(ValueError, match="only Dart2"):
        DartEnv(1, sensor_encoding="release")
    with pytest.raises(ValueError, match="sensor_encoding must be one of"):
        DartEnv(2, sensor_encoding="gyro")
    with pytest.raises(ValueError, match="release_degree"):
        DartEnv(2, release_degree=0)


def test_release_degree_one_is_the_release_time_alone() -> None:
    """gym.make("Dart2-v0", release_degree=1): one sensor, the standardised release time of the trial."""
    env = gym.make("Dart2-v0", release_degree=1)
    assert env.unwrapped.sensor_dim == 1
    times = []
    for seed in range(3):
        env.reset(seed=seed)
        _, _, info = one_trial(env, GOOD_KNOTS)
        np.testing.assert_allclose(info["sensors"], [(info["release_time"] - NOMINAL_RELEASE_TIME) / 0.01], rtol=1e-12)
        times.append(info["release_time"])
    assert len(set(times)) == 3  # the release time varies from trial to trial
    env.close()
