"""Seeded Monte-Carlo checks of the estimator extensions (``docs/estimators.md``, Extensions): mirrored pairs,
cross-fitted baselines and the diagonal second-order response surface.

As in ``test_estimators_properties``: tolerances are 4.5 Monte-Carlo standard errors computed from the samples,
and each test shows that a plausible wrong variant sits more than twice that away (``rejected``).

The model is the thesis's T = 1 Gaussian one with curvature: rows of Psi ~ N(0, Sigma), and
f = psi^T a + psi^T Q psi + b + w. The gradient is Sigma a and the natural gradient a (odd moments vanish). In a
mirrored pair (psi, -psi) the even part b + psi^T Q psi is the same for both trials, so it cancels from every
pair's contribution psi (f_+ - f_-) / 2, and the odd part psi^T a + (w_+ - w_-) / 2 is exactly linear.
"""

from __future__ import annotations

from functools import cache

import numpy as np
import pytest
from test_estimators_reference import assert_mean, cov_and_se, rejected, run_many, trace_and_se

from sb3_rsm.estimators import ReusedTrials, estimate, estimate_with_stats, min_trials

Z = 4.5
SIGMA = np.array([[1.0, 0.3], [0.3, 0.5]])
A = np.array([1.5, -1.0])
Q_FULL = np.array([[0.8, 0.5], [0.5, -0.6]])
B, NOISE = 2.0, 0.5
A_S = np.array([1.0, 0.6])  # sensor coefficients (sensors ~ N(0, I), independent of Psi)


