"""Sensor encodings for motor control (Lawrence 2009, section 5.3): velocity prediction errors and RBF projections.

A good encoding is uncorrelated with the exploration noise (the agent's own choice of action) and correlated with
the score perturbations the environment's noise causes. The velocity prediction error removes the expected effect
of the agent's own command from the sensed motion (eq. 5.8):

    e_t = v~_t - (v~_{t-1} + a^(x~_{t-1}, v~_{t-1}, u_{t-1}) dt),

where ``x~`` are the sensed (noisy) joint angles, ``v~`` velocities estimated from them, ``u`` the commanded
noise-free torques and ``a^`` a :class:`~envs._mujoco.dynamics.JointDynamics` model. Each joint's curve is then
reduced to a few numbers by dot products with Gaussian radial basis functions evenly spaced in time (section
5.3.3); with unit-peak Gaussians a feature is the velocity error accumulated under its bump (rad/s), which does not
depend on the sampling rate.
"""

import numpy as np

from envs._mujoco.dynamics import JointDynamics

__all__ = ["GaussianRBFs", "SavitzkyGolayDifferentiator", "VelocityErrorEncoder", "velocity_prediction_error"]


class SavitzkyGolayDifferentiator:
    """Velocities from sampled positions by a Savitzky-Golay filter (local polynomial least squares).

    Equal to ``scipy.signal.savgol_filter(q, window, polyorder, deriv=1, delta=dt, mode="interp", axis=-2)``: a
    fixed kernel in the interior and, within half a window of either end, the derivative of the polynomial fitted
    to the first / last ``window`` samples. The weights are computed once.

    :param dt: sampling interval (s).
    :param window: odd number of samples in the local fit.
    :param polyorder: degree of the local polynomial.
    """

    def __init__(self, dt: float, window: int = 9, polyorder: int = 2) -> None:
        if window % 2 != 1 or window <= polyorder:
            raise ValueError(f"window must be odd and larger than polyorder, got {window}, {polyorder}")
        self.dt, self.window, self.polyorder = float(dt), int(window), int(polyorder)
        # weights[k] gives the derivative at position k of a window from the window's samples
        offsets = np.arange(window, dtype=np.float64)
        weights = np.empty((window, window))
        for k in range(window):
            design = np.vander(offsets - k, polyorder + 1, increasing=True)
            weights[k] = np.linalg.pinv(design)[1] / self.dt
        self._weights = weights

    def __call__(self, q: np.ndarray) -> np.ndarray:
        """Velocities ``(..., T, n)`` from positions ``(..., T, n)`` (``T >= window``)."""
        w, h = self.window, self.window // 2
        n_samples = q.shape[-2]
        if n_samples < w:
            raise ValueError(f"{n_samples} samples are fewer than the window of {w}")
        v = np.empty_like(q, dtype=np.float64)
        windows = np.lib.stride_tricks.sliding_window_view(q, w, axis=-2)  # (..., T - w + 1, n, w)
        v[..., h : n_samples - h, :] = windows @ self._weights[h]
        v[..., :h, :] = self._weights[:h] @ q[..., :w, :]
        v[..., n_samples - h :, :] = self._weights[h + 1 :] @ q[..., n_samples - w :, :]
        return v

    def batch(self, q: np.ndarray, last: np.ndarray) -> np.ndarray:
        """Velocities of ``B`` trajectories on a common grid ``(B, T, n)``, trajectory ``b`` ending at ``last[b]``.

        Samples after ``last[b]`` are ignored (their velocities are undefined). The arithmetic of each trajectory
        does not depend on the others, so results equal those of batches of one.
        """
        w, h = self.window, self.window // 2
        n_batch, n_samples = q.shape[:2]
        last = np.asarray(last, dtype=int)
        if last.min(initial=n_samples) < w - 1 or last.max(initial=0) >= n_samples:
            raise ValueError(f"every trajectory needs {w} to {n_samples} samples")
        v = np.empty_like(q, dtype=np.float64)
        centre = self._weights[h]
        interior = v[:, h : n_samples - h]
        np.multiply(q[:, : n_samples - w + 1], centre[0], out=interior)
        for j in range(1, w):  # the interior kernel as shifted sums: elementwise, so exact per trajectory
            interior += centre[j] * q[:, j : n_samples - w + 1 + j]
        for b in range(n_batch):
            v[b, :h] = self._weights[:h] @ q[b, :w]
            end = last[b] + 1
            v[b, end - h : end] = self._weights[h + 1 :] @ q[b, end - w : end]
        return v


def velocity_prediction_error(q: np.ndarray, v: np.ndarray, tau: np.ndarray, dynamics: JointDynamics, dt: float) -> np.ndarray:
    """Eq. 5.8's difference between sensed and predicted velocity at each sample.

    :param q: sensed positions ``(..., T, n)``.
    :param v: sensed (estimated) velocities ``(..., T, n)``.
    :param tau: commanded torques ``(..., T, n)``; row ``t`` acts from sample ``t`` to ``t + 1``.
    :param dynamics: the acceleration model.
    :param dt: sampling interval (s).
    :return: errors ``(..., T, n)``; the first row, which has no prediction, is zero.
    """
    acc = dynamics.acceleration(q[..., :-1, :], v[..., :-1, :], tau[..., :-1, :])
    err = np.zeros_like(v)
    err[..., 1:, :] = v[..., 1:, :] - v[..., :-1, :] - acc * dt
    return err


