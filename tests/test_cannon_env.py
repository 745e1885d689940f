"""Tests of the cannon task (thesis section 3.1): the environment, its exact expected score and optimum."""

from __future__ import annotations

import pickle
import warnings

import gymnasium as gym
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from numpy.typing import NDArray

import envs  # noqa: F401  (registers the ids)
from envs.cannon import (
    G0,
    SIGMA_E,
    SIGMA_O,
    SIGMA_U,
    CannonEnv,
    eq33_optimum,
    expected_score,
    expected_score_grad,
    optimal_policy,
    total_noise_cov,
)

DEG = np.pi / 180.0
IDS = ("Cannon0-v0", "Cannon1-v0")


# ---------------------------------------------------------------------------------------------------------------------
# Independent references
# ---------------------------------------------------------------------------------------------------------------------
def miss(u: NDArray[np.float64], d0: float = 1000.0) -> NDArray[np.float64]:
    """Signed miss of eq. 3.1, written out again here."""
    u = np.asarray(u, dtype=np.float64)
    return u[..., 1] ** 2 * np.sin(2.0 * u[..., 0] * DEG) / G0 - d0


def closed_form_score(pi: NDArray[np.float64], cov: NDArray[np.float64], d0: float = 1000.0) -> float:
    """-E[d^2] in closed form, derived independently of the quadrature.

    E[d^2] = E[v^4 sin^2 2t] / g^2 - 2 d0 E[v^2 sin 2t] / g + d0^2 with sin^2 2t = (1 - cos 4t) / 2. For jointly
    Gaussian (t, v) with means (m, mu), Var t = s2, Var v = tau2, Cov = c, and a polynomial h,
    E[exp(i w t) h(v)] = exp(i w m - w^2 s2 / 2) E[h(v')], v' ~ N(mu + i w c, tau2) (complex mean shift: regress v
    on t, then the exponential tilts t's mean by i w s2). Raw moments: E v'^2 = M^2 + tau2,
    E v'^4 = M^4 + 6 M^2 tau2 + 3 tau2^2.
    """
    m, mu = pi[0] * DEG, pi[1]
    s2, c, tau2 = cov[0, 0] * DEG**2, cov[0, 1] * DEG, cov[1, 1]

    def char(w: float) -> complex:
        return np.exp(1j * w * m - 0.5 * w * w * s2)

    def mom2(mean: complex) -> complex:
        return mean**2 + tau2

    def mom4(mean: complex) -> complex:
        return mean**4 + 6.0 * mean**2 * tau2 + 3.0 * tau2**2

    e_v4_sin2sq = 0.5 * (mom4(mu).real - (char(4.0) * mom4(mu + 4j * c)).real)
    e_v2_sin2 = (char(2.0) * mom2(mu + 2j * c)).imag
    return -(e_v4_sin2sq / G0**2 - 2.0 * d0 * e_v2_sin2 / G0 + d0**2)


def hessian_fd(pi: NDArray[np.float64], cov: NDArray[np.float64], d0: float, h: float = 1e-3) -> NDArray[np.float64]:
    """Hessian of V by central differences of the exact gradient."""
    cols = [(expected_score_grad(pi + h * e, cov, d0) - expected_score_grad(pi - h * e, cov, d0)) / (2 * h) for e in np.eye(2)]
    hess = np.column_stack(cols)
    return 0.5 * (hess + hess.T)


COVS = {
    "cannon0": total_noise_cov(0, SIGMA_E[0]),
    "cannon1": total_noise_cov(1, SIGMA_E[1]),
    "cannon1_2x": total_noise_cov(1, SIGMA_E[1], actuator_noise_scale=2.0),
    "correlated": np.array([[3.0, 1.5], [1.5, 6.0]]),
    "wide": np.array([[100.0, -20.0], [-20.0, 50.0]]),
    "angle_only": np.diag([1.0, 0.0]),
    "speed_only": np.diag([0.0, 4.0]),
}
POLICIES = [np.array([45.0, 99.0]), np.array([30.0, 110.0]), np.array([60.0, 95.0]), np.array([16.0, 42.8])]


