"""The Fourier-series gait of section 3.3: 24 parameters -> desired angles of the 16 joints.

Every joint tracks ``q(t) = c0 + c1 cos(w t) + c2 sin(w t)``. The action holds ``(c0, c1, c2)`` for the eight
left-side joints (left front, then left hind; each abduction, flexion, rotation, knee); the right side repeats
its left partner half a period later, ``q_right(t) = q_left(t + pi / w)``, i.e. coefficients ``(c0, -c1, -c2)``.
The right-side abduction and rotation axes are mirrored in the model, so this is a mirror-image gait.
"""

from __future__ import annotations

import numpy as np

from envs.quadruped.model import JOINT_TYPES, STANDING_POSE

__all__ = [
    "ACTION_DIM",
    "ACTION_NAMES",
    "FAST_ACTION",
    "GAIT_FREQUENCY",
    "GAIT_PERIOD",
    "default_action",
    "desired_angles",
    "joint_coefficients",
]

GAIT_PERIOD: float = 0.3
"""Gait period (s). A 0.3-s decision segment of Quadruped1/3 is exactly one stride and a 3-s trial ten; at this
fairly brisk 3.3 Hz the trot's diagonal stance phases are short compared with the robot's tipping time
(about sqrt(h/g) = 0.16 s), which keeps a wide range of gaits upright."""

GAIT_FREQUENCY: float = 2.0 * np.pi / GAIT_PERIOD
"""Angular frequency w (rad/s) of the Fourier series."""

ACTION_DIM: int = 24

ACTION_NAMES: tuple[str, ...] = tuple(
    f"{leg}_{joint}_{coef}" for leg in ("lf", "lh") for joint in JOINT_TYPES for coef in ("c0", "c1", "c2")
)
"""Name of every action entry, in order: ``lf_abd_c0, lf_abd_c1, lf_abd_c2, lf_flex_c0, ..., lh_knee_c2``."""

_DEFAULT_HIP_AMPLITUDE = 0.05  # rad of hip flexion swing: short strides, hence a slow walk
_DEFAULT_KNEE_AMPLITUDE = 0.1  # rad of knee lift, a quarter period ahead of the hip swing


def default_action() -> np.ndarray:
    """The default initial policy: a slow trot (about 0.17 m/s) about :data:`~envs.quadruped.model.STANDING_POSE`.

    Hip flexion swings by ``0.05 sin(w t)`` and the knee bends by ``0.1 cos(w t)``; the hind legs run in
    anti-phase with the front legs, so diagonal legs move together (with the right side half a period late).
    """
    coef = np.zeros((2, len(JOINT_TYPES), 3))
    coef[:, :, 0] = STANDING_POSE
    flex, knee = JOINT_TYPES.index("flex"), JOINT_TYPES.index("knee")
    for leg, sign in ((0, 1.0), (1, -1.0)):
        coef[leg, flex, 2] = sign * _DEFAULT_HIP_AMPLITUDE
        coef[leg, knee, 1] = sign * _DEFAULT_KNEE_AMPLITUDE
    return coef.reshape(ACTION_DIM)


def joint_coefficients(action: np.ndarray) -> np.ndarray:
    """Fourier coefficients of all 16 joints in model order (lf, rf, lh, rh), shape ``(3, 16)``.

    :param action: the 24 gait parameters (see the module docstring).
    """
    left = np.asarray(action, dtype=np.float64).reshape(2, len(JOINT_TYPES), 3)
    right = left * np.array([1.0, -1.0, -1.0])  # half a period later: cos and sin change sign
    legs = np.stack([left[0], right[0], left[1], right[1]])  # (4 legs, 4 joints, 3)
    return legs.reshape(-1, 3).T


def desired_angles(action: np.ndarray, times: np.ndarray, low: np.ndarray, high: np.ndarray) -> np.ndarray:
    """Desired joint angles ``q_des(t)`` of all 16 joints at ``times``, clipped to the joint ranges.

    Clipping keeps the servo targets physical whatever the action is (an action far outside the range just
    pushes joints against their limits).

    :param action: the 24 gait parameters.
    :param times: ``(T,)`` times (s) since the start of the trial.
    :param low: ``(16,)`` lower joint limits.
    :param high: ``(16,)`` upper joint limits.
    :return: ``(T, 16)``.
    """
    c = joint_coefficients(action)
    phase = GAIT_FREQUENCY * np.asarray(times, dtype=np.float64)[:, None]
    return np.clip(c[0] + c[1] * np.cos(phase) + c[2] * np.sin(phase), low, high)


FAST_ACTION: np.ndarray = np.array(
    [
        *(0.245, -0.109, -0.044, 0.768, 0.125, 0.385, 0.295, 0.025, 0.054, -1.214, 0.315, 0.105),  # left front
        *(0.248, 0.125, -0.068, 0.65, -0.323, -0.209, -0.073, 0.124, -0.099, -1.166, -0.307, -0.018),  # left hind
    ]
)
"""A bounding trot about ten times faster than the default (about 4.9 m per trial, 1.6 m/s, noise-free), found by
20 steps of finite-difference hill climbing from :func:`default_action`
(:func:`envs.quadruped.calibration.hill_climb` with its defaults), rounded to 1 mrad. Around it the score is
rugged: fast gaits are sensitive to small perturbations."""
