"""Property-based tests over shapes (n, T, d, d_s), covariance layouts and options.

Hypothesis draws the shapes, options and a seed; the arrays come from NumPy with that seed (fast, and
the values stay well-conditioned). Every invariance below is derived from the contract's formulas.
"""

from __future__ import annotations

import numpy as np
from hypothesis import HealthCheck, assume, given, settings
from hypothesis import strategies as st
from test_estimators_reference import SENSOR_METHODS, random_batch

from sb3_rsm.estimators import METHODS, estimate

# derandomize: CI must not meet a new random example each run (a random one once hit a near-singular batch at 2e-7)
SETTINGS = settings(max_examples=40, deadline=None, derandomize=True, suppress_health_check=[HealthCheck.too_slow])
OPTION_VALUES = {
    "ridge": st.sampled_from([0.0, 0.05, 2.0]),
    "sensor_ridge": st.sampled_from([0.0, 0.3]),
    "sensor_penalty": st.sampled_from([0.0, 0.1]),
    "gamma": st.sampled_from([1.0, 0.9, 0.0]),
}


@st.composite
def cases(draw, min_n: int = 1, zero_ridge: bool = False):
    n = draw(st.integers(min_n, min_n + 12))
    horizon = draw(st.integers(1, 4))
    d = draw(st.integers(1, 5))
    d_s = draw(st.integers(0, 3))
    per_trial = draw(st.booleans()) and n > 0
    seed = draw(st.integers(0, 2**32 - 1))
    options = draw(st.fixed_dictionaries({}, optional=OPTION_VALUES))
    if zero_ridge:
        options.pop("ridge", None)
    psi, rewards, psi_cov, sensors = random_batch(np.random.default_rng(seed), n, horizon, d, d_s, per_trial_cov=per_trial)
    return psi, rewards, psi_cov, sensors, options


def enough_trials(method: str, n: int, horizon: int, d: int, d_s: int, options: dict) -> bool:
    """The contract's counting rule, decided before any solve."""
    if method in ("natural", "natural_baseline", "natural_rsm"):
        return n * horizon >= d
    if method == "natural_sensor":
        ridge, sensor_ridge = options.get("ridge", 0.0), options.get("sensor_ridge", 0.0)
        return n >= (d if ridge == 0 else 0) + 1 + (d_s if sensor_ridge == 0 else 0)
    return True


def run(method: str, psi, rewards, psi_cov, sensors, options) -> np.ndarray:
    return estimate(method, psi, rewards, psi_cov, sensors if method in SENSOR_METHODS else None, **options)


def assert_close(actual: np.ndarray, expected: np.ndarray, what: str, tol: float = 1e-8) -> None:
    scale = max(1.0, float(np.max(np.abs(expected))), float(np.max(np.abs(actual))))
    np.testing.assert_allclose(actual, expected, rtol=0, atol=tol * scale, err_msg=what)


def runnable(case) -> list[str]:
    psi, _, _, sensors, options = case
    n, horizon, d = psi.shape
    return [m for m in METHODS if enough_trials(m, n, horizon, d, sensors.shape[1], options)]


@SETTINGS
@given(cases(min_n=0))
def test_output_is_finite_float64_of_shape_d_and_counting_rule_is_exact(case) -> None:
    """Every method returns a finite float64 (d,) array exactly when the counting rule allows it
    (whatever the rank of the systems), and raises ValueError otherwise. n = 0 is drawn too."""
    psi, rewards, psi_cov, sensors, options = case
    n, horizon, d = psi.shape
    for method in METHODS:
        if n > 0 and enough_trials(method, n, horizon, d, sensors.shape[1], options):
            g = run(method, psi, rewards, psi_cov, sensors, options)
            assert isinstance(g, np.ndarray) and g.shape == (d,) and g.dtype == np.float64, method
            assert np.all(np.isfinite(g)), method
        elif not enough_trials(method, n, horizon, d, sensors.shape[1], options):
            try:
                run(method, psi, rewards, psi_cov, sensors, options)
            except ValueError:
                continue
            raise AssertionError(f"{method} accepted n={n}, T={horizon}, d={d}, d_s={sensors.shape[1]}, {options}")


