"""Seeded Monte-Carlo checks of the contract's properties (section "Properties every implementation must show").

Every tolerance is 4.5 Monte-Carlo standard errors, computed from the samples themselves. Each test
also states (and, where it is cheap, asserts) that the means/covariances of plausible wrong formulas
sit many SE away, so that the test could not pass on them: ``rejected`` demands |z| > 9 (twice the
tolerance). Draws are cached per (model, n, runs, seed) so the covariance tests reuse the batches of
the unbiasedness tests; the whole module runs in ~25 s on one core.
"""

from __future__ import annotations

from functools import cache

import numpy as np
import pytest
from test_estimators_reference import (
    LinearGaussian,
    assert_mean,
    cov_and_se,
    random_spd,
    rejected,
    run_many,
    trace_and_se,
)

Z = 4.5

# The T = 1 linear-Gaussian model of the contract: d = 2, d_s = 2, correlated Sigma (so that Sigma a,
# a and Sigma^-1 a are far apart and a transposed Sigma or a missing F^-1 shows), b = 2 and sensor
# noise a_s^T Sigma_s a_s = 1.72 both large enough that dropping either term is visible.
GENERAL = LinearGaussian(
    sigma_psi=np.array([[1.0, 0.3], [0.3, 0.5]]),
    a=np.array([1.5, -1.0]),
    b=2.0,
    sigma=0.5,
    a_s=np.array([1.0, 0.6]),
    sigma_s=np.diag([1.0, 2.0]),
)
# Same Psi-model, little noise: |a| large against sigma_v, so an RSM without the linear term (alpha = 0)
# has a variance far above the rsm limit (sigma_v^2 / n) Sigma (property 3).
QUIET = LinearGaussian(GENERAL.sigma_psi, GENERAL.a, 2.0, 0.5, np.zeros(0), np.eye(0))
# Isotropic and cannon-like anisotropic models for the eq. 2.9 baseline bias.
ISOTROPIC = LinearGaussian(np.eye(2), np.array([1.0, 0.5]), 2.0, 1.0, np.zeros(0), np.eye(0))
CANNON = LinearGaussian(np.diag([1.0, 4.0]), np.array([0.5, 1.0]), 2.0, 1.0, np.zeros(0), np.eye(0))
MODELS = {"general": GENERAL, "quiet": QUIET, "isotropic": ISOTROPIC, "cannon": CANNON}


