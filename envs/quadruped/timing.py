"""Wall-time of quadruped trials, against raw ``mj_step`` on the same model (for ``benchmarks/trials.py``).

``python -m envs.quadruped.timing`` prints the numbers for all four variants.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from typing import Any

import mujoco
import numpy as np

from envs.quadruped.env import QuadrupedEnv
from envs.quadruped.gait import default_action

__all__ = ["batched_trials", "time_batched_trials", "time_trials"]


def time_trials(variant: int = 0, n_trials: int = 20, sensor_encoding: str = "feet", seed: int = 0) -> dict[str, float]:
    """Milliseconds per 3-s trial of the environment (``reset`` + its steps) and of raw simulation.

    The raw references replay the very control sequence of a default-policy trial from the same start state:
    ``mj_step`` called in a Python loop (setting ``ctrl`` each step), and one ``mujoco.rollout`` call.

    :param variant: 0..3.
    :param n_trials: trials timed (after one warm-up trial).
    :param sensor_encoding: the encoding of Quadruped2/3.
    :param seed: reset seed of the first trial.
    :return: ``env_ms``, ``mj_step_ms``, ``rollout_ms`` per trial and ``ratio`` = ``env_ms / mj_step_ms``.
    """
    env = QuadrupedEnv(variant=variant, sensor_encoding=sensor_encoding, record_streams=False)
    action = env.default_action

    def run_env(k: int) -> None:
        env.reset(seed=seed + k)
        for _ in range(env.n_decisions):
            env.step(action)

    run_env(0)
    start = time.perf_counter()
    for k in range(n_trials):
        run_env(k)
    env_ms = 1e3 * (time.perf_counter() - start) / n_trials

    # The whole trial's controls, in one piece (as the single-decision variants plan them).
    raw = QuadrupedEnv(variant=2 if env.noisy else 0, record_streams=False)
    raw.reset(seed=seed)
    raw.segment_steps, raw.n_decisions = raw.trial_steps, 1
    initial, control = raw.plan_segment(action)
    model, data = raw.model, mujoco.MjData(raw.model)
    start = time.perf_counter()
    for _ in range(n_trials):
        mujoco.mj_setState(model, data, initial, mujoco.mjtState.mjSTATE_FULLPHYSICS)
        data.qacc_warmstart[:] = 0.0
        for row in control:
            data.ctrl[:] = row
            mujoco.mj_step(model, data)
    step_ms = 1e3 * (time.perf_counter() - start) / n_trials
    start = time.perf_counter()
    for _ in range(n_trials):
        raw._runner.run(initial[None], control[None])
    rollout_ms = 1e3 * (time.perf_counter() - start) / n_trials
    env.close()
    raw.close()
    return {"env_ms": env_ms, "mj_step_ms": step_ms, "rollout_ms": rollout_ms, "ratio": env_ms / step_ms}


def batched_trials(
    variant: int = 0, n_envs: int = 8, vec_env_cls: type | None = None, **vec_env_kwargs: Any
) -> tuple[Callable[[], None], Callable[[], None]]:
    """A function that runs one whole trial on each of ``n_envs`` batched sub-environments, and one that closes them.

    :param variant: 0..3.
    :param n_envs: sub-environments (trials simulated per rollout call).
    :param vec_env_cls: the VecEnv (default :class:`~envs._mujoco.batched_vec_env.BatchedRolloutVecEnv`).
    :param vec_env_kwargs: its keyword arguments (``nthread``, ``chunks_per_thread``, ``n_processes``).
    """
    from stable_baselines3.common.env_util import make_vec_env

    from envs._mujoco.batched_vec_env import BatchedRolloutVecEnv

    venv = make_vec_env(
        QuadrupedEnv,
        n_envs=n_envs,
        seed=0,
        env_kwargs={"variant": variant, "record_streams": False},
        vec_env_cls=vec_env_cls or BatchedRolloutVecEnv,
        vec_env_kwargs=vec_env_kwargs,
    )
    n_decisions = venv.get_attr("n_decisions")[0]
    actions = np.tile(default_action(), (n_envs, 1))
    venv.reset()

    def run_trials() -> None:
        for _ in range(n_decisions):
            venv.step(actions)

    run_trials()  # warm-up
    return run_trials, venv.close


def time_batched_trials(variant: int = 0, n_envs: int = 8, n_trials: int = 4, **vec_env_kwargs: Any) -> float:
    """Milliseconds per trial through :func:`batched_trials` (``n_trials`` trials per sub-environment)."""
    run_trials, close = batched_trials(variant, n_envs, **vec_env_kwargs)
    start = time.perf_counter()
    for _ in range(n_trials):
        run_trials()
    ms = 1e3 * (time.perf_counter() - start) / (n_trials * n_envs)
    close()
    return ms


if __name__ == "__main__":
    for v in range(4):
        t = time_trials(v)
        print(
            f"Quadruped{v}: env {t['env_ms']:.1f} ms/trial, raw mj_step {t['mj_step_ms']:.1f} ms, "
            f"rollout {t['rollout_ms']:.1f} ms, ratio {t['ratio']:.2f}; batched x8: {time_batched_trials(v):.1f} ms/trial"
        )
