"""Joint-space forward-dynamics models for predicting accelerations from sensed states (Lawrence 2009, eq. 5.6-5.7).

Eq. 5.6 writes the joint accelerations as ``a = M^-1 u + M^-1 g + M^-1 c (+ M^-1 w)``: the applied torque ``u``
through the inverse inertia, gravity ``g(x)``, Coriolis / centrifugal terms ``c(x, v)`` and the unknown noise and
external forces ``w``. A model predicts the known part from the *sensed* joint positions and velocities of the
controlled joints. Two implementations share the :class:`JointDynamics` interface (``acceleration(q, v, tau)``):

* :class:`RegressionDynamics` is the thesis's model (eq. 5.7): every entry of ``M^-1``, ``M^-1 g`` and ``M^-1 c``
  is a linear function of linear and quadratic features, of ``q`` for the first two and of ``(q, v)`` for the
  last, fitted once by least squares to MuJoCo's exact values at sampled states (:meth:`RegressionDynamics.fit`).
* :class:`ExactDynamics` asks MuJoCo at every sensed state (slow; a reference and an ablation).

Here ``g`` and ``c`` include MuJoCo's passive joint forces (springs in ``g``, damping in ``c``) and are signed as
forces on the left-hand side: ``M qacc = u + g + c`` with ``g = qfrc_passive(q, 0) - qfrc_bias(q, 0)`` and
``c = [qfrc_passive - qfrc_bias](q, v) - [qfrc_passive - qfrc_bias](q, 0)``. For models with more degrees of
freedom than the controlled joints (a floating base), the other coordinates are held at ``base_qpos`` with zero
velocity, and ``M^-1`` is restricted to the controlled rows and columns, which is exact for torques applied at
those joints only (the rest is the approximation the thesis describes for the quadruped).
"""

import functools
from collections.abc import Sequence
from typing import Protocol

import mujoco
import numpy as np

__all__ = ["ExactDynamics", "JointDynamics", "RegressionDynamics", "exact_dynamics_terms", "quadratic_features"]


class JointDynamics(Protocol):
    """Predicts the accelerations of ``n`` controlled joints."""

    n_joints: int

    def acceleration(self, q: np.ndarray, v: np.ndarray, tau: np.ndarray) -> np.ndarray:
        """Predicted ``qacc`` of the controlled joints for positions, velocities and applied torques ``(..., n)``."""
        ...


def quadratic_features(x: np.ndarray) -> np.ndarray:
    """``[1, x_i, x_i x_j (i <= j)]`` along the last axis: ``(..., d) -> (..., 1 + d + d (d + 1) / 2)``."""
    d = x.shape[-1]
    iu, ju = _triu(d)
    out = np.empty((*x.shape[:-1], 1 + d + len(iu)))
    out[..., 0] = 1.0
    out[..., 1 : 1 + d] = x
    np.multiply(x[..., iu], x[..., ju], out=out[..., 1 + d :])
    return out


@functools.lru_cache(maxsize=16)
def _triu(d: int) -> tuple[np.ndarray, np.ndarray]:
    return np.triu_indices(d)


class _JointSelection:
    """Maps controlled-joint coordinates into full ``qpos`` / ``qvel`` vectors of a model."""

    def __init__(self, model: mujoco.MjModel, joints: Sequence[str], base_qpos: np.ndarray | None = None) -> None:
        ids = [model.joint(j).id for j in joints]
        for j, i in zip(joints, ids, strict=True):
            if int(model.jnt_type[i]) not in (int(mujoco.mjtJoint.mjJNT_HINGE), int(mujoco.mjtJoint.mjJNT_SLIDE)):
                raise ValueError(f"joint {j!r} is not a hinge or slide joint")
        self.qpos_adr = model.jnt_qposadr[ids].copy()
        self.dof_adr = model.jnt_dofadr[ids].copy()
        self.base_qpos = np.array(model.qpos0 if base_qpos is None else base_qpos, dtype=np.float64)


