"""A native SB3 ``VecEnv`` that simulates its sub-environments' segments together in batched ``mujoco.rollout`` calls.

:class:`BatchedRolloutVecEnv` behaves exactly like SB3's ``DummyVecEnv`` over the same environments and seeds
(same observations, rewards, dones, infos, auto-reset with ``terminal_observation``), because it *is* a
``DummyVecEnv`` whose ``step_wait`` first simulates the sub-environments' segments together
(:meth:`~envs._mujoco.segment_env.SegmentMujocoEnv.prepare`: vectorised planning, one rollout in C per chunk on
``nthread`` threads without the GIL, vectorised read-out); the ordinary per-environment ``step`` through the
wrappers (``Monitor``, ``TimeLimit``, ...) then only concludes it. The sub-environments must be (wrapped)
:class:`~envs._mujoco.segment_env.SegmentMujocoEnv` instances with models of equal sizes.

Use it wherever SB3 takes a ``VecEnv``, e.g.
``make_vec_env("Dart1-v0", n_envs=12, seed=0, vec_env_cls=BatchedRolloutVecEnv, vec_env_kwargs={"nthread": 2})``.
"""

import copy
import threading
from collections.abc import Callable
from concurrent.futures import ThreadPoolExecutor
from typing import Any

import gymnasium as gym
import numpy as np
from stable_baselines3.common.vec_env import DummyVecEnv
from stable_baselines3.common.vec_env.base_vec_env import VecEnvStepReturn

from envs._mujoco.rollout import BatchRollout
from envs._mujoco.segment_env import SegmentMujocoEnv

__all__ = ["BatchedRolloutVecEnv"]

_IMMUTABLE = (bool, int, float, str, bytes, type(None), np.generic)


def _copy_info(info: dict[str, Any]) -> dict[str, Any]:
    """``copy.deepcopy`` of an info dict, with fast paths for arrays and immutable scalars."""
    out: dict[str, Any] = {}
    for key, value in info.items():
        if isinstance(value, np.ndarray):
            out[key] = value.copy()
        elif isinstance(value, _IMMUTABLE):
            out[key] = value
        else:
            out[key] = copy.deepcopy(value)
    return out


class BatchedRolloutVecEnv(DummyVecEnv):
    """``DummyVecEnv`` semantics, batched MuJoCo rollouts per ``step``.

    Sub-environments of one class and ``batch_key`` form a group. With ``nthread`` = k > 1 each group is split
    into ``chunks_per_thread`` * k contiguous chunks, and k threads (the calling thread and k - 1 workers) take
    chunks from a shared queue: each simulates its chunk (plan, one ``mujoco.rollout`` call in C without the GIL,
    read-out) and steps its environments (conclude and auto-reset), so one thread's Python work overlaps another's
    physics. Planning
    and reading out take a lock: Python cannot run on two threads at once anyway, and two threads interleaving
    their planning would start both rollouts late (measured: 1.3x instead of 1.5x on Dart2 with 2 threads).
    One chunk per thread is the default: on the dart tasks the vectorised planning and
    read-out cost more per trial in small chunks than the finer overlap saves (``benchmarks/trials.py``).
    The environments are independent, so which thread steps which of them changes no result.

    :param env_fns: functions that each create a (wrapped) ``SegmentMujocoEnv``.
    :param nthread: threads (0 or 1: one rollout call on the calling thread).
    :param chunks_per_thread: chunks per thread when ``nthread`` > 1 (at least one environment per chunk).
    """

    def __init__(self, env_fns: list[Callable[[], gym.Env]], nthread: int = 1, chunks_per_thread: int = 1) -> None:
        super().__init__(env_fns)
        self.tasks: list[SegmentMujocoEnv] = [env.unwrapped for env in self.envs]  # type: ignore[misc]
        for task in self.tasks:
            if not isinstance(task, SegmentMujocoEnv):
                raise TypeError(f"{type(task).__name__} is not a SegmentMujocoEnv")
        if int(nthread) < 0 or int(chunks_per_thread) < 1:
            raise ValueError(f"nthread must be >= 0 and chunks_per_thread >= 1, got {nthread}, {chunks_per_thread}")
        self.nthread = int(nthread)
        n_threads = max(1, min(self.nthread, self.num_envs))
        n_chunks = 1 if n_threads == 1 else n_threads * int(chunks_per_thread)
        groups: dict[tuple, list[int]] = {}
        for i, task in enumerate(self.tasks):
            groups.setdefault((type(task), task.batch_key), []).append(i)
        self._chunks = [list(c) for g in groups.values() for c in np.array_split(g, min(len(g), n_chunks))]
        self._runners = [BatchRollout(self.tasks[0].model, nthread=0) for _ in range(n_threads)]
        self._executor = ThreadPoolExecutor(max_workers=n_threads - 1) if n_threads > 1 else None

    def step_wait(self) -> VecEnvStepReturn:
        """Plan all segments, roll them out in batches, then step each environment on its own result."""
        queue = iter(self._chunks)
        python = threading.Lock()

        def work(runner: BatchRollout) -> None:
            while True:
                with python:
                    chunk = next(queue, None)
                if chunk is None:
                    return
                tasks = [self.tasks[i] for i in chunk]
                type(tasks[0]).prepare(tasks, [self.actions[i] for i in chunk], runner, python)
                with python:
                    self._step_chunk(chunk)

        futures = [self._executor.submit(work, runner) for runner in self._runners[1:]] if self._executor else []
        work(self._runners[0])
        for future in futures:
            future.result()
        infos = [_copy_info(info) for info in self.buf_infos]
        return self._obs_from_buf(), np.copy(self.buf_rews), np.copy(self.buf_dones), infos

    def _step_chunk(self, chunk: list[int]) -> None:
        """``DummyVecEnv.step_wait`` for these environments (the infos are copied by the caller)."""
        for env_idx in chunk:
            obs, self.buf_rews[env_idx], terminated, truncated, self.buf_infos[env_idx] = self.envs[env_idx].step(
                self.actions[env_idx]
            )
            self.buf_dones[env_idx] = terminated or truncated
            self.buf_infos[env_idx]["TimeLimit.truncated"] = truncated and not terminated
            if self.buf_dones[env_idx]:
                self.buf_infos[env_idx]["terminal_observation"] = obs
                obs, self.reset_infos[env_idx] = self.envs[env_idx].reset()
            self._save_obs(env_idx, obs)

    def close(self) -> None:
        """Close the environments, the worker threads and the rollout pools."""
        super().close()
        if self._executor is not None:
            self._executor.shutdown(wait=True)
            self._executor = None
        for runner in self._runners:
            runner.close()
