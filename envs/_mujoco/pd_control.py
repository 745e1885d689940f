"""The noisy PD controller of eq. 3.5 realised with MuJoCo actuators and open-loop control sequences.

Lawrence (2009, eq. 3.5) drives every joint with

    tau_t = (I + diag(zeta_t)) (K1 (q_des(t) - q_t) - K2 qdot_t) + xi_t,

with diagonal gains ``K1 = diag(kp)``, ``K2 = diag(kv)`` and multiplicative / additive noise ``zeta``, ``xi``. The
desired path and the noise are fixed before a trial starts, so the whole law can run inside ``mj_step`` (and hence
inside ``mujoco.rollout``) with two actuators per joint and a precomputed control sequence:

=================  ===================================================  =====================================
actuator           MJCF                                                  control
=================  ===================================================  =====================================
servo (first n)    ``general``, gainprm ``kp``, biastype ``affine``,     ``(1 + zeta_t) q_des(t) + xi_t / kp``
                   biasprm ``0 -kp -kv``
mult (next n)      ``general``, gaintype ``affine``, gainprm             ``zeta_t``
                   ``0 -kp -kv``, no bias
=================  ===================================================  =====================================

The servo produces ``kp ctrl - kp q - kv qdot = (1 + zeta) kp q_des + xi - kp q - kv qdot`` and the second
``zeta (-kp q - kv qdot)``; their sum is eq. 3.5 exactly. Torque limits are the joints' ``actuatorfrcrange``:
MuJoCo clamps the *sum* of the actuator forces acting on a joint (``qfrc_actuator``), which is the total torque
of eq. 3.5, while ``actuator_force`` keeps the unclamped per-actuator values.

The actuator order must be ``servo_<joint>`` for all controlled joints, then ``mult_<joint>`` in the same joint
order, and no other actuators; :func:`pd_actuator_xml` writes such a block and :class:`NoisyPDActuation` checks a
compiled model against this layout and reads the gains from it, so the MJCF file stays the single source of truth.
"""

from collections.abc import Sequence

import mujoco
import numpy as np

__all__ = ["NoisyPDActuation", "pd_actuator_xml"]


def pd_actuator_xml(joints: Sequence[str], kp: Sequence[float], kv: Sequence[float], indent: str = "    ") -> str:
    """Write the ``<actuator>`` block that realises eq. 3.5 for ``joints`` (see the module docstring).

    Torque limits are not part of it: put ``actuatorfrcrange="-lim lim"`` on each ``<joint>``.

    :param joints: names of the controlled hinge/slide joints, in control order.
    :param kp: proportional gains (N m / rad), one per joint.
    :param kv: derivative gains (N m s / rad), one per joint.
    :param indent: indentation of the actuator lines.
    :return: MJCF text.
    """
    lines = ["<actuator>"]
    for joint, p, v in zip(joints, kp, kv, strict=True):
        lines.append(
            f'{indent}<general name="servo_{joint}" joint="{joint}" gainprm="{p:g}" '
            f'biastype="affine" biasprm="0 {-p:g} {-v:g}"/>'
        )
    for joint, p, v in zip(joints, kp, kv, strict=True):
        lines.append(f'{indent}<general name="mult_{joint}" joint="{joint}" gaintype="affine" gainprm="0 {-p:g} {-v:g}"/>')
    lines.append("</actuator>")
    return "\n".join(lines)


