"""Independent reference implementations and Monte-Carlo helpers for the estimator tests.

Everything here is written from ``docs/estimators.md`` (the contract) and the thesis,
in plain loops over trials and decisions, so that it shares no code path with ``sb3_rsm.estimators``.
The other ``test_estimators_*`` modules import it (pytest puts ``tests/`` on ``sys.path``); the few
tests at the bottom check the reference against itself (loops vs. the thesis's single-step matrices).
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numpy as np

from sb3_rsm.estimators import estimate

Array = np.ndarray

RSM_FAMILY = ("baseline", "rsm", "natural_baseline", "natural_rsm", "rsm_sensor")
SENSOR_METHODS = ("rsm_sensor", "natural_sensor")
NATURAL_METHODS = ("natural", "natural_baseline", "natural_rsm", "natural_sensor")


# ----------------------------------------------------------------------------------------------
# Plain-loop reference of the contract
# ----------------------------------------------------------------------------------------------
def returns_to_go(rewards: Array, gamma: float = 1.0) -> Array:
    """f_t^(i) = sum_{u >= t} gamma^(u - t) r_u^(i), written as the double loop of eq. 2.12."""
    n, horizon = rewards.shape
    f = np.zeros((n, horizon))
    for i in range(n):
        for t in range(horizon):
            for u in range(t, horizon):
                f[i, t] += gamma ** (u - t) * rewards[i, u]
    return f


def full_cov(psi_cov: Array, n: int, horizon: int) -> Array:
    """Sigma_{i,t} for every trial and decision: a (d, d) psi_cov is shared by all of them."""
    psi_cov = np.asarray(psi_cov, dtype=float)
    if psi_cov.ndim == 2:
        return np.broadcast_to(psi_cov, (n, horizon, *psi_cov.shape)).copy()
    return psi_cov.copy()


def fisher(psi_cov: Array, n: int, horizon: int) -> Array:
    """F = sum_t mean_i Sigma_{i,t} (a loop, on purpose)."""
    cov = full_cov(psi_cov, n, horizon)
    d = cov.shape[-1]
    total = np.zeros((d, d))
    for t in range(horizon):
        for i in range(n):
            total += cov[i, t] / n
    return total


def rsm_features(method: str, psi: Array, sensors: Array | None, psi_cov: Array) -> tuple[list[Array], Array]:
    """The feature matrices Phi_t (n x m) and G (d x m) of the contract's table, built row by row."""
    n, horizon, d = psi.shape
    d_s = 0 if sensors is None or method not in SENSOR_METHODS else sensors.shape[1]
    with_psi = method in ("rsm", "natural_rsm", "rsm_sensor")
    m = horizon + (d if with_psi else 0) + d_s
    phis = []
    for t in range(horizon):
        phi_t = np.zeros((n, m))
        for i in range(n):
            phi_t[i, t] = 1.0  # e_t: one constant per decision
            if with_psi:
                phi_t[i, horizon : horizon + d] = psi[i, t:].sum(axis=0)  # sum_{u >= t} psi_u
            if d_s:
                phi_t[i, horizon + d :] = sensors[i]
        phis.append(phi_t)
    big_g = np.zeros((d, m))
    if with_psi:
        big_g[:, horizon : horizon + d] = fisher(psi_cov, n, horizon)
    return phis, big_g


def rsm_regulariser(method: str, psi: Array, sensors: Array | None, m: int, options: dict) -> Array:
    """Lambda_rho: ridge * I, or blockdiag(ridge I_{T+d}, sensor_ridge I + penalty sum_t S^T Psi_t Psi_t^T S)."""
    ridge = options.get("ridge", 0.0)
    lam = ridge * np.eye(m)
    if method == "rsm_sensor" and sensors is not None and sensors.shape[1]:
        _, horizon, d = psi.shape
        k = horizon + d
        block = options.get("sensor_ridge", 0.0) * np.eye(sensors.shape[1])
        for t in range(horizon):
            cross = sensors.T @ psi[:, t, :]  # S^T Psi_t, d_s x d
            block = block + options.get("sensor_penalty", 0.0) * cross @ cross.T
        lam[k:, k:] = block
    return lam