def make(env_id: str, **kwargs: object) -> CannonEnv:
    env = gym.make(env_id, **kwargs).unwrapped
    assert isinstance(env, CannonEnv)
    return env


def run_trials(env: CannonEnv, actions: NDArray[np.float64]) -> tuple[NDArray[np.float64], list[dict]]:
    rewards, infos = np.empty(len(actions)), []
    for k, a in enumerate(actions):
        env.reset()
        _, r, terminated, truncated, info = env.step(a)
        assert terminated and not truncated
        rewards[k] = r
        infos.append(info)
    return rewards, infos


# ---------------------------------------------------------------------------------------------------------------------
# API conformance
# ---------------------------------------------------------------------------------------------------------------------
@pytest.mark.parametrize("env_id", IDS)
def test_gymnasium_check_env(env_id: str) -> None:
    from gymnasium.utils.env_checker import check_env

    env = gym.make(env_id)
    with warnings.catch_warnings():
        warnings.filterwarnings("ignore", message=".*symmetric and normalized.*")
        check_env(env.unwrapped)
    env.close()


@pytest.mark.parametrize("env_id", IDS)
def test_sb3_check_env(env_id: str) -> None:
    from stable_baselines3.common.env_checker import check_env

    with warnings.catch_warnings():
        warnings.filterwarnings("ignore", message=".*symmetric and normalized.*")
        check_env(gym.make(env_id).unwrapped)


@pytest.mark.parametrize(("env_id", "dim"), [("Cannon0-v0", 0), ("Cannon1-v0", 2)])
def test_sensor_length_fixed_by_id(env_id: str, dim: int) -> None:
    env = make(env_id)
    assert env.sensor_dim == dim
    _, info = env.reset(seed=0)
    assert info["sensors"].shape == (dim,) and info["sensors"].dtype == np.float64
    for a in ([45.0, 99.0], [10.0, 300.0], [89.0, 1.0]):
        _, r, terminated, _, info = env.step(np.array(a, dtype=np.float32))
        assert info["sensors"].shape == (dim,) and info["sensors"].dtype == np.float64
        assert info["score"] == r and terminated
        assert info["actual_control"].shape == (2,)


def test_spaces() -> None:
    env = make("Cannon1-v0")
    assert env.action_space.dtype == np.float32
    np.testing.assert_array_equal(env.action_space.low, [0.0, 0.0])
    np.testing.assert_array_equal(env.action_space.high, [90.0, 400.0])
    obs, _ = env.reset(seed=1)
    assert obs in env.observation_space
    np.testing.assert_array_equal(obs, [0.0])
    # Exploration of the thesis around sensible policies (std 1 deg, 2 m/s) stays far inside the box.
    for pi in ([45.0, 99.0], [16.0, 42.8], [74.0, 42.8]):
        assert np.all(np.array(pi) - 6 * np.array([1.0, 2.0]) > env.action_space.low)
        assert np.all(np.array(pi) + 6 * np.array([1.0, 2.0]) < env.action_space.high)


# ---------------------------------------------------------------------------------------------------------------------
# Dynamics and noise
# ---------------------------------------------------------------------------------------------------------------------
def test_cannon0_is_deterministic_minus_d_squared() -> None:
    env = make("Cannon0-v0")
    env.reset(seed=3)
    for a in ([45.0, 99.0], [30.0, 105.5], [45.0, np.sqrt(1000.0 * G0)], [0.0, 50.0], [90.0, 50.0]):
        a = np.array(a)
        _, r, *_, info = env.step(a)
        expected = -((a[1] ** 2 * np.sin(2 * a[0] * DEG) / G0 - 1000.0) ** 2)
        assert r == pytest.approx(expected, rel=1e-14, abs=1e-9)
        np.testing.assert_array_equal(info["actual_control"], a)
    # The noise-free curve of eq. 3.2 hits the target exactly.
    _, r, *_ = env.step(np.array([30.0, np.sqrt(1000.0 * G0 / np.sin(60 * DEG))]))
    assert abs(r) < 1e-18


