"""Wall time of a batch of dart trials against the raw ``mj_step`` time of the same simulation.

For each dart variant this measures, in one process:

* ``mj_step``: a Python loop of ``mujoco.mj_step`` replaying the batch's trajectories (12 trials x the steps the
  batch simulated; state set per trial, ``ctrl`` per step), the reference cost of the physics; ``rollout``, the same
  steps in one ``mujoco.rollout`` call (C, no Python per step);
* ``batched``: one ``step`` of :class:`~envs._mujoco.BatchedRolloutVecEnv` over 12 sub-environments on 1 thread
  (plan + one ``mujoco.rollout`` call + read-out, sensors and auto-reset included), and its ratio to ``mj_step``
  (target <= 1.3);
* ``dummy``: the same 12 trials through SB3's ``DummyVecEnv`` (each environment rolls out alone), for reference;
* the 2-thread speed-up of the batched step (target >= 1.8) and of its physics part alone (``rollout``).

Times are the best of several interleaved repetitions (robust when the machine is shared; the thread speed-ups
need two idle cores to show).
For each quadruped variant it measures the wall time per 3-s trial of the environment against raw ``mj_step``
replaying the same controls (target <= 30 ms per trial and ratio <= 1.3), and the batched VecEnv's time per
trial on 1 and 2 threads (``envs.quadruped.timing``).
Usage: ``python benchmarks/trials.py [--reps N] [--skip-quadruped]``.
"""

import argparse
import time
from collections.abc import Callable

import mujoco
import numpy as np
from stable_baselines3.common.env_util import make_vec_env

import envs  # noqa: F401  (registers the ids)
from envs._mujoco import BatchedRolloutVecEnv, BatchRollout
from envs.dart import EXPLORATION_STD, GOOD_KNOTS

N_TRIALS = 12


def best_times(fns: dict[str, Callable[[], object]], reps: int) -> dict[str, float]:
    """Best wall time of each function over ``reps`` rounds; the rounds interleave the functions, so every one
    of them sees the same conditions on a shared machine."""
    best = dict.fromkeys(fns, float("inf"))
    for _ in range(reps):
        for name, fn in fns.items():
            start = time.perf_counter()
            fn()
            best[name] = min(best[name], time.perf_counter() - start)
    return best