class GaussianRBFs:
    """Unit-peak Gaussian bumps in time, ``exp(-(t - c_k)^2 / (2 w^2))``.

    :param centres: bump centres (s).
    :param width: standard deviation ``w`` of every bump (s).
    """

    def __init__(self, centres: np.ndarray, width: float) -> None:
        self.centres = np.asarray(centres, dtype=np.float64)
        self.width = float(width)

    @classmethod
    def evenly_spaced(cls, duration: float, n_rbf: int, width_factor: float = 0.5) -> "GaussianRBFs":
        """``n_rbf`` centres at the middles of equal slices of ``[0, duration]``, width ``width_factor`` slices."""
        spacing = duration / n_rbf
        return cls(spacing * (np.arange(n_rbf) + 0.5), width_factor * spacing)

    @property
    def n_rbf(self) -> int:
        """Number of bumps."""
        return len(self.centres)

    def basis(self, times: np.ndarray) -> np.ndarray:
        """``(T, k)`` bump values at the sample times."""
        return np.exp(-0.5 * ((np.asarray(times)[:, None] - self.centres[None, :]) / self.width) ** 2)

    def project(self, curves: np.ndarray, times: np.ndarray | None = None, basis: np.ndarray | None = None) -> np.ndarray:
        """Dot products of each curve with each bump: ``(..., T, n) -> (..., n * k)``, joint-major.

        Give the sample ``times``, or a precomputed ``basis(times)``.
        """
        if basis is None:
            if times is None:
                raise ValueError("project() needs the sample times or a precomputed basis")
            basis = self.basis(times)
        proj = np.swapaxes(curves, -1, -2) @ basis
        return proj.reshape(*proj.shape[:-2], -1)


class VelocityErrorEncoder:
    """Sensed joint angles and commanded torques -> RBF projections of the velocity prediction errors.

    :param dynamics: acceleration model (regression or exact).
    :param rbfs: the time bumps.
    :param differentiator: velocity estimator for the sensed angles.
    """

    def __init__(self, dynamics: JointDynamics, rbfs: GaussianRBFs, differentiator: SavitzkyGolayDifferentiator) -> None:
        self.dynamics, self.rbfs, self.differentiator = dynamics, rbfs, differentiator

    @property
    def dim(self) -> int:
        """Number of features."""
        return self.dynamics.n_joints * self.rbfs.n_rbf

    def errors(self, q_sensed: np.ndarray, tau_cmd: np.ndarray) -> np.ndarray:
        """The per-sample velocity prediction errors ``(..., T, n)``."""
        v_sensed = self.differentiator(q_sensed)
        return velocity_prediction_error(q_sensed, v_sensed, tau_cmd, self.dynamics, self.differentiator.dt)

    def encode(
        self, q_sensed: np.ndarray, tau_cmd: np.ndarray, times: np.ndarray, basis: np.ndarray | None = None
    ) -> tuple[np.ndarray, np.ndarray]:
        """Features ``(..., n * k)`` and the error curves ``(..., T, n)`` they summarise.

        :param q_sensed: sensed positions ``(..., T, n)``.
        :param tau_cmd: commanded torques ``(..., T, n)``.
        :param times: the sample times ``(T,)``.
        :param basis: optionally ``rbfs.basis(times)``, precomputed.
        """
        err = self.errors(q_sensed, tau_cmd)
        return self.rbfs.project(err, times, basis), err

    def encode_batch(
        self, q_sensed: np.ndarray, tau_cmd: np.ndarray, last: np.ndarray, basis: np.ndarray
    ) -> tuple[np.ndarray, np.ndarray]:
        """Features ``(B, n * k)`` and error curves ``(B, T, n)`` of trajectories on a common time grid.

        Trajectory ``b`` uses its samples ``0 .. last[b]`` (its error curve is zero after them); a batch gives
        bit-identical results to batches of one, so vectorised and one-by-one environments agree exactly.

        :param q_sensed: sensed positions ``(B, T, n)``.
        :param tau_cmd: commanded torques ``(B, T, n)``.
        :param last: index of each trajectory's last sample ``(B,)``.
        :param basis: ``rbfs.basis(times)`` of the common grid ``(T, k)``.
        """
        v = self.differentiator.batch(q_sensed, last)
        err = velocity_prediction_error(q_sensed, v, tau_cmd, self.dynamics, self.differentiator.dt)
        err[np.arange(err.shape[1])[None, :] > np.asarray(last)[:, None]] = 0.0
        features = np.empty((len(err), self.dim))
        for b in range(len(err)):
            features[b] = (err[b].T @ basis).reshape(-1)
        return features, err
