"""The one linear solve every estimator uses."""

from __future__ import annotations

import numpy as np
import scipy.linalg

__all__ = ["solve_min_norm"]

_MIN_PIVOT_RATIO = 1e-5  # Cholesky pivots this far apart mean a condition number near 1e10: treat as singular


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