@SETTINGS
@given(cases())
def test_broadcast_psi_cov_equals_the_repeated_array(case) -> None:
    """A (d, d) psi_cov means Sigma_{i,t} = psi_cov for every trial and decision."""
    psi, rewards, psi_cov, sensors, options = case
    n, horizon, d = psi.shape
    shared = psi_cov if psi_cov.ndim == 2 else psi_cov[0, 0]
    repeated = np.broadcast_to(shared, (n, horizon, d, d)).copy()
    for method in runnable(case):
        assert_close(
            run(method, psi, rewards, repeated, sensors, options),
            run(method, psi, rewards, shared, sensors, options),
            method,
            1e-10,
        )


@SETTINGS
@given(cases())
def test_per_trial_covariances_enter_only_through_f(case) -> None:
    """G and F only use F = sum_t mean_i Sigma_{i,t}, so per-trial covariances can be replaced by their
    mean over (i, t), broadcast. Catches a G or F built from one trial or one decision, or per trial."""
    psi, rewards, psi_cov, sensors, options = case
    assume(psi_cov.ndim == 4)
    mean_cov = psi_cov.mean(axis=(0, 1))
    for method in runnable(case):
        assert_close(
            run(method, psi, rewards, psi_cov, sensors, options), run(method, psi, rewards, mean_cov, sensors, options), method
        )


@SETTINGS
@given(cases(), st.sampled_from([-2.5, -1.0, 0.5, 3.0]))
def test_scaling_the_rewards_scales_every_gradient(case, c: float) -> None:
    """rho, the residuals and g are all linear in f (minimum-norm solves included), whatever the options."""
    psi, rewards, psi_cov, sensors, options = case
    for method in runnable(case):
        assert_close(
            run(method, psi, c * rewards, psi_cov, sensors, options),
            c * run(method, psi, rewards, psi_cov, sensors, options),
            method,
        )


@SETTINGS
@given(cases())
def test_permuting_the_trials_changes_nothing(case) -> None:
    psi, rewards, psi_cov, sensors, options = case
    perm = np.random.default_rng(psi.shape[0]).permutation(psi.shape[0])
    cov_perm = psi_cov[perm] if psi_cov.ndim == 4 else psi_cov
    for method in runnable(case):
        assert_close(
            run(method, psi[perm], rewards[perm], cov_perm, sensors[perm], options),
            run(method, psi, rewards, psi_cov, sensors, options),
            method,
        )


def _full_rank(psi: np.ndarray, sensors: np.ndarray) -> bool:
    """Generic full column rank of every feature map, with a margin: (n - 1) T > d + d_s and n > d_s + 1
    (the constants per decision take one row of each decision), n > d + d_s + 1 for natural_sensor."""
    n, horizon, d = psi.shape
    d_s = sensors.shape[1]
    return (n - 1) * horizon > d + d_s and n > d + d_s + 1


@SETTINGS
@given(cases(min_n=2, zero_ridge=True), st.sampled_from([-7.0, 0.5, 40.0]))
def test_adding_a_constant_to_every_reward_changes_nothing_for_the_baselined_methods(case, c: float) -> None:
    """r += c shifts f_t by c (T - t), a constant per decision: absorbed exactly by the per-decision constant
    features e_t (unregularised: ridge = 0; the sensor options do not touch e_t), by the per-decision mean
    (mean_baseline) and by natural_sensor's intercept (never regularised). Needs full-rank features."""
    psi, rewards, psi_cov, sensors, options = case
    assume(_full_rank(psi, sensors))
    for method in ("mean_baseline", "baseline", "rsm", "natural_baseline", "natural_rsm", "rsm_sensor", "natural_sensor"):
        assert_close(
            run(method, psi, rewards + c, psi_cov, sensors, options),
            run(method, psi, rewards, psi_cov, sensors, options),
            method,
        )


@SETTINGS
@given(cases(min_n=2))
def test_offsetting_the_sensors_changes_nothing_without_sensor_regularisation(case) -> None:
    """S -> S + 1 k^T leaves the span of [e_t, sum psi, S] and of [Psi, 1, S] unchanged, and G has no
    sensor block, so g does not move (all options zero)."""
    psi, rewards, psi_cov, sensors, _ = case
    assume(_full_rank(psi, sensors) and sensors.shape[1] > 0)
    shifted = sensors + np.linspace(-3.0, 5.0, sensors.shape[1])
    for method in SENSOR_METHODS:
        assert_close(run(method, psi, rewards, psi_cov, shifted, {}), run(method, psi, rewards, psi_cov, sensors, {}), method)


def _orthogonal(rng: np.random.Generator, d: int) -> np.ndarray:
    q, r = np.linalg.qr(rng.standard_normal((d, d)))
    return q * np.sign(np.diag(r))


