"""Open-loop batched simulation with ``mujoco.rollout`` and helpers to read its state trajectories.

``mujoco.rollout`` steps many trajectories in C (optionally on a thread pool, without the GIL). It records, for
every step ``t = 0 .. nstep-1``, the full physics state *after* the step, i.e. at time ``t0 + (t + 1) dt``; control
row ``t`` is applied during that step. Warm-starts are zero unless given, so a trajectory's result does not depend
on which thread or batch it ran in. When MuJoCo raises a warning (e.g. a non-finite acceleration, after which
``mj_step`` resets the data) the rollout freezes the remaining outputs at the current state, which
:func:`trajectory_diverged` detects from the time stamps.
"""

from collections.abc import Sequence

import mujoco
import numpy as np
from mujoco import rollout as mj_rollout

__all__ = ["BatchRollout", "StateLayout", "trajectory_diverged"]

FULLPHYSICS = int(mujoco.mjtState.mjSTATE_FULLPHYSICS)
_CTRL = int(mujoco.mjtState.mjSTATE_CTRL)


class StateLayout:
    """Where time, ``qpos`` and ``qvel`` sit in a ``mjSTATE_FULLPHYSICS`` vector of ``model``.

    :param model: the compiled model.
    """

    def __init__(self, model: mujoco.MjModel) -> None:
        t = int(mujoco.mjtState.mjSTATE_TIME)
        q = int(mujoco.mjtState.mjSTATE_QPOS)
        self.size = mujoco.mj_stateSize(model, FULLPHYSICS)
        self.time = 0
        start_qpos = mujoco.mj_stateSize(model, t)
        start_qvel = mujoco.mj_stateSize(model, t | q)
        self.qpos = slice(start_qpos, start_qpos + model.nq)
        self.qvel = slice(start_qvel, start_qvel + model.nv)

    def state_of(self, model: mujoco.MjModel, data: mujoco.MjData) -> np.ndarray:
        """The current full physics state of ``data``."""
        state = np.empty(self.size)
        mujoco.mj_getState(model, data, state, FULLPHYSICS)
        return state

    def make(self, time: float, qpos: np.ndarray, qvel: np.ndarray, template: np.ndarray) -> np.ndarray:
        """A copy of ``template`` with time, ``qpos`` and ``qvel`` replaced."""
        state = np.array(template, dtype=np.float64)
        state[self.time] = time
        state[self.qpos] = qpos
        state[self.qvel] = qvel
        return state


class BatchRollout:
    """A persistent ``mujoco.rollout`` thread pool with one ``MjData`` per thread.

    :param model: the compiled model all trajectories share.
    :param nthread: number of worker threads; 0 or 1 runs on the calling thread.
    """

    def __init__(self, model: mujoco.MjModel, nthread: int = 0) -> None:
        self.model = model
        self.nthread = int(nthread)
        if self.nthread < 0:
            raise ValueError(f"nthread must be >= 0, got {nthread}")
        self._pool = mj_rollout.Rollout(nthread=self.nthread if self.nthread > 1 else 0)
        self._datas = [mujoco.MjData(model) for _ in range(max(1, self.nthread))]
        self.layout = StateLayout(model)

    def run(
        self,
        initial_states: np.ndarray,
        controls: np.ndarray | Sequence[np.ndarray],
        nstep: int | None = None,
        models: Sequence[mujoco.MjModel] | None = None,
    ) -> tuple[np.ndarray, np.ndarray]:
        """Roll out ``B`` trajectories.

        :param initial_states: ``(B, nstate)`` full physics states.
        :param controls: ``(B, T, nu)`` array, or ``B`` arrays of shapes ``(T_i, nu)``; shorter sequences are padded
            with their last row up to ``nstep`` (the padding only affects steps after ``T_i``).
        :param nstep: number of steps (default: the longest control sequence).
        :param models: one model per trajectory (default: this runner's model for all); they must have the same
            sizes as this runner's model.
        :return: ``states (B, nstep, nstate)`` after each step and ``sensordata (B, nstep, nsensordata)``.
        """
        initial_states = np.ascontiguousarray(np.atleast_2d(initial_states), dtype=np.float64)
        n_batch = initial_states.shape[0]
        nu = self.model.nu
        if isinstance(controls, np.ndarray) and controls.ndim == 3:
            lengths = [controls.shape[1]] * controls.shape[0]
        else:
            lengths = [len(c) for c in controls]
        if len(lengths) != n_batch:
            raise ValueError(f"{len(lengths)} control sequences for {n_batch} initial states")
        nstep = max(lengths) if nstep is None else int(nstep)
        if isinstance(controls, np.ndarray) and controls.ndim == 3 and controls.shape[1] == nstep:
            ctrl = np.ascontiguousarray(controls, dtype=np.float64)
        else:
            ctrl = np.empty((n_batch, nstep, nu))
            for i, c in enumerate(controls):
                n = min(len(c), nstep)
                ctrl[i, :n] = c[:n]
                ctrl[i, n:] = c[n - 1] if n > 0 else 0.0
        if models is not None and len(models) != n_batch:
            raise ValueError(f"{len(models)} models for {n_batch} trajectories")
        if ctrl.shape[2] != nu:
            raise ValueError(f"controls have {ctrl.shape[2]} columns, the model has {nu} actuators")
        states = np.empty((n_batch, nstep, self.layout.size))
        sensordata = np.empty((n_batch, nstep, self.model.nsensordata))
        if self._pool is None:  # closed before: start again
            self._pool = mj_rollout.Rollout(nthread=self.nthread if self.nthread > 1 else 0)
        if nstep > 0:
            # Shapes are checked above, so the wrapper's own checks (and their copies) are skipped.
            self._pool.rollout(
                [self.model] * n_batch if models is None else list(models),
                self._datas,
                initial_states,
                ctrl,
                control_spec=_CTRL,
                skip_checks=True,
                nstep=nstep,
                state=states,
                sensordata=sensordata,
            )
        return states, sensordata

    def close(self) -> None:
        """Stop the thread pool."""
        if self._pool is not None:
            self._pool.close()
            self._pool = None

    def __del__(self) -> None:
        try:
            self.close()
        except Exception:  # interpreter shutdown
            pass


def trajectory_diverged(
    states: np.ndarray, layout: StateLayout, t0: float, dt: float, qvel_limit: float = np.inf, n_valid: int | None = None
) -> bool:
    """Whether a rollout's trajectory left the well-behaved regime.

    Divergence is any non-finite value, a time stamp that is not ``t0 + (t + 1) dt`` (MuJoCo warned, reset the
    data and the rollout froze), or a generalized velocity beyond ``qvel_limit``.

    :param states: ``(T, nstate)`` states of one trajectory.
    :param layout: the model's state layout.
    :param t0: time of the initial state.
    :param dt: the model's time step.
    :param qvel_limit: largest acceptable ``|qvel|``.
    :param n_valid: only check the first ``n_valid`` steps (default all).
    """
    states = states[:n_valid]
    if not np.isfinite(states).all():
        return True
    expected = t0 + dt * np.arange(1, len(states) + 1)
    if np.abs(states[:, layout.time] - expected).max(initial=0.0) > 1e-6 * dt + 1e-9:
        return True
    return bool(np.abs(states[:, layout.qvel]).max(initial=0.0) > qvel_limit)
