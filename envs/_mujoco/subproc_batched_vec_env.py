"""An SB3 ``VecEnv`` that splits its sub-environments over processes, each group a :class:`BatchedRolloutVecEnv`.

Threads share one GIL: in a :class:`~envs._mujoco.batched_vec_env.BatchedRolloutVecEnv` only the physics runs in
parallel, and the Python that plans and reads out each trial (a fifth to a third of a dart step) runs on one core
at a time. :class:`SubprocBatchedVecEnv` runs the first group of environments in the calling process and every
other group in its own worker process, so the groups' Python runs in parallel too. One ``step`` costs one pipe
round trip per worker (actions out; observations, rewards and infos back), which is small against a batch of
whole trials, unlike SB3's ``SubprocVecEnv``, which pays it per environment.

Results are those of ``DummyVecEnv`` over the same environments and seeds: every environment is stepped, reset
and seeded exactly as there, only in another process.
"""

import multiprocessing as mp
from collections.abc import Callable, Sequence
from typing import Any, cast

import gymnasium as gym
import numpy as np
from stable_baselines3.common.vec_env.base_vec_env import (
    CloudpickleWrapper,
    VecEnv,
    VecEnvIndices,
    VecEnvObs,
    VecEnvStepReturn,
)

from envs._mujoco.batched_vec_env import BatchedRolloutVecEnv

__all__ = ["SubprocBatchedVecEnv"]


def _serve(remote: Any, parent_remote: Any, env_fns: CloudpickleWrapper, kwargs: dict[str, Any]) -> None:
    """Worker loop: a ``BatchedRolloutVecEnv`` answering ``(method, args)`` requests until ``close``."""
    import envs  # noqa: F401  (registers the ids the environment functions may use)

    parent_remote.close()
    vec = BatchedRolloutVecEnv(env_fns.var, **kwargs)
    while True:
        try:
            method, args = remote.recv()
        except (EOFError, KeyboardInterrupt):
            break
        try:
            if method == "step":
                result: Any = (*vec.step(*args), vec.reset_infos)
            elif method == "reset":
                vec._seeds, vec._options = args
                result = (vec.reset(), vec.reset_infos)
            elif method == "env_method":
                name, method_args, method_kwargs, indices = args
                result = vec.env_method(name, *method_args, indices=indices, **method_kwargs)
            else:
                result = getattr(vec, method)(*args)
        except Exception as error:  # sent back and raised in the caller
            remote.send(("error", error))
            continue
        remote.send(("ok", result))
        if method == "close":
            break
    remote.close()


class _Worker:
    """The caller's end of one worker process."""

    def __init__(self, ctx: Any, env_fns: list[Callable[[], gym.Env]], kwargs: dict[str, Any]) -> None:
        self.remote, work_remote = ctx.Pipe()
        self.process = ctx.Process(
            target=_serve, args=(work_remote, self.remote, CloudpickleWrapper(env_fns), kwargs), daemon=True
        )
        self.process.start()
        work_remote.close()

    def send(self, method: str, *args: Any) -> None:
        self.remote.send((method, args))

    def recv(self) -> Any:
        status, result = self.remote.recv()
        if status == "error":
            raise result
        return result

    def call(self, method: str, *args: Any) -> Any:
        self.send(method, *args)
        return self.recv()


