"""Policy-gradient estimators of Lawrence (2009), per ``docs/estimators.md``.

>>> from sb3_rsm.estimators import METHODS, estimate
>>> g = estimate("rsm", psi, rewards, psi_cov)  # doctest: +SKIP

``psi`` is (n, T, d), ``rewards`` (n, T), ``psi_cov`` (d, d) or (n, T, d, d),
``sensors`` (n, d_s). The natural methods return the natural gradient
F^-1 grad V; the others the plain gradient grad V.
"""

from __future__ import annotations

import numpy as np

from sb3_rsm.estimators._batch import OPTION_DEFAULTS, make_batch, parse_options
from sb3_rsm.estimators._methods import NATURAL_METHODS, REGISTRY, SENSOR_METHODS
from sb3_rsm.estimators._steps import GradientEstimate

__all__ = [
    "METHODS",
    "NATURAL_METHODS",
    "OPTION_DEFAULTS",
    "SENSOR_METHODS",
    "GradientEstimate",
    "estimate",
    "estimate_with_stats",
    "min_trials",
]

METHODS: tuple[str, ...] = tuple(REGISTRY)


def min_trials(method: str, T: int, d: int, d_s: int = 0, **options: float) -> int:
    """The smallest n the contract allows for ``method`` (decided by counting, before any solve)."""
    _check_method(method)
    opts = parse_options(options)
    if method == "natural_sensor":
        return (d if opts["ridge"] == 0 else 0) + 1 + (d_s if opts["sensor_ridge"] == 0 else 0)
    if method in NATURAL_METHODS:
        return -(-d // T)  # n T >= d
    return 1


def estimate_with_stats(
    method: str,
    psi: np.ndarray,
    rewards: np.ndarray,
    psi_cov: np.ndarray,
    sensors: np.ndarray | None = None,
    **options: float,
) -> GradientEstimate:
    """Like :func:`estimate`, and also return the estimator's covariance and explained-variance diagnostics."""
    _check_method(method)
    opts = parse_options(options)
    batch = make_batch(psi, rewards, psi_cov, sensors)
    if method in SENSOR_METHODS and sensors is None:
        raise ValueError(f"sensors: method {method!r} needs sensor data (an (n, d_s) array), got None")
    needed = min_trials(method, batch.T, batch.d, batch.d_s, **options)
    if batch.n < needed:
        raise ValueError(
            f"psi: method {method!r} needs at least {needed} trials for T={batch.T}, d={batch.d}, "
            f"d_s={batch.d_s} and options {options or {}}; got n={batch.n}"
        )
    return REGISTRY[method](batch, opts)


def estimate(
    method: str,
    psi: np.ndarray,
    rewards: np.ndarray,
    psi_cov: np.ndarray,
    sensors: np.ndarray | None = None,
    **options: float,
) -> np.ndarray:
    """Estimate the policy gradient at pi0 from one batch of trials.

    :param method: one of :data:`METHODS`
    :param psi: eligibilities, (n, T, d)
    :param rewards: reward of each decision, (n, T)
    :param psi_cov: covariance of each eligibility, (d, d) broadcast or (n, T, d, d)
    :param sensors: encoded sensor features, (n, d_s); required by the sensor methods
    :param options: ``ridge``, ``sensor_ridge``, ``sensor_penalty``, ``gamma`` (all >= 0)
    :return: the gradient estimate, (d,) float64
    """
    return estimate_with_stats(method, psi, rewards, psi_cov, sensors, **options).gradient


def _check_method(method: str) -> None:
    if method not in REGISTRY:
        raise ValueError(f"method: unknown estimator {method!r}; choose one of {METHODS}")