def test_reward_matches_info_streams() -> None:
    env = make("Cannon1-v0", target_distance=500.0)
    env.reset(seed=4)
    for _ in range(20):
        _, r, *_, info = env.step(np.array([40.0, 70.0]))
        u = info["actual_control"]
        np.testing.assert_allclose(info["actuator_noise"], u - info["commanded_control"], atol=1e-12)
        assert info["miss"] == pytest.approx(float(miss(u, 500.0)), rel=1e-12, abs=1e-9)
        assert r == pytest.approx(-(float(miss(u, 500.0)) ** 2), rel=1e-12)
        assert not info["diverged"]


def test_mc_mean_reward_at_fixed_action_matches_expected_score() -> None:
    """Cannon1 at a fixed action a: u ~ N(a, Sigma_u), so the mean reward is expected_score(a, Sigma_u)."""
    n = 20000
    env = make("Cannon1-v0")
    env.reset(seed=11)
    for a in (np.array([45.0, 99.0]), np.array([35.0, 102.0])):
        rewards, _ = run_trials(env, np.tile(a, (n, 1)))
        se = rewards.std(ddof=1) / np.sqrt(n)
        target = expected_score(a, SIGMA_U)
        assert abs(rewards.mean() - target) < 4.0 * se, (rewards.mean(), target, se)
        # Not vacuous: ignoring the actuator noise is many standard errors off.
        assert abs(rewards.mean() - (-(float(miss(a)) ** 2))) > 8.0 * se


@pytest.mark.parametrize("variant", [0, 1])
def test_mc_mean_score_under_exploration(variant: int) -> None:
    """a ~ N(pi, Sigma_e) then the env: the mean score is expected_score(pi, Sigma_e + Sigma_u)."""
    n = 20000
    rng = np.random.default_rng(5 + variant)
    sigma_e = SIGMA_E[variant]
    pi = np.array([44.0, 99.5])
    actions = rng.multivariate_normal(pi, sigma_e, size=n)
    env = make(f"Cannon{variant}-v0")
    env.reset(seed=21)
    rewards, _ = run_trials(env, actions)
    se = rewards.std(ddof=1) / np.sqrt(n)
    cov = env.total_cov(sigma_e)
    np.testing.assert_allclose(cov, sigma_e + (SIGMA_U if variant == 1 else 0.0))
    assert abs(rewards.mean() - expected_score(pi, cov)) < 4.0 * se
    if variant == 1:  # forgetting either noise source is detectably wrong
        assert abs(rewards.mean() - expected_score(pi, sigma_e)) > 8.0 * se
        assert abs(rewards.mean() - expected_score(pi, SIGMA_U)) > 4.0 * se


def test_seeding_determinism() -> None:
    def trace(seed: int) -> tuple[list[float], list[NDArray[np.float64]]]:
        env = make("Cannon1-v0")
        env.reset(seed=seed)
        out = [env.step(np.array([45.0, 99.0])) for _ in range(5)]
        return [o[1] for o in out], [o[4]["sensors"] for o in out]

    r1, s1 = trace(7)
    r2, s2 = trace(7)
    r3, _ = trace(8)
    assert r1 == r2
    np.testing.assert_array_equal(np.array(s1), np.array(s2))
    assert r1 != r3


