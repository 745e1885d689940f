"""The exact expected score of a Gaussian policy on the cannon task, its gradient and its maximiser.

:func:`expected_score` and :func:`expected_score_grad` integrate the score over the executed control by
Gauss-Hermite quadrature, :func:`optimal_policy` finds the exact maximiser, and :func:`eq33_optimum` is the thesis's
approximate optimum (eq. 3.3). Their ``cov`` is the total noise covariance around the policy mean,
:func:`total_noise_cov`'s.
"""

from __future__ import annotations

import functools
from typing import NamedTuple

import numpy as np
from numpy.polynomial.hermite_e import hermegauss
from numpy.typing import ArrayLike, NDArray
from scipy.optimize import minimize

from envs.cannon.task import _DEG, G0, _as_cov, _as_n_points, _as_policy, _as_target, _psd_cholesky

__all__ = ["DEFAULT_N_POINTS", "CannonOptimum", "eq33_optimum", "expected_score", "expected_score_grad", "optimal_policy"]

DEFAULT_N_POINTS: int = 24
"""Default Gauss-Hermite points per axis of :func:`expected_score` (see its docstring for the accuracy)."""


@functools.lru_cache(maxsize=8)
def _gauss_hermite(n: int) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """The n Gauss-Hermite nodes and weights for the standard normal (weights summing to 1), computed once per n."""
    x, w = hermegauss(n)  # weight exp(-x^2 / 2); sum(w) = sqrt(2 pi)
    x.setflags(write=False)
    w = w / np.sqrt(2.0 * np.pi)
    w.setflags(write=False)
    return x, w


def _quadrature(
    pi: NDArray[np.float64], cov: NDArray[np.float64], n: int
) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64]]:
    """Tensor-product Gauss-Hermite nodes for u ~ N(pi, cov).

    Returns the angle nodes in radians, shape (..., n, 1), the speed nodes, shape (..., n, n), and the
    normalised product weights, shape (n, n). The angle depends on the first standard-normal coordinate only
    (lower-triangular factor), the speed on both.
    """
    x, w = _gauss_hermite(n)
    lf = _psd_cholesky(cov)
    theta = (pi[..., 0, None, None] + lf[0, 0] * x[:, None]) * _DEG
    speed = pi[..., 1, None, None] + lf[1, 0] * x[:, None] + lf[1, 1] * x[None, :]
    return theta, speed, np.outer(w, w)


def expected_score(
    pi: ArrayLike, cov: ArrayLike, target_distance: float = 1000.0, n_points: int = DEFAULT_N_POINTS
) -> NDArray[np.float64] | float:
    """Exact expected score V(pi) = -E[d^2] over controls u ~ N(pi, cov), by Gauss-Hermite quadrature.

    ``cov`` is the *total* noise covariance between the policy mean and the executed control: the exploration
    covariance for ``Cannon0``, exploration plus actuator covariance for ``Cannon1`` (see
    :func:`total_noise_cov`). Any symmetric PSD 2 x 2 matrix is accepted (correlations included, singular allowed).

    Method: write u = pi + L z with L the lower Cholesky factor of ``cov`` and z ~ N(0, I_2), and use an
    ``n_points`` x ``n_points`` tensor-product Gauss-Hermite rule in z. Along z_2 only the speed moves and the
    integrand is a polynomial of degree 4 in the speed, so 3 points are already exact there. Along z_1 the
    integrand is a degree-4 polynomial times sin(2 theta) and cos(4 theta) with theta Gaussian; Gauss-Hermite
    converges super-exponentially for such entire functions (the error falls like (4 sigma_theta)^(2n) / (2n)!
    with sigma_theta in radians). With the default 24 points the result is exact to rounding (about 1e-13
    relative) for angle standard deviations up to tens of degrees, far beyond every setting of the thesis.

    Args:
        pi: policy mean(s), shape (..., 2): (angle in deg, speed in m/s). Batches evaluate elementwise.
        cov: total noise covariance, 2 x 2 (or its length-2 diagonal), units deg^2 and (m/s)^2.
        target_distance: d0 in metres.
        n_points: Gauss-Hermite points per axis.

    Returns:
        V(pi), a float for a single policy, else an array of shape ``pi.shape[:-1]``.
    """
    p = _as_policy(pi)
    c = _as_cov(cov, "cov")
    d0 = _as_target(target_distance)
    theta, speed, w = _quadrature(p, c, _as_n_points(n_points))
    miss = speed**2 * np.sin(2.0 * theta) / G0 - d0
    value = -np.sum(w * miss**2, axis=(-2, -1))
    return float(value) if value.ndim == 0 else value


