"""The two generic steps every RSM-family estimator shares (contract, "The methods").

A method is a feature map: it supplies Phi_t (as an (n, T, m) array), G (d x m)
and the prior Lambda_rho (m x m); these functions do the rest. Singular systems
are solved by the minimum-norm least-squares solution, so that one unlucky
batch never stops a hill-climbing run.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.linalg

from sb3_rsm.estimators._batch import Batch

__all__ = ["GradientEstimate", "natural_rsm_step", "rsm_step", "solve_min_norm"]

_MIN_PIVOT_RATIO = 1e-5  # Cholesky pivots this far apart mean a condition number near 1e10: treat as singular


@dataclass(frozen=True)
class GradientEstimate:
    """A gradient estimate with the estimator's own view of its quality.

    :param gradient: the estimate, shape (d,)
    :param covariance: plug-in estimate of its covariance from the per-trial
        contributions (the fitted model held fixed), shape (d, d)
    :param explained_variance: fraction of the spread of the returns explained
        by the fitted baseline / response surface / sensor regression (``nan``
        for methods that fit no model)
    """

    gradient: np.ndarray
    covariance: np.ndarray
    explained_variance: float


def solve_min_norm(matrix: np.ndarray, rhs: np.ndarray) -> np.ndarray:
    """x = matrix^+ rhs for a symmetric positive semi-definite ``matrix`` (every system here is one).

    A Cholesky solve when the matrix is safely positive definite (pivots within a factor
    1e5 of each other, i.e. condition number below 1e10); otherwise the minimum-norm
    least-squares solution, which is what a singular system must get.
    """
    if matrix.shape[0] == 0:
        return np.zeros((0, *rhs.shape[1:]))
    try:
        factor = np.linalg.cholesky(matrix)
    except np.linalg.LinAlgError:
        factor = None
    if factor is not None:
        pivots = np.abs(np.diag(factor))
        if pivots.min() > _MIN_PIVOT_RATIO * pivots.max():
            return scipy.linalg.cho_solve((factor, True), rhs, check_finite=False)
    return np.linalg.lstsq(matrix, rhs, rcond=None)[0]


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


def _fit_response_surface(batch: Batch, phi: np.ndarray, weights: np.ndarray, prior: np.ndarray) -> np.ndarray:
    """rho = (sum_t Phi_t^T W_t Phi_t + Lambda_rho)^-1 sum_t Phi_t^T W_t f_t, W_t diagonal."""
    m = phi.shape[2]
    if m == 0:
        return np.zeros(0)
    phi_flat, w_flat, f_flat = phi.reshape(-1, m), weights.reshape(-1), batch.returns.reshape(-1)
    weighted = phi_flat * w_flat[:, None]
    return solve_min_norm(weighted.T @ phi_flat + prior, weighted.T @ f_flat)


def rsm_step(batch: Batch, phi: np.ndarray, G: np.ndarray, prior: np.ndarray) -> GradientEstimate:
    """Alg. 4.3 (Alg. 4.1 when T = 1): g = G rho + (1/n) sum_t Psi_t^T (f_t - Phi_t rho)."""
    weights = np.einsum("itd,itd->it", batch.psi, batch.psi) / batch.n  # W_t = ddiag(Psi_t Psi_t^T) / n
    rho = _fit_response_surface(batch, phi, weights, prior)
    residuals = batch.returns - phi @ rho
    per_trial = np.einsum("itd,it->id", batch.psi, residuals)  # sum_t psi_t^(i) (f_t^(i) - phi_t^(i) rho)
    gradient = G @ rho + per_trial.mean(axis=0)
    return GradientEstimate(gradient, sample_covariance_of_mean(per_trial), _model_fit(batch, phi, residuals))


def natural_rsm_step(batch: Batch, phi: np.ndarray, G: np.ndarray, prior: np.ndarray) -> GradientEstimate:
    """Alg. 4.4 (Alg. 4.2 when T = 1): g = F^-1 G rho + (1/n) F_e^-1 sum_t Psi_t^T (f_t - Phi_t rho)."""
    fisher_inv = solve_min_norm(batch.fisher, np.eye(batch.d))
    natural_psi = batch.psi @ fisher_inv  # rows F^-1 psi_t^(i) (F is symmetric)
    weights = np.einsum("itd,itd->it", natural_psi, natural_psi) / batch.n  # W_t = ddiag(Psi_t F^-2 Psi_t^T) / n
    rho = _fit_response_surface(batch, phi, weights, prior)
    residuals = batch.returns - phi @ rho
    per_trial = solve_min_norm(batch.empirical_fisher, np.einsum("itd,it->id", batch.psi, residuals).T).T
    gradient = fisher_inv @ (G @ rho) + per_trial.mean(axis=0)
    return GradientEstimate(gradient, sample_covariance_of_mean(per_trial), _model_fit(batch, phi, residuals))


def _model_fit(batch: Batch, phi: np.ndarray, residuals: np.ndarray) -> float:
    return explained_fraction(batch.returns, residuals) if phi.shape[2] else float("nan")
