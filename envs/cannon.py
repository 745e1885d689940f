"""The toy cannon problem of Lawrence (2009), section 3.1, as a Gymnasium environment.

Besides :class:`CannonEnv` (registered as ``Cannon0-v0`` and ``Cannon1-v0``) this module holds the exact
expected score of a Gaussian policy (:func:`expected_score`), its gradient (:func:`expected_score_grad`),
its exact maximiser (:func:`optimal_policy`), the thesis's approximate optimum (:func:`eq33_optimum`, eq. 3.3)
and the total noise covariance an environment variant adds to a given exploration covariance
(:func:`total_noise_cov`).

Conventions used everywhere in this module: a control or policy vector is ``(angle, speed)`` with the angle in
degrees and the speed in m/s, and every covariance is a 2 x 2 matrix in that order and in those units
(deg^2, deg m/s, (m/s)^2). The score of one shot is ``-d**2`` where ``d`` is the signed miss
``speed**2 * sin(2 * angle) / G0 - target_distance`` (level ground, no drag).
"""

from __future__ import annotations

from typing import Any, NamedTuple

import gymnasium as gym
import numpy as np
from gymnasium import spaces
from gymnasium.utils import EzPickle
from numpy.polynomial.hermite_e import hermegauss
from numpy.typing import ArrayLike, NDArray
from scipy.optimize import minimize

__all__ = [
    "DEFAULT_N_POINTS",
    "G0",
    "SIGMA_E",
    "SIGMA_O",
    "SIGMA_U",
    "CannonEnv",
    "CannonOptimum",
    "eq33_optimum",
    "expected_score",
    "expected_score_grad",
    "optimal_policy",
    "total_noise_cov",
]

G0: float = 9.81
"""Acceleration due to gravity g0 in m/s^2 (thesis eq. 3.1)."""

SIGMA_U: NDArray[np.float64] = np.diag([1.0, 4.0])
"""Actuator noise covariance of ``Cannon1`` (thesis section 3.1.1), order (angle, speed), units (deg^2, (m/s)^2)."""

SIGMA_O: NDArray[np.float64] = np.diag([0.1, 0.4])
"""Sensor noise covariance of ``Cannon1`` (thesis section 3.1.1), same order and units."""

SIGMA_E: dict[int, NDArray[np.float64]] = {0: np.diag([1.0, 4.0]), 1: np.diag([0.1, 0.4])}
"""The thesis's exploration covariances per variant (section 3.1.1). They are algorithm settings; the
environment never uses them. Kept here so tests, plots and configs quote one source."""

DEFAULT_N_POINTS: int = 24
"""Default Gauss-Hermite points per axis of :func:`expected_score` (see its docstring for the accuracy)."""

_DEG = np.pi / 180.0
_D_MAX = 1e150  # |miss| saturation that keeps -d**2 finite (only reachable with absurd noise covariances)
_ACTION_LOW = np.array([0.0, 0.0])  # float64 for clipping; exactly representable in the float32 Box
_ACTION_HIGH = np.array([90.0, 400.0])


# ---------------------------------------------------------------------------------------------------------------------
# Validation helpers
# ---------------------------------------------------------------------------------------------------------------------
def _as_cov(cov: ArrayLike, name: str) -> NDArray[np.float64]:
    """Return ``cov`` as a finite, symmetric, positive semi-definite 2 x 2 float64 matrix, or raise ValueError.

    A length-2 vector is read as the diagonal of a diagonal covariance.
    """
    try:
        c = np.array(cov, dtype=np.float64)
    except (TypeError, ValueError) as exc:
        raise ValueError(f"{name} must be a 2x2 covariance matrix or a length-2 diagonal, got {cov!r}") from exc
    if c.shape == (2,):
        c = np.diag(c)
    if c.shape != (2, 2):
        raise ValueError(f"{name} must be a 2x2 covariance matrix or a length-2 diagonal, got shape {c.shape}")
    if not np.all(np.isfinite(c)):
        raise ValueError(f"{name} must be finite, got {c.tolist()}")
    scale = max(float(np.max(np.abs(c))), np.finfo(np.float64).tiny)
    if abs(c[0, 1] - c[1, 0]) > 1e-12 * scale:
        raise ValueError(f"{name} must be symmetric, got {c.tolist()}")
    c = 0.5 * (c + c.T)
    if c[0, 0] < 0 or c[1, 1] < 0 or np.linalg.eigvalsh(c)[0] < -1e-12 * scale:
        raise ValueError(f"{name} must be positive semi-definite, got {c.tolist()}")
    return c