def test_sensor_statistics() -> None:
    """u - a ~ N(0, Sigma_u); o - (u - a) ~ N(0, Sigma_o), independent of u - a."""
    n = 20000
    env = make("Cannon1-v0")
    env.reset(seed=12)
    _, infos = run_trials(env, np.tile([45.0, 99.0], (n, 1)))
    noise = np.array([i["actual_control"] - np.array([45.0, 99.0]) for i in infos])
    sens_err = np.array([i["sensors"] for i in infos]) - noise
    joint = np.cov(np.hstack([noise, sens_err]).T)
    expected = np.zeros((4, 4))
    expected[:2, :2], expected[2:, 2:] = SIGMA_U, SIGMA_O
    # standard error of a sample covariance entry: sqrt((S_ii S_jj + S_ij^2) / n)
    sd = np.sqrt(np.diag(expected))
    se = np.sqrt((np.outer(sd**2, sd**2) + expected**2) / n)
    assert np.all(np.abs(joint - expected) < 5.0 * se), joint
    assert np.all(np.abs(noise.mean(0)) < 5.0 * np.sqrt(np.diag(SIGMA_U) / n))
    assert np.all(np.abs(sens_err.mean(0)) < 5.0 * np.sqrt(np.diag(SIGMA_O) / n))


@pytest.mark.parametrize("scale", [0.1, 0.5, 2.0])
def test_actuator_noise_scale(scale: float) -> None:
    n = 4000
    env = make("Cannon1-v0", actuator_noise_scale=scale)
    np.testing.assert_allclose(env.actuator_cov, scale * SIGMA_U)
    np.testing.assert_allclose(env.total_cov(SIGMA_E[1]), total_noise_cov(1, SIGMA_E[1], actuator_noise_scale=scale))
    np.testing.assert_allclose(env.sensor_cov, SIGMA_O)  # the sensor noise does not scale
    env.reset(seed=2)
    _, infos = run_trials(env, np.tile([45.0, 99.0], (n, 1)))
    var = np.var([i["actuator_noise"] for i in infos], axis=0, ddof=1)
    target = scale * np.diag(SIGMA_U)
    assert np.all(np.abs(var - target) < 5.0 * target * np.sqrt(2.0 / n))


def test_explicit_covariances_override_variant() -> None:
    env = CannonEnv(0, actuator_cov=[2.0, 3.0], sensor_cov=np.diag([0.5, 0.5]))
    assert env.sensor_dim == 2
    np.testing.assert_allclose(env.actuator_cov, np.diag([2.0, 3.0]))
    env1 = CannonEnv(1, actuator_cov=np.zeros((2, 2)), sensor_cov=np.zeros((2, 2)))
    env1.reset(seed=0)
    _, r, *_, info = env1.step(np.array([45.0, 99.0]))
    assert r == -(float(miss(np.array([45.0, 99.0]))) ** 2)
    np.testing.assert_array_equal(info["sensors"], [0.0, 0.0])
    assert CannonEnv(0).sensor_dim == 0 and np.all(CannonEnv(0).actuator_cov == 0)


@pytest.mark.parametrize("bad", [np.nan, np.inf, -np.inf])
def test_non_finite_action_raises(bad: float) -> None:
    env = make("Cannon1-v0")
    env.reset(seed=0)
    with pytest.raises(ValueError, match="action"):
        env.step(np.array([45.0, bad]))
    with pytest.raises(ValueError, match="action"):
        env.step(np.array([bad, 99.0]))
    with pytest.raises(ValueError, match="action"):
        env.step(np.array([45.0, 99.0, 1.0]))


@settings(max_examples=60, deadline=None)
@given(
    st.floats(allow_nan=False, allow_infinity=False),
    st.floats(allow_nan=False, allow_infinity=False),
    st.sampled_from([0, 1]),
)
def test_extreme_finite_actions_give_finite_outputs(angle: float, speed: float, variant: int) -> None:
    env = CannonEnv(variant)
    env.reset(seed=0)
    obs, r, _, _, info = env.step(np.array([angle, speed]))
    assert np.isfinite(r) and r <= 0 and np.all(np.isfinite(obs))
    for key in ("sensors", "actual_control", "commanded_control", "actuator_noise"):
        assert np.all(np.isfinite(info[key]))
    assert np.isfinite(info["miss"]) and np.isfinite(info["landing_distance"])
    assert np.all(info["commanded_control"] >= env.action_space.low)
    assert np.all(info["commanded_control"] <= env.action_space.high)


