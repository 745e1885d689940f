"""Stationary Ornstein-Uhlenbeck noise, sampled exactly on the simulator's time grid (Lawrence 2009, eq. 3.6).

The thesis writes the process with a mean ``mu``, a mean-reversion rate ``lambda`` and a diffusion ``sigma``:

    x_t = mu + exp(-lambda dt) (x_{t-1} - mu) + sigma sqrt((1 - exp(-2 lambda dt)) / (2 lambda)) w_t,   w_t ~ N(0, I).

This recursion is the exact transition of the continuous process, so the samples do not depend on ``dt`` beyond the
grid they are read on. Its stationary standard deviation is ``sigma / sqrt(2 lambda)``; the environments are
calibrated in that unit (it is the typical size of the noise), and the first sample is drawn from the stationary
law so the process is stationary from the first step.
"""

from typing import NamedTuple

import numpy as np
from scipy.signal import lfilter

__all__ = ["OUParams", "ou_from_normals", "sample_ou"]


class OUParams(NamedTuple):
    """Parameters of a (vector of independent) stationary Ornstein-Uhlenbeck process(es).

    :param rate: mean-reversion rate lambda (1/s); the correlation time is ``1 / rate``.
    :param stationary_std: stationary standard deviation ``sigma / sqrt(2 lambda)`` (scalar or one per component).
    :param mean: mean mu (scalar or one per component).
    """

    rate: float
    stationary_std: float | np.ndarray
    mean: float | np.ndarray = 0.0

    @property
    def sigma(self) -> np.ndarray:
        """The diffusion parameter sigma of eq. 3.6."""
        return np.asarray(self.stationary_std, dtype=np.float64) * np.sqrt(2.0 * self.rate)


def sample_ou(rng: np.random.Generator, params: OUParams, n_steps: int, dim: int, dt: float) -> np.ndarray:
    """Draw one stationary OU path per component with the exact discretisation of eq. 3.6.

    Exactly ``n_steps * dim`` standard normals are drawn from ``rng`` (one call), so the generator's stream stays
    aligned whatever the parameters are.

    :param rng: the environment's random generator.
    :param params: process parameters (``stationary_std`` and ``mean`` broadcast against ``dim``).
    :param n_steps: number of samples on the grid ``0, dt, 2 dt, ...``.
    :param dim: number of independent components.
    :param dt: grid spacing (s).
    :return: array of shape ``(n_steps, dim)``.
    """
    return ou_from_normals(rng.standard_normal((n_steps, dim)), params, dt)


def ou_from_normals(w: np.ndarray, params: OUParams, dt: float) -> np.ndarray:
    """Turn standard normals ``(..., n_steps, dim)`` into stationary OU paths along the time axis ``-2``.

    The recursion runs independently on every path, so a batch of paths equals the paths computed one by one.
    ``w`` is overwritten.
    """
    if params.rate <= 0.0:
        raise ValueError(f"the mean-reversion rate must be positive, got {params.rate}")
    phi = np.exp(-params.rate * dt)
    # Stationary start, then x_t = phi x_{t-1} + sqrt(1 - phi^2) w_t in units of the stationary std; the
    # recursion is a first-order IIR filter, run in C by lfilter.
    w[..., 1:, :] *= np.sqrt(1.0 - phi * phi)
    unit = lfilter([1.0], [1.0, -phi], w, axis=-2)
    std = np.asarray(params.stationary_std, dtype=np.float64)
    return np.asarray(params.mean, dtype=np.float64) + unit * std
