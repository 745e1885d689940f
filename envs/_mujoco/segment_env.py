"""Base class for MuJoCo tasks whose every ``step`` is one open-loop simulation segment.

In the thesis's tasks the action fixes the controller's whole plan for a while: a dart trial, or a 0.3 s segment
of a quadruped trial. Such a segment is simulated by ``mujoco.rollout`` in C, and the environment only works in
Python before (plan) and after (read out). One class method, :meth:`SegmentMujocoEnv.simulate`, does all three
for a batch of environments: ``step`` calls it with a batch of one,
:class:`~envs._mujoco.batched_vec_env.BatchedRolloutVecEnv` with all its sub-environments of equal
:attr:`~SegmentMujocoEnv.batch_key` (through :meth:`SegmentMujocoEnv.prepare`; the environment's own ``step``,
called through any wrappers, then returns the prepared result if it receives the action it was prepared with).
A subclass implements either

* the vectorised pair :meth:`SegmentMujocoEnv.plan` ``(envs, actions) -> SegmentPlan`` (a frozen dataclass: the
  start states, controls and whatever the read-out needs; all the environment noise is drawn here, from each
  environment's ``np_random``) and :meth:`SegmentMujocoEnv.read_out` ``(envs, plan, states, sensordata)`` -> one
  outcome per environment, without side effects, plus :meth:`SegmentMujocoEnv.conclude` ``(outcome)`` -> the step
  tuple, which applies them; or
* the one-environment pair :meth:`SegmentMujocoEnv.plan_segment` ``(action) -> (initial_state, control)`` and
  :meth:`SegmentMujocoEnv.finish_segment` ``(states, sensordata) -> (obs, reward, terminated, truncated, info)``,
  which the defaults of the three call one environment at a time.

The vectorised versions must give every environment bit-identical results whatever the batch (the equality of
the batched VecEnv with ``DummyVecEnv`` rests on it). If a wrapper changed the action, the random generator is
rewound and the segment simulated alone, so the result is always what the unbatched environment would produce.
With several threads, different batches may be simulated on different threads (never one environment on two),
so instances must not share mutable state.
"""

import math
import os
from collections.abc import Hashable, Mapping, Sequence
from contextlib import AbstractContextManager, nullcontext
from dataclasses import dataclass
from typing import Any, Self, SupportsFloat

import gymnasium as gym
import mujoco
import numpy as np

from envs._mujoco.rollout import BatchRollout, StateLayout

__all__ = ["SegmentMujocoEnv", "SegmentPlan", "make_offscreen_renderer"]

_NO_LOCK = nullcontext()


def make_offscreen_renderer(model: mujoco.MjModel, width: int, height: int) -> mujoco.Renderer:
    """A ``mujoco.Renderer``; headless, it falls back to EGL when ``mujoco`` was imported without ``MUJOCO_GL``.

    ``mujoco`` picks its OpenGL backend at import from ``MUJOCO_GL`` and defaults to GLFW, which needs a display.
    When there is none and no backend was requested, the renderer's context is created with EGL instead (only
    for this renderer; the process-wide default is left alone).
    """
    from mujoco.rendering.classic import gl_context

    headless_default = not os.environ.get("DISPLAY") and not os.environ.get("MUJOCO_GL")
    if not headless_default or os.environ.get("PYOPENGL_PLATFORM", "egl").lower() != "egl":
        return mujoco.Renderer(model, height=height, width=width)
    from mujoco.egl import GLContext as EGLContext

    default = gl_context.GLContext
    gl_context.GLContext = EGLContext
    try:
        return mujoco.Renderer(model, height=height, width=width)
    finally:
        gl_context.GLContext = default


@dataclass(frozen=True)
class SegmentPlan:
    """A batch's planned segments; subclasses add what their read-out needs.

    :param initial_states: ``(B, nstate)`` full physics states (``mjSTATE_FULLPHYSICS``) the segments start from.
    :param controls: ``(B, T, nu)`` controls, or ``B`` arrays ``(T_i, nu)``; row ``t`` is applied during step ``t``.
    """

    initial_states: np.ndarray
    controls: np.ndarray | Sequence[np.ndarray]