def expected_score_grad(
    pi: ArrayLike, cov: ArrayLike, target_distance: float = 1000.0, n_points: int = DEFAULT_N_POINTS
) -> NDArray[np.float64]:
    """Exact gradient dV/dpi of :func:`expected_score`, shape ``pi.shape`` (per deg and per m/s).

    Because u = pi + L z, the gradient is E[grad_u f(u)] with f(u) = -d(u)^2; this analytic integrand,
    -2 d (dd/du), is integrated with the same rule as :func:`expected_score` (still a polynomial of degree <= 4
    in the speed, so the same accuracy argument holds).
    """
    p = _as_policy(pi)
    c = _as_cov(cov, "cov")
    d0 = _as_target(target_distance)
    theta, speed, w = _quadrature(p, c, _as_n_points(n_points))
    s2, c2 = np.sin(2.0 * theta), np.cos(2.0 * theta)
    miss = speed**2 * s2 / G0 - d0
    d_angle = -2.0 * miss * (2.0 * speed**2 * c2 / G0) * _DEG  # chain rule: angle in degrees
    d_speed = -2.0 * miss * (2.0 * speed * s2 / G0)
    return np.stack([np.sum(w * d_angle, axis=(-2, -1)), np.sum(w * d_speed, axis=(-2, -1))], axis=-1)


def _hessian_fd(pi: NDArray[np.float64], cov: NDArray[np.float64], d0: float) -> NDArray[np.float64]:
    """Hessian of V at pi by central differences of the exact gradient (steps 1e-3 deg, 1e-3 m/s)."""
    h = 1e-3
    cols = [(expected_score_grad(pi + h * e, cov, d0) - expected_score_grad(pi - h * e, cov, d0)) / (2 * h) for e in np.eye(2)]
    hess = np.column_stack(cols)
    return 0.5 * (hess + hess.T)


def eq33_optimum(cov: ArrayLike, target_distance: float = 1000.0) -> NDArray[np.float64]:
    """The thesis's approximate optimum, eq. 3.3: (45 deg, sqrt(d0 g0 (1 - 2 s_th^2) / (1 - 4 s_th^2) - 3 s_v^2)).

    s_th^2 = cov[0, 0] converted to rad^2 and s_v^2 = cov[1, 1]; the correlation, if any, is ignored (eq. 3.3 is
    derived for a diagonal covariance from a truncated Taylor expansion of V). The thesis prints the diagonal of
    Sigma_u as (sigma_v^2, sigma_theta^2); here the order is the action's, (angle, speed).

    Raises:
        ValueError: if the formula has no real solution (4 s_th^2 >= 1 or a negative radicand).
    """
    c = _as_cov(cov, "cov")
    d0 = _as_target(target_distance)
    s_th2 = c[0, 0] * _DEG**2
    s_v2 = c[1, 1]
    if 4.0 * s_th2 >= 1.0:
        raise ValueError(f"eq. 3.3 needs 4 sigma_theta^2 < 1 rad^2, got sigma_theta^2 = {s_th2:.4g} rad^2")
    radicand = d0 * G0 * (1.0 - 2.0 * s_th2) / (1.0 - 4.0 * s_th2) - 3.0 * s_v2
    if radicand <= 0:
        raise ValueError(f"eq. 3.3 has no real speed for cov={c.tolist()} and target_distance={d0}")
    return np.array([45.0, np.sqrt(radicand)])