def generic_step(
    psi: Array,
    f: Array,
    phis: Sequence[Array],
    big_g: Array,
    lam: Array,
    natural: bool,
    fisher_matrix: Array,
    rho: Array | None = None,
) -> tuple[Array, Array]:
    """Alg. 4.3 / 4.4 with the contract's corrections (Psi^T, 1/n F_e^-1), loops over i and t.

    ``rho=None`` fits rho by the weighted normal equations (minimum-norm solve); otherwise rho is
    held fixed. Returns (g, rho).
    """
    n, horizon, d = psi.shape
    m = big_g.shape[1]
    f_inv = np.linalg.pinv(fisher_matrix)
    metric = f_inv @ f_inv if natural else np.eye(d)
    if rho is None:
        lhs = lam.astype(float).copy()
        rhs = np.zeros(m)
        for t in range(horizon):
            for i in range(n):
                w_it = psi[i, t] @ metric @ psi[i, t] / n  # diagonal entry of W_t
                lhs += w_it * np.outer(phis[t][i], phis[t][i])
                rhs += w_it * phis[t][i] * f[i, t]
        rho = np.linalg.lstsq(lhs, rhs, rcond=None)[0]
    resid = np.zeros(d)
    fisher_emp = np.zeros((d, d))
    for t in range(horizon):
        for i in range(n):
            resid += psi[i, t] * (f[i, t] - phis[t][i] @ rho)
            fisher_emp += np.outer(psi[i, t], psi[i, t]) / n
    if natural:
        g = f_inv @ big_g @ rho + np.linalg.pinv(fisher_emp) @ resid / n
    else:
        g = big_g @ rho + resid / n
    return g, rho


def reference(method: str, psi: Array, rewards: Array, psi_cov: Array, sensors: Array | None = None, **options) -> Array:
    """The contract's formula for every method, independent of the implementation."""
    psi = np.asarray(psi, dtype=float)
    rewards = np.asarray(rewards, dtype=float)
    n, horizon, _ = psi.shape
    f = returns_to_go(rewards)
    if method == "reinforce":
        return sum(psi[i].sum(axis=0) * f[i, 0] for i in range(n)) / n
    if method == "gpomdp":
        fg = returns_to_go(rewards, options.get("gamma", 1.0))
        return sum(psi[i, t] * fg[i, t] for i in range(n) for t in range(horizon)) / n
    if method == "mean_baseline":
        return sum(psi[i, t] * (f[i, t] - f[:, t].mean()) for i in range(n) for t in range(horizon)) / n
    if method == "natural":
        fisher_emp = sum(np.outer(psi[i, t], psi[i, t]) for i in range(n) for t in range(horizon)) / n
        score = sum(psi[i, t] * f[i, t] for i in range(n) for t in range(horizon)) / n
        return np.linalg.pinv(fisher_emp) @ score
    if method == "natural_sensor":
        return natural_sensor_reference(psi, f[:, 0], sensors, **options)
    phis, big_g = rsm_features(method, psi, sensors, psi_cov)
    lam = rsm_regulariser(method, psi, sensors, big_g.shape[1], options)
    natural = method.startswith("natural")
    return generic_step(psi, f, phis, big_g, lam, natural, fisher(psi_cov, n, horizon))[0]


def natural_sensor_reference(psi: Array, score: Array, sensors: Array, **options) -> Array:
    """Alg. 5.1: beta = (X^T X + Lam)^-1 X^T f with X = [Psi, 1, S] and Psi the whole-trial eligibility."""
    n, _, d = psi.shape
    whole = psi.sum(axis=1)
    d_s = sensors.shape[1]
    x = np.hstack([whole, np.ones((n, 1)), sensors])
    lam = np.zeros((d + 1 + d_s, d + 1 + d_s))
    lam[:d, :d] = options.get("ridge", 0.0) * np.eye(d)
    cross = sensors.T @ whole
    lam[d + 1 :, d + 1 :] = (
        options.get("sensor_ridge", 0.0) * np.eye(d_s) + options.get("sensor_penalty", 0.0) * cross @ cross.T
    )
    beta = np.linalg.lstsq(x.T @ x + lam, x.T @ score, rcond=None)[0]
    return beta[:d]