@cache
def draws(model: str, n: int, runs: int, seed: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    return MODELS[model].draw(np.random.default_rng(seed), runs, n)


@cache
def samples(method: str, model: str, n: int, runs: int, seed: int) -> np.ndarray:
    psi, f, sensors = draws(model, n, runs, seed)
    out = run_many(method, psi, f, MODELS[model].sigma_psi, sensors)
    out.setflags(write=False)  # shared between tests through the cache
    return out


def assert_cov(cov: np.ndarray, se: np.ndarray, expected: np.ndarray, what: str) -> None:
    z = (cov - expected) / se
    assert np.all(np.abs(z) < Z), f"{what}: covariance {cov.tolist()} vs {expected.tolist()}, z = {z.round(1).tolist()}"


def cov_rejects(cov: np.ndarray, se: np.ndarray, wrong: np.ndarray) -> bool:
    return bool(np.max(np.abs((cov - wrong) / se)) > 2 * Z)


# ----------------------------------------------------------------------------------------------
# 1. Unbiasedness
# ----------------------------------------------------------------------------------------------
def test_reinforce_unbiased() -> None:
    """E[g] = Sigma a. R = 20000, n = 8: SE ~ 0.007 per component; dropping the 1/n (mean n Sigma a)
    or dividing by n - 1 (mean Sigma a n/(n-1), off by 0.17 in the first component) is > 20 SE off."""
    g = samples("reinforce", "general", 8, 20000, 1)
    assert_mean(g, GENERAL.gradient, Z, "reinforce")
    assert rejected(g, 8 * GENERAL.gradient) and rejected(g, GENERAL.gradient * 8 / 7)
    # Psi^T f / n is not the natural gradient a, nor Sigma^-1 a (a transposed / inverted metric).
    assert rejected(g, GENERAL.a) and rejected(g, np.linalg.solve(GENERAL.sigma_psi, GENERAL.a))


def _multistep(rng: np.random.Generator, runs: int, n: int, covs: np.ndarray, coupling: np.ndarray) -> tuple:
    """psi_{i,t} ~ N(0, Sigma_{i,t}); r_u = sum_t psi_t^T C[u, t] + b_u + w_u (coupling C: (T, T, d))."""
    chol = np.linalg.cholesky(covs)
    psi = np.einsum("itjk,ritk->ritj", chol, rng.standard_normal((runs, *covs.shape[:3])))
    horizon = covs.shape[1]
    rewards = np.einsum("ritj,utj->riu", psi, coupling) + np.linspace(1.0, 2.0, horizon)
    return psi, rewards + 0.5 * rng.standard_normal(rewards.shape)


def test_gpomdp_unbiased_multistep() -> None:
    """T = 3, a different fixed Sigma_{i,t} for every trial and decision, rewards caused by the current
    and earlier decisions (C[u, t] != 0 for t <= u, including delayed effects t < u).

    E[psi_t r_u] = Sigma_{i,t} C[u, t], so the true gradient is sum_{t <= u} mean_i Sigma_{i,t} C[u, t],
    and E[gpomdp_gamma] = sum_{t <= u} gamma^(u - t) mean_i Sigma_{i,t} C[u, t]. R = 20000, SE ~ 0.01.

    Rejected by the same tolerance: pairing psi_t with r_t only (drops the delayed terms, ~1.0 off), with
    the rewards after t only (u > t), gamma^u instead of gamma^(u-t), and the undiscounted mean for gamma = 0.6.
    An anti-causal probe (rewards that depend on later decisions, impossible physically but a clean
    check of the time index) must be seen by reinforce and ignored by gpomdp.
    """
    rng = np.random.default_rng(2)
    n, horizon, d = 6, 3, 2
    covs = np.stack([np.stack([random_spd(rng, d, rng.uniform(0.5, 2.0)) for _ in range(horizon)]) for _ in range(n)])
    causal = rng.uniform(0.5, 1.5, (horizon, horizon, d)) * np.tril(np.ones((horizon, horizon)))[:, :, None]
    mean_cov = covs.mean(axis=0)  # (T, d, d): mean_i Sigma_{i,t}
    lag = np.subtract.outer(np.arange(horizon), np.arange(horizon))  # u - t

    def expected(coupling: np.ndarray, weight: np.ndarray) -> np.ndarray:
        return np.einsum("ut,tjk,utk->j", weight, mean_cov, coupling)

    causal_mask = (lag >= 0).astype(float)
    truth = expected(causal, causal_mask)
    psi, rewards = _multistep(rng, 20000, n, covs, causal)
    for gamma in (1.0, 0.6):
        g = run_many("gpomdp", psi, rewards, covs, gamma=gamma)
        discounted = expected(causal, np.where(lag >= 0, gamma ** np.abs(lag), 0.0))
        assert_mean(g, discounted, Z, f"gpomdp gamma={gamma}")
        assert rejected(g, expected(causal, np.eye(horizon)))  # psi_t r_t only
        assert rejected(g, expected(causal, (lag > 0).astype(float)))  # u > t
        if gamma < 1:
            assert rejected(g, expected(causal, np.where(lag >= 0, gamma ** np.arange(horizon)[:, None], 0.0)))  # gamma^u
            assert rejected(g, truth)
    assert_mean(run_many("reinforce", psi, rewards, covs), truth, Z, "reinforce T=3")

    anti = causal + rng.uniform(0.5, 1.5, causal.shape) * np.triu(np.ones((horizon, horizon)), 1)[:, :, None]
    psi, rewards = _multistep(rng, 20000, n, covs, anti)
    g = run_many("gpomdp", psi, rewards, covs)
    assert_mean(g, expected(anti, causal_mask), Z, "gpomdp anti-causal probe")
    assert rejected(g, expected(anti, np.ones_like(causal_mask)))
    assert_mean(run_many("reinforce", psi, rewards, covs), expected(anti, np.ones_like(causal_mask)), Z, "reinforce probe")


@pytest.mark.xdist_group("general-n10-seed3")  # shares the cached samples of the natural estimators
def test_rsm_forms_unbiased_with_fitted_rho() -> None:
    """T = 1, n = 10, sensors present: rsm and rsm_sensor -> Sigma a; natural_rsm, natural_sensor and natural -> a.

    Why: f lies in the span of every feature map up to noise independent of Psi, so E[rho | Psi, S] is the
    true rho and the residual term has zero conditional mean (natural: E[(Psi^T Psi)^-1 Psi^T 1] = 0 by
    sign symmetry). SE ~ 0.005-0.02 at R = 20000. Rejected: each family's target swapped with the other's
    (a missing or extra F^-1: Sigma a = (1.2, -0.05) vs a = (1.5, -1.0)), zero (G = 0 leaves only the
    zero-mean residual term) and Sigma^-1 times the target (an inverted metric).
    """
    vanilla, natural = GENERAL.gradient, GENERAL.a
    for method, target, wrong in (
        ("rsm", vanilla, natural),
        ("rsm_sensor", vanilla, natural),
        ("natural_rsm", natural, vanilla),
        ("natural_sensor", natural, vanilla),
        ("natural", natural, vanilla),
    ):
        g = samples(method, "general", 10, 20000, 3)
        assert_mean(g, target, Z, method)
        assert rejected(g, wrong) and rejected(g, np.zeros(2))
        assert rejected(g, np.linalg.solve(GENERAL.sigma_psi, target))


def test_time_variant_forms_unbiased() -> None:
    """T = 3 with per-(trial, decision) covariances Sigma_{i,t}: r_u = psi_u^T c + b_u + [u = T] s^T a_s + w_u,
    so f_t = (sum_{u >= t} psi_u)^T c + const_t + s^T a_s + noise lies in the span of the rsm(-sensor)
    features of every decision. With F = sum_t mean_i Sigma_{i,t}:
    rsm, rsm_sensor, gpomdp -> F c; natural_rsm, natural, natural_sensor -> c; mean_baseline -> F c (1 - 1/n).

    R = 10000. Rejected: G built from the first decision only (mean_i Sigma_{i,1} c), from the mean over
    decisions instead of the sum (F c / T), and from the first trial only (sum_t Sigma_{1,t} c).
    """
    rng = np.random.default_rng(4)
    runs, n, horizon, d, d_s = 10000, 6, 3, 2, 1
    covs = np.stack([np.stack([random_spd(rng, d, rng.uniform(0.5, 2.0)) for _ in range(horizon)]) for _ in range(n)])
    c, a_s = np.array([1.0, -0.7]), np.array([1.5])
    chol = np.linalg.cholesky(covs)
    psi = np.einsum("itjk,ritk->ritj", chol, rng.standard_normal((runs, n, horizon, d)))
    sensors = rng.standard_normal((runs, n, d_s))
    rewards = psi @ c + np.array([1.0, -0.5, 2.0]) + 0.5 * rng.standard_normal((runs, n, horizon))
    rewards[:, :, -1] += sensors @ a_s
    fisher = covs.mean(axis=0).sum(axis=0)
    wrongs = (covs.mean(axis=0)[0] @ c, fisher @ c / horizon, covs[0].sum(axis=0) @ c)
    results = {}
    for method, target in (
        ("rsm", fisher @ c),
        ("rsm_sensor", fisher @ c),
        ("gpomdp", fisher @ c),
        ("mean_baseline", fisher @ c * (1 - 1 / n)),
        ("natural_rsm", c),
        ("natural", c),
        ("natural_sensor", c),
    ):
        g = results[method] = run_many(method, psi, rewards, covs, sensors)
        assert_mean(g, target, Z, method)
        if method.startswith("natural"):
            assert rejected(g, fisher @ c), method  # the natural forms carry no F
        else:
            assert all(rejected(g, w) for w in wrongs), method


def test_mean_baseline_biased_by_minus_sigma_a_over_n() -> None:
    """E[(1/n) Psi^T (f - mean f)] = Sigma a - (1/n^2) sum_i E[psi_i f_i] = Sigma a (1 - 1/n) exactly.
    n = 8: bias (-0.15, 0.006), SE ~ 0.006 at R = 20000, so the unbiased target is ~25 SE off."""
    g = samples("mean_baseline", "general", 8, 20000, 1)
    assert_mean(g, GENERAL.gradient * (1 - 1 / 8), Z, "mean_baseline")
    assert rejected(g, GENERAL.gradient)


def test_baseline_eq_2_9_bias_isotropic_closed_form() -> None:
    """Eq. 2.9 fitted from the batch: b = sum w_i f_i / sum w_i with w_i = |psi_i|^2. Flipping the sign of
    one psi_i shows E[g] = Sigma a - (1/n) E[sum_i w_i psi_i psi_i^T / sum_j w_j] a.

    For Sigma = I, w_i ~ chi^2_d = 2 Gamma(d/2): with Dirichlet weights, E[sum w_i^2 / sum w_j] =
    n d (d + 2) / (n d + 2), so E[g] = a (1 - (d + 2) / (n d + 2)); d = 2, n = 8: a (1 - 2/9), a bias of
    22% of the gradient. SE ~ 0.004 at R = 20000; the mean_baseline bias (1/8) a is > 12 SE away.
    """
    n, d = 8, 2
    g = samples("baseline", "isotropic", n, 20000, 5)
    assert_mean(g, ISOTROPIC.gradient * (1 - (d + 2) / (n * d + 2)), Z, "baseline isotropic")
    assert rejected(g, ISOTROPIC.gradient) and rejected(g, ISOTROPIC.gradient * (1 - 1 / n))


def test_baseline_eq_2_9_bias_against_large_sample_estimate() -> None:
    """Cannon-like Sigma = diag(1, 4), a = (0.5, 1), n = 8: the bias -(1/n) M a with
    M = E[sum_i w_i psi_i psi_i^T / sum_j w_j] is estimated from 200000 batches of Psi alone (no estimator
    involved) and compared with the estimator's Monte-Carlo mean (combined SE). The bias is about a
    quarter of the gradient (|bias| / |Sigma a| ~ 0.27) and significantly larger than the mean_baseline's 1/n.
    """
    n = 8
    rng = np.random.default_rng(6)
    big = rng.standard_normal((200000, n, 2)) @ np.linalg.cholesky(CANNON.sigma_psi).T
    w = (big**2).sum(axis=2)
    per_batch = -np.einsum("rn,rnj,rnk,k->rj", w / w.sum(axis=1, keepdims=True), big, big, CANNON.a) / n
    bias, bias_se = per_batch.mean(axis=0), per_batch.std(axis=0, ddof=1) / np.sqrt(len(per_batch))

    g = samples("baseline", "cannon", n, 20000, 7)
    g_se = g.std(axis=0, ddof=1) / np.sqrt(len(g))
    z = (g.mean(axis=0) - CANNON.gradient - bias) / np.hypot(g_se, bias_se)
    assert np.all(np.abs(z) < Z), (g.mean(axis=0), CANNON.gradient + bias, z)

    relative = np.linalg.norm(g.mean(axis=0) - CANNON.gradient) / np.linalg.norm(CANNON.gradient)
    rel_se = np.linalg.norm(g_se) / np.linalg.norm(CANNON.gradient)
    assert relative - Z * rel_se > 0.2, relative  # "not small at the thesis's batch sizes"
    assert rejected(g, CANNON.gradient) and rejected(g, CANNON.gradient * (1 - 1 / n))


# ----------------------------------------------------------------------------------------------
# 2-5. Covariances
# ----------------------------------------------------------------------------------------------
def test_reinforce_covariance_eq_4_5() -> None:
    """Cov = (1/n)(tr(a a^T Sigma) Sigma + Sigma a a^T Sigma + (b^2 + sigma_v^2) Sigma), all four entries.

    Exact for Gaussian psi (Isserlis: E[psi psi^T (psi^T a)^2] = a^T Sigma a Sigma + 2 Sigma a a^T Sigma).
    R = 20000, n = 8; entry SE ~ 1% of the entry. Rejected (asserted): no 1/n, 1/(n-1), the
    Sigma a a^T Sigma term dropped or doubled (mean not subtracted), b^2 dropped, sigma^2 for sigma_v^2.
    """
    n, m = 8, GENERAL
    cov, se = cov_and_se(samples("reinforce", "general", n, 20000, 1))

    def formula(quad: float = 1.0, outer: float = 1.0, offset: float = m.b**2, noise: float = m.sigma_v2, k: float = n):
        ga = m.gradient
        return (quad * (m.a @ m.sigma_psi @ m.a) * m.sigma_psi + outer * np.outer(ga, ga) + (offset + noise) * m.sigma_psi) / k

    assert_cov(cov, se, formula(), "reinforce eq. 4.5")
    for wrong in (
        formula(k=1),
        formula(k=n - 1),
        formula(outer=0),
        formula(outer=2),
        formula(offset=0),
        formula(noise=m.sigma**2),
    ):
        assert cov_rejects(cov, se, wrong)


def _rsm_without_linear_term_floor(m: LinearGaussian, n: int) -> float:
    """tr of the thesis's RSM variance with alpha = 0, beta = b: the best any constant-baseline estimator
    (or an rsm whose G rho cancels its Psi alpha term, e.g. G = F_e) can do."""
    s, a = m.sigma_psi, m.a
    return float((a @ s @ a) * np.trace(s) + a @ s @ s @ a + m.sigma_v2 * np.trace(s)) / n


def test_rsm_fitted_rho_variance_approaches_sigma_v2_over_n() -> None:
    """tr Cov[rsm] with fitted rho at n = 8, 20, 60 vs the true-rho limit (sigma_v^2 / n) tr Sigma.

    The excess (tr Cov / limit - 1) must be positive (> 4.5 SE at every n: "from above"), shrink
    significantly from n = 8 to 20 to 60, and be in the range the contract quotes (~1.5, 0.4, 0.1;
    a +-50% band, the SE is 3-10% of each). The fit exactly absorbs Psi a + b, so the excess depends on
    the law of Psi only, not on a, b or sigma. R = 10000 per n.

    An rsm with the empirical G (G = F_e: then G rho cancels the Psi alpha term and the estimator is a
    weighted-baseline one) cannot get below the alpha = 0 floor, which is 12x the limit in this model:
    every tr Cov must be far below that floor.
    """
    excess, spread = [], []
    for n, band in ((8, (0.75, 2.25)), (20, (0.2, 0.6)), (60, (0.05, 0.15))):
        limit = QUIET.sigma_v2 / n * np.trace(QUIET.sigma_psi)
        tr, se = trace_and_se(samples("rsm", "quiet", n, 10000, 8))
        excess.append(tr / limit - 1)
        spread.append(se / limit)
        assert excess[-1] > Z * spread[-1], (n, excess[-1], spread[-1])
        assert band[0] < excess[-1] < band[1], (n, excess[-1])
        assert tr + Z * se < _rsm_without_linear_term_floor(QUIET, n) / 2, (n, tr)
    for k in range(2):
        assert excess[k] - excess[k + 1] > Z * np.hypot(spread[k], spread[k + 1]), excess


@pytest.mark.xdist_group("general-n10-seed3")  # shares the cached samples of the natural estimators
def test_natural_mean_a_and_covariance_eq_5_1() -> None:
    """natural (T = 1, empirical Fisher): mean a, Cov = (b^2 + sigma_v^2) Sigma^-1 / (n - d - 1) (inverse
    Wishart; the b term by rotation invariance of Psi). n = 10 keeps E|g|^4 finite (n > d + 3), so the SE
    of each entry is reliable (~1%). Rejected: denominators n - d and n - d - 2 (-12%, +17%), b^2 or the sensor
    noise dropped."""
    n, d, m = 10, 2, GENERAL
    g = samples("natural", "general", n, 20000, 3)
    assert_mean(g, m.a, Z, "natural")
    cov, se = cov_and_se(g)
    inv = np.linalg.inv(m.sigma_psi)
    assert_cov(cov, se, (m.b**2 + m.sigma_v2) * inv / (n - d - 1), "natural eq. 5.1")
    for wrong in (
        (m.b**2 + m.sigma_v2) * inv / (n - d),
        (m.b**2 + m.sigma_v2) * inv / (n - d - 2),
        m.sigma_v2 * inv / (n - d - 1),
        (m.b**2 + m.sigma**2) * inv / (n - d - 1),
    ):
        assert cov_rejects(cov, se, wrong)


@pytest.mark.xdist_group("general-n10-seed3")  # shares the cached samples of the natural estimators
def test_natural_sensor_covariance_intercept_corrected_eq_5_3() -> None:
    """natural_sensor (all options zero): Cov = sigma^2 Sigma^-1 / (n - d - d_s - 2): the intercept and the
    sensors absorb b and S a_s exactly; the remaining Psi block is sigma^2 (Psi^T M Psi)^-1 with M the
    residual projector of [1, S] (rank n - 1 - d_s, independent of Psi), an inverse Wishart.

    The thesis's eq. 5.3 is the regression on [Psi, S] without intercept. Computed here with numpy on the
    same batches, its covariance is (b^2 + sigma^2) Sigma^-1 / (n - d - d_s - 1) (exact: E[1^T M_S 1] =
    n - d_s), and the two are told apart by > 9 SE in both directions; so are the neighbouring
    denominators (n - d - d_s - 1 with sigma^2) and sigma_v^2 for sigma^2 (sensors ignored).
    n = 10, d = d_s = 2, R = 20000.
    """
    n, d, d_s, m = 10, 2, 2, GENERAL
    inv = np.linalg.inv(m.sigma_psi)
    intercept = m.sigma**2 * inv / (n - d - d_s - 2)
    eq_5_3 = (m.b**2 + m.sigma**2) * inv / (n - d - d_s - 1)

    cov, se = cov_and_se(samples("natural_sensor", "general", n, 20000, 3))
    assert_cov(cov, se, intercept, "natural_sensor")
    for wrong in (eq_5_3, m.sigma**2 * inv / (n - d - d_s - 1), m.sigma_v2 * inv / (n - d - d_s - 2)):
        assert cov_rejects(cov, se, wrong)

    psi, f, sensors = draws("general", n, 20000, 3)
    x = np.concatenate([psi[:, :, 0], sensors], axis=2)
    no_intercept = np.linalg.solve(np.einsum("rni,rnj->rij", x, x), np.einsum("rni,rn->ri", x, f[:, :, 0])[..., None])[
        :, :d, 0
    ]
    assert_mean(no_intercept, m.a, Z, "eq. 5.2 regression")
    cov, se = cov_and_se(no_intercept)
    assert_cov(cov, se, eq_5_3, "eq. 5.3 (no intercept)")
    assert cov_rejects(cov, se, intercept)