def benchmark_variant(env_id: str, reps: int) -> dict[str, float]:
    rng = np.random.default_rng(0)
    actions = (GOOD_KNOTS + EXPLORATION_STD * rng.standard_normal((N_TRIALS, 9))).astype(np.float32)
    vec = {
        n: make_vec_env(env_id, n_envs=N_TRIALS, seed=0, vec_env_cls=BatchedRolloutVecEnv, vec_env_kwargs={"nthread": n})
        for n in (1, 2)
    }
    dummy = make_vec_env(env_id, n_envs=N_TRIALS, seed=0)
    for v in (*vec.values(), dummy):
        v.reset()
        v.step(actions)  # warm up (first-use fits, caches)

    # the physics the batch simulates: its initial states and control sequences
    tasks = vec[1].tasks
    plans = [task.prepare_segment(a) for task, a in zip(tasks, actions, strict=True)]  # (the next step re-plans)
    n_steps = max(len(p[1]) for p in plans)
    total_steps = N_TRIALS * n_steps
    model = tasks[0].model
    data = mujoco.MjData(model)
    controls = np.stack([np.vstack([p[1], np.repeat(p[1][-1:], n_steps - len(p[1]), axis=0)]) for p in plans])
    flat_controls = controls.reshape(-1, model.nu)

    def raw_mj_step() -> None:
        for i in range(N_TRIALS):
            mujoco.mj_setState(model, data, plans[i][0], mujoco.mjtState.mjSTATE_FULLPHYSICS)
            for t in range(n_steps):
                data.ctrl[:] = flat_controls[i * n_steps + t]
                mujoco.mj_step(model, data)

    initial = np.stack([p[0] for p in plans])
    runners = {n: BatchRollout(model, nthread=n) for n in (1, 2)}  # MuJoCo's own thread pool
    fns = {
        "mj_step": raw_mj_step,
        "rollout": lambda: runners[1].run(initial, controls),
        "rollout_2t": lambda: runners[2].run(initial, controls),
        "batched": lambda: vec[1].step(actions),
        "batched_2t": lambda: vec[2].step(actions),
        "dummy": lambda: dummy.step(actions),
    }
    results = {"steps": total_steps, **best_times(fns, reps)}
    for v in (*vec.values(), dummy, *runners.values()):
        v.close()
    return results


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--reps", type=int, default=50, help="interleaved repetitions per measurement")
    parser.add_argument("--skip-quadruped", action="store_true", help="only the dart tasks")
    args = parser.parse_args()
    print(f"{N_TRIALS} trials per batch, best of {args.reps} repetitions, times in ms")
    print(
        f"{'task':<10}{'steps':>7}{'mj_step':>9}{'rollout':>9}{'batched':>9}{'ratio':>7}{'ratio/C':>9}{'dummy':>8}"
        f"{'batched 2t':>12}{'speed-up':>10}{'rollout 2t':>12}{'speed-up':>10}"
    )
    for env_id in ("Dart0-v0", "Dart1-v0", "Dart2-v0"):
        r = benchmark_variant(env_id, args.reps)
        ms = {k: 1e3 * v for k, v in r.items() if k != "steps"}
        print(
            f"{env_id:<10}{r['steps']:>7}{ms['mj_step']:>9.2f}{ms['rollout']:>9.2f}{ms['batched']:>9.2f}"
            f"{r['batched'] / r['mj_step']:>7.2f}{r['batched'] / r['rollout']:>9.2f}{ms['dummy']:>8.2f}"
            f"{ms['batched_2t']:>12.2f}{r['batched'] / r['batched_2t']:>10.2f}"
            f"{ms['rollout_2t']:>12.2f}{r['rollout'] / r['rollout_2t']:>10.2f}"
        )
    print(
        "mj_step: Python loop of mujoco.mj_step replaying the batch's trajectories (state set per trial, ctrl per step);\n"
        "rollout: the same steps in one mujoco.rollout call (C); batched: one BatchedRolloutVecEnv.step (1 thread);\n"
        "ratio = batched / mj_step (target <= 1.3), ratio/C = batched / rollout; dummy: DummyVecEnv.step;\n"
        "speed-ups: 1 vs 2 threads, for the whole step (nthread=2: two chunks, each planned, rolled out and read out by\n"
        "its own thread) and for the rollout alone (MuJoCo's thread pool); target >= 1.8."
    )

    if not args.skip_quadruped:
        benchmark_quadruped()


def benchmark_quadruped(n_trials: int = 16) -> None:
    from envs.quadruped.timing import time_batched_trials, time_trials

    print(f"\nQuadruped: ms per 3-s trial (best of 3 rounds of {n_trials} trials)")
    print(
        f"{'task':<15}{'env':>8}{'mj_step':>9}{'ratio':>7}{'batched':>9}{'2t, 1 chunk':>13}{'speed-up':>10}"
        f"{'2t, 2 chunks':>14}{'speed-up':>10}"
    )
    for variant in range(4):
        single = min((time_trials(variant, n_trials) for _ in range(3)), key=lambda t: t["env_ms"])
        batched = {
            (n, c): min(time_batched_trials(variant, 8, 2, nthread=n, chunks_per_thread=c) for _ in range(3))
            for n, c in ((1, 1), (2, 1), (2, 2))
        }
        one = batched[1, 1]
        print(
            f"{f'Quadruped{variant}-v0':<15}{single['env_ms']:>8.2f}{single['mj_step_ms']:>9.2f}{single['ratio']:>7.2f}"
            f"{one:>9.2f}{batched[2, 1]:>13.2f}{one / batched[2, 1]:>10.2f}{batched[2, 2]:>14.2f}{one / batched[2, 2]:>10.2f}"
        )
    print(
        "env: reset + steps of one QuadrupedEnv; mj_step: raw replay of the same controls; ratio = env / mj_step\n"
        "(targets: <= 30 ms per trial, ratio <= 1.3); batched: BatchedRolloutVecEnv over 8 trials, 1 and 2 threads\n"
        "(chunks_per_thread 1 or 2: with two chunks per thread one thread's read-out overlaps the other's physics)."
    )


if __name__ == "__main__":
    main()