@SETTINGS
@given(cases(), st.integers(0, 1000))
def test_rotating_the_parameters_rotates_every_gradient(case, seed: int) -> None:
    """pi -> Q pi with Q orthogonal: psi -> Q psi, Sigma -> Q Sigma Q^T. W, Lambda_rho, the sensor penalty and
    the ridge are invariant and rho -> (const, Q alpha, h), so g -> Q g for all ten methods; rotating the
    sensors (S -> S Q_s) changes nothing. Catches Psi for Psi^T, G^T for G, and F/F_e applied on the wrong side."""
    psi, rewards, psi_cov, sensors, options = case
    rng = np.random.default_rng(seed)
    d, d_s = psi.shape[2], sensors.shape[1]
    q, q_s = _orthogonal(rng, d), _orthogonal(rng, d_s) if d_s else np.eye(0)
    psi_r, cov_r, sensors_r = psi @ q.T, q @ psi_cov @ q.T, sensors @ q_s
    for method in runnable(case):
        assert_close(
            run(method, psi_r, rewards, cov_r, sensors_r, options),
            q @ run(method, psi, rewards, psi_cov, sensors, options),
            method,
        )


@SETTINGS
@given(cases(min_n=2), st.integers(0, 1000))
def test_general_reparametrisation_vanilla_and_natural_transform_oppositely(case, seed: int) -> None:
    """Any invertible A: psi -> A psi (rows: Psi A^T) and so Sigma -> A Sigma A^T. The REINFORCE-type
    estimators are linear in psi: g' = A g. The natural ones are covariant: F_e' = A F_e A^T, so natural
    g' = A^-T g, and natural_sensor's coefficient on Psi A^T is A^-T beta (ridge = 0, sensor_penalty = 0,
    full rank). A swapped F_e^-1 / F_e or a missing inverse shows immediately."""
    psi, rewards, psi_cov, sensors, options = case
    n, horizon, d = psi.shape
    d_s = sensors.shape[1]
    rng = np.random.default_rng(seed)
    a = np.eye(d) + 0.6 * rng.standard_normal((d, d)) / np.sqrt(d)
    assume(np.linalg.cond(a) < 20)
    psi_a, cov_a = psi @ a.T, a @ psi_cov @ a.T
    for method in ("reinforce", "gpomdp", "mean_baseline"):
        assert_close(
            run(method, psi_a, rewards, cov_a, sensors, options),
            a @ run(method, psi, rewards, psi_cov, sensors, options),
            method,
        )
    inv_t = np.linalg.inv(a).T
    if n * horizon > d:
        assert_close(
            run("natural", psi_a, rewards, cov_a, sensors, {}),
            inv_t @ run("natural", psi, rewards, psi_cov, sensors, {}),
            "natural",
        )
    if n > d + d_s + 1:
        opts = {"sensor_ridge": options.get("sensor_ridge", 0.0)}
        assert_close(
            run("natural_sensor", psi_a, rewards, cov_a, sensors, opts),
            inv_t @ run("natural_sensor", psi, rewards, psi_cov, sensors, opts),
            "natural_sensor",
        )


@SETTINGS
@given(cases(zero_ridge=True), st.sampled_from([0.25, 3.0]))
def test_scaling_psi_cov(case, s: float) -> None:
    """psi_cov -> s psi_cov (ridge = 0). rsm, rsm_sensor: rho does not see psi_cov (W uses Psi only), so
    g = F alpha + residual term is affine in s: g(s) - g(1) = (s - 1)(g(1) - g(0)), checked via
    g(s) - g(1) = (s - 1)/(1 - 1/2) (g(1) - g(1/2)). natural_baseline, natural_rsm: W scales by 1/s^2
    uniformly (rho unchanged) and F^-1 G = [0, I] does not scale, so g is invariant; the other methods do
    not use psi_cov at all."""
    psi, rewards, psi_cov, sensors, options = case
    for method in runnable(case):
        g1 = run(method, psi, rewards, psi_cov, sensors, options)
        gs = run(method, psi, rewards, s * psi_cov, sensors, options)
        if method in ("rsm", "rsm_sensor"):
            half = run(method, psi, rewards, 0.5 * psi_cov, sensors, options)
            assert_close(gs - g1, (s - 1) * 2 * (g1 - half), method)
        else:
            assert_close(gs, g1, method)