def exact_dynamics_terms(
    model: mujoco.MjModel,
    data: mujoco.MjData,
    selection: "_JointSelection",
    q: np.ndarray,
    v: np.ndarray,
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """MuJoCo's ``M^-1`` (controlled block), ``M^-1 g`` and ``M^-1 c`` at each of the states ``q, v (N, n)``.

    :return: arrays of shapes ``(N, n, n)``, ``(N, n)``, ``(N, n)``.
    """
    q, v = np.atleast_2d(q), np.atleast_2d(v)
    n_samples, n = q.shape
    nv = model.nv
    minv, minv_g, minv_c = np.empty((n_samples, n, n)), np.empty((n_samples, n)), np.empty((n_samples, n))
    full_m = np.zeros((nv, nv))
    eye = np.eye(nv)
    rows = selection.dof_adr
    for k in range(n_samples):
        data.qpos[:] = selection.base_qpos
        data.qpos[selection.qpos_adr] = q[k]
        data.qvel[:] = 0.0
        data.ctrl[:] = 0.0
        mujoco.mj_forward(model, data)
        forces_rest = data.qfrc_passive - data.qfrc_bias
        mujoco.mj_fullM(model, data, full_m)
        inv = np.linalg.solve(full_m, eye)
        data.qvel[selection.dof_adr] = v[k]
        mujoco.mj_forward(model, data)
        forces_moving = data.qfrc_passive - data.qfrc_bias
        minv[k] = inv[np.ix_(rows, rows)]
        minv_g[k] = (inv @ forces_rest)[rows]
        minv_c[k] = (inv @ (forces_moving - forces_rest))[rows]
    return minv, minv_g, minv_c


class RegressionDynamics:
    """The linear-quadratic regression model of eq. 5.7.

    Inputs are standardised with the sample mean and spread, ``zq = (q - q_mean) / q_scale`` and
    ``zv = v / v_scale``, before the features are formed (for conditioning; the model is still linear in linear
    and quadratic terms of the raw inputs). The features of ``(q, v)`` are ordered
    ``[1, zq, zq_i zq_j (i <= j), zv, zq_i zv_j, zv_i zv_j (i <= j)]``, so those of ``q`` alone are their first
    ``F_q = 1 + n + n (n + 1) / 2`` entries.

    :param theta_minv: ``(F_q, n * n)`` coefficients of the entries of ``M^-1`` (row-major).
    :param theta_g: ``(F_q, n)`` coefficients of ``M^-1 g``.
    :param theta_c: ``(F_qv, n)`` coefficients of ``M^-1 c``.
    :param q_mean: mean of the sampled positions; also ``q_scale``, ``v_scale`` (velocities are not centred).
    """

    def __init__(
        self,
        theta_minv: np.ndarray,
        theta_g: np.ndarray,
        theta_c: np.ndarray,
        q_mean: np.ndarray,
        q_scale: np.ndarray,
        v_scale: np.ndarray,
    ) -> None:
        self.n_joints = n = len(q_mean)
        self.theta_minv = np.asarray(theta_minv)
        self.theta_g = np.asarray(theta_g)
        self.theta_c = np.asarray(theta_c)
        self.q_mean, self.q_scale, self.v_scale = np.asarray(q_mean), np.asarray(q_scale), np.asarray(v_scale)
        self.n_q_features = 1 + n + n * (n + 1) // 2
        # acceleration() uses M^-1 g and M^-1 c together, with their coefficients summed
        theta_gc = self.theta_c.copy()
        theta_gc[: self.n_q_features] += self.theta_g
        self._theta_minv_t = np.ascontiguousarray(self.theta_minv.T)
        self._theta_gc_t = np.ascontiguousarray(theta_gc.T)

    @classmethod
    def fit(
        cls,
        model: mujoco.MjModel,
        joints: Sequence[str],
        q_samples: np.ndarray,
        v_samples: np.ndarray,
        base_qpos: np.ndarray | None = None,
        ridge: float = 1e-8,
    ) -> "RegressionDynamics":
        """Fit eq. 5.7 by least squares to MuJoCo's exact terms at the sampled states (the pre-processing phase).

        :param model: the simulated model.
        :param joints: controlled joint names (the order of ``q``, ``v`` and ``tau``).
        :param q_samples: ``(N, n)`` sampled joint positions, from the states policies visit.
        :param v_samples: ``(N, n)`` sampled joint velocities.
        :param base_qpos: ``qpos`` used for the uncontrolled coordinates (default ``model.qpos0``).
        :param ridge: relative Tikhonov regularisation of the normal equations.
        """
        selection = _JointSelection(model, joints, base_qpos)
        minv, minv_g, minv_c = exact_dynamics_terms(model, mujoco.MjData(model), selection, q_samples, v_samples)
        n = len(joints)
        q_mean = q_samples.mean(axis=0)
        q_scale = np.maximum(q_samples.std(axis=0), 1e-6)
        v_scale = np.maximum(np.sqrt((v_samples**2).mean(axis=0)), 1e-6)
        fqv = _state_features(q_samples, v_samples, q_mean, q_scale, v_scale).T
        fq = fqv[:, : 1 + n + n * (n + 1) // 2]
        theta_minv = _least_squares(fq, minv.reshape(len(q_samples), n * n), ridge)
        theta_g = _least_squares(fq, minv_g, ridge)
        theta_c = _least_squares(fqv, minv_c, ridge)
        return cls(theta_minv, theta_g, theta_c, q_mean, q_scale, v_scale)

    def terms(self, q: np.ndarray, v: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Predicted ``M^-1 (..., n, n)``, ``M^-1 g (..., n)`` and ``M^-1 c (..., n)``."""
        n = self.n_joints
        fqv = np.moveaxis(_state_features(q, v, self.q_mean, self.q_scale, self.v_scale), -2, -1)
        fq = fqv[..., : self.n_q_features]
        minv = (fq @ self.theta_minv).reshape(*q.shape[:-1], n, n)
        return minv, fq @ self.theta_g, fqv @ self.theta_c

    def acceleration(self, q: np.ndarray, v: np.ndarray, tau: np.ndarray) -> np.ndarray:
        """Eq. 5.6 without the noise term, with the regressed terms.

        Two products give every sample's ``M^-1`` entries and ``M^-1 (g + c)``; the torque then enters
        elementwise. For inputs ``(B, T, n)`` each trajectory gets the same ``(K, F) @ (F, T)`` products it would
        get alone, so batched and one-by-one predictions are bit-identical.
        """
        n = self.n_joints
        features = _state_features(q, v, self.q_mean, self.q_scale, self.v_scale)  # (..., F, T)
        minv = (self._theta_minv_t @ features[..., : self.n_q_features, :]).reshape(*features.shape[:-2], n, n, -1)
        acc = self._theta_gc_t @ features  # (..., n, T)
        tau_t = np.moveaxis(tau, -1, -2)
        for j in range(n):
            acc += minv[..., j, :] * tau_t[..., j : j + 1, :]
        return np.moveaxis(acc, -2, -1)


def _state_features(q: np.ndarray, v: np.ndarray, q_mean: np.ndarray, q_scale: np.ndarray, v_scale: np.ndarray) -> np.ndarray:
    """The ``(q, v)`` features of :class:`RegressionDynamics`, ``(..., T, n) -> (..., F, T)`` (``(N, n) -> (F, N)``).

    Feature-major within each trajectory: every feature is one contiguous row, so all the work is a few
    elementwise operations and each trajectory's block is a contiguous ``(F, T)`` matrix.
    """
    n = q.shape[-1]
    iu, ju = _triu(n)
    n_q = 1 + n + len(iu)
    f = np.empty((*q.shape[:-2], n_q + n + n * n + len(iu), q.shape[-2]))
    f[..., 0, :] = 1.0
    zq, zv = f[..., 1 : 1 + n, :], f[..., n_q : n_q + n, :]
    np.subtract(np.moveaxis(q, -1, -2), q_mean[:, None], out=zq)
    zq /= q_scale[:, None]
    np.divide(np.moveaxis(v, -1, -2), v_scale[:, None], out=zv)
    np.multiply(zq[..., iu, :], zq[..., ju, :], out=f[..., 1 + n : n_q, :])
    cross = f[..., n_q + n : n_q + n + n * n, :].reshape(*f.shape[:-2], n, n, f.shape[-1])
    np.multiply(zq[..., :, None, :], zv[..., None, :, :], out=cross)
    np.multiply(zv[..., iu, :], zv[..., ju, :], out=f[..., n_q + n + n * n :, :])
    return f


class ExactDynamics:
    """Eq. 5.6 with MuJoCo's exact ``M``, ``g`` and ``c`` at each sensed state (the swap-in for the regression).

    :param model: the simulated model.
    :param joints: controlled joint names.
    :param base_qpos: ``qpos`` used for the uncontrolled coordinates (default ``model.qpos0``).
    """

    def __init__(self, model: mujoco.MjModel, joints: Sequence[str], base_qpos: np.ndarray | None = None) -> None:
        self.model = model
        self._data = mujoco.MjData(model)
        self._selection = _JointSelection(model, joints, base_qpos)
        self.n_joints = len(joints)

    def acceleration(self, q: np.ndarray, v: np.ndarray, tau: np.ndarray) -> np.ndarray:
        """Eq. 5.6 without the noise term, from MuJoCo."""
        shape = q.shape
        q2, v2, tau2 = (np.reshape(x, (-1, self.n_joints)) for x in (q, v, tau))
        minv, minv_g, minv_c = exact_dynamics_terms(self.model, self._data, self._selection, q2, v2)
        return (np.einsum("kij,kj->ki", minv, tau2) + minv_g + minv_c).reshape(shape)


def _least_squares(features: np.ndarray, targets: np.ndarray, ridge: float) -> np.ndarray:
    gram = features.T @ features
    gram[np.diag_indices_from(gram)] += ridge * np.trace(gram) / len(gram)
    return np.linalg.solve(gram, features.T @ targets)
