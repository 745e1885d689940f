"""Base class for MuJoCo tasks whose every ``step`` is one open-loop simulation segment.

In the thesis's tasks the action fixes the controller's whole plan for a while: a dart trial, or a 0.3 s segment
of a quadruped trial. Such a segment is simulated by ``mujoco.rollout`` in C, and the environment only works in
Python before (plan) and after (read out). A subclass implements

* :meth:`SegmentMujocoEnv.plan_segment` ``(action) -> (initial_state, control)``: the full physics state the
  segment starts from (``mjSTATE_FULLPHYSICS``) and its control sequence ``(T, nu)``, row ``t`` applied during
  step ``t``. All of the segment's environment noise is drawn here, from ``self.np_random``, and whatever
  :meth:`finish_segment` needs is kept on ``self``.
* :meth:`SegmentMujocoEnv.finish_segment` ``(states, sensordata) -> (obs, reward, terminated, truncated, info)``:
  reads the rollout's ``(T, nstate)`` states after each step (and sensor values) and returns the usual tuple.
* optionally :meth:`SegmentMujocoEnv.segment_warmstart` (``qacc_warmstart`` for the segment; default zeros).
* optionally the class methods :meth:`SegmentMujocoEnv.plan_segments` and
  :meth:`SegmentMujocoEnv.precompute_segments`, vectorised versions over many environments for the batched
  VecEnv (defaults: one by one / nothing); they must give bit-identical results to the one-by-one path.

``step`` is then plan -> one rollout -> finish. :class:`~envs._mujoco.batched_vec_env.BatchedRolloutVecEnv` runs
the same plan and finish for every sub-environment around batched rollouts (one per thread); it hands each
environment its slice through :meth:`prepare_segment` / :meth:`provide_rollout`, and the environment's own
``step`` (called through any wrappers, e.g. ``Monitor``) uses it if it receives the action it was prepared with.
If a wrapper changed the action, the random generator is rewound and the segment re-planned and simulated alone,
so the result is always what the unbatched environment would produce. With several threads, different
environments may be stepped on different threads (never one environment on two), so instances must not share
mutable state.
"""

import math
import os
from collections.abc import Mapping, Sequence
from typing import Any, Self, SupportsFloat

import gymnasium as gym
import mujoco
import numpy as np

from envs._mujoco.rollout import BatchRollout, StateLayout

__all__ = ["SegmentMujocoEnv", "make_offscreen_renderer"]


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