@cache
def draws(n: int, runs: int, seed: int, mirrored: bool, q: str = "full", sensors: bool = False) -> tuple:
    """(runs, n, 1, d) psi, (runs, n, 1) scores, (runs, n, d_s) sensors; mirrored: rows 2k + 1 = -rows 2k."""
    rng = np.random.default_rng(seed)
    chol = np.linalg.cholesky(SIGMA)
    if mirrored:
        half = rng.standard_normal((runs, n // 2, 2)) @ chol.T
        psi = np.stack([half, -half], axis=2).reshape(runs, n, 2)
    else:
        psi = rng.standard_normal((runs, n, 2)) @ chol.T
    curvature = {"full": Q_FULL, "diag": np.diag(np.diag(Q_FULL)), "none": np.zeros((2, 2))}[q]
    s = rng.standard_normal((runs, n, 2)) if sensors else np.zeros((runs, n, 0))
    f = psi @ A + np.einsum("rni,ij,rnj->rn", psi, curvature, psi) + B + s @ A_S[: s.shape[2]]
    f = f + NOISE * rng.standard_normal((runs, n))
    for array in (psi, f, s):
        array.setflags(write=False)
    return psi[:, :, None, :], f[:, :, None], s


@cache
def samples(method: str, n: int, runs: int, seed: int, mirrored: bool, q: str = "full", sensors: bool = False, **options):
    psi, f, s = draws(n, runs, seed, mirrored, q, sensors)
    out = run_many(method, psi, f, SIGMA, s, mirrored=mirrored, **options)
    out.setflags(write=False)
    return out


# ----------------------------------------------------------------------------------------------
# Mirrored pairs
# ----------------------------------------------------------------------------------------------
def test_mirrored_estimators_reduce_to_the_pair_forms():
    """On mirrored T = 1 rows Psi^T 1_n = 0, so every constant baseline cancels: reinforce, gpomdp, mean_baseline and
    baseline are one number, (1/n) sum_k psi_k (f_+ - f_-); natural, natural_baseline and natural_rsm are the
    regression of the pairs' odd parts on psi (the linear term of natural_rsm cancels identically)."""
    psi, f, _ = draws(8, 20, 0, True)
    for r in range(20):
        pairs = psi[r, 0::2, 0] * (f[r, 0::2] - f[r, 1::2]) / 8
        plain = [estimate(m, psi[r], f[r], SIGMA, mirrored=True) for m in ("reinforce", "gpomdp", "mean_baseline", "baseline")]
        np.testing.assert_allclose(plain, np.broadcast_to(pairs.sum(axis=0), (4, 2)), rtol=1e-10, atol=1e-12)
        odd = (f[r, 0::2, 0] - f[r, 1::2, 0]) / 2
        regression = np.linalg.lstsq(psi[r, 0::2, 0], odd, rcond=None)[0]
        natural = [estimate(m, psi[r], f[r], SIGMA, mirrored=True) for m in ("natural", "natural_baseline", "natural_rsm")]
        np.testing.assert_allclose(natural, np.broadcast_to(regression, (3, 2)), rtol=1e-9, atol=1e-12)


def test_mirrored_estimators_unbiased_on_a_curved_score():
    """n = 8 mirrored, full (non-diagonal) Q: reinforce (and with it gpomdp, the two baselines) -> Sigma a; rsm ->
    Sigma a, since its slope is fitted on the pairs' odd parts, which are exactly linear; natural (and its
    baseline/RSM forms) -> a. R = 6000. Rejected: a pair form that forgot the 1/2 (2 Sigma a), and the other
    family's target. Unmirrored, the eq. 2.9 baseline on the same score is biased (see the properties tests)."""
    for method, target, wrong in (("reinforce", SIGMA @ A, A), ("rsm", SIGMA @ A, A), ("natural", A, SIGMA @ A)):
        g = samples(method, 8, 6000, 1, True)
        assert_mean(g, target, Z, f"{method} mirrored")
        assert rejected(g, 2 * target) and rejected(g, wrong)
    assert rejected(samples("baseline", 8, 6000, 2, False), SIGMA @ A)


def test_mirrored_sensor_estimators_unbiased_in_the_linear_model():
    """The sensors are independent of the pair's exploration (one draw per trial): in the linear model (Q = 0) the
    score lies in the span of rsm_sensor's and natural_sensor's regressors, so they stay unbiased. R = 4000, n = 8."""
    for method, target in (("rsm_sensor", SIGMA @ A), ("natural_sensor", A)):
        g = samples(method, 8, 4000, 3, True, "none", True)
        assert_mean(g, target, Z, f"{method} mirrored")
        assert rejected(g, 2 * target)


def _pair_formula(n: int, units: float) -> np.ndarray:
    """Cov of the mirrored reinforce: per pair psi (psi^T a + (w_+ - w_-) / 2), whose covariance is
    (a^T Sigma a) Sigma + Sigma a a^T Sigma + (sigma^2 / 2) Sigma (Isserlis), over ``units`` independent pairs."""
    ga = SIGMA @ A
    return ((A @ SIGMA @ A) * SIGMA + np.outer(ga, ga) + NOISE**2 / 2 * SIGMA) / units


def test_mirrored_reinforce_covariance_closed_form():
    """Cov = (2/n) ((a^T Sigma a) Sigma + Sigma a a^T Sigma + (sigma^2 / 2) Sigma): b and Q are gone. Rejected: the same
    per-pair covariance over n units instead of n / 2 (pairs counted as independent trials), and eq. 4.5 with b."""
    n = 8
    cov, se = cov_and_se(samples("reinforce", n, 6000, 1, True))
    z = (cov - _pair_formula(n, n / 2)) / se
    assert np.all(np.abs(z) < Z), z
    assert np.max(np.abs((cov - _pair_formula(n, n)) / se)) > 2 * Z
    ga = SIGMA @ A
    eq_4_5 = ((A @ SIGMA @ A) * SIGMA + np.outer(ga, ga) + (B**2 + NOISE**2) * SIGMA) / n
    assert np.max(np.abs((cov - eq_4_5) / se)) > 2 * Z


@pytest.mark.parametrize("method", ["reinforce", "baseline"])
def test_reported_covariance_counts_pairs_as_the_independent_unit(method):
    """E[GradientEstimate.covariance] = Cov[g] when the covariance is computed from the pairs (exact for these
    per-trial forms: the sample covariance of n / 2 iid pair means). The planted variant, the same mirrored rows
    with trials taken as independent (mirrored=False), overstates reinforce's (the even part b + psi^T Q psi is in
    every trial's contribution but cancels in the pair's; the baseline removes b, so there it is checked only to
    match). R = 4000, n = 8."""
    psi, f, _ = draws(8, 4000, 4, True)
    reported = {
        flag: np.array([estimate_with_stats(method, psi[r], f[r], SIGMA, mirrored=flag).covariance for r in range(len(psi))])
        for flag in (True, False)
    }
    g = np.array([estimate(method, psi[r], f[r], SIGMA, mirrored=True) for r in range(len(psi))])
    cov, cov_se = cov_and_se(g)
    for flag, must_match in ((True, True), (False, False))[: 2 if method == "reinforce" else 1]:
        mean, mean_se = reported[flag].mean(axis=0), reported[flag].std(axis=0, ddof=1) / np.sqrt(len(g))
        z = (mean - cov) / np.hypot(mean_se, cov_se)
        assert np.all(np.abs(z) < Z) if must_match else np.max(np.abs(z)) > 2 * Z, (flag, mean, cov, z)


def test_mirroring_reduces_variance_on_a_curved_score():
    """Same number of trials (n = 8), same curved score: the pairs cancel psi^T Q psi, which no linear surface can
    remove, while rsm's slope is fitted on the pairs' exactly linear odd parts. tr Cov of mirrored rsm must be below
    the unmirrored one by more than 4.5 SE (measured 1.3 against 2.4).

    For the constant baselines theory promises less: mirroring doubles the terms in a of eq. 4.5 (n / 2 pairs) and
    removes the curvature's, so it wins only when the curvature's spread dominates (here 1.11 against 1.33, not
    asserted)."""
    mirrored, plain = (trace_and_se(samples("rsm", 8, 6000, 1 + k, bool(1 - k))) for k in (0, 1))
    assert plain[0] - mirrored[0] > Z * np.hypot(plain[1], mirrored[1]), (mirrored, plain)


def test_mirrored_input_is_checked():
    """n odd, and rows that reuse the same sign (psi[2k + 1] = +psi[2k]: the planted wrong mirroring), are errors."""
    psi, f, _ = draws(8, 1, 0, True)
    with pytest.raises(ValueError, match="even number of trials"):
        estimate("rsm", psi[0, :7], f[0, :7], SIGMA, mirrored=True)
    same_sign = np.repeat(psi[0, 0::2], 2, axis=0)
    with pytest.raises(ValueError, match=r"rows 0 and 1 are not an antithetic pair at decision 0"):
        estimate("reinforce", same_sign, f[0], SIGMA, mirrored=True)
    with pytest.raises(ValueError, match="option 'mirrored' must be True or False"):
        estimate("reinforce", psi[0], f[0], SIGMA, mirrored="yes")
    assert min_trials("natural", 1, 2, mirrored=True) == 4 and min_trials("natural", 1, 2) == 2
    with pytest.raises(ValueError, match="needs at least 4 trials"):
        estimate("natural", psi[0, :2], f[0, :2], SIGMA, mirrored=True)


def test_mirrored_time_variant_rows_with_padding():
    """With resample="step" every decision's draw is mirrored; a trial shorter than its partner is padded with zero
    rows, which the pair check accepts. gpomdp on such a batch equals the per-trial formula."""
    rng = np.random.default_rng(5)
    half = rng.standard_normal((3, 4, 2))
    psi = np.stack([half, -half], axis=1).reshape(6, 4, 2)
    psi[1, 3] = 0.0  # trial 1 stopped after three decisions
    rewards = rng.standard_normal((6, 4))
    rewards[1, 3] = 0.0
    expected = np.einsum("itd,it->d", psi, np.cumsum(rewards[:, ::-1], axis=1)[:, ::-1]) / 6
    np.testing.assert_allclose(estimate("gpomdp", psi, rewards, np.eye(2), mirrored=True), expected)


# ----------------------------------------------------------------------------------------------
# Cross-fitted baselines
# ----------------------------------------------------------------------------------------------
def test_cross_fit_removes_the_in_batch_baseline_bias():
    """n = 4, linear score (Q = 0). In-batch: mean_baseline is off by -Sigma a / n, the eq. 2.9 baseline by O(1/n)
    (both many SE, asserted); cross_fit=True: both within 4.5 SE of Sigma a, since trial i's baseline is fitted on
    the other trials and so is independent of psi_i. R = 8000."""
    n, truth = 4, SIGMA @ A
    for method in ("mean_baseline", "baseline"):
        in_batch = samples(method, n, 8000, 6, False, "none")
        assert rejected(in_batch, truth), method
        cross = samples(method, n, 8000, 6, False, "none", cross_fit=True)
        assert_mean(cross, truth, Z, f"{method} cross_fit")
        assert rejected(cross, truth * (1 - 1 / n))
    assert_mean(samples("mean_baseline", n, 8000, 6, False, "none"), truth * (1 - 1 / n), Z, "in-batch -Sigma a / n")


def test_cross_fit_on_pairs_leaves_the_pair_out():
    """Mirrored rows, n = 4 (two pairs): cross_fit fits trial i's baseline without its partner too. The planted
    variant leaves out the trial only; its baseline then contains the partner's score f(theta - eps), which is
    correlated with psi_i, and the estimate is n / (n - 1) times reinforce (biased by Sigma a / (n - 1))."""
    n, truth = 4, SIGMA @ A
    psi, f, _ = draws(n, 8000, 7, True, "none")
    assert_mean(samples("mean_baseline", n, 8000, 7, True, "none", cross_fit=True), truth, Z, "pair cross_fit")
    returns = f[:, :, 0]
    trial_left_out = (returns.sum(axis=1, keepdims=True) - returns) / (n - 1)
    planted = np.einsum("rnd,rn->rd", psi[:, :, 0], returns - trial_left_out) / n
    assert_mean(planted, truth * n / (n - 1), Z, "planted leave-one-trial-out")
    assert rejected(planted, truth)


def test_cross_fit_matches_explicit_refits():
    """The closed form equals refitting without each unit (loops, here), for the eq. 2.9 baseline with a ridge and
    for rsm on mirrored pairs."""
    rng = np.random.default_rng(8)
    psi, rewards = rng.standard_normal((6, 2, 2)), rng.standard_normal((6, 2))
    returns = np.cumsum(rewards[:, ::-1], axis=1)[:, ::-1]
    w = (psi**2).sum(axis=2)
    g = np.zeros(2)
    for i in range(6):
        others = np.arange(6) != i
        b = (w[others] * returns[others]).sum(axis=0) / (w[others].sum(axis=0) + 6 * 0.3)  # the ridge is on n W_t
        g += np.einsum("td,t->d", psi[i], returns[i] - b) / 6
    np.testing.assert_allclose(estimate("baseline", psi, rewards, np.eye(2), ridge=0.3, cross_fit=True), g, rtol=1e-10)

    half = rng.standard_normal((4, 1, 2))
    psi = np.stack([half, -half], axis=1).reshape(8, 1, 2)
    f = rng.standard_normal((8, 1))
    g = np.zeros(2)
    for k in range(4):
        keep = np.arange(8) // 2 != k
        X = np.hstack([np.ones((6, 1)), psi[keep, 0]])
        wk = (psi[keep, 0] ** 2).sum(axis=1)
        rho = np.linalg.solve((X * wk[:, None]).T @ X, (X * wk[:, None]).T @ f[keep, 0])
        for i in (2 * k, 2 * k + 1):
            g += (rho[1:] + psi[i, 0] * (f[i, 0] - rho[0] - psi[i, 0] @ rho[1:])) / 8
    np.testing.assert_allclose(estimate("rsm", psi, f, np.eye(2), mirrored=True, cross_fit=True), g, rtol=1e-9)


# ----------------------------------------------------------------------------------------------
# Second-order response surface (quadratic="diag")
# ----------------------------------------------------------------------------------------------
def test_quadratic_surface_is_exact_on_a_diagonal_quadratic_score():
    """f = psi^T a + sum_j q_j psi_j^2 + b, no noise: the diagonal quadratic surface fits f exactly, so the residual
    term vanishes and g = G rho = F a = Sigma a in every batch (variance ~0), also with ridge="loo" (the grid holds
    0, whose left-out error is 0) and in the natural form (g = a). Plain rsm leaves the curvature in its residuals."""
    rng = np.random.default_rng(9)
    psi = rng.standard_normal((200, 8, 1, 2)) @ np.linalg.cholesky(SIGMA).T
    q = np.diag(Q_FULL)
    f = psi @ A + (psi**2) @ q + B
    for method, options, target in (
        ("rsm", {}, SIGMA @ A),
        ("rsm", {"ridge": "loo"}, SIGMA @ A),
        ("natural_rsm", {}, A),
    ):
        g = run_many(method, psi, f, SIGMA, quadratic="diag", **options)
        np.testing.assert_allclose(g, np.broadcast_to(target, g.shape), atol=1e-8, err_msg=f"{method} {options}")
    plain = run_many("rsm", psi, f, SIGMA)
    assert trace_and_se(plain)[0] > 0.05


def test_quadratic_surface_unbiased_with_noise_and_sensors():
    """Diagonal Q, noise, and (for rsm_sensor) sensors: the score is in the span of [1, psi, centred psi^2 (, s)] up
    to noise independent of Psi, and the squares' block of G is E[psi q^T] = 0, so rsm and rsm_sensor -> Sigma a,
    natural_rsm -> a. R = 4000, n = 10. Rejected: a G whose quadratic block is Sigma (psi^2 taken for psi: mean
    Sigma (a + q)), and the other family's target."""
    q = np.diag(Q_FULL)
    for method, target, sensors in (("rsm", SIGMA @ A, False), ("natural_rsm", A, False), ("rsm_sensor", SIGMA @ A, True)):
        g = samples(method, 10, 4000, 10, False, "diag", sensors, quadratic="diag")
        assert_mean(g, target, Z, f"{method} quadratic")
        wrong = SIGMA @ (A + q) if method != "natural_rsm" else A + q
        assert rejected(g, wrong) and rejected(g, SIGMA @ A if method == "natural_rsm" else A)


def test_quadratic_option_is_checked():
    psi, f, _ = draws(8, 1, 0, False)
    with pytest.raises(ValueError, match=r"option 'quadratic' must be one of \(None, 'diag'\)"):
        estimate("rsm", psi[0], f[0], SIGMA, quadratic="full")


# ----------------------------------------------------------------------------------------------
# Reuse of earlier steps' trials (importance sampling, thesis 6.2)
# ----------------------------------------------------------------------------------------------
def _reused(rng: np.random.Generator, m: int, q: np.ndarray = Q_FULL) -> ReusedTrials:
    """m trials of the same model drawn at the current policy (importance weights 1)."""
    psi = (rng.standard_normal((m, 2)) @ np.linalg.cholesky(SIGMA).T)[:, None, :]
    f = psi[:, 0] @ A + np.einsum("ni,ij,nj->n", psi[:, 0], q, psi[:, 0]) + B + NOISE * rng.standard_normal(m)
    return ReusedTrials(psi, f[:, None], np.zeros((m, 0)), np.ones(m))


def test_reused_trials_in_the_fit_keep_the_estimate_unbiased_with_cross_fit():
    """n = 4 current trials, m = 40 reused ones from the same distribution, curved score. With cross_fit the fit of
    trial i's baseline / surface holds the other current trials and the reused ones, all independent of trial i:
    baseline and rsm -> Sigma a (R = 4000). Without cross_fit the in-batch bias remains but is diluted: the eq. 2.9
    baseline's bias at n = 4 (asserted > 9 SE without reuse) is within 4.5 SE of zero with the 40 reused trials."""
    rng = np.random.default_rng(11)
    psi, f, _ = draws(4, 4000, 12, False)
    reused = [_reused(rng, 40) for _ in range(len(psi))]
    truth = SIGMA @ A
    for method in ("baseline", "rsm"):
        g = np.array([estimate(method, psi[r], f[r], SIGMA, reuse_trials=reused[r], cross_fit=True) for r in range(len(psi))])
        assert_mean(g, truth, Z, f"{method} reuse + cross_fit")
    g = np.array([estimate("baseline", psi[r], f[r], SIGMA, reuse_trials=reused[r]) for r in range(len(psi))])
    assert_mean(g, truth, Z, "baseline reuse, in-batch")
    assert rejected(samples("baseline", 4, 4000, 12, False), truth)


def test_reused_trials_reduce_the_variance_of_a_fitted_surface():
    """rsm at n = 8 on the curved score: the surface fitted on 40 more trials is closer to the best linear one, so
    tr Cov falls (measured 2.4 -> ~1.9); and with weights 0 the reused trials change nothing."""
    rng = np.random.default_rng(13)
    psi, f, _ = draws(8, 6000, 1, False)
    reused = [_reused(rng, 40) for _ in range(len(psi))]
    g = np.array([estimate("rsm", psi[r], f[r], SIGMA, reuse_trials=reused[r]) for r in range(len(psi))])
    with_reuse, plain = trace_and_se(g), trace_and_se(samples("rsm", 8, 6000, 1, False))
    assert plain[0] - with_reuse[0] > Z * np.hypot(plain[1], with_reuse[1]), (with_reuse, plain)
    zero = ReusedTrials(reused[0].psi, reused[0].rewards, reused[0].sensors, np.zeros(40))
    np.testing.assert_allclose(estimate("rsm", psi[0], f[0], SIGMA, reuse_trials=zero), samples("rsm", 8, 6000, 1, False)[0])


def test_trial_reuse_weights_are_the_likelihood_ratios():
    """TrialReuse: at the policy that drew them the weights are all 1 (ESS = m) and psi is unchanged; at a moved
    policy psi is Sigma^-1 (a - theta) and the weights are proportional to N(a; theta, s) / N(a; theta_k, s_k)
    truncated at sqrt(m) x their mean, scaled to sum to the ESS."""
    from sb3_rsm.common.reuse import TrialReuse

    rng = np.random.default_rng(14)
    theta, std = np.array([1.0, -2.0]), np.array([0.5, 2.0])
    psi = rng.standard_normal((6, 1, 2)) / std
    memory = TrialReuse(2)
    memory.add(psi, rng.standard_normal((6, 1)), np.zeros((6, 0)), theta, std)
    same = memory.trials(theta, std, 1)
    np.testing.assert_allclose(same.psi, psi)
    np.testing.assert_allclose(same.weights, np.ones(6))
    assert memory.effective_size == pytest.approx(6.0)
    new_theta, new_std = theta + np.array([0.3, 0.5]), std * 1.2
    moved = memory.trials(new_theta, new_std, 1)
    actions = theta + psi[:, 0] * std**2
    np.testing.assert_allclose(moved.psi[:, 0], (actions - new_theta) / new_std**2)

    def log_normal(x, mean, s):
        return -0.5 * np.sum(((x - mean) / s) ** 2, axis=1) - np.sum(np.log(s))

    ratio = np.exp(log_normal(actions, new_theta, new_std) - log_normal(actions, theta, std))
    truncated = np.minimum(ratio, np.sqrt(6) * ratio.mean())
    assert np.sum(truncated < ratio) == 1  # these draws have one ratio above the cap
    ratio = truncated
    np.testing.assert_allclose(moved.weights, ratio / ratio.sum() * memory.effective_size)
    assert memory.effective_size == pytest.approx(ratio.sum() ** 2 / np.sum(ratio**2))
    assert memory.trials(theta, std, 3) is None  # trials of another length are not reused