# ----------------------------------------------------------------------------------------------
# The linear-Gaussian model of the contract (T = 1) and Monte-Carlo statistics
# ----------------------------------------------------------------------------------------------
@dataclass(frozen=True)
class LinearGaussian:
    """f = Psi a + b 1_n + S a_s + w, rows of Psi ~ N(0, Sigma), rows of S ~ N(0, Sigma_s), var w = sigma^2."""

    sigma_psi: Array
    a: Array
    b: float
    sigma: float
    a_s: Array
    sigma_s: Array

    @property
    def d(self) -> int:
        return self.a.shape[0]

    @property
    def d_s(self) -> int:
        return self.a_s.shape[0]

    @property
    def sigma_v2(self) -> float:
        """Noise only the sensors can explain plus the unexplainable noise: a_s^T Sigma_s a_s + sigma^2."""
        return float(self.a_s @ self.sigma_s @ self.a_s + self.sigma**2)

    @property
    def gradient(self) -> Array:
        return self.sigma_psi @ self.a

    def draw(self, rng: np.random.Generator, runs: int, n: int) -> tuple[Array, Array, Array]:
        """(runs, n, 1, d) eligibilities, (runs, n, 1) rewards and (runs, n, d_s) sensors, all at once."""
        psi = rng.standard_normal((runs, n, self.d)) @ np.linalg.cholesky(self.sigma_psi).T
        if self.d_s:
            sensors = rng.standard_normal((runs, n, self.d_s)) @ np.linalg.cholesky(self.sigma_s).T
        else:
            sensors = np.zeros((runs, n, 0))
        f = psi @ self.a + self.b + sensors @ self.a_s + self.sigma * rng.standard_normal((runs, n))
        return psi[:, :, None, :], f[:, :, None], sensors


def run_many(method: str, psi: Array, rewards: Array, psi_cov: Array, sensors: Array | None = None, **options) -> Array:
    """One ``estimate`` call per batch (the API is per batch), stacked into (runs, d).

    Sensors go to the sensor methods only: what the others do with them is not in the contract.
    """
    out = np.empty((psi.shape[0], psi.shape[-1]))
    use = sensors is not None and method in SENSOR_METHODS
    for r in range(psi.shape[0]):
        out[r] = estimate(method, psi[r], rewards[r], psi_cov, sensors[r] if use else None, **options)
    return out


def mean_z(samples: Array, target: Array) -> Array:
    """z-scores of the Monte-Carlo mean against ``target``: (mean - target) / (sd / sqrt(R))."""
    runs = samples.shape[0]
    se = samples.std(axis=0, ddof=1) / np.sqrt(runs)
    return (samples.mean(axis=0) - target) / se


def cov_and_se(samples: Array) -> tuple[Array, Array]:
    """Sample covariance and the standard error of each entry (from the spread of the centred products)."""
    centred = samples - samples.mean(axis=0)
    prods = centred[:, :, None] * centred[:, None, :]
    runs = samples.shape[0]
    return prods.mean(axis=0) * runs / (runs - 1), prods.std(axis=0, ddof=1) / np.sqrt(runs)


def trace_and_se(samples: Array) -> tuple[float, float]:
    """tr of the sample covariance and its standard error (spread of |g - mean g|^2 over runs)."""
    sq = ((samples - samples.mean(axis=0)) ** 2).sum(axis=1)
    runs = samples.shape[0]
    return float(sq.mean() * runs / (runs - 1)), float(sq.std(ddof=1) / np.sqrt(runs))


def assert_mean(samples: Array, target: Array, z_max: float = 4.5, what: str = "") -> None:
    z = mean_z(samples, target)
    assert np.all(np.abs(z) < z_max), f"{what}: MC mean {samples.mean(axis=0)} vs {target}, z = {z}"


def rejected(samples: Array, target: Array, z_max: float = 4.5, margin: float = 2.0) -> bool:
    """True if the same tolerance would reject ``target`` by a clear margin (|z| > margin * z_max)."""
    return bool(np.max(np.abs(mean_z(samples, target))) > margin * z_max)


def random_spd(rng: np.random.Generator, d: int, scale: float = 1.0) -> Array:
    q = rng.standard_normal((d, d))
    return scale * (q @ q.T / d + 0.5 * np.eye(d))


def random_batch(
    rng: np.random.Generator, n: int, horizon: int, d: int, d_s: int, per_trial_cov: bool = True
) -> tuple[Array, Array, Array, Array]:
    """Generic random inputs: psi, rewards, psi_cov ((n,T,d,d) all different, or (d,d)), sensors."""
    if per_trial_cov:
        psi_cov = np.stack([np.stack([random_spd(rng, d, rng.uniform(0.3, 3.0)) for _ in range(horizon)]) for _ in range(n)])
        chol = np.linalg.cholesky(psi_cov)
        psi = np.einsum("itjk,itk->itj", chol, rng.standard_normal((n, horizon, d)))
    else:
        psi_cov = random_spd(rng, d)
        psi = rng.standard_normal((n, horizon, d)) @ np.linalg.cholesky(psi_cov).T
    rewards = rng.standard_normal((n, horizon)) + psi.sum(axis=2) + 1.5
    sensors = rng.standard_normal((n, d_s))
    return psi, rewards, psi_cov, sensors