class _Pending:
    """A segment prepared for a batched rollout: the validated action, the generator's state before planning (to
    re-plan from the same noise) and, once provided, the rollout's result."""

    __slots__ = ("action", "rng_state", "sensordata", "states")

    def __init__(self, action: np.ndarray, rng_state: Mapping[str, Any]) -> None:
        self.action, self.rng_state = action, rng_state
        self.states: np.ndarray | None = None
        self.sensordata: np.ndarray | None = None

    def result_for(self, action: Any) -> tuple[np.ndarray, np.ndarray] | None:
        """The provided rollout's ``(states, sensordata)`` if it was prepared with ``action``, else ``None``."""
        if self.states is None or self.sensordata is None or not np.array_equal(self.action, action):
            return None
        return self.states, self.sensordata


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
        self._pending: _Pending | None = None

    # ----------------------------------------------------------------------------------------------- subclass API
    def plan_segment(self, action: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Draw the segment's noise and return ``(initial_state, control)``; see the module docstring."""
        raise NotImplementedError

    def finish_segment(
        self, states: np.ndarray, sensordata: np.ndarray
    ) -> tuple[np.ndarray, SupportsFloat, bool, bool, dict[str, Any]]:
        """Turn the segment's ``(T, nstate)`` states and ``(T, nsensordata)`` sensor values into a step result."""
        raise NotImplementedError

    def segment_warmstart(self) -> np.ndarray | None:
        """``qacc_warmstart`` the segment starts with (``None``: zeros)."""
        return None

    # Optional vectorised versions for the batched VecEnv. A subclass may override them to do the numerical work
    # of many environments in fewer numpy calls, provided every environment gets bit-identical results to its own
    # plan_segment / finish_segment (the equality with DummyVecEnv rests on it).
    @classmethod
    def plan_segments(cls, envs: Sequence[Self], actions: Sequence[np.ndarray]) -> list[tuple[np.ndarray, np.ndarray]]:
        """``plan_segment`` of each environment (validated actions); default: one by one."""
        return [env.plan_segment(action) for env, action in zip(envs, actions, strict=True)]

    @classmethod
    def precompute_segments(cls, envs: Sequence[Self], states: np.ndarray, sensordata: np.ndarray) -> None:
        """Called after a batched rollout, before each environment's ``finish_segment``; default: nothing.

        Must not change anything but caches that ``finish_segment`` reads (a re-planned segment discards them).

        :param envs: the environments, in batch order.
        :param states: ``(B, T, nstate)`` rollout states (rows after an environment's own control length are padding).
        :param sensordata: ``(B, T, nsensordata)``.
        """

    # ------------------------------------------------------------------------------------------------- stepping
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

    def prepare_segment(self, action: Any) -> tuple[np.ndarray, np.ndarray]:
        """Plan the segment for a batched rollout; the next :meth:`step` with this action will use its result."""
        return self.prepare_segments([self], [action])[0]

    @classmethod
    def prepare_segments(cls, envs: Sequence[Self], actions: Sequence[Any]) -> list[tuple[np.ndarray, np.ndarray]]:
        """:meth:`prepare_segment` for several environments of this class, through :meth:`plan_segments`."""
        actions = [env.validate_action(a) for env, a in zip(envs, actions, strict=True)]
        rng_states = [env.np_random.bit_generator.state for env in envs]
        plans = cls.plan_segments(envs, actions)
        for env, action, rng_state in zip(envs, actions, rng_states, strict=True):
            env._pending = _Pending(action, rng_state)
        return plans

    def provide_rollout(self, states: np.ndarray, sensordata: np.ndarray) -> None:
        """Hand over the batched rollout's result for the prepared segment."""
        if self._pending is None:
            raise RuntimeError("provide_rollout() without prepare_segment()")
        self._pending.states, self._pending.sensordata = states, sensordata

    def step(self, action: Any) -> tuple[np.ndarray, SupportsFloat, bool, bool, dict[str, Any]]:
        """Plan, simulate and read out one segment (or read out a prepared batched one)."""
        pending, self._pending = self._pending, None
        # the action may equal the validated one it was prepared with as given, or only once validated
        result = None if pending is None else pending.result_for(action)
        if result is None:
            action = self.validate_action(action)
            result = None if pending is None else pending.result_for(action)
            if result is None:
                result = self._simulate_alone(action, pending)
        return self.finish_segment(*result)

    def _simulate_alone(self, action: np.ndarray, pending: "_Pending | None") -> tuple[np.ndarray, np.ndarray]:
        if pending is not None:  # a wrapper changed the action: plan again from the same noise
            self.np_random.bit_generator.state = pending.rng_state
        self.discard_precomputed()
        initial_state, control = self.plan_segment(action)
        warmstart = self.segment_warmstart()
        states, sensordata = self._runner.run(
            initial_state[None], [control], warmstarts=None if warmstart is None else warmstart[None]
        )
        return states[0], sensordata[0]

    def discard_precomputed(self) -> None:
        """Drop caches of :meth:`precompute_segments` (override together with it)."""

    def reset(self, *, seed: int | None = None, options: dict[str, Any] | None = None) -> tuple[np.ndarray, dict]:
        """Seed the generator (when ``seed`` is given) and drop any prepared segment; subclasses add the rest."""
        super().reset(seed=seed, options=options)
        self._pending = None
        self.discard_precomputed()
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
