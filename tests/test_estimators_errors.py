"""Input validation and robustness of ``estimate``, from the contract's "Entry point" section:
every bad input is a ValueError naming the argument; counting rules for "too few trials" on both sides
of each boundary; singular systems solved by minimum norm, never by raising; no mutation; unused
options accepted and ignored."""

from __future__ import annotations

import re

import numpy as np
import pytest
from test_estimators_reference import SENSOR_METHODS, random_batch, reference

from sb3_rsm.estimators import METHODS, estimate

N, T, D, D_S = 9, 2, 3, 2


@pytest.fixture
def batch() -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    return random_batch(np.random.default_rng(0), N, T, D, D_S)


def names(argument: str) -> str:
    """Regex for a message that names ``argument`` as a word ("psi" must not match inside "psi_cov")."""
    return rf"(?<![A-Za-z0-9_]){re.escape(argument)}(?![A-Za-z0-9_])"


def raises_naming(argument: str, method: str, psi, rewards, psi_cov, sensors=None, **options) -> None:
    """Sensors go to the sensor methods only (what the others do with them is not in the contract)."""
    sensors = sensors if method in SENSOR_METHODS else None
    with pytest.raises(ValueError, match=names(argument)):
        estimate(method, psi, rewards, psi_cov, sensors, **options)


def test_methods_tuple() -> None:
    assert isinstance(METHODS, tuple)
    assert set(METHODS) == {
        "reinforce",
        "gpomdp",
        "mean_baseline",
        "baseline",
        "rsm",
        "natural",
        "natural_baseline",
        "natural_rsm",
        "natural_sensor",
        "rsm_sensor",
    }


# ----------------------------------------------------------------------------------------------
# Shapes, ndim, non-finite values
# ----------------------------------------------------------------------------------------------
@pytest.mark.parametrize("method", METHODS)
def test_wrong_ndim_names_the_argument(method: str, batch) -> None:
    psi, rewards, psi_cov, sensors = batch
    raises_naming("psi", method, psi[:, 0], rewards, psi_cov, sensors)  # (n, d): T axis missing
    raises_naming("psi", method, psi[None], rewards, psi_cov, sensors)
    raises_naming("rewards", method, psi, rewards[:, 0], psi_cov, sensors)  # (n,) for (n, T)
    raises_naming("rewards", method, psi, rewards[..., None], psi_cov, sensors)
    raises_naming("psi_cov", method, psi, rewards, psi_cov[0], sensors)  # (T, d, d)
    raises_naming("psi_cov", method, psi, rewards, psi_cov[0, 0, 0], sensors)  # (d,)
    if method in SENSOR_METHODS:
        raises_naming("sensors", method, psi, rewards, psi_cov, sensors[:, 0])
        raises_naming("sensors", method, psi, rewards, psi_cov, sensors[None])


@pytest.mark.parametrize("method", METHODS)
def test_mismatched_shapes_name_the_argument(method: str, batch) -> None:
    """psi fixes n, T and d (the notation table); the argument that disagrees with it is named."""
    psi, rewards, psi_cov, sensors = batch
    raises_naming("rewards", method, psi, rewards[:-1], psi_cov, sensors)  # n
    raises_naming("rewards", method, psi, rewards[:, :-1], psi_cov, sensors)  # T
    raises_naming("psi_cov", method, psi, rewards, psi_cov[:-1], sensors)  # n
    raises_naming("psi_cov", method, psi, rewards, psi_cov[:, :-1], sensors)  # T
    raises_naming("psi_cov", method, psi, rewards, psi_cov[:, :, :-1, :-1], sensors)  # d
    raises_naming("psi_cov", method, psi, rewards, psi_cov[:, :, :, :-1], sensors)  # not square
    raises_naming("psi_cov", method, psi, rewards, np.eye(D + 1), sensors)  # broadcast form, wrong d
    raises_naming("psi_cov", method, psi, rewards, np.ones((D, D + 1)), sensors)
    if method in SENSOR_METHODS:
        raises_naming("sensors", method, psi, rewards, psi_cov, sensors[:-1])


@pytest.mark.parametrize("bad", [np.nan, np.inf, -np.inf], ids=["nan", "inf", "-inf"])
@pytest.mark.parametrize("method", METHODS)
def test_non_finite_values_name_the_argument(method: str, bad: float, batch) -> None:
    psi, rewards, psi_cov, sensors = batch
    for argument in ("psi", "rewards", "psi_cov", "sensors"):
        if argument == "sensors" and method not in SENSOR_METHODS:
            continue
        arrays = {"psi": psi.copy(), "rewards": rewards.copy(), "psi_cov": psi_cov.copy(), "sensors": sensors.copy()}
        arrays[argument][(-1,) * arrays[argument].ndim] = bad  # one bad entry, in the last trial
        with pytest.raises(ValueError, match=names(argument)):
            estimate(
                method,
                arrays["psi"],
                arrays["rewards"],
                arrays["psi_cov"],
                arrays["sensors"] if method in SENSOR_METHODS else None,
            )
    broadcast = np.eye(D)
    broadcast[0, 1] = bad
    raises_naming("psi_cov", method, psi, rewards, broadcast, sensors)


