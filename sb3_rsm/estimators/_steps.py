"""The two generic steps every RSM-family estimator shares (contract, "The methods").

A method is a feature map: it supplies Phi_t (as an (n, T, m) array), G (d x m)
and the prior Lambda_rho (m x m); these functions do the rest. Singular systems
are solved by the minimum-norm least-squares solution, so that one unlucky
batch never stops a hill-climbing run.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from sb3_rsm.estimators._batch import Batch
from sb3_rsm.estimators._linalg import solve_min_norm
from sb3_rsm.estimators._prior import Prior, fit_with_prior, loo_coefficients

__all__ = ["GradientEstimate", "natural_rsm_step", "rsm_step", "solve_min_norm"]


@dataclass(frozen=True)
class GradientEstimate:
    """A gradient estimate with the estimator's own view of its quality.

    :param gradient: the estimate, shape (d,)
    :param covariance: plug-in estimate of its covariance from the per-trial
        contributions (the fitted model held fixed), shape (d, d)
    :param explained_variance: fraction of the spread of the returns explained
        by the fitted baseline / response surface / sensor regression (``nan``
        for methods that fit no model)
    :param prior_strengths: the strength of every prior block (``ridge``, ``sensor_ridge``) the fit used,
        including the ones chosen by leave-one-out
    """

    gradient: np.ndarray
    covariance: np.ndarray
    explained_variance: float
    prior_strengths: dict[str, float] = field(default_factory=dict)


def explained_fraction(returns: np.ndarray, residuals: np.ndarray) -> float:
    """1 - |residual|^2 / |f_t - mean_i f_t|^2 over all trials and decisions."""
    spread = float(np.sum((returns - returns.mean(axis=0)) ** 2))
    return 1.0 - float(np.sum(residuals**2)) / spread if spread > 0 else float("nan")


def sample_covariance_of_mean(contributions: np.ndarray) -> np.ndarray:
    """Covariance of the mean of n iid rows: S / n with S the unbiased sample covariance."""
    n = contributions.shape[0]
    if n < 2:
        return np.full((contributions.shape[1],) * 2, np.nan)
    centred = contributions - contributions.mean(axis=0)
    return centred.T @ centred / (n * (n - 1))


def _fit_response_surface(
    batch: Batch,
    phi: np.ndarray,
    weights: np.ndarray,
    prior: Prior,
    cross_fit: bool = False,
    reused: tuple[np.ndarray, np.ndarray, np.ndarray] | None = None,
) -> tuple[np.ndarray, dict]:
    """rho = (sum_t Phi_t^T W_t Phi_t + Lambda_rho)^-1 sum_t Phi_t^T W_t f_t, W_t diagonal, fitted on the independent
    units (a mirrored pair is one) and the ``reused`` rows (phi, weights, returns) of earlier steps.
    ``cross_fit``: one rho per trial, (n, m), fitted without the trial's own unit."""
    if phi.shape[2] == 0:
        return np.zeros((batch.n, 0) if cross_fit else 0), {}
    X, w, f = (batch.grouped(a) for a in (phi, weights, batch.returns))
    if reused is not None:  # earlier steps' rows, grouped like the batch's (pairs stay together)
        X, w, f = (np.concatenate([a, batch.grouped(b)]) for a, b in zip((X, w, f), reused, strict=True))
    rho, strengths = fit_with_prior(X, w, f, prior)
    if cross_fit:  # the strengths stay those chosen on the whole batch
        own = loo_coefficients(X, w, f, prior.matrix(strengths))[: batch.n // batch.unit_size]
        rho = np.repeat(own, batch.unit_size, axis=0)
    return rho, strengths


def rsm_step(
    batch: Batch,
    phi: np.ndarray,
    G: np.ndarray,
    prior: Prior,
    cross_fit: bool = False,
    reused: tuple[np.ndarray, np.ndarray, np.ndarray] | None = None,
) -> GradientEstimate:
    """Alg. 4.3 (Alg. 4.1 when T = 1): g = G rho + (1/n) sum_t Psi_t^T (f_t - Phi_t rho).

    ``cross_fit``: g = (1/n) sum_i [G rho_(-i) + sum_t psi_t^(i) (f_t^(i) - phi_t^(i) rho_(-i))] with rho_(-i) fitted
    without trial i (its pair): each term has mean grad V whatever the score, since rho_(-i) is independent of trial i.
    ``reused``: earlier steps' (phi, W, f) rows join the fit of rho only; the gradient's terms stay on-policy.
    """
    weights = np.einsum("itd,itd->it", batch.psi, batch.psi) / batch.n  # W_t = ddiag(Psi_t Psi_t^T) / n
    rho, strengths = _fit_response_surface(batch, phi, weights, prior, cross_fit, reused)
    rho_i = rho if cross_fit else np.broadcast_to(rho, (batch.n, phi.shape[2]))
    residuals = batch.returns - np.einsum("itm,im->it", phi, rho_i)
    per_trial = np.einsum("itd,it->id", batch.psi, residuals) + rho_i @ G.T  # G rho + sum_t psi_t (f_t - phi_t rho)
    gradient = per_trial.mean(axis=0)
    covariance = sample_covariance_of_mean(batch.unit_means(per_trial))
    return GradientEstimate(gradient, covariance, _model_fit(batch, phi, residuals), strengths)


def natural_rsm_step(batch: Batch, phi: np.ndarray, G: np.ndarray, prior: Prior) -> GradientEstimate:
    """Alg. 4.4 (Alg. 4.2 when T = 1): g = F^-1 G rho + (1/n) F_e^-1 sum_t Psi_t^T (f_t - Phi_t rho)."""
    fisher_inv = solve_min_norm(batch.fisher, np.eye(batch.d))
    natural_psi = batch.psi @ fisher_inv  # rows F^-1 psi_t^(i) (F is symmetric)
    weights = np.einsum("itd,itd->it", natural_psi, natural_psi) / batch.n  # W_t = ddiag(Psi_t F^-2 Psi_t^T) / n
    rho, strengths = _fit_response_surface(batch, phi, weights, prior)
    residuals = batch.returns - phi @ rho
    per_trial = solve_min_norm(batch.empirical_fisher, np.einsum("itd,it->id", batch.psi, residuals).T).T
    gradient = fisher_inv @ (G @ rho) + per_trial.mean(axis=0)
    covariance = sample_covariance_of_mean(batch.unit_means(per_trial))
    return GradientEstimate(gradient, covariance, _model_fit(batch, phi, residuals), strengths)


def _model_fit(batch: Batch, phi: np.ndarray, residuals: np.ndarray) -> float:
    return explained_fraction(batch.returns, residuals) if phi.shape[2] else float("nan")
