"""Desired joint paths of the dart thrower: cubic splines through the action's knots (Lawrence 2009, eq. 3.4).

Each joint's path starts at the fixed cocked posture at rest (clamped start, zero velocity) and passes through
three knots at equally spaced times up to the nominal release time; the end condition is "natural" (zero
curvature), so the path arrives at the release with the speed the knots imply. After the last knot the path
continues as a straight line with that end velocity (a follow-through, used when the release is late).

For fixed knot times the spline is linear in its values, so the path is ``q_des(t) = phi_0(t) q_0 + Phi_t a`` with
``Phi_t`` the block-diagonal ``3 x 9`` matrix of the thesis (its printed form has a typo; the blocks do not
overlap) built from the basis functions ``phi_1..3(t)``; :class:`SplinePath` tabulates these on the time grid.
"""

import numpy as np
from scipy.interpolate import CubicSpline

__all__ = ["SplinePath"]


class SplinePath:
    """Cubic-spline paths from a fixed start through ``n_knots`` knots per joint.

    :param start: the starting posture ``(n_joints,)``.
    :param knot_times: times of the knots (s), increasing and positive.
    :param times: the time grid the path is tabulated on (s).
    """

    def __init__(self, start: np.ndarray, knot_times: np.ndarray, times: np.ndarray) -> None:
        self.start = np.asarray(start, dtype=np.float64)
        self.knot_times = np.asarray(knot_times, dtype=np.float64)
        self.times = np.asarray(times, dtype=np.float64)
        self.n_joints, self.n_knots = len(self.start), len(self.knot_times)
        # The spline of the i-th unit vector of (start, knots) values is the i-th basis function.
        x = np.concatenate([[0.0], self.knot_times])
        zeros = np.zeros(len(x))
        self._unit_splines = CubicSpline(x, np.eye(len(x)), bc_type=((1, zeros), (2, zeros)), axis=0)
        # basis[:, 0] multiplies the start value, basis[:, 1:] the knots
        self.basis = self.basis_functions(self.times)

    def basis_functions(self, t: float | np.ndarray) -> np.ndarray:
        """``[phi_0(t), phi_1(t), ..., phi_k(t)]``: the path at ``t`` as a combination of start and knot values."""
        t = np.asarray(t, dtype=np.float64)
        t_end = self.knot_times[-1]
        inside = self._unit_splines(np.minimum(t, t_end))
        slope = self._unit_splines(t_end, 1)
        return inside + np.maximum(t - t_end, 0.0)[..., None] * slope

    def phi_matrix(self, t: float) -> np.ndarray:
        """The thesis's block-diagonal ``Phi_t`` (``n_joints x n_joints * n_knots``), knots joint-major."""
        phi = self.basis_functions(t)[1:]
        return np.kron(np.eye(self.n_joints), phi[None, :])

    def desired(self, knots: np.ndarray) -> np.ndarray:
        """Desired positions on the time grid, ``(T, n_joints)``, for knots ``(n_joints * n_knots,)`` joint-major."""
        knots = np.reshape(knots, (self.n_joints, self.n_knots))
        return np.outer(self.basis[:, 0], self.start) + self.basis[:, 1:] @ knots.T