class SegmentMujocoEnv(gym.Env):
    """A Gymnasium environment stepping open-loop MuJoCo segments (see the module docstring).

    :param model: the compiled model.
    :param render_mode: ``None`` or ``"rgb_array"`` (offscreen).
    :param width: image width for rendering.
    :param height: image height for rendering.
    :param camera: camera name or id for rendering (``-1``: the free camera).
    """

    metadata = {"render_modes": ["rgb_array"], "render_fps": 30}

    def __init__(
        self,
        model: mujoco.MjModel,
        render_mode: str | None = None,
        width: int = 480,
        height: int = 360,
        camera: str | int = -1,
    ) -> None:
        if render_mode is not None and render_mode not in self.metadata["render_modes"]:
            raise ValueError(f"render_mode must be one of {self.metadata['render_modes']} or None, got {render_mode!r}")
        self.model = model
        self.data = mujoco.MjData(model)
        self.layout = StateLayout(model)
        self.render_mode = render_mode
        self._width, self._height, self._camera = width, height, camera
        self._renderer: mujoco.Renderer | None = None
        self._runner = BatchRollout(model, nthread=0)
        self._pending: tuple[np.ndarray, Mapping[str, Any], Any] | None = None  # (action, generator state, outcome)
        self.batch_key: Hashable = None
        """Environments of one class and equal ``batch_key`` are simulated together by the batched VecEnv."""

    # ----------------------------------------------------------------------------------------------- subclass API
    def plan_segment(self, action: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Draw the segment's noise and return ``(initial_state, control)`` (used by the default :meth:`plan`)."""
        raise NotImplementedError

    def finish_segment(
        self, states: np.ndarray, sensordata: np.ndarray
    ) -> tuple[np.ndarray, SupportsFloat, bool, bool, dict[str, Any]]:
        """Turn the segment's ``(T, nstate)`` states and ``(T, nsensordata)`` sensor values into a step result
        (used by the default :meth:`conclude`)."""
        raise NotImplementedError

    @classmethod
    def plan(cls, envs: Sequence[Self], actions: Sequence[np.ndarray]) -> SegmentPlan:
        """The segments of a batch for validated actions; default: :meth:`plan_segment` one by one."""
        starts, controls = zip(*(env.plan_segment(a) for env, a in zip(envs, actions, strict=True)), strict=True)
        return SegmentPlan(np.stack(starts), list(controls))

    @classmethod
    def read_out(cls, envs: Sequence[Self], plan: SegmentPlan, states: np.ndarray, sensordata: np.ndarray) -> list[Any]:
        """Each environment's outcome of the rolled-out batch, without side effects; default: its own rows.

        :param states: ``(B, T, nstate)`` states after each step (rows after a segment's own length are padding).
        :param sensordata: ``(B, T, nsensordata)``.
        """
        return [(s[: len(c)], sd[: len(c)]) for s, sd, c in zip(states, sensordata, plan.controls, strict=True)]

    def conclude(self, outcome: Any) -> tuple[np.ndarray, SupportsFloat, bool, bool, dict[str, Any]]:
        """Apply an outcome of :meth:`read_out` to this environment; the step's result. Default: :meth:`finish_segment`."""
        return self.finish_segment(*outcome)

    # ------------------------------------------------------------------------------------------------- stepping
    @classmethod
    def simulate(
        cls,
        envs: Sequence[Self],
        actions: Sequence[np.ndarray],
        runner: BatchRollout,
        lock: AbstractContextManager[Any] = _NO_LOCK,
    ) -> list[Any]:
        """Plan, roll out and read out the segments of environments of one :attr:`batch_key`.

        :param envs: the environments.
        :param actions: their validated actions.
        :param runner: the rollout pool.
        :param lock: held while planning and reading out (Python), released during the rollout (C).
        :return: the outcomes of :meth:`read_out`.
        """
        with lock:
            plan = cls.plan(envs, actions)
        states, sensordata = runner.run(plan.initial_states, plan.controls, models=[env.model for env in envs])
        with lock:
            return cls.read_out(envs, plan, states, sensordata)

    @classmethod
    def prepare(
        cls,
        envs: Sequence[Self],
        actions: Sequence[Any],
        runner: BatchRollout,
        lock: AbstractContextManager[Any] = _NO_LOCK,
    ) -> None:
        """:meth:`simulate` a batch ahead of each environment's :meth:`step`, which then returns its outcome."""
        with lock:
            actions = [env.validate_action(a) for env, a in zip(envs, actions, strict=True)]
            rng_states = [env.np_random.bit_generator.state for env in envs]
        outcomes = cls.simulate(envs, actions, runner, lock)
        for env, action, rng_state, outcome in zip(envs, actions, rng_states, outcomes, strict=True):
            env._pending = (action, rng_state, outcome)

    def validate_action(self, action: Any) -> np.ndarray:
        """The action as a float64 array of the action space's shape; ``ValueError`` if it has non-finite entries."""
        action = np.asarray(action, dtype=np.float64)
        shape = self.action_space.shape
        assert shape is not None, "a segment environment has a Box action space"
        if action.shape != shape:
            if action.size != math.prod(shape):
                raise ValueError(f"expected an action of shape {shape}, got {action.shape}")
            action = action.reshape(shape)
        if not np.isfinite(action).all():
            raise ValueError(f"the action must be finite, got {action}")
        return action

    def step(self, action: Any) -> tuple[np.ndarray, SupportsFloat, bool, bool, dict[str, Any]]:
        """Simulate one segment (or take the prepared one) and conclude it."""
        action = self.validate_action(action)
        pending, self._pending = self._pending, None
        if pending is not None and np.array_equal(pending[0], action):
            return self.conclude(pending[2])
        if pending is not None:  # a wrapper changed the action: simulate again from the same noise
            self.np_random.bit_generator.state = pending[1]
        return self.conclude(type(self).simulate([self], [action], self._runner)[0])

    def reset(self, *, seed: int | None = None, options: dict[str, Any] | None = None) -> tuple[np.ndarray, dict]:
        """Seed the generator (when ``seed`` is given) and drop any prepared segment; subclasses add the rest."""
        super().reset(seed=seed, options=options)
        self._pending = None
        return np.zeros(0), {}

    # ------------------------------------------------------------------------------------------------ rendering
    def render_posture(self, qpos: np.ndarray | None = None, mocap_pos: np.ndarray | None = None) -> np.ndarray:
        """An RGB image ``(height, width, 3)`` of ``qpos`` (default: the current posture), offscreen."""
        if qpos is not None:
            self.data.qpos[:] = qpos
        if mocap_pos is not None:
            self.data.mocap_pos[:] = mocap_pos
        mujoco.mj_forward(self.model, self.data)
        if self._renderer is None:
            self._renderer = make_offscreen_renderer(self.model, self._width, self._height)
        self._renderer.update_scene(self.data, camera=self._camera)
        return self._renderer.render()

    def render(self) -> np.ndarray | None:
        """The current posture as an RGB array in ``"rgb_array"`` mode, else ``None``."""
        if self.render_mode != "rgb_array":
            return None
        return self.render_posture()

    def close(self) -> None:
        """Release the renderer and the rollout pool."""
        if self._renderer is not None:
            self._renderer.close()
            self._renderer = None
        self._runner.close()
