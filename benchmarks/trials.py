"""Wall time of a batch of dart trials against the raw ``mj_step`` time of the same simulation.

For each dart variant this measures, in one process:

* ``mj_step``: a Python loop of ``mujoco.mj_step`` replaying the batch's trajectories (12 trials x the steps the
  batch simulated; state set per trial, ``ctrl`` per step), the reference cost of the physics; ``rollout``, the same
  steps in one ``mujoco.rollout`` call (C, no Python per step);
* ``batched``: one ``step`` of :class:`~envs._mujoco.BatchedRolloutVecEnv` over 12 sub-environments on 1 thread
  (plan + one ``mujoco.rollout`` call + read-out, sensors and auto-reset included), and its ratio to ``mj_step``
  (target <= 1.3);
* ``dummy``: the same 12 trials through SB3's ``DummyVecEnv`` (each environment rolls out alone), for reference;
* the same batch on 2 threads (``BatchedRolloutVecEnv(nthread=2)``) and on 2 processes
  (:class:`~envs._mujoco.SubprocBatchedVecEnv`), and their speed-ups over 1 thread (target >= 1.8), and the
  2-thread speed-up of the physics alone (``rollout``, MuJoCo's own thread pool): the ceiling for any Python
  around it.

Each round runs every configuration once, back to back; the table gives the best round's times, and each
speed-up both as the ratio of best rounds and as the median of the rounds' own ratios (bursts of load from
other tenants of a shared machine slow whole rounds; the speed-ups need two idle cores to show).
For each quadruped variant it measures the wall time per 3-s trial of the environment against raw ``mj_step``
replaying the same controls (target <= 30 ms per trial and ratio <= 1.3), and the batched VecEnv's time per
trial on 1 and 2 threads and 2 processes (``envs.quadruped.timing``).
Usage: ``python -m benchmarks.trials [--reps N] [--skip-quadruped] [--skip-dart] [--tasks ID ...] [--report PATH]``.
``--report PATH`` also writes the tables as a Markdown page headed by the command that produced them (without
``--report``).
"""

import argparse
import os
import sys
import time
from collections.abc import Callable, Sequence
from pathlib import Path

import mujoco
import numpy as np
from stable_baselines3.common.env_util import make_vec_env

import envs  # noqa: F401  (registers the ids)
from benchmarks.common import recorded_command
from envs._mujoco import BatchedRolloutVecEnv, BatchRollout, SubprocBatchedVecEnv
from envs.dart import EXPLORATION_STD, GOOD_KNOTS

N_TRIALS = 12
DART_TASKS = ("Dart0-v0", "Dart1-v0", "Dart2-v0")
QUADRUPED_TASKS = tuple(f"Quadruped{v}-v0" for v in range(4))


def interleaved_times(fns: dict[str, Callable[[], object]], reps: int) -> dict[str, np.ndarray]:
    """Wall times of each function over ``reps`` rounds; each round runs every function once, back to back, so
    all of them see the same conditions on a shared machine."""
    times = {name: np.empty(reps) for name in fns}
    for r in range(reps):
        for name, fn in fns.items():
            start = time.perf_counter()
            fn()
            times[name][r] = time.perf_counter() - start
    return times


def speed_up(times: dict[str, np.ndarray], one: str, many: str) -> tuple[float, float]:
    """``(best-of ratio, median of the rounds' ratios)`` of ``one`` over ``many``; the second resists bursts of
    load from other tenants of the machine, which slow whole rounds."""
    return float(times[one].min() / times[many].min()), float(np.median(times[one] / times[many]))


def benchmark_variant(env_id: str, reps: int) -> dict[str, np.ndarray | int]:
    rng = np.random.default_rng(0)
    actions = (GOOD_KNOTS + EXPLORATION_STD * rng.standard_normal((N_TRIALS, 9))).astype(np.float32)
    vec = {
        name: make_vec_env(env_id, n_envs=N_TRIALS, seed=0, vec_env_cls=cls, vec_env_kwargs=kw)
        for name, (cls, kw) in VEC_ENVS.items()
    }
    dummy = make_vec_env(env_id, n_envs=N_TRIALS, seed=0)
    for v in (*vec.values(), dummy):
        v.reset()
        v.step(actions)  # warm up (first-use fits, caches)

    # the physics the batch simulates: its initial states and control sequences
    tasks = vec["batched"].tasks
    plan = type(tasks[0]).plan(tasks, [task.validate_action(a) for task, a in zip(tasks, actions, strict=True)])
    initial, controls = plan.initial_states, np.asarray(plan.controls)
    n_steps = controls.shape[1]
    total_steps = N_TRIALS * n_steps
    model = tasks[0].model
    data = mujoco.MjData(model)
    flat_controls = controls.reshape(-1, model.nu)

    def raw_mj_step() -> None:
        for i in range(N_TRIALS):
            mujoco.mj_setState(model, data, initial[i], mujoco.mjtState.mjSTATE_FULLPHYSICS)
            for t in range(n_steps):
                data.ctrl[:] = flat_controls[i * n_steps + t]
                mujoco.mj_step(model, data)

    runners = {n: BatchRollout(model, nthread=n) for n in (1, 2)}  # MuJoCo's own thread pool
    fns = {
        "mj_step": raw_mj_step,
        "rollout": lambda: runners[1].run(initial, controls),
        "rollout_2t": lambda: runners[2].run(initial, controls),
        **{name: (lambda v=v: v.step(actions)) for name, v in vec.items()},
        "dummy": lambda: dummy.step(actions),
    }
    results: dict = {"steps": total_steps, **interleaved_times(fns, reps)}
    for v in (*vec.values(), dummy, *runners.values()):
        v.close()
    return results