# ----------------------------------------------------------------------------------------------
# Method and options
# ----------------------------------------------------------------------------------------------
def test_unknown_method(batch) -> None:
    psi, rewards, psi_cov, _ = batch
    for bad in ("REINFORCE", "natural-rsm", "", "gpomdp "):
        raises_naming("method", bad, psi, rewards, psi_cov)


@pytest.mark.parametrize("method", METHODS)
def test_unknown_option_names_it(method: str, batch) -> None:
    psi, rewards, psi_cov, sensors = batch
    for bad in ("lambda_rho", "Ridge", "discount"):
        raises_naming(bad, method, psi, rewards, psi_cov, sensors, **{bad: 0.1})


@pytest.mark.parametrize("method", METHODS)
def test_negative_option_names_it_even_if_unused(method: str, batch) -> None:
    """ "A negative option is a ValueError" (all options are >= 0); zero is allowed (the boundary)."""
    psi, rewards, psi_cov, sensors = batch
    for option in ("ridge", "sensor_ridge", "sensor_penalty", "gamma"):
        raises_naming(option, method, psi, rewards, psi_cov, sensors, **{option: -1e-3})
        assert np.all(np.isfinite(estimate(method, psi, rewards, psi_cov, sensors, **{option: 0.0})))


@pytest.mark.parametrize("method", METHODS)
def test_nan_option_is_rejected(method: str, batch) -> None:
    """NaN is not >= 0 (and would poison the batch silently)."""
    psi, rewards, psi_cov, sensors = batch
    for option in ("ridge", "sensor_ridge", "sensor_penalty", "gamma"):
        raises_naming(option, method, psi, rewards, psi_cov, sensors, **{option: np.nan})


@pytest.mark.parametrize("method", SENSOR_METHODS)
def test_sensor_method_without_sensors(method: str, batch) -> None:
    psi, rewards, psi_cov, _ = batch
    raises_naming("sensors", method, psi, rewards, psi_cov, None)
    raises_naming("sensors", method, psi, rewards, psi_cov)


def test_unused_options_are_accepted_and_ignored(batch) -> None:
    """ridge: rsm family and natural_sensor only; sensor_ridge/penalty: sensor methods only; gamma: gpomdp
    only. So e.g. natural must not add ridge to F_e and reinforce must not discount."""
    psi, rewards, psi_cov, sensors = batch
    users = {
        "ridge": {"baseline", "rsm", "natural_baseline", "natural_rsm", "rsm_sensor", "natural_sensor"},
        "sensor_ridge": set(SENSOR_METHODS),
        "sensor_penalty": set(SENSOR_METHODS),
        "gamma": {"gpomdp"},
    }
    for method in METHODS:
        s = sensors if method in SENSOR_METHODS else None
        plain = estimate(method, psi, rewards, psi_cov, s)
        unused = {opt: 0.7 for opt, who in users.items() if method not in who}
        np.testing.assert_allclose(estimate(method, psi, rewards, psi_cov, s, **unused), plain, rtol=1e-13, atol=1e-13)
        for opt, who in users.items():  # and the used ones do change something
            if method in who:
                assert not np.allclose(estimate(method, psi, rewards, psi_cov, s, **{opt: 0.7}), plain), (method, opt)


# ----------------------------------------------------------------------------------------------
# Too few trials: counted before any solve, both sides of every boundary
# ----------------------------------------------------------------------------------------------
def _batch(n: int, horizon: int, d: int, d_s: int, seed: int = 1):
    return random_batch(np.random.default_rng(seed), n, horizon, d, d_s, per_trial_cov=n > 0)