def test_absurd_noise_stays_finite() -> None:
    env = CannonEnv(1, actuator_cov=np.diag([1e300, 1e300]))
    env.reset(seed=0)
    for _ in range(20):
        _, r, *_, info = env.step(np.array([45.0, 99.0]))
        assert np.isfinite(r) and np.all(np.isfinite(info["sensors"]))
    assert info["diverged"]


def test_ezpickle_round_trip() -> None:
    env = CannonEnv(1, target_distance=300.0, actuator_noise_scale=0.5, render_mode="rgb_array")
    clone = pickle.loads(pickle.dumps(env))
    assert isinstance(clone, CannonEnv)
    assert clone.variant == 1 and clone.target_distance == 300.0 and clone.render_mode == "rgb_array"
    np.testing.assert_array_equal(clone.actuator_cov, env.actuator_cov)
    for e in (env, clone):
        e.reset(seed=5)
    out = [e.step(np.array([45.0, 55.0])) for e in (env, clone)]
    assert out[0][1] == out[1][1]
    np.testing.assert_array_equal(out[0][4]["sensors"], out[1][4]["sensors"])


@pytest.mark.parametrize(
    "kwargs",
    [
        {"variant": 2},
        {"variant": True},
        {"target_distance": 0.0},
        {"target_distance": np.nan},
        {"actuator_cov": [[1.0, 2.0], [2.0, 1.0]]},  # not PSD
        {"actuator_cov": [[1.0, 0.1], [0.0, 1.0]]},  # not symmetric
        {"sensor_cov": [1.0, 2.0, 3.0]},
        {"sensor_cov": [np.nan, 1.0]},
        {"actuator_noise_scale": -1.0},
        {"render_mode": "human"},
    ],
)
def test_bad_arguments_raise(kwargs: dict) -> None:
    with pytest.raises(ValueError, match=f"^{next(iter(kwargs))} must"):  # the message names the argument
        CannonEnv(**kwargs)


def test_render_rgb_array() -> None:
    env = make("Cannon1-v0", render_mode="rgb_array")
    env.reset(seed=0)
    img0 = env.render()
    env.step(np.array([45.0, 99.0]))
    img1 = env.render()
    for img in (img0, img1):
        assert isinstance(img, np.ndarray) and img.dtype == np.uint8 and img.ndim == 3 and img.shape[2] == 3
    assert not np.array_equal(img0, img1)  # the trajectory was drawn
    assert make("Cannon0-v0").render() is None


# ---------------------------------------------------------------------------------------------------------------------
# Exact expected score and gradient
# ---------------------------------------------------------------------------------------------------------------------
@pytest.mark.parametrize("cov_name", list(COVS))
def test_expected_score_matches_closed_form(cov_name: str) -> None:
    cov = COVS[cov_name]
    for pi in POLICIES:
        for d0 in (1000.0, 100.0):
            # The closed form adds terms of size d0^2 that cancel down to E[d^2]; its own rounding is ~ eps d0^2.
            assert expected_score(pi, cov, d0) == pytest.approx(closed_form_score(pi, cov, d0), rel=1e-10, abs=1e-14 * d0**2)


def test_noise_free_and_batched() -> None:
    pi = np.array([[40.0, 100.0], [50.0, 90.0]])
    np.testing.assert_allclose(expected_score(pi, np.zeros((2, 2))), -(miss(pi) ** 2), rtol=1e-13)
    grid = np.stack(np.meshgrid(np.linspace(20, 70, 4), np.linspace(80, 120, 3)), axis=-1)
    batched = expected_score(grid, COVS["cannon1"])
    assert batched.shape == (3, 4)
    assert batched[1, 2] == expected_score(grid[1, 2], COVS["cannon1"])
    assert expected_score_grad(grid, COVS["cannon1"]).shape == (3, 4, 2)