class NoisyPDActuation:
    """Gains, limits and control sequences of the eq. 3.5 controller of a compiled model.

    :param model: a model whose actuators follow the layout of the module docstring.
    :param joints: the controlled joint names in control order; by default the joints of the servo actuators.
    """

    def __init__(self, model: mujoco.MjModel, joints: Sequence[str] | None = None) -> None:
        n = model.nu // 2
        if model.nu != 2 * n or n == 0:
            raise ValueError(f"expected 2 actuators per controlled joint, the model has nu={model.nu}")
        if joints is None:
            joints = [model.joint(int(model.actuator_trnid[i, 0])).name for i in range(n)]
        self.joints: tuple[str, ...] = tuple(joints)
        if len(self.joints) != n:
            raise ValueError(f"{len(self.joints)} joints given for {n} servo actuators")
        self.joint_ids = np.array([model.joint(j).id for j in self.joints])
        self.qpos_adr = model.jnt_qposadr[self.joint_ids].copy()
        self.dof_adr = model.jnt_dofadr[self.joint_ids].copy()
        self.kp = np.empty(n)
        self.kv = np.empty(n)
        for i, joint in enumerate(self.joints):
            servo, mult = model.actuator(f"servo_{joint}"), model.actuator(f"mult_{joint}")
            if servo.id != i or mult.id != n + i:
                raise ValueError(f"actuators of {joint!r} are not at positions {i} and {n + i}")
            for act in (servo, mult):
                drives_joint = int(act.trntype[0]) == int(mujoco.mjtTrn.mjTRN_JOINT) and int(act.trnid[0]) == self.joint_ids[i]
                if not drives_joint or act.gear[0] != 1:
                    raise ValueError(f"actuator {act.name!r} must drive joint {joint!r} directly with gear 1")
                if int(act.dyntype[0]) != int(mujoco.mjtDyn.mjDYN_NONE):
                    raise ValueError(f"actuator {act.name!r} must have no activation dynamics")
            kp, kv = servo.gainprm[0], -servo.biasprm[2]
            ok_servo = (
                int(servo.gaintype[0]) == int(mujoco.mjtGain.mjGAIN_FIXED)
                and int(servo.biastype[0]) == int(mujoco.mjtBias.mjBIAS_AFFINE)
                and np.allclose(servo.biasprm[:3], [0.0, -kp, -kv])
            )
            ok_mult = (
                int(mult.gaintype[0]) == int(mujoco.mjtGain.mjGAIN_AFFINE)
                and int(mult.biastype[0]) == int(mujoco.mjtBias.mjBIAS_NONE)
                and np.allclose(mult.gainprm[:3], [0.0, -kp, -kv])
            )
            if not (ok_servo and ok_mult and kp > 0 and kv >= 0):
                raise ValueError(f"actuators of {joint!r} do not realise eq. 3.5 (see envs._mujoco.pd_control)")
            if servo.ctrllimited[0] or mult.ctrllimited[0] or servo.forcelimited[0] or mult.forcelimited[0]:
                raise ValueError(f"actuators of {joint!r} must not clamp ctrl or force; use the joint's actuatorfrcrange")
            self.kp[i], self.kv[i] = kp, kv
        limited = model.jnt_actfrclimited[self.joint_ids].astype(bool)
        self.torque_low = np.where(limited, model.jnt_actfrcrange[self.joint_ids, 0], -np.inf)
        self.torque_high = np.where(limited, model.jnt_actfrcrange[self.joint_ids, 1], np.inf)

    @property
    def n_joints(self) -> int:
        """Number of controlled joints."""
        return len(self.joints)

    def controls(self, q_des: np.ndarray, zeta: np.ndarray | None = None, xi: np.ndarray | None = None) -> np.ndarray:
        """Control sequence(s) that make ``mj_step`` apply eq. 3.5.

        Row ``t`` is applied during the step from time ``t dt`` to ``(t + 1) dt`` (as ``mujoco.rollout`` does).

        :param q_des: desired joint positions, shape ``(..., T, n)``.
        :param zeta: multiplicative noise, same shape (``None``: no noise).
        :param xi: additive noise torques (N m), same shape (``None``: no noise).
        :return: controls of shape ``(..., T, 2 n)``, servo columns first.
        """
        q_des = np.asarray(q_des, dtype=np.float64)
        ctrl = np.empty((*q_des.shape[:-1], 2 * self.n_joints))
        servo, mult = ctrl[..., : self.n_joints], ctrl[..., self.n_joints :]
        if zeta is None:
            servo[...] = q_des
            mult[...] = 0.0
        else:
            np.multiply(q_des, 1.0 + zeta, out=servo)
            mult[...] = zeta
        if xi is not None:
            servo += xi / self.kp
        return ctrl

    def commanded_torque(self, q_des: np.ndarray, q: np.ndarray, qdot: np.ndarray) -> np.ndarray:
        """The noise-free PD torque ``K1 (q_des - q) - K2 qdot`` clamped to the torque limits (the efference copy).

        :param q_des: desired positions ``(..., n)``.
        :param q: joint positions ``(..., n)``.
        :param qdot: joint velocities ``(..., n)``.
        :return: torques ``(..., n)``.
        """
        return np.clip(self.kp * (q_des - q) - self.kv * qdot, self.torque_low, self.torque_high)

    def applied_torque(
        self, q_des: np.ndarray, q: np.ndarray, qdot: np.ndarray, zeta: np.ndarray | None = None, xi: np.ndarray | None = None
    ) -> np.ndarray:
        """The torque of eq. 3.5 after the limits, as MuJoCo applies it (for checks and analysis)."""
        tau = self.kp * (q_des - q) - self.kv * qdot
        if zeta is not None:
            tau = (1.0 + zeta) * tau
        if xi is not None:
            tau = tau + xi
        return np.clip(tau, self.torque_low, self.torque_high)