def check_all(fn: Callable[[str], None], methods: Sequence[str]) -> None:
    """Run ``fn`` for every method and report all failures at once."""
    failures = []
    for method in methods:
        try:
            fn(method)
        except AssertionError as err:  # collect, then fail with every method's message
            failures.append(f"{method}: {err}")
    assert not failures, "\n".join(failures)


# ----------------------------------------------------------------------------------------------
# Self-checks of the reference (no implementation involved)
# ----------------------------------------------------------------------------------------------
def test_reference_single_step_matches_alg_4_1_and_4_2_matrices() -> None:
    """The looped generic step at T = 1 equals Alg. 4.1/4.2 written with n x n matrices and Psi^T."""
    rng = np.random.default_rng(11)
    n, d = 9, 3
    psi, rewards, _, _ = random_batch(rng, n, 1, d, 0, per_trial_cov=False)
    sigmas = np.stack([random_spd(rng, d) for _ in range(n)])  # Sigma_i of Alg. 4.1's input
    big_psi, f = psi[:, 0], rewards[:, 0]
    phi = np.hstack([np.ones((n, 1)), big_psi])
    fm = sigmas.mean(axis=0)
    big_g = np.hstack([np.zeros((d, 1)), fm])
    ridge = 0.3
    w = np.diag(np.diag(big_psi @ big_psi.T)) / n
    rho = np.linalg.solve(phi.T @ w @ phi + ridge * np.eye(d + 1), phi.T @ w @ f)
    alg41 = big_g @ rho + big_psi.T @ (f - phi @ rho) / n
    f_inv = np.linalg.inv(fm)
    w = np.diag(np.diag(big_psi @ f_inv @ f_inv @ big_psi.T)) / n
    rho = np.linalg.solve(phi.T @ w @ phi + ridge * np.eye(d + 1), phi.T @ w @ f)
    alg42 = f_inv @ big_g @ rho + np.linalg.solve(big_psi.T @ big_psi, big_psi.T @ (f - phi @ rho))
    cov = sigmas[:, None]
    np.testing.assert_allclose(reference("rsm", psi, rewards, cov, ridge=ridge), alg41, rtol=1e-12)
    np.testing.assert_allclose(reference("natural_rsm", psi, rewards, cov, ridge=ridge), alg42, rtol=1e-12)


def test_reference_generic_step_fixed_rho_unbiased_and_true_rho_variance() -> None:
    """The generic step with the exact G and a FIXED rho is unbiased; with the true rho its covariance
    is (sigma_v^2 / n) Sigma (section 4.2.1). Both are properties of the formula, checked on the
    reference, which the identity tests then tie to the implementation to 1e-10.

    The same tolerance rejects the step with G = 0 (bias -Sigma alpha, ~60 SE here).
    """
    rng = np.random.default_rng(12)
    model = LinearGaussian(np.array([[1.0, 0.3], [0.3, 0.5]]), np.array([1.0, -0.8]), 2.0, 0.5, np.array([0.7]), np.eye(1))
    runs, n = 4000, 8
    psi, f, _ = model.draw(rng, runs, n)
    phi = np.concatenate([np.ones((runs, n, 1)), psi[:, :, 0]], axis=2)  # T = 1 rsm features
    big_g = np.hstack([np.zeros((2, 1)), model.sigma_psi])
    arbitrary = np.array([0.4, -1.0, 2.0])  # far from the optimum: still unbiased
    true_rho = np.concatenate([[model.b], model.a])

    def step(rho: Array, g_mat: Array) -> Array:
        return g_mat @ rho + np.einsum("rnd,rn->rd", psi[:, :, 0], f[:, :, 0] - phi @ rho) / n

    assert_mean(step(arbitrary, big_g), model.gradient, what="fixed rho")
    assert rejected(step(arbitrary, np.zeros_like(big_g)), model.gradient)
    at_truth = step(true_rho, big_g)
    assert_mean(at_truth, model.gradient, what="true rho")
    cov, se = cov_and_se(at_truth)
    expected = model.sigma_v2 / n * model.sigma_psi
    assert np.all(np.abs(cov - expected) < 4.5 * se), (cov, expected, se)