VEC_ENVS = {
    "batched": (BatchedRolloutVecEnv, {"nthread": 1}),
    "batched_2t": (BatchedRolloutVecEnv, {"nthread": 2}),
    "batched_2p": (SubprocBatchedVecEnv, {"n_processes": 2}),
}


def main(argv: list[str] | None = None) -> None:
    argv = list(sys.argv[1:] if argv is None else argv)
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--reps", type=int, default=100, help="interleaved repetitions per measurement")
    parser.add_argument("--skip-quadruped", action="store_true", help="only the dart tasks")
    parser.add_argument("--skip-dart", action="store_true", help="only the quadruped tasks")
    parser.add_argument("--tasks", nargs="+", choices=DART_TASKS + QUADRUPED_TASKS, help="only these tasks (default: all)")
    parser.add_argument("--report", type=Path, default=None, help="also write the tables as a Markdown page here")
    args = parser.parse_args(argv)
    tasks = args.tasks or DART_TASKS + QUADRUPED_TASKS
    dart = [t for t in DART_TASKS if t in tasks]
    quadruped = [QUADRUPED_TASKS.index(t) for t in QUADRUPED_TASKS if t in tasks]
    begin, load_before = time.perf_counter(), os.getloadavg()[0]
    sections = []
    if dart and not args.skip_dart:
        sections.append(benchmark_dart(args.reps, dart))
    if quadruped and not args.skip_quadruped:
        sections.append(benchmark_quadruped(max(5, args.reps // 10), quadruped))
    if args.report is not None:
        head = [
            "## Wall time of batches of trials",
            "",
            f"`{recorded_command('benchmarks.trials', argv)}`",
            "",
            "Times are the best of the interleaved rounds (every configuration runs once per round, back to back); each "
            "speed-up over one thread is given as the ratio of the best rounds / the median of the rounds' own ratios; "
            f"{(time.perf_counter() - begin) / 60:.1f} min of run time on {os.cpu_count()} cores, 1-minute load average "
            f"{load_before:.1f} at the start and {os.getloadavg()[0]:.1f} at the end (other processes' work slows "
            "whole rounds and lowers the speed-ups).",
        ]
        args.report.parent.mkdir(parents=True, exist_ok=True)
        args.report.write_text("\n".join(head) + "".join("\n\n" + section for section in sections) + "\n")


def benchmark_dart(reps: int, env_ids: Sequence[str] = DART_TASKS) -> str:
    """Print the dart table; return it as Markdown."""
    rows = [
        f"### Dart: {N_TRIALS} trials per batch, {reps} rounds",
        "",
        "| task | steps | `mj_step` loop (ms) | one `mujoco.rollout` (ms) | `BatchedRolloutVecEnv` (ms) | per trial (ms) "
        "| batched / `mj_step` (target <= 1.3) | `DummyVecEnv` (ms) | 2 threads (target >= 1.8) | 2 processes "
        "| physics alone, 2 threads |",
        "|---|---|---|---|---|---|---|---|---|---|---|",
    ]
    print(f"Dart: {N_TRIALS} trials per batch, {reps} interleaved rounds; times in ms (best round)")
    print(
        f"{'task':<10}{'steps':>7}{'mj_step':>9}{'rollout':>9}{'batched':>9}{'ratio':>7}{'dummy':>8}"
        f"{'2 threads':>11}{'speed-up':>15}{'2 processes':>13}{'speed-up':>15}{'rollout 2t':>12}{'speed-up':>15}"
    )
    for env_id in env_ids:
        r = benchmark_variant(env_id, reps)
        ms = {k: 1e3 * v.min() for k, v in r.items() if k != "steps"}
        ups = {
            k: "{:.2f} / {:.2f}".format(*speed_up(r, one, k))
            for one, k in (("batched", "batched_2t"), ("batched", "batched_2p"), ("rollout", "rollout_2t"))
        }
        print(
            f"{env_id:<10}{r['steps']:>7}{ms['mj_step']:>9.2f}{ms['rollout']:>9.2f}{ms['batched']:>9.2f}"
            f"{ms['batched'] / ms['mj_step']:>7.2f}{ms['dummy']:>8.2f}"
            f"{ms['batched_2t']:>11.2f}{ups['batched_2t']:>15}{ms['batched_2p']:>13.2f}{ups['batched_2p']:>15}"
            f"{ms['rollout_2t']:>12.2f}{ups['rollout_2t']:>15}"
        )
        rows.append(
            f"| {env_id} | {r['steps']} | {ms['mj_step']:.2f} | {ms['rollout']:.2f} | {ms['batched']:.2f} "
            f"| {ms['batched'] / N_TRIALS:.3f} | {ms['batched'] / ms['mj_step']:.2f} | {ms['dummy']:.2f} "
            f"| {ups['batched_2t']} | {ups['batched_2p']} | {ups['rollout_2t']} |"
        )
    print(
        "mj_step: Python loop of mujoco.mj_step replaying the batch's trajectories (state set per trial, ctrl per step);\n"
        "rollout: the same steps in one mujoco.rollout call (C); batched: one BatchedRolloutVecEnv.step (1 thread);\n"
        "ratio = batched / mj_step (target <= 1.3); dummy: DummyVecEnv.step; 2 threads: BatchedRolloutVecEnv(nthread=2);\n"
        "2 processes: SubprocBatchedVecEnv(n_processes=2); rollout 2t: the physics alone on MuJoCo's thread pool.\n"
        "speed-ups against 1 thread (target >= 1.8): best round / median of the rounds' ratios."
    )
    return "\n".join(rows)


def benchmark_quadruped(reps: int, variants: Sequence[int] = range(4), n_envs: int = 8) -> str:
    """Print the quadruped table; return it as Markdown."""
    from envs.quadruped.timing import batched_trials, time_trials

    rows = [
        f"### Quadruped: ms per 3-s trial, {n_envs} sub-environments, {reps} rounds",
        "",
        "| task | one `QuadrupedEnv` | `mj_step` replay | env / `mj_step` (target <= 1.3) | `BatchedRolloutVecEnv` "
        "| 2 threads | 2 threads, 2 chunks | 2 processes | speed-up, 2 threads | speed-up, 2 threads, 2 chunks "
        "| speed-up, 2 processes |",
        "|---|---|---|---|---|---|---|---|---|---|---|",
    ]

    print(f"\nQuadruped: ms per 3-s trial ({n_envs} sub-environments, {reps} interleaved rounds, best round)")
    print(
        f"{'task':<15}{'env':>8}{'mj_step':>9}{'ratio':>7}{'batched':>9}{'2 threads':>11}{'speed-up':>15}"
        f"{'2t, 2 chunks':>14}{'speed-up':>15}{'2 processes':>13}{'speed-up':>15}"
    )
    configs = {**VEC_ENVS, "batched_2t2c": (BatchedRolloutVecEnv, {"nthread": 2, "chunks_per_thread": 2})}
    for variant in variants:
        single = min((time_trials(variant, 16) for _ in range(3)), key=lambda t: t["env_ms"])
        runs = {name: batched_trials(variant, n_envs, cls, **kw) for name, (cls, kw) in configs.items()}
        times = interleaved_times({name: run for name, (run, _) in runs.items()}, reps)
        for _, close in runs.values():
            close()
        ms = {k: 1e3 * v.min() / n_envs for k, v in times.items()}
        ups = {
            k: "{:.2f} / {:.2f}".format(*speed_up(times, "batched", k)) for k in ("batched_2t", "batched_2t2c", "batched_2p")
        }
        print(
            f"{f'Quadruped{variant}-v0':<15}{single['env_ms']:>8.2f}{single['mj_step_ms']:>9.2f}{single['ratio']:>7.2f}"
            f"{ms['batched']:>9.2f}{ms['batched_2t']:>11.2f}{ups['batched_2t']:>15}"
            f"{ms['batched_2t2c']:>14.2f}{ups['batched_2t2c']:>15}{ms['batched_2p']:>13.2f}{ups['batched_2p']:>15}"
        )
        rows.append(
            f"| Quadruped{variant}-v0 | {single['env_ms']:.2f} | {single['mj_step_ms']:.2f} | {single['ratio']:.2f} "
            f"| {ms['batched']:.2f} | {ms['batched_2t']:.2f} | {ms['batched_2t2c']:.2f} | {ms['batched_2p']:.2f} "
            f"| {ups['batched_2t']} | {ups['batched_2t2c']} | {ups['batched_2p']} |"
        )
    print(
        "env: reset + steps of one QuadrupedEnv; mj_step: raw replay of the same controls; ratio = env / mj_step\n"
        "(targets: <= 30 ms per trial, ratio <= 1.3); batched: BatchedRolloutVecEnv, 1 thread; 2 threads with 1 or 2\n"
        "chunks per thread; 2 processes: SubprocBatchedVecEnv; speed-ups: best round / median of the rounds' ratios."
    )
    return "\n".join(rows)


if __name__ == "__main__":
    main()
