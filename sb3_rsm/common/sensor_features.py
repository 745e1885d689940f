"""Sensor features: the encoded sensors as the estimators see them, linear or with their second-order terms.

The thesis's sensor estimators (chapter 5) explain the score linearly in the encoded sensors, S h. That holds
far from the optimum, where the score's noise is dominated by its first-order part: a miss d moves linearly
with the noise, and -d^2 changes by -2 d (J s). Near the optimum d is about 0, the first-order part vanishes
and what remains, -(J s)^2, is quadratic in the sensors: there a linear sensor model loses the sensors'
information exactly where the gradient is small and the noise matters most, and ``sensor_features="quadratic"``
keeps it.

Any function of the sensors is a valid control variate when the sensors are independent of the exploration
(E[psi phi(s)^T] = 0), so the second-order features keep the estimators unbiased. They multiply the
coefficients to fit, d_s (d_s + 3) / 2 instead of d_s, which one batch of n ~ d trials cannot carry: use them
with ``sensor_memory`` (beyond the thesis, and off by default).
"""

from __future__ import annotations

import numpy as np

__all__ = ["SENSOR_FEATURES", "check_sensor_features", "expand_sensors", "feature_dim"]

SENSOR_FEATURES: tuple[str, ...] = ("linear", "quadratic")


def check_sensor_features(features: str) -> None:
    """Raise a ValueError naming the choices unless ``features`` is one of :data:`SENSOR_FEATURES`."""
    if features not in SENSOR_FEATURES:
        raise ValueError(f"sensor_features must be one of {SENSOR_FEATURES}, got {features!r}")


def feature_dim(sensor_dim: int, features: str) -> int:
    """How many features ``sensor_dim`` encoded sensors become."""
    check_sensor_features(features)
    return sensor_dim if features == "linear" else sensor_dim * (sensor_dim + 3) // 2


def expand_sensors(sensors: np.ndarray, features: str) -> np.ndarray:
    """(n, d_s) sensors -> their features: unchanged, or followed by every product s_i s_j with i <= j."""
    check_sensor_features(features)
    if features == "linear":
        return sensors
    i, j = np.triu_indices(sensors.shape[-1])
    return np.concatenate([sensors, sensors[..., i] * sensors[..., j]], axis=-1)