class CannonOptimum(NamedTuple):
    """Result of :func:`optimal_policy`."""

    policy: NDArray[np.float64]
    """The maximiser (angle in deg, speed in m/s)."""
    value: float
    """V at the maximiser, i.e. minus the smallest achievable E[d^2]."""


def optimal_policy(cov: ArrayLike, target_distance: float = 1000.0) -> CannonOptimum:
    """The exact maximiser of :func:`expected_score` for a total noise covariance ``cov``.

    BFGS with the analytic gradient, started from the eq. 3.3 point (or, where eq. 3.3 has no solution, from
    45 deg on the noise-free curve of eq. 3.2). 45 deg is always a stationary angle for a diagonal ``cov``
    (V is symmetric under angle -> 90 - angle), so that start can end on a saddle: whenever the Hessian
    there (central differences of the exact gradient) has a positive eigenvalue, the search restarts on both
    sides along that eigenvector. For robustness it also restarts from a few points of the noise-free curve
    (15, 30, 60 and 75 deg). The best point wins; a tie (the mirror pair of a diagonal ``cov``, equal to within
    1e-9 relative) goes to the flatter shot. Each search ends with up to three Newton steps (Hessian by central
    differences of the exact gradient) where V is locally concave, which pins the flat direction down to
    about 1e-9 deg.
    """
    c = _as_cov(cov, "cov")
    d0 = _as_target(target_distance)
    scale = d0 * d0  # E[d^2] <= about d0^2 near sensible policies; keeps the objective O(1)

    def objective(x: NDArray[np.float64]) -> tuple[float, NDArray[np.float64]]:
        return -float(expected_score(x, c, d0)) / scale, -expected_score_grad(x, c, d0) / scale

    def run(x0: NDArray[np.float64]) -> NDArray[np.float64]:
        res = minimize(objective, x0, jac=True, method="BFGS", options={"gtol": 1e-13, "maxiter": 500})
        x = np.asarray(res.x, dtype=np.float64)
        # BFGS stalls early along the flat angle direction; polish with Newton steps on the exact gradient.
        for _ in range(3):
            hess = _hessian_fd(x, c, d0)
            if np.linalg.eigvalsh(hess)[-1] >= 0:
                break
            grad = expected_score_grad(x, c, d0)
            x_new = x - np.linalg.solve(hess, grad)
            if not np.linalg.norm(expected_score_grad(x_new, c, d0)) < np.linalg.norm(grad):
                break
            x = x_new
        return x

    try:
        start = eq33_optimum(c, d0)
    except ValueError:
        start = np.array([45.0, np.sqrt(d0 * G0)])
    candidates = [run(start)]
    hess = _hessian_fd(candidates[0], c, d0)
    eigval, eigvec = np.linalg.eigh(hess)
    if eigval[-1] > 0:  # not a maximum of V: leave along the direction of positive curvature
        step = 10.0 * eigvec[:, -1]  # 10 deg / 10 m/s: well past the saddle's neighbourhood
        candidates += [run(candidates[0] + step), run(candidates[0] - step)]
    for angle in (15.0, 30.0, 60.0, 75.0):
        candidates.append(run(np.array([angle, np.sqrt(d0 * G0 / np.sin(2.0 * angle * _DEG))])))
    values = [float(expected_score(x, c, d0)) for x in candidates]
    best = max(values)
    tol = 1e-9 * abs(best) + 1e-300
    near = [x for x, v in zip(candidates, values, strict=True) if v >= best - tol]
    x_best = min(near, key=lambda x: x[0])
    return CannonOptimum(policy=x_best, value=float(expected_score(x_best, c, d0)))