@pytest.mark.parametrize("method", ["natural", "natural_baseline", "natural_rsm"])
@pytest.mark.parametrize(("horizon", "d"), [(1, 4), (3, 6), (2, 5)])
def test_natural_forms_need_n_times_t_at_least_d(method: str, horizon: int, d: int) -> None:
    """n T >= d passes (finite, even where rho is underdetermined), n T < d raises naming psi / the trials."""
    n_min = -(-d // horizon)  # ceil(d / T)
    psi, rewards, psi_cov, _ = _batch(n_min, horizon, d, 0)
    assert np.all(np.isfinite(estimate(method, psi, rewards, psi_cov)))
    if (n_min - 1) * horizon < d and n_min > 1:
        psi, rewards, psi_cov, _ = _batch(n_min - 1, horizon, d, 0)
        with pytest.raises(ValueError, match=r"psi|trial|\bn\b"):
            estimate(method, psi, rewards, psi_cov)


@pytest.mark.parametrize(("ridge", "sensor_ridge"), [(0.0, 0.0), (0.5, 0.0), (0.0, 0.5), (0.5, 0.5)])
@pytest.mark.parametrize("horizon", [1, 3])
def test_natural_sensor_counting_rule(ridge: float, sensor_ridge: float, horizon: int) -> None:
    """n >= (d if ridge == 0 else 0) + 1 + (d_s if sensor_ridge == 0 else 0); sensor_penalty does not count."""
    d, d_s = 4, 3
    n_min = (d if ridge == 0 else 0) + 1 + (d_s if sensor_ridge == 0 else 0)
    opts = {"ridge": ridge, "sensor_ridge": sensor_ridge, "sensor_penalty": 0.3}
    psi, rewards, psi_cov, sensors = _batch(n_min, horizon, d, d_s)
    assert np.all(np.isfinite(estimate("natural_sensor", psi, rewards, psi_cov, sensors, **opts)))
    psi, rewards, psi_cov, sensors = _batch(n_min - 1, horizon, d, d_s) if n_min > 1 else _batch(0, horizon, d, d_s)
    with pytest.raises(ValueError, match=r"psi|trial|\bn\b"):
        estimate("natural_sensor", psi, rewards, psi_cov, sensors, **opts)


@pytest.mark.parametrize("method", ["reinforce", "gpomdp", "mean_baseline", "baseline", "rsm", "rsm_sensor"])
def test_methods_without_counting_rule_accept_a_single_trial(method: str) -> None:
    """No counting rule applies to these, so n = 1 is "enough trials": minimum norm, finite, no raise."""
    psi, rewards, psi_cov, sensors = _batch(1, 3, 4, 2)
    g = estimate(method, psi, rewards, psi_cov, sensors if method in SENSOR_METHODS else None)
    assert g.shape == (4,) and np.all(np.isfinite(g))
    np.testing.assert_allclose(g, reference(method, psi, rewards, psi_cov, sensors), atol=1e-10)


# ----------------------------------------------------------------------------------------------
# Singular systems: minimum norm, never raise
# ----------------------------------------------------------------------------------------------
def test_zero_psi_column_is_solved_by_minimum_norm() -> None:
    """A parameter that never explored (psi[:, :, j] = 0) with a Sigma that does not couple j to the rest:
    the minimum-norm solution puts 0 in component j and solves the reduced problem for the rest, for
    every method (F_e, the rho system and natural_sensor's X^T X are all singular)."""
    rng = np.random.default_rng(2)
    n, horizon, d, d_s, j = 10, 2, 4, 2, 1
    psi, rewards, _, sensors = random_batch(rng, n, horizon, d, d_s)
    psi[:, :, j] = 0.0
    cov = np.diag(rng.uniform(0.5, 2.0, d))
    keep = [k for k in range(d) if k != j]
    for method in METHODS:
        s = sensors if method in SENSOR_METHODS else None
        g = estimate(method, psi, rewards, cov, s)
        reduced = estimate(method, psi[:, :, keep], rewards, cov[np.ix_(keep, keep)], s)
        assert g[j] == pytest.approx(0.0, abs=1e-9), method
        np.testing.assert_allclose(g[keep], reduced, atol=1e-8, err_msg=method)
        np.testing.assert_allclose(g, reference(method, psi, rewards, cov, sensors), atol=1e-8, err_msg=method)


def test_duplicated_sensors_give_the_deduplicated_gradient() -> None:
    """Two identical sensor columns: the system is singular but the Psi-coefficients of every least-squares
    solution are the same (the null direction (h, -h) has no Psi part, and the penalty only sees h1 + h2),
    so g must equal the one-column result; compared with numpy lstsq on [Psi, 1, s] too."""
    rng = np.random.default_rng(3)
    n, d = 9, 3
    for horizon in (1, 3):
        psi, rewards, psi_cov, sensors = random_batch(rng, n, horizon, d, 1)
        doubled = np.hstack([sensors, sensors])
        for method in SENSOR_METHODS:
            for opts in ({}, {"sensor_penalty": 0.4}):
                g = estimate(method, psi, rewards, psi_cov, doubled, **opts)
                np.testing.assert_allclose(g, estimate(method, psi, rewards, psi_cov, sensors, **opts), atol=1e-9)
        x = np.hstack([psi.sum(axis=1), np.ones((n, 1)), doubled])
        expected = np.linalg.lstsq(x, rewards.sum(axis=1), rcond=None)[0][:d]
        np.testing.assert_allclose(estimate("natural_sensor", psi, rewards, psi_cov, doubled), expected, atol=1e-9)


def test_all_zero_eligibilities_give_zero_without_raising() -> None:
    """A batch without any exploration noise (Psi = 0): W = 0, F_e = 0, X = [0, 1, S]; min norm gives g = 0."""
    psi, rewards, psi_cov, sensors = _batch(8, 3, 3, 2)
    psi = np.zeros_like(psi)
    for method in METHODS:
        g = estimate(method, psi, rewards, psi_cov, sensors if method in SENSOR_METHODS else None)
        np.testing.assert_allclose(g, 0.0, atol=1e-12, err_msg=method)


def test_identical_trials_natural_is_pinv() -> None:
    """Enough trials by count, but all identical (rank-1 F_e): natural = pinv(F_e) (1/n) sum Psi_t^T f_t."""
    psi, rewards, psi_cov, _ = _batch(1, 1, 3, 0)
    psi, rewards, psi_cov = (np.repeat(a, 5, axis=0) for a in (psi, rewards, psi_cov))
    g = estimate("natural", psi, rewards, psi_cov)
    np.testing.assert_allclose(g, np.linalg.pinv(psi[:, 0]) @ rewards[:, 0], atol=1e-10)
    for method in ("natural_baseline", "natural_rsm"):
        assert np.all(np.isfinite(estimate(method, psi, rewards, psi_cov)))


# ----------------------------------------------------------------------------------------------
# No mutation; read-only and non-float64 inputs
# ----------------------------------------------------------------------------------------------
@pytest.mark.parametrize("per_trial", [True, False])
def test_inputs_are_not_mutated_and_read_only_inputs_work(per_trial: bool) -> None:
    psi, rewards, psi_cov, sensors = random_batch(np.random.default_rng(4), N, T, D, D_S, per_trial_cov=per_trial)
    originals = [a.copy() for a in (psi, rewards, psi_cov, sensors)]
    options = {"ridge": 0.2, "sensor_ridge": 0.1, "sensor_penalty": 0.1, "gamma": 0.9}
    results = {m: estimate(m, psi, rewards, psi_cov, sensors if m in SENSOR_METHODS else None, **options) for m in METHODS}
    for before, after in zip(originals, (psi, rewards, psi_cov, sensors), strict=True):
        np.testing.assert_array_equal(before, after)
    for a in (psi, rewards, psi_cov, sensors):
        a.setflags(write=False)
    for method in METHODS:
        s = sensors if method in SENSOR_METHODS else None
        np.testing.assert_array_equal(estimate(method, psi, rewards, psi_cov, s, **options), results[method])


def test_integer_and_float32_inputs_are_computed_in_float64() -> None:
    rng = np.random.default_rng(5)
    psi = rng.integers(-3, 4, (12, 2, 3))
    rewards = rng.integers(-5, 6, (12, 2))
    sensors = rng.integers(-2, 3, (12, 2))
    cov = 2 * np.eye(3, dtype=int)
    for method in METHODS:
        s = sensors if method in SENSOR_METHODS else None
        g = estimate(method, psi, rewards, cov, s)
        assert g.dtype == np.float64
        np.testing.assert_allclose(
            g, estimate(method, psi.astype(float), rewards.astype(float), cov.astype(float), s), atol=1e-12
        )
        g32 = estimate(method, psi.astype(np.float32), rewards.astype(np.float32), cov.astype(np.float32), s)
        assert g32.dtype == np.float64
        np.testing.assert_allclose(g32, g, atol=1e-10)  # small integers are exact in float32


def test_non_symmetric_psi_cov_is_rejected():
    import numpy as np

    from sb3_rsm.estimators import estimate

    rng = np.random.default_rng(0)
    psi, rewards = rng.standard_normal((6, 1, 2)), rng.standard_normal((6, 1))
    with pytest.raises(ValueError, match="psi_cov must be symmetric"):
        estimate("natural_rsm", psi, rewards, np.array([[1.0, 0.5], [0.0, 1.0]]))
    estimate("natural_rsm", psi, rewards, np.array([[1.0, 0.5], [0.5, 1.0]]))
    # rounding noise against an exact zero (a covariance computed by a subtraction) is still symmetric
    estimate("natural_rsm", psi, rewards, np.array([[1.0, 1e-17], [0.0, 1.0]]))