@pytest.mark.parametrize("cov_name", list(COVS))
def test_quadrature_converged(cov_name: str) -> None:
    cov = COVS[cov_name]
    for pi in POLICIES:
        v = expected_score(pi, cov)
        assert expected_score(pi, cov, n_points=64) == pytest.approx(v, rel=1e-10)
        np.testing.assert_allclose(
            expected_score_grad(pi, cov, n_points=64), expected_score_grad(pi, cov), rtol=1e-10, atol=1e-10
        )


def test_speed_axis_needs_three_points() -> None:
    """With the angle fixed the integrand is a quartic in the speed: 3 points are exact, 2 are not.

    A 2-point Gauss-Hermite rule gets E[z^4] = 1 instead of 3, so its error is exactly 2 tau^4 sin^2(2 theta) / g^2.
    """
    pi, tau2 = np.array([40.0, 100.0]), 9.0
    cov = np.diag([0.0, tau2])
    exact = closed_form_score(pi, cov)
    assert expected_score(pi, cov, n_points=3) == pytest.approx(exact, rel=1e-13)
    err2 = expected_score(pi, cov, n_points=2) - exact
    assert err2 == pytest.approx(2.0 * tau2**2 * np.sin(2 * pi[0] * DEG) ** 2 / G0**2, rel=1e-6)


@pytest.mark.parametrize("cov_name", list(COVS))
def test_gradient_matches_finite_differences(cov_name: str) -> None:
    cov = COVS[cov_name]
    for pi in POLICIES:
        g = expected_score_grad(pi, cov)
        h = 1e-4
        fd = np.array([(expected_score(pi + h * e, cov) - expected_score(pi - h * e, cov)) / (2 * h) for e in np.eye(2)])
        scale = np.max(np.abs(g)) + 1.0
        np.testing.assert_allclose(g, fd, rtol=1e-6, atol=1e-6 * scale)


# ---------------------------------------------------------------------------------------------------------------------
# Optima: eq. 3.3 and the exact maximiser
# ---------------------------------------------------------------------------------------------------------------------
def test_eq33_formula() -> None:
    cov = np.diag([4.0, 9.0])
    s2 = 4.0 * DEG**2
    expected = np.sqrt(500.0 * G0 * (1 - 2 * s2) / (1 - 4 * s2) - 27.0)
    np.testing.assert_allclose(eq33_optimum(cov, 500.0), [45.0, expected], rtol=1e-14)
    np.testing.assert_allclose(eq33_optimum(np.zeros((2, 2)), 1000.0), [45.0, np.sqrt(1000.0 * G0)])
    with pytest.raises(ValueError, match=r"eq\. 3\.3 has no real speed"):
        eq33_optimum(np.diag([1.0, 1e6]), 100.0)  # negative radicand


@pytest.mark.parametrize("variant", [0, 1])
def test_exact_optimum_at_1000m_is_45_degrees_and_eq33_is_close(variant: int) -> None:
    cov = total_noise_cov(variant, SIGMA_E[variant])
    opt = optimal_policy(cov, 1000.0)
    # Symmetry angle -> 90 - angle makes 45 deg stationary; it is the maximum to optimiser precision.
    assert abs(opt.policy[0] - 45.0) < 1e-6
    assert opt.value == pytest.approx(expected_score(opt.policy, cov), rel=1e-14)
    np.testing.assert_allclose(expected_score_grad(opt.policy, cov), 0.0, atol=1e-8)
    assert np.all(np.linalg.eigvalsh(hessian_fd(opt.policy, cov, 1000.0)) < 0)
    # eq. 3.3 neglects higher-order Taylor terms of size O(sigma^4): about 1e-4 m/s here.
    e33 = eq33_optimum(cov, 1000.0)
    assert e33[0] == 45.0
    assert abs(e33[1] - opt.policy[1]) < 1e-3
    assert expected_score(e33, cov) == pytest.approx(opt.value, rel=1e-8)
    # ... and the optimum is off the noise-free curve (eq. 3.2) the way eq. 3.3 predicts, by far more than that.
    v_free = np.sqrt(1000.0 * G0)
    assert (opt.policy[1] - v_free) * (e33[1] - v_free) > 0 and abs(opt.policy[1] - v_free) > 0.02
    assert -(miss(opt.policy) ** 2) > opt.value  # the noise-free score at pi exceeds V: noise costs