def _psd_cholesky(c: NDArray[np.float64]) -> NDArray[np.float64]:
    """Lower-triangular L with L L^T = c for a 2 x 2 PSD matrix, also when c is singular."""
    l00 = np.sqrt(max(c[0, 0], 0.0))
    l10 = c[1, 0] / l00 if l00 > 0 else 0.0
    l11 = np.sqrt(max(c[1, 1] - l10 * l10, 0.0))
    return np.array([[l00, 0.0], [l10, l11]])


def _as_target(target_distance: float) -> float:
    try:
        d0 = float(target_distance)
    except (TypeError, ValueError) as exc:
        raise ValueError(f"target_distance must be a positive finite number, got {target_distance!r}") from exc
    if not np.isfinite(d0) or d0 <= 0:
        raise ValueError(f"target_distance must be a positive finite number, got {target_distance!r}")
    return d0


def _as_policy(pi: ArrayLike) -> NDArray[np.float64]:
    try:
        p = np.asarray(pi, dtype=np.float64)
    except (TypeError, ValueError) as exc:
        raise ValueError(f"pi must be an array of shape (..., 2) (angle in deg, speed in m/s), got {pi!r}") from exc
    if p.ndim == 0 or p.shape[-1] != 2:
        raise ValueError(f"pi must have shape (..., 2) (angle in deg, speed in m/s), got shape {p.shape}")
    if not np.all(np.isfinite(p)):
        raise ValueError(f"pi must be finite, got {p.tolist()}")
    return p


def _as_n_points(n_points: int) -> int:
    if isinstance(n_points, bool) or not isinstance(n_points, int | np.integer) or n_points < 1:
        raise ValueError(f"n_points must be a positive integer, got {n_points!r}")
    return int(n_points)


def _as_scale(actuator_noise_scale: float) -> float:
    try:
        s = float(actuator_noise_scale)
    except (TypeError, ValueError) as exc:
        raise ValueError(f"actuator_noise_scale must be a finite number >= 0, got {actuator_noise_scale!r}") from exc
    if not np.isfinite(s) or s < 0:
        raise ValueError(f"actuator_noise_scale must be a finite number >= 0, got {actuator_noise_scale!r}")
    return s


def _as_variant(variant: int) -> int:
    if isinstance(variant, bool) or not isinstance(variant, int | np.integer) or int(variant) not in (0, 1):
        raise ValueError(f"variant must be 0 (Cannon0: no noise, no sensors) or 1 (Cannon1), got {variant!r}")
    return int(variant)


# ---------------------------------------------------------------------------------------------------------------------
# Exact expected score
# ---------------------------------------------------------------------------------------------------------------------
def _quadrature(
    pi: NDArray[np.float64], cov: NDArray[np.float64], n: int
) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64]]:
    """Tensor-product Gauss-Hermite nodes for u ~ N(pi, cov).

    Returns the angle nodes in radians, shape (..., n, 1), the speed nodes, shape (..., n, n), and the
    normalised product weights, shape (n, n). The angle depends on the first standard-normal coordinate only
    (lower-triangular factor), the speed on both.
    """
    x, w = hermegauss(n)  # weight exp(-x^2 / 2); sum(w) = sqrt(2 pi)
    w = w / np.sqrt(2.0 * np.pi)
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


# ---------------------------------------------------------------------------------------------------------------------
# Environment
# ---------------------------------------------------------------------------------------------------------------------
def _variant_covs(
    variant: int, actuator_cov: ArrayLike | None, sensor_cov: ArrayLike | None, actuator_noise_scale: float
) -> tuple[NDArray[np.float64], NDArray[np.float64] | None]:
    """(scaled actuator covariance, sensor covariance or None) of a configuration."""
    v = _as_variant(variant)
    scale = _as_scale(actuator_noise_scale)
    if actuator_cov is None:
        act = SIGMA_U.copy() if v == 1 else np.zeros((2, 2))
    else:
        act = _as_cov(actuator_cov, "actuator_cov")
    if sensor_cov is None:
        sen = SIGMA_O.copy() if v == 1 else None
    else:
        sen = _as_cov(sensor_cov, "sensor_cov")
    return scale * act, sen


