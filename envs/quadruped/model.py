"""The quadruped's MuJoCo model: file, joint layout, standing posture and the 45-dimensional state of section 3.3."""

from __future__ import annotations

from functools import lru_cache
from pathlib import Path

import mujoco
import numpy as np

__all__ = [
    "FOOT_SENSORS",
    "JOINT_NAMES",
    "JOINT_TYPES",
    "LEGS",
    "MODEL_PATH",
    "STANDING_POSE",
    "initial_state",
    "load_model",
    "quat_to_euler",
    "thesis_state",
]

MODEL_PATH: Path = Path(__file__).parent / "assets" / "quadruped.xml"
"""The MJCF file (its header comment documents the timestep, solver and contact settings)."""

LEGS: tuple[str, ...] = ("lf", "rf", "lh", "rh")
"""Leg prefixes in model order: left front, right front, left hind, right hind."""

JOINT_TYPES: tuple[str, ...] = ("abd", "flex", "rot", "knee")
"""The four hinges of a leg: hip abduction, hip flexion, hip rotation, knee."""

JOINT_NAMES: tuple[str, ...] = tuple(f"{leg}_{joint}" for leg in LEGS for joint in JOINT_TYPES)
"""The 16 actuated joints in control order (equal to the model's qpos order after the free joint)."""

FOOT_SENSORS: tuple[str, ...] = tuple(f"{leg}_touch" for leg in LEGS)
"""Touch sensors: normal contact force on each foot (N), the model's only sensors."""

STANDING_POSE: np.ndarray = np.array([0.2, 0.6, 0.0, -1.2])
"""Joint angles (rad) of every leg at the start of a trial, in :data:`JOINT_TYPES` order: legs splayed out by
0.2 rad, hips flexed so the knees point backwards and the feet stand roughly under the hips."""

_SETTLE_TIME = 0.5  # s of holding the standing pose before a trial, so a trial starts at rest on the ground


@lru_cache(maxsize=1)
def _compiled() -> mujoco.MjModel:
    return mujoco.MjModel.from_xml_path(str(MODEL_PATH))


def load_model() -> mujoco.MjModel:
    """A fresh copy of the compiled model (each environment owns one, so it may change options safely)."""
    return _compiled().__copy__()


def initial_state(model: mujoco.MjModel) -> np.ndarray:
    """The full physics state every trial starts from.

    The robot is dropped in :data:`STANDING_POSE` with its feet just above the floor and held there by the
    servos for 0.5 s; then time, the horizontal position and all velocities are zeroed. The result is
    deterministic and depends only on the model.

    :param model: the quadruped model.
    :return: a ``mjSTATE_FULLPHYSICS`` vector.
    """
    data = mujoco.MjData(model)
    n = len(JOINT_NAMES)
    pose = np.tile(STANDING_POSE, len(LEGS))
    data.qpos[7:] = pose
    mujoco.mj_kinematics(model, data)
    foot_z = min(data.geom(f"{leg}_foot").xpos[2] for leg in LEGS) - model.geom(f"{LEGS[0]}_foot").size[0]
    data.qpos[2] -= foot_z - 0.002
    data.ctrl[:n] = pose
    data.ctrl[n:] = 0.0
    for _ in range(round(_SETTLE_TIME / model.opt.timestep)):
        mujoco.mj_step(model, data)
    data.time = 0.0
    data.qpos[:2] = 0.0
    data.qvel[:] = 0.0
    data.qacc_warmstart[:] = 0.0
    state = np.empty(mujoco.mj_stateSize(model, mujoco.mjtState.mjSTATE_FULLPHYSICS))
    mujoco.mj_getState(model, data, state, mujoco.mjtState.mjSTATE_FULLPHYSICS)
    return state


def quat_to_euler(quat: np.ndarray) -> np.ndarray:
    """Roll, pitch, yaw (rad; z-y-x convention) of unit quaternions ``(w, x, y, z)`` of shape ``(..., 4)``."""
    w, x, y, z = np.moveaxis(np.asarray(quat, dtype=np.float64), -1, 0)
    roll = np.arctan2(2.0 * (w * x + y * z), 1.0 - 2.0 * (x * x + y * y))
    pitch = np.arcsin(np.clip(2.0 * (w * y - z * x), -1.0, 1.0))
    yaw = np.arctan2(2.0 * (w * z + x * y), 1.0 - 2.0 * (y * y + z * z))
    return np.stack([roll, pitch, yaw], axis=-1)


def thesis_state(time: np.ndarray, qpos: np.ndarray, qvel: np.ndarray) -> np.ndarray:
    """The 45-dimensional state of section 3.3 from MuJoCo's ``qpos`` (23) and ``qvel`` (22).

    MuJoCo stores the torso orientation as a quaternion; the thesis counts 6 pose degrees of freedom. So the
    positions are the torso position (3), its roll/pitch/yaw (3) and the 16 joint angles (22 in all), the
    velocities are ``qvel`` (torso linear velocity in the world frame, angular velocity in the torso frame, 16
    joint velocities: 22), and the time makes 45.

    :param time: ``(...)`` times.
    :param qpos: ``(..., 23)``.
    :param qvel: ``(..., 22)``.
    :return: ``(..., 45)``.
    """
    time = np.asarray(time, dtype=np.float64)[..., None]
    return np.concatenate([qpos[..., :3], quat_to_euler(qpos[..., 3:7]), qpos[..., 7:], qvel, time], axis=-1)