@pytest.mark.parametrize("variant", [0, 1])
def test_at_100m_eq33_is_a_saddle_and_the_optimum_is_flat_or_lob(variant: int) -> None:
    cov = total_noise_cov(variant, SIGMA_E[variant])
    e33 = eq33_optimum(cov, 100.0)
    # 45 deg is stationary in angle by symmetry, and eq. 3.3's speed is nearly stationary.
    g = expected_score_grad(e33, cov, 100.0)
    assert abs(g[0]) < 1e-10 and abs(g[1]) < 1e-2
    eig = np.linalg.eigvalsh(hessian_fd(e33, cov, 100.0))
    assert eig[0] < 0 < eig[1], eig
    opt = optimal_policy(cov, 100.0)
    assert 15.0 < opt.policy[0] < 17.0  # spec: "a flat shot near 16 degrees"
    lob = np.array([90.0 - opt.policy[0], opt.policy[1]])  # mirror image, same value for a diagonal cov
    assert expected_score(lob, cov, 100.0) == pytest.approx(opt.value, rel=1e-12)
    assert 73.0 < lob[0] < 75.0
    improvement = 1.0 - opt.value / expected_score(e33, cov, 100.0)  # relative reduction of E[d^2]
    assert 0.25 < improvement < 0.31  # spec: "about 28 % lower E[d^2]"
    assert np.all(np.linalg.eigvalsh(hessian_fd(opt.policy, cov, 100.0)) < 0)
    np.testing.assert_allclose(expected_score_grad(opt.policy, cov, 100.0), 0.0, atol=1e-8)


@pytest.mark.parametrize("variant", [0, 1])
def test_saddle_threshold_follows_the_spec_criterion(variant: int) -> None:
    """Spec: 45 deg is optimal roughly while 2 sigma_theta^2 v^2 > sigma_v^2, i.e. d0 > sigma_v^2 / (2 sigma_theta^2 g0)."""
    cov = total_noise_cov(variant, SIGMA_E[variant])
    d_crit = cov[1, 1] / (2.0 * cov[0, 0] * DEG**2 * G0)
    for factor, is_max in ((0.8, False), (1.25, True)):
        d0 = factor * d_crit
        opt = optimal_policy(cov, d0)
        assert (abs(opt.policy[0] - 45.0) < 1e-4) == is_max, (d0, opt)


def test_optimal_policy_with_correlated_noise_beats_neighbours() -> None:
    cov = COVS["correlated"]
    opt = optimal_policy(cov, 1000.0)
    np.testing.assert_allclose(expected_score_grad(opt.policy, cov), 0.0, atol=1e-7)
    rng = np.random.default_rng(0)
    for step in rng.normal(size=(20, 2)) * [0.5, 0.5]:
        assert expected_score(opt.policy + step, cov) < opt.value


def test_total_noise_cov() -> None:
    np.testing.assert_allclose(total_noise_cov(0, SIGMA_E[0]), SIGMA_E[0])
    np.testing.assert_allclose(total_noise_cov(1, SIGMA_E[1]), np.diag([1.1, 4.4]))
    np.testing.assert_allclose(total_noise_cov(1, [0.1, 0.4], actuator_noise_scale=0.5), np.diag([0.6, 2.4]))
    with pytest.raises(ValueError, match="variant must be 0"):
        total_noise_cov(3, SIGMA_E[1])
    with pytest.raises(ValueError, match="pi must be finite"):
        expected_score([45.0, np.nan], SIGMA_U)
    with pytest.raises(ValueError, match="n_points must be a positive integer"):
        expected_score([45.0, 99.0], SIGMA_U, n_points=0)