def total_noise_cov(
    variant: int, exploration_cov: ArrayLike, actuator_noise_scale: float = 1.0, actuator_cov: ArrayLike | None = None
) -> NDArray[np.float64]:
    """Covariance of the executed control u around the policy mean pi for a given exploration covariance.

    a ~ N(pi, exploration_cov) and u = a + N(0, actuator_noise_scale * Sigma_u), so u ~ N(pi, exploration_cov +
    actuator_noise_scale * Sigma_u), where Sigma_u is ``actuator_cov`` if given, else the variant's (zero for
    variant 0, :data:`SIGMA_U` for variant 1). Pass the result to :func:`expected_score` / :func:`optimal_policy`.
    """
    act, _ = _variant_covs(variant, actuator_cov, None, actuator_noise_scale)
    return _as_cov(exploration_cov, "exploration_cov") + act


class CannonEnv(gym.Env[NDArray[np.float32], NDArray[np.float32]], EzPickle):
    r"""
    ## Description

    The toy cannon problem of Lawrence (2009), section 3.1 (figure 3.1): fire a cannonball over level ground, with
    no air drag, so that it lands on a target `target_distance` metres away (d0 = 1000 m by default). The agent
    chooses a cannon angle and a muzzle speed; the ball lands at the projectile range
    `speed**2 * sin(2 * angle) / g0` with g0 = 9.81 m/s^2 (eq. 3.1). There is a single state, and one episode is
    one policy trial consisting of one shot.

    Without noise every point of the curve speed = sqrt(d0 g0 / sin(2 angle)) hits exactly (eq. 3.2); noise in the
    executed control removes this redundancy and leaves a single best policy near 45 degrees (eq. 3.3, figure
    3.2(b)), which is why the task is the thesis's small example of the Bernstein problem.

    Two variants (section 3.1.1):

    * `Cannon0-v0` (`variant=0`): the environment executes the action exactly; the only randomness is the
      algorithm's exploration (the thesis uses Sigma_e = diag(1, 4) there). No sensors.
    * `Cannon1-v0` (`variant=1`): actuator noise, the executed control is u = a + N(0, Sigma_u) with
      Sigma_u = diag(1, 4), and a noisy sensor of that perturbation, o = (u - a) + N(0, Sigma_o) with
      Sigma_o = diag(0.1, 0.4) (thesis exploration: Sigma_e = diag(0.1, 0.4)). These are the sensor data of
      chapter 5 (Algorithms 5.1/5.2, figure 5.3).

    All vectors are ordered (angle, speed) and all covariances are in (deg^2, (m/s)^2). (The thesis's derivation
    of eq. 3.3 writes the diagonal as (sigma_v^2, sigma_theta^2); this environment uses the action's order.)

    The module also provides the exact expected score `expected_score(pi, cov)` with its gradient and exact
    optimum `optimal_policy(cov)`, where `cov = env.total_cov(exploration_cov)`.

    ## Action Space

    `Box(low=[0, 0], high=[90, 400], shape=(2,), dtype=float32)`:

    | Num | Action                      | Min | Max | Unit |
    |-----|-----------------------------|-----|-----|------|
    | 0   | desired cannon angle a_theta | 0   | 90  | deg  |
    | 1   | desired muzzle speed a_v     | 0   | 400 | m/s  |

    The bounds are the thesis's 0 <= a_theta <= pi/2 and a_v > 0; 400 m/s (a range of 16 km at 45 degrees) leaves
    a wide margin around sensible policies (45 deg, about 99 m/s at 1000 m), so SB3's clipping of Gaussian
    exploration with standard deviations of about 1 deg and 2 m/s never bites. The dtype is float32 as SB3
    recommends, but the environment does its arithmetic in float64 on the values it is given (it does not round
    them to float32). An action outside the box is clipped to it first, as the cannon's mechanical limits
    (SB3 does the same before calling `step`); the actuator noise is added after that clipping and is not
    clipped. A non-finite action raises `ValueError`.

    ## Observation Space

    `Box(-1, 1, shape=(1,), dtype=float32)`, always `[0.0]`: the task has a single state s0 and the policy is
    open loop, so the observation is a constant placeholder that carries no information.

    ## Rewards

    The reward of the single step is the trial's score r = -d^2 (m^2), d = u_v^2 sin(2 u_theta) / g0 - d0 the
    signed landing distance from the target computed from the executed control u. It is always finite: a miss
    is saturated at +-1e150 m (which only absurd user-supplied noise covariances can reach), in which case
    `info["diverged"]` is True.

    `info` of every `step` (and of `reset`) holds:

    * `"sensors"`: 1-D float64 array of length `env.sensor_dim` (2 for Cannon1: the sensor o; 0 for Cannon0). At
      `reset`, before any shot, it is zeros.

    and of every `step` also the raw streams

    * `"score"`: the trial's score -d^2 (equal to the reward),
    * `"actual_control"`: u (float64, shape (2,)),
    * `"commanded_control"`: the executed nominal action a (the action after clipping to the box),
    * `"actuator_noise"`: u - a,
    * `"landing_distance"`: the range in m, and `"miss"`: d (also as `"outcome"`, the length-1 array [d] of
      `env.outcome_dim` = 1, whose negated square is the score),
    * `"diverged"`: whether the miss was saturated.

    ## Starting State

    The single state s0; `reset` only (re)seeds the noise generator `self.np_random` (actuator and sensor noise
    are drawn from it) and returns the constant observation.

    ## Episode End

    The episode terminates (`terminated=True`) after the single step; it is never truncated.

    ## Arguments

    | Parameter | Type | Default | Description |
    |-----------|------|---------|-------------|
    | `variant` | int | `0` | 0: Cannon0 (no noise, no sensors); 1: Cannon1 (Sigma_u = diag(1, 4), Sigma_o = diag(0.1, 0.4)) |
    | `target_distance` | float | `1000.0` | d0 in metres, > 0 |
    | `actuator_cov` | 2x2 array, length-2 diagonal or None | `None` | overrides the variant's Sigma_u (zero for variant 0) |
    | `sensor_cov` | 2x2 array, length-2 diagonal or None | `None` | overrides Sigma_o; for variant 0 it adds the sensor |
    | `actuator_noise_scale` | float | `1.0` | multiplies Sigma_u, for the sweep of figure 5.3 (0.1, 0.5, 1 and 2 Sigma_u) |
    | `render_mode` | str or None | `None` | `"rgb_array"` draws the last shot's trajectory with matplotlib |

    Covariances must be finite, symmetric and positive semi-definite (singular is allowed), else `ValueError`.
    Pickling goes through the constructor arguments (`EzPickle`); the noise generator's state is not kept.

    ## Version History

    * v0: initial version (the thesis used its own simulation; this is the closed-form projectile model of eq. 3.1).
    """

    metadata = {"render_modes": ["rgb_array"], "render_fps": 1}

    def __init__(
        self,
        variant: int = 0,
        *,
        target_distance: float = 1000.0,
        actuator_cov: ArrayLike | None = None,
        sensor_cov: ArrayLike | None = None,
        actuator_noise_scale: float = 1.0,
        render_mode: str | None = None,
    ) -> None:
        EzPickle.__init__(
            self,
            variant,
            target_distance=target_distance,
            actuator_cov=actuator_cov,
            sensor_cov=sensor_cov,
            actuator_noise_scale=actuator_noise_scale,
            render_mode=render_mode,
        )
        if render_mode is not None and render_mode not in self.metadata["render_modes"]:
            raise ValueError(f"render_mode must be None or one of {self.metadata['render_modes']}, got {render_mode!r}")
        self.variant: int = _as_variant(variant)
        self.target_distance: float = _as_target(target_distance)
        self.actuator_noise_scale: float = _as_scale(actuator_noise_scale)
        self._actuator_cov, self._sensor_cov = _variant_covs(variant, actuator_cov, sensor_cov, actuator_noise_scale)
        self._actuator_factor = _psd_cholesky(self._actuator_cov)
        self._sensor_factor = None if self._sensor_cov is None else _psd_cholesky(self._sensor_cov)
        self.sensor_dim: int = 0 if self._sensor_cov is None else 2
        self.outcome_dim: int = 1  # info["outcome"] = [d]: the score is -d^2
        self.render_mode = render_mode

        self.action_space = spaces.Box(
            low=_ACTION_LOW.astype(np.float32), high=_ACTION_HIGH.astype(np.float32), shape=(2,), dtype=np.float32
        )
        self.observation_space = spaces.Box(low=-1.0, high=1.0, shape=(1,), dtype=np.float32)
        self._last_control: NDArray[np.float64] | None = None

    # -- configuration -------------------------------------------------------------------------------------------
    @property
    def actuator_cov(self) -> NDArray[np.float64]:
        """The actuator noise covariance in use (already multiplied by ``actuator_noise_scale``), a copy."""
        return self._actuator_cov.copy()

    @property
    def sensor_cov(self) -> NDArray[np.float64] | None:
        """The sensor noise covariance, or None when the environment has no sensors; a copy."""
        return None if self._sensor_cov is None else self._sensor_cov.copy()

    def total_cov(self, exploration_cov: ArrayLike) -> NDArray[np.float64]:
        """exploration_cov + this environment's actuator covariance: the covariance of u around the policy mean.

        ``expected_score(pi, env.total_cov(Sigma_e), env.target_distance)`` is the exact expected reward of the
        policy a ~ N(pi, Sigma_e) in this environment (away from the action bounds).
        """
        return _as_cov(exploration_cov, "exploration_cov") + self._actuator_cov

    # -- Gymnasium API -------------------------------------------------------------------------------------------
    def _obs(self) -> NDArray[np.float32]:
        return np.zeros(1, dtype=np.float32)

    def reset(
        self, *, seed: int | None = None, options: dict[str, Any] | None = None
    ) -> tuple[NDArray[np.float32], dict[str, Any]]:
        super().reset(seed=seed)  # the last shot stays drawn: a VecEnv films after its automatic reset
        return self._obs(), {"sensors": np.zeros(self.sensor_dim, dtype=np.float64)}

    def step(self, action: ArrayLike) -> tuple[NDArray[np.float32], float, bool, bool, dict[str, Any]]:
        try:
            a = np.asarray(action, dtype=np.float64)
        except (TypeError, ValueError) as exc:
            raise ValueError(f"action must be a length-2 array (angle in deg, speed in m/s), got {action!r}") from exc
        if a.size != 2:
            raise ValueError(f"action must be a length-2 array (angle in deg, speed in m/s), got shape {a.shape}")
        a = a.reshape(2)
        if not np.all(np.isfinite(a)):
            raise ValueError(f"action must be finite, got action={a.tolist()}")
        a = np.clip(a, _ACTION_LOW, _ACTION_HIGH)

        rng = self.np_random
        noise = self._actuator_factor @ rng.standard_normal(2)
        u = a + noise
        if self._sensor_factor is not None:
            sensors = noise + self._sensor_factor @ rng.standard_normal(2)
        else:
            sensors = np.zeros(0, dtype=np.float64)

        with np.errstate(over="ignore", invalid="ignore"):
            landing = u[1] ** 2 * np.sin(2.0 * u[0] * _DEG) / G0
            miss = landing - self.target_distance
        diverged = not (np.isfinite(miss) and abs(miss) <= _D_MAX)
        if diverged:
            miss = _D_MAX if not np.isfinite(miss) or miss > 0 else -_D_MAX
            landing = self.target_distance + miss
        score = -(float(miss) ** 2)
        self._last_control = u.copy()

        info = {
            "sensors": np.asarray(sensors, dtype=np.float64),
            "score": score,
            "actual_control": u,
            "commanded_control": a,
            "actuator_noise": noise,
            "landing_distance": float(landing),
            "miss": float(miss),
            "outcome": np.array([float(miss)]),
            "diverged": diverged,
        }
        return self._obs(), score, True, False, info

    def render(self) -> NDArray[np.uint8] | None:
        """With ``render_mode="rgb_array"``: an RGB image (H, W, 3) of the last shot's trajectory and the target.

        The last shot is kept across ``reset``, so the frame a VecEnv's video recorder takes after a step (the
        automatic reset has already run) shows that step's shot.
        """
        if self.render_mode != "rgb_array":
            return None
        from matplotlib.backends.backend_agg import FigureCanvasAgg
        from matplotlib.figure import Figure

        d0 = self.target_distance
        fig = Figure(figsize=(4.0, 2.5), dpi=80)
        canvas = FigureCanvasAgg(fig)
        ax = fig.add_subplot()
        x_max = 1.3 * d0
        if self._last_control is not None:
            theta, speed = self._last_control[0] * _DEG, self._last_control[1]
            t_flight = max(2.0 * speed * np.sin(theta) / G0, 0.0)
            t = np.linspace(0.0, t_flight, 100)
            x, y = speed * np.cos(theta) * t, speed * np.sin(theta) * t - 0.5 * G0 * t**2
            if np.all(np.isfinite(x)) and np.all(np.isfinite(y)):
                ax.plot(x, y, color="tab:blue")
                x_max = max(x_max, 1.05 * float(np.max(np.abs(x))))
        ax.plot([0.0], [0.0], "ks")
        ax.plot([d0], [0.0], "rv", markersize=8)
        ax.axhline(0.0, color="0.5", linewidth=0.8)
        ax.set_xlim(-0.05 * x_max, x_max)
        ax.set_ylim(bottom=-0.02 * x_max)
        ax.set_xlabel("distance [m]")
        ax.set_ylabel("height [m]")
        fig.tight_layout()
        canvas.draw()
        return np.ascontiguousarray(np.asarray(canvas.buffer_rgba())[..., :3])