class SubprocBatchedVecEnv(VecEnv):
    """``DummyVecEnv`` semantics; the environments split into ``n_processes`` contiguous groups, each simulated by a
    :class:`BatchedRolloutVecEnv` in its own process (the first in the calling process).

    Use it wherever SB3 takes a ``VecEnv``, e.g. ``make_vec_env("Dart1-v0", n_envs=12, seed=0,
    vec_env_cls=SubprocBatchedVecEnv, vec_env_kwargs={"n_processes": 2})``. As with SB3's ``SubprocVecEnv``, a
    script that creates one should guard its entry point with ``if __name__ == "__main__":`` (the workers start
    with ``forkserver`` or ``spawn``).

    :param env_fns: functions that each create a (wrapped) ``SegmentMujocoEnv``; they must be picklable
        (cloudpickle), and an id they ``gym.make`` must be registered by importing ``envs``.
    :param n_processes: number of groups (at most one per environment); 1 is a plain ``BatchedRolloutVecEnv``.
    :param nthread: rollout threads within each group (see ``BatchedRolloutVecEnv``).
    :param chunks_per_thread: see ``BatchedRolloutVecEnv``.
    :param start_method: multiprocessing start method (default ``forkserver`` where available, else ``spawn``).
    """

    def __init__(
        self,
        env_fns: list[Callable[[], gym.Env]],
        n_processes: int = 2,
        nthread: int = 1,
        chunks_per_thread: int = 1,
        start_method: str | None = None,
    ) -> None:
        if int(n_processes) < 1:
            raise ValueError(f"n_processes must be >= 1, got {n_processes}")
        n_groups = min(int(n_processes), len(env_fns))
        self._groups = [list(g) for g in np.array_split(np.arange(len(env_fns)), n_groups)]
        kwargs = {"nthread": nthread, "chunks_per_thread": chunks_per_thread}
        if start_method is None:
            start_method = "forkserver" if "forkserver" in mp.get_all_start_methods() else "spawn"
        ctx = mp.get_context(start_method)
        # the workers start first, so they build their environments while the local group builds its own
        self._workers = [_Worker(ctx, [env_fns[i] for i in g], kwargs) for g in self._groups[1:]]
        self._local = BatchedRolloutVecEnv([env_fns[i] for i in self._groups[0]], **kwargs)
        self._actions: np.ndarray | None = None
        self.closed = False
        super().__init__(len(env_fns), self._local.observation_space, self._local.action_space)

    # ------------------------------------------------------------------------------------------------ stepping
    def step_async(self, actions: np.ndarray) -> None:
        """Send each worker its group's actions; the local group steps in :meth:`step_wait`."""
        actions = np.asarray(actions)
        if len(actions) != self.num_envs:
            raise ValueError(f"expected {self.num_envs} actions, got {len(actions)}")
        for worker, group in zip(self._workers, self._groups[1:], strict=True):
            worker.send("step", actions[group])
        self._actions = actions

    def step_wait(self) -> VecEnvStepReturn:
        """Step the local group while the workers step theirs, then gather all results in environment order."""
        actions, self._actions = self._actions, None
        if actions is None:
            raise RuntimeError("step_wait() without step_async()")
        try:
            local = (*self._local.step(actions[self._groups[0]]), self._local.reset_infos)
        finally:  # always collect the workers' answers, so the pipes stay in step even if the local group failed
            remote = [self._recv_all(worker) for worker in self._workers]
        results = [local, *remote]
        for result in remote:
            if isinstance(result, Exception):
                raise result
        obs, rews, dones, infos, reset_infos = zip(*results, strict=True)
        self.reset_infos = [info for group in reset_infos for info in group]
        return (
            _concatenate_obs(obs),
            np.concatenate(rews),
            np.concatenate(dones),
            [info for group in infos for info in group],
        )

    def reset(self) -> VecEnvObs:
        """Reset every environment with the seeds and options set by ``seed`` / ``set_options`` (as DummyVecEnv)."""
        for worker, group in zip(self._workers, self._groups[1:], strict=True):
            worker.send("reset", [self._seeds[i] for i in group], [self._options[i] for i in group])
        self._local._seeds = [self._seeds[i] for i in self._groups[0]]
        self._local._options = [self._options[i] for i in self._groups[0]]
        results = [(self._local.reset(), self._local.reset_infos), *(worker.recv() for worker in self._workers)]
        self._reset_seeds()
        self._reset_options()
        self.reset_infos = [info for _, group in results for info in group]
        return _concatenate_obs([obs for obs, _ in results])

    @staticmethod
    def _recv_all(worker: _Worker) -> Any:
        try:
            return worker.recv()
        except Exception as error:
            return error

    # -------------------------------------------------------------------------------------- attribute access
    def _route(self, indices: VecEnvIndices) -> list[tuple[Any, list[int]]]:
        """``(group VecEnv or worker, local indices)`` for the global ``indices``, in their order."""
        owners = {}
        for pos, group in enumerate(self._groups):
            for local, i in enumerate(group):
                owners[i] = (pos, local)
        routes: list[tuple[Any, list[int]]] = []
        for i in self._get_indices(indices):
            pos, local = owners[i]
            target = self._local if pos == 0 else self._workers[pos - 1]
            if routes and routes[-1][0] is target:
                routes[-1][1].append(local)
            else:
                routes.append((target, [local]))
        return routes

    def _gather(self, method: str, indices: VecEnvIndices, *args: Any) -> list[Any]:
        out: list[Any] = []
        for target, local in self._route(indices):
            if target is self._local:
                out.extend(getattr(self._local, method)(*args, indices=local))
            else:
                out.extend(target.call(method, *args, local))
        return out

    def get_attr(self, attr_name: str, indices: VecEnvIndices = None) -> list[Any]:
        """Attribute ``attr_name`` of the chosen environments."""
        return self._gather("get_attr", indices, attr_name)

    def set_attr(self, attr_name: str, value: Any, indices: VecEnvIndices = None) -> None:
        """Set ``attr_name`` on the chosen environments."""
        for target, local in self._route(indices):
            if target is self._local:
                self._local.set_attr(attr_name, value, indices=local)
            else:
                target.call("set_attr", attr_name, value, local)

    def env_method(
        self, method_name: str, *method_args: Any, indices: VecEnvIndices = None, **method_kwargs: Any
    ) -> list[Any]:
        """Call ``method_name`` on the chosen environments."""
        out: list[Any] = []
        for target, local in self._route(indices):
            if target is self._local:
                out.extend(self._local.env_method(method_name, *method_args, indices=local, **method_kwargs))
            else:
                out.extend(target.call("env_method", method_name, method_args, method_kwargs, local))
        return out

    def env_is_wrapped(self, wrapper_class: type[gym.Wrapper], indices: VecEnvIndices = None) -> list[bool]:
        """Whether the chosen environments are wrapped with ``wrapper_class``."""
        return self._gather("env_is_wrapped", indices, wrapper_class)

    def get_images(self) -> Sequence[np.ndarray | None]:
        """``render()`` of every environment (``rgb_array`` mode)."""
        return [*self._local.get_images(), *(image for worker in self._workers for image in worker.call("get_images"))]

    def close(self) -> None:
        """Close every group and stop the workers."""
        if self.closed:
            return
        self._local.close()
        for worker in self._workers:
            try:
                worker.call("close")
            except (EOFError, BrokenPipeError, OSError):
                pass
            worker.process.join(timeout=10)
            worker.remote.close()
        self.closed = True


def _concatenate_obs(parts: Sequence[VecEnvObs]) -> VecEnvObs:
    """Concatenate the groups' observations along the environment axis (arrays, dicts or tuples of arrays)."""
    first = parts[0]
    # every group has the observation structure of the first
    if isinstance(first, dict):
        dicts = cast(Sequence[dict[str, np.ndarray]], parts)
        return {key: np.concatenate([p[key] for p in dicts]) for key in first}
    if isinstance(first, tuple):
        tuples = cast(Sequence[tuple[np.ndarray, ...]], parts)
        return tuple(np.concatenate([p[k] for p in tuples]) for k in range(len(first)))
    return np.concatenate(cast(Sequence[np.ndarray], parts))
