"""Every method at its own library's defaults, given only what a user knows about a task.

Run ``python -m benchmarks.untuned [--tasks ...] [--methods ...] [--seeds N] [--out DIR]``. A user with a new task
knows the initial plan x0 (or starts a linear controller at zero), one exploration scale s, the trials per step n
and a trial budget. Each method gets exactly these, and every other argument is left at its library's default:

* ``reinforce``, ``rsm``, ``natural_pg``: ``REINFORCE("ConstantPolicy", task, n_trials=n, exploration_std=s,
  policy_kwargs=dict(initial_mean=x0), seed=seed).learn(total_timesteps=budget in env steps)``, and the same for
  ``RSM`` and ``NaturalPG``; on the multi-decision quadrupeds (Quadruped1/3) with ``resample="step"``, as the task
  requires; on the Gymnasium tasks ``"LinearPolicy"`` without an initial mean (W = 0). The classes' defaults are
  whatever they are at the commit that runs (this file sets nothing else);
* ``cma``: pycma's ``CMAEvolutionStrategy(x0, 1.0, {"CMA_stds": s})``, its default population;
* ``ars``: sb3-contrib's ``ARS("LinearPolicy", ...)`` with ``n_delta = n // 2`` directions (2 n_delta trials per
  update) and ``delta_std`` = s: on the open-loop tasks ARS acts in the plan scaled by s (the peers benchmark's
  scaled plan environment, ``benchmarks/PROTOCOL.md``) with ``delta_std=1`` and its weights set to x0 / s; on the
  Gymnasium tasks ``delta_std=s`` on the task's observations from ARS's zero policy; everything else ARS's default
  (``learning_rate`` 0.02, ``n_top = n_delta``);
* ``pgpe``: EvoTorch's ``PGPE`` with ClipUp at its documented recommended settings for ``stdev_init = 1`` in units
  of s (:func:`benchmarks.peers.methods.pgpe_settings`: max_speed = sqrt(d) / 15, center_learning_rate = max_speed
  / 2, a population of n rounded down to pairs);
* ``bo`` (opt-in, slow): BoTorch BO as in the peers benchmark, at the first point of its grid (open-loop tasks).

Tasks: the nine thesis tasks and ``Swimmer-v5`` (x0, s, n and the budget from the thesis profile's natural_pg
entry, as the peers benchmark takes them), and two tasks no default was designed on: ``Pendulum-v1`` with a
linear policy (s = 0.5, n = 16 and 500 episodes from its zoo entry) and ``InvertedPendulum-v5`` with a linear
policy, added for this benchmark with s = 0.5 and n = 16 copied from the Pendulum entry (the other one-action
Gymnasium task) and a budget of 500 episodes, counted as episodes since their length varies: values a user would
copy, not tuned for any method. ``Hopper-v5`` is opt-in (the fast entry's s and n, 2000 episodes, no observation
normalisation). sb3-rsm's ``learn`` ends after the batch that reaches its total_timesteps, so where the budget is no
multiple of n it uses up to n - 1 more trials (Pendulum, InvertedPendulum: 512 of 500); the others stop before the
update that would exceed it. Seeds are held out: ``--first-seed`` 50000 on, 10 per cell and 40 on the noisy Dart1/2 and
Quadruped2/3 by default.

A run's score is its final policy mean's, as in the peers benchmark (:class:`benchmarks.peers.protocol.Evaluator`):
exact on the cannon, else on ``--final-episodes`` (200) fresh episodes on the tasks scored by a mean over episodes.
The report gives per cell the mean, 95 % CI, median and worst run; per thesis task the fraction of the gap between
the start (the initial plan's score on the same episodes) and the tuned fast entry's final score that each method
closes (the reference is the best ``fast:`` entry's mean final score in a peers raw file given with ``--tuned``,
or run here with ``--with-tuned`` on the same seeds); and it flags every run that diverged (an error or a
non-finite score) or ended worse than its start. ``--report-only`` rewrites OUT/untuned.md from
OUT/untuned_raw.json.

Each run is kept in OUT/jobs as it finishes, so a stopped benchmark resumes: a rerun with the same arguments runs
only what is missing. A run of an sb3-rsm class is kept under a hash of the classes' defaults and is run again once
they change. The report's command line leaves out ``--out`` and ``--workers``, which do not change the results.

    python -m benchmarks.untuned --quick                        # 3 tasks, 2 seeds, 2 batches: a minute
    python -m benchmarks.untuned --workers 2 --with-tuned      # every task at the thesis's budgets (hours)
    python -m benchmarks.untuned --tasks Cannon1-v0 Dart2-v0 Pendulum-v1 --seeds 4
    python -m benchmarks.untuned --report-only --out DIR --report docs/results/untuned.md
"""

from __future__ import annotations

import argparse
import dataclasses
import importlib.util
import json
import math
import os
import sys
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np

from benchmarks.common import ci95, recorded_command, share_log_folder
from benchmarks.peers import methods as adapters
from benchmarks.peers.protocol import (
    FINAL_SEED,
    MULTI_DECISION,
    NOISY,
    RSM_ALGOS,
    THESIS_TASKS,
    Evaluator,
    Job,
    budget,
    has_entry,
    steps_per_trial,
    task_info,
    zoo_config,
)
from benchmarks.peers.report import final_mean, group_runs
from benchmarks.peers.runner import plan_jobs, run_all, run_job
from envs._pages import publish_page
from sb3_rsm.experiments.storage import read_json, write_json_atomic

HELD_OUT_TASKS = ("Pendulum-v1", "InvertedPendulum-v5")
DEFAULT_TASKS = (*THESIS_TASKS, "Swimmer-v5", *HELD_OUT_TASKS)
OPT_IN_TASKS = ("Hopper-v5",)
LINEAR_TASKS = ("Swimmer-v5", *HELD_OUT_TASKS, *OPT_IN_TASKS)
QUICK_TASKS = ("Cannon1-v0", "Dart0-v0", "Pendulum-v1")
QUICK_BATCHES = 2  # --quick: a budget of two batches of n trials
# (s, n, budget in episodes) of the tasks without a thesis-profile entry to take them from
USER_INPUTS = {"InvertedPendulum-v5": (0.5, 16, 500)}
EPISODE_TASKS = ("InvertedPendulum-v5", "Hopper-v5")  # episodes of varying length: the budget counts episodes
HOPPER_EPISODES = 2000
METHODS = ("reinforce", "rsm", "natural_pg", "cma", "ars", "pgpe", "bo")
DEFAULT_METHODS = METHODS[:-1]  # bo is opt-in: its GP refits take minutes per run
NAMES = {"reinforce": "REINFORCE", "rsm": "RSM", "natural_pg": "NaturalPG", "cma": "CMA-ES", "ars": "ARS",
         "pgpe": "PGPE", "bo": "BO"}  # fmt: skip
FIRST_SEED = 50_000
SEEDS, NOISY_SEEDS = 10, 40
FINAL_EPISODES = 200


@dataclasses.dataclass(frozen=True)
class UserInputs:
    """What a user gives every method: the initial plan (zeros for a linear controller), the exploration scale s
    (per parameter), the trials per step n, the budget in trials, and the env steps per trial (None: varying)."""

    x0: np.ndarray
    s: np.ndarray
    n: int
    budget: int
    steps: int | None
    linear: bool


def user_inputs(task: str) -> UserInputs:
    """The inputs of :class:`UserInputs` for ``task`` (see the module docstring for where each comes from)."""
    import gymnasium as gym

    import envs  # noqa: F401

    if task not in LINEAR_TASKS:
        info = task_info(task)
        return UserInputs(info["initial"], info["std"], info["n"], budget(task), steps_per_trial(task), False)
    env = gym.make(task)
    d = env.observation_space.shape[0] * env.action_space.shape[0]
    length = env.spec.max_episode_steps
    env.close()
    if task in USER_INPUTS:
        s, n, trials = USER_INPUTS[task]
    elif task == "Hopper-v5":
        cfg = zoo_config("reinforce", task, "fast")
        s, n, trials = float(cfg["exploration_std"]), int(cfg["n_trials"]), HOPPER_EPISODES
    else:
        cfg = zoo_config("natural_pg", task)
        s, n, trials = float(cfg["exploration_std"]), int(cfg["n_trials"]), int(float(cfg["n_timesteps"])) // length
    steps = None if task in EPISODE_TASKS else length
    return UserInputs(np.zeros(d), np.full(d, s), n, trials, steps, True)


def snapshot(task: str, weights: np.ndarray) -> np.ndarray:
    """What the Evaluator scores: the plan or weights; on Hopper (which the Evaluator scores on normalised
    observations) the weights with identity statistics, since no method here normalises (|obs| <= 10 there, so the
    Evaluator's clip at 10 changes nothing)."""
    weights = np.asarray(weights, dtype=np.float64).ravel()
    if task != "Hopper-v5":
        return weights
    n_obs = 11
    return np.concatenate([weights, np.zeros(n_obs), np.full(n_obs, 1.0 - 1e-8)])


def run_rsm_default(job: Job, n_trials_budget: int, snaps: list) -> None:
    """One of the three sb3-rsm classes with the user's inputs and nothing else."""
    import envs  # noqa: F401
    from sb3_rsm import ALGOS

    u = user_inputs(job.task)
    cls = ALGOS[job.method]
    if u.linear:
        model = cls("LinearPolicy", job.task, n_trials=u.n, exploration_std=float(u.s[0]), seed=job.seed)
    else:
        extra = {"resample": "step"} if job.task in MULTI_DECISION else {}
        model = cls("ConstantPolicy", job.task, n_trials=u.n, exploration_std=u.s.tolist(),
                    policy_kwargs=dict(initial_mean=u.x0.tolist()), seed=job.seed, **extra)  # fmt: skip
    get = lambda m: snapshot(job.task, m.policy.mean)  # noqa: E731
    if u.steps is None:  # count the trials of the updates; a rollout cut short by the stop is dropped
        trials_of, steps, stop_at = (lambda m: m.num_trials), n_trials_budget * 1000, n_trials_budget
    else:
        trials_of, steps, stop_at = (lambda m: m.num_timesteps // u.steps), n_trials_budget * u.steps, None
    model.learn(total_timesteps=steps, callback=adapters.snapshot_callback(snaps, get, trials_of, stop_at))
    snaps.append((trials_of(model), get(model)))
    model.env.close()


def run_cma_default(job: Job, n_trials_budget: int, snaps: list) -> None:
    """pycma with sigma0 = 1 in units of s (``CMA_stds = s``) from x0, its default population."""
    import gymnasium as gym

    import envs  # noqa: F401

    u = user_inputs(job.task)
    env = gym.make(job.task)
    raw: list = []
    adapters.cma_search(env, u.x0, 1.0, u.s, u.linear, job.seed, n_trials_budget, raw)
    snaps += [(used, snapshot(job.task, x)) for used, x in raw]
    env.close()


def run_pgpe_default(job: Job, n_trials_budget: int, snaps: list) -> None:
    """EvoTorch's PGPE with ClipUp at the recommended settings for stdev_init = 1 in units of s."""
    import gymnasium as gym

    import envs  # noqa: F401

    u = user_inputs(job.task)
    env = gym.make(job.task)
    raw: list = []
    settings = adapters.pgpe_settings(u.x0.size, u.n)
    adapters.pgpe_search(env, u.x0, u.s, settings, u.linear, job.seed, n_trials_budget, raw)
    snaps += [(used, snapshot(job.task, x)) for used, x in raw]
    env.close()


def run_ars_default(job: Job, n_trials_budget: int, snaps: list) -> None:
    """sb3-contrib ARS with n // 2 directions and delta_std = s, else its defaults; one ``learn`` call per update
    (2 n_delta trials), so episodes of varying length count as trials."""
    import torch as th
    from sb3_contrib import ARS
    from stable_baselines3.common.env_util import make_vec_env

    import envs  # noqa: F401

    u = user_inputs(job.task)
    n_delta = max(1, u.n // 2)
    if u.linear:
        env = make_vec_env(job.task, n_envs=1, seed=job.seed)
        model = ARS("LinearPolicy", env, n_delta=n_delta, delta_std=float(u.s[0]), seed=job.seed)
        get = lambda: snapshot(job.task, model.policy.parameters_to_vector())  # noqa: E731
    else:
        env = make_vec_env(lambda: adapters.scaled_plan_env(job.task, u.s), n_envs=1, seed=job.seed)
        model = ARS("LinearPolicy", env, n_delta=n_delta, delta_std=1.0, zero_policy=False, seed=job.seed)
        z0 = u.x0 / u.s
        model.policy.load_from_vector(z0.astype(np.float32))
        model.weights = th.as_tensor(z0, dtype=model.weights.dtype, device=model.device)
        get = lambda: model.policy.parameters_to_vector().astype(np.float64) * u.s  # noqa: E731
    used, per_update = 0, 2 * n_delta
    snaps.append((0, get()))
    while used + per_update <= n_trials_budget:
        model.learn(1, reset_num_timesteps=False)  # one update
        used += per_update
        snaps.append((used, get()))
    env.close()


RUNNERS = {
    **dict.fromkeys(RSM_ALGOS, run_rsm_default),
    "cma": run_cma_default,
    "ars": run_ars_default,
    "pgpe": run_pgpe_default,
    "bo": adapters.run_bo,
}


def run_untuned(job: Job) -> dict[str, Any]:
    """:func:`benchmarks.peers.runner.run_job` with this benchmark's adapters (tuned ``fast:`` entries as there)."""
    return run_job(job, RUNNERS.get(job.method))


def defaults_fingerprint() -> str:
    """A short hash of sb3-rsm's defaults (the three classes' and the adaptive rule's default values), so that a stored
    run of an sb3-rsm class made under other defaults is run again rather than reported."""
    import hashlib
    import inspect

    from sb3_rsm import ALGOS
    from sb3_rsm.common.step_rules import StepLengthAdaptation

    def defaults(function: Any) -> str:
        return repr({k: v.default for k, v in inspect.signature(function).parameters.items() if v.default is not v.empty})

    parts = [f"{name}:{ALGOS[name].default_estimator}:{ALGOS[name].default_options}:{defaults(ALGOS[name].__init__)}"
             for name in RSM_ALGOS]  # fmt: skip
    parts.append(defaults(StepLengthAdaptation.__init__))
    return hashlib.sha1("\n".join(parts).encode()).hexdigest()[:10]


def job_path(out: Path, job: Job, fingerprint: str) -> Path:
    """Where one run's result is kept: OUT/jobs/<task>/<label>[@<defaults>]/<seed>_<budget>_<episodes>.json."""
    label = job.label.replace("/", "_").replace(" ", "")
    if job.method in RSM_ALGOS:
        label += f"@{fingerprint}"
    return out / "jobs" / job.task / label / f"{job.seed}_{job.budget}_{job.final_episodes}.json"


def stored_run(item: tuple[Job, str], run: Callable[[Job], dict[str, Any]]) -> dict[str, Any]:
    """The result stored at the item's path, or ``run(job)``'s, stored there atomically (a killed benchmark resumes
    from the runs on disk).

    :param item: the job and the path of its result (:func:`job_path`)
    :param run: what runs the job when no result is stored
    """
    job, path = item
    done = read_json(Path(path))  # another benchmark writing to the same OUT may have run it meanwhile
    if done is not None:
        return done
    result = run(job)
    write_json_atomic(Path(path), result)
    return result


def run_stored(item: tuple[Job, str]) -> dict[str, Any]:
    """Run one job with this benchmark's adapters and store its result (:func:`stored_run`)."""
    return stored_run(item, run_untuned)


def run_missing(
    jobs: list[Job], out: Path, workers: int, run: Callable[[tuple[Job, str]], dict[str, Any]]
) -> list[dict[str, Any]]:
    """The results of ``jobs``, in their order: those stored under ``out`` read, the others run by ``run`` (a
    module-level function such as :func:`run_stored`, in a pool of ``workers`` processes) and stored.

    :param jobs: the runs wanted
    :param out: the benchmark's output folder (results in ``out/jobs``, :func:`job_path`)
    :param workers: processes of the pool (1: in this process)
    :param run: runs and stores one ``(job, path)`` item
    """
    fingerprint = defaults_fingerprint()
    paths = [job_path(out, j, fingerprint) for j in jobs]
    stored = {p: read_json(p) for p in paths if p.exists()}
    todo = [(j, str(p)) for j, p in zip(jobs, paths, strict=True) if stored.get(p) is None]
    tasks = list(dict.fromkeys(j.task for j in jobs))
    print(f"{len(jobs)} runs on {tasks} ({len(jobs) - len(todo)} on disk), {workers} workers -> {out}")
    run_all(todo, workers, progress=True, run=run)  # type: ignore[arg-type]
    runs = [read_json(p) for p in paths]
    lost = [str(p) for p, r in zip(paths, runs, strict=True) if r is None]
    if lost:
        raise RuntimeError(f"{len(lost)} runs left no result, e.g. {lost[0]}")
    return [r for r in runs if r is not None]


def fast_jobs(task: str, n_seeds: int, first_seed: int, final_episodes: int, trials: int) -> list[Job]:
    """The runs of the task's tuned ``fast:`` entries (those that exist) on seeds ``first_seed ..``, each given
    ``trials`` trials; ``final_episodes`` applies where the peers benchmark applies it (:func:`plan_jobs`).

    :param task: the task
    :param n_seeds: seeds per entry
    :param first_seed: the first seed
    :param final_episodes: fresh episodes of a final score on the tasks scored by episodes
    :param trials: the trial budget of every run
    """
    fast = plan_jobs([task], n_seeds, ["fast"], first_seed=first_seed, final_episodes=final_episodes)
    return [dataclasses.replace(j, budget=trials) for j in fast if has_entry(j.method[5:], task, "fast")]


def plan(
    tasks: list[str],
    methods: list[str],
    seeds: int | None,
    first_seed: int,
    final_episodes: int,
    quick: bool = False,
    with_tuned: bool = False,
) -> list[Job]:
    """Every (task, method, seed): ``seeds`` per cell (default 10, 40 on the noisy tasks); BO only on the open-loop
    tasks; with ``with_tuned`` the tuned fast entries of the thesis tasks on the same seeds and budgets."""
    jobs = []
    for task in tasks:
        u = user_inputs(task)
        n_seeds = seeds or (NOISY_SEEDS if task in NOISY else SEEDS)
        trials = QUICK_BATCHES * u.n if quick else u.budget
        scored = task in NOISY or u.linear
        for method in methods:
            if method == "bo" and u.linear:
                continue
            config = adapters.bo_grid(task)[0] if method == "bo" else {}
            for seed in range(first_seed, first_seed + n_seeds):
                jobs.append(Job(task, method, config, seed, budget=trials, final_episodes=final_episodes if scored else 0))
        if with_tuned and task in THESIS_TASKS:
            jobs += fast_jobs(task, n_seeds, first_seed, final_episodes, trials)
    slow = ("Hopper", "Swimmer", "Quadruped", "InvertedPendulum", "Pendulum")
    peers_first = lambda j: (j.method not in RSM_ALGOS, j.task.startswith(slow), j.task.startswith("Dart"))  # noqa: E731
    return sorted(jobs, key=peers_first, reverse=True)


def start_scores(tasks: list[str], final_episodes: int) -> dict[str, float]:
    """The initial plan's (or zero controller's) score on the episodes the final scores use."""
    out = {}
    for task in tasks:
        u = user_inputs(task)
        evaluate = Evaluator(task)
        x0 = snapshot(task, u.x0)
        scored = evaluate.exact is None and (task in NOISY or u.linear)
        out[task] = evaluate(x0, final_episodes, FINAL_SEED) if scored else evaluate(x0)
    return out


def tuned_reference(groups: dict[str, dict[str, dict]]) -> dict[str, dict[str, Any]]:
    """Per task, the ``fast:`` entry with the best mean final score (an entry the fast profile left as the thesis's
    is its ``rsm:`` row when the file has no ``fast:`` row for that algorithm)."""
    out = {}
    for task, task_groups in groups.items():
        labels = [lab for lab in task_groups if lab.startswith("fast:")]
        if labels:
            labels += [lab for lab in task_groups if lab.startswith("rsm:") and f"fast:{lab[4:]}" not in task_groups]
            best = max(labels, key=lambda lab: final_mean(task_groups[lab]))
            out[task] = dict(label=best, final=final_mean(task_groups[best]), seeds=len(task_groups[best]["finals"]))
    return out


# ---------------------------------------------------------------------------------------------------------------------
# Report
# ---------------------------------------------------------------------------------------------------------------------
def _num(x: float) -> str:
    return f"{x:.4g}" if math.isfinite(x) else "n/a"


def flags(runs: list[dict], starts: dict[str, float]) -> list[str]:
    """One line per run that diverged (an error, or a non-finite score or plan) or ended worse than its start."""
    out = []
    for r in runs:
        if r["label"].startswith(("fast:", "rsm:")):
            continue
        theta = r.get("final_theta")
        diverged = r["error"] or not math.isfinite(r["final"]) or theta is None or not np.all(np.isfinite(theta))
        where = f"{r['task']} {NAMES.get(r['method'], r['method'])} seed {r['seed']}"
        if diverged:
            out.append(f"- {where}: diverged ({r['error'] or 'non-finite score'})")
        elif r["final"] < starts[r["task"]]:
            out.append(f"- {where}: ended at {r['final']:.6g}, below its start {starts[r['task']]:.6g}")
    return out


def report_text(raw: dict[str, Any], header: str) -> str:
    """The Markdown report of a raw results file (see :func:`main`)."""
    runs, starts, tuned = raw["runs"], raw["starts"], dict(raw.get("tuned", {}))
    all_groups = group_runs(runs)
    tuned.update(tuned_reference(all_groups))  # runs of --with-tuned
    groups = {  # task -> method -> its runs (the tuned fast entries aside)
        task: {g["method"]: g for label, g in task_groups.items() if not label.startswith(("fast:", "rsm:"))}
        for task, task_groups in all_groups.items()
    }
    tasks = [t for t in raw["tasks"] if t in groups]
    methods = [m for m in METHODS if any(m in groups[t] for t in tasks)]
    lines = [header, "", "| task (start) | " + " | ".join(NAMES[m] for m in methods) + " | best |",
             "|---|" + "---|" * (len(methods) + 1)]  # fmt: skip
    for task in tasks:
        means = {m: final_mean(groups[task][m]) for m in methods if m in groups[task]}
        best = max(means, key=means.__getitem__)
        cells = []
        for m in methods:
            if m not in groups[task]:
                cells.append("n/a")
                continue
            mean, half = ci95(groups[task][m]["finals"])
            cell = f"{_num(mean)} ± {half:.2g}" if math.isfinite(half) else _num(mean)
            cells.append(f"**{cell}**" if m == best else cell)
        lines.append(f"| {task} ({_num(starts[task])}) | " + " | ".join(cells) + f" | {NAMES[best]} |")
    lines += ["", "Final score of the policy mean, mean ± 95 % CI over seeds (t interval); the best mean in bold.", ""]
    lines += ["| task | method | mean | 95 % CI | median | worst | seeds | flagged |", "|---|---|---|---|---|---|---|---|"]
    flagged = flags(runs, starts)
    for task in tasks:
        for m in methods:
            if m not in groups[task]:
                continue
            finals = groups[task][m]["finals"]
            mean, half = ci95(finals)
            low, high = (mean - half, mean + half) if math.isfinite(half) else (math.nan, math.nan)
            worst = float(np.min(np.nan_to_num(finals, nan=-np.inf)))
            n_flag = sum(1 for f in flagged if f.startswith(f"- {task} {NAMES[m]} seed"))
            lines.append(f"| {task} | {NAMES[m]} | {_num(mean)} | [{_num(low)}, {_num(high)}] | "
                         f"{_num(float(np.nanmedian(finals)))} | {_num(worst)} | {finals.size} | {n_flag} |")  # fmt: skip
    gap_tasks = [t for t in tasks if t in THESIS_TASKS and t in tuned]
    if gap_tasks:
        lines += ["", "Fraction of the gap between the start and the tuned fast entry's final score closed "
                  "(mean final - start) / (tuned - start):", ""]  # fmt: skip
        lines += ["| task | start | tuned (entry, seeds) | " + " | ".join(NAMES[m] for m in methods) + " |",
                  "|---|---|---|" + "---|" * len(methods)]  # fmt: skip
        for task in gap_tasks:
            ref, start = tuned[task], starts[task]
            cells = []
            for m in methods:
                gap = ref["final"] - start
                ok = m in groups[task] and gap != 0
                cells.append(f"{(final_mean(groups[task][m]) - start) / gap:.2f}" if ok else "n/a")
            lines.append(f"| {task} | {_num(start)} | {_num(ref['final'])} ({ref['label']}, {ref['seeds']}) | "
                         + " | ".join(cells) + " |")  # fmt: skip
    lines += ["", f"Runs that diverged or ended worse than their start: {len(flagged) or 'none'}", *flagged]
    return "\n".join(lines) + "\n"


def scored_on(runs: list[dict[str, Any]], seeds_label: str, episodes_of: list[dict[str, Any]] | None = None) -> str:
    """The end of a report's first line: the seeds of ``runs`` and the fresh episodes of the final scores.

    :param runs: the runs whose seeds are named
    :param seeds_label: what the seeds are called (``"seeds"``, ``"held-out seeds"``)
    :param episodes_of: the runs whose final episodes count (default: ``runs``)
    """
    seeds = sorted({r["seed"] for r in runs})
    episodes = max((r["final_episodes"] for r in (runs if episodes_of is None else episodes_of)), default=0)
    text = f"; {seeds_label} {seeds[0]}-{seeds[-1]}" if seeds else f"; no {seeds_label} yet"
    return text + (f"; scores by episodes on {episodes} fresh ones from seed {FINAL_SEED}." if episodes else ".")


def checked_selection(
    parser: argparse.ArgumentParser,
    tasks: list[str] | None,
    methods: list[str] | None,
    known: tuple[str, ...],
    default_tasks: tuple[str, ...],
    default_methods: tuple[str, ...],
) -> tuple[list[str], list[str]]:
    """The tasks and methods a command line asks for (defaults filled in), or ``parser.error`` naming an unknown task
    or a method whose library is not installed.

    :param parser: the command's parser (its ``error`` exits with code 2)
    :param tasks: ``--tasks`` (None: ``default_tasks``)
    :param methods: ``--methods`` (None: ``default_methods``)
    :param known: every task the benchmark runs (its default and opt-in tasks)
    :param default_tasks: the tasks without ``--tasks`` (the quick ones under ``--quick``)
    :param default_methods: the methods without ``--methods``
    """
    tasks = tasks or list(default_tasks)
    unknown = [t for t in tasks if t not in known]
    if unknown:
        parser.error(f"--tasks: unknown {unknown}; choose from {known}")
    methods = methods or list(default_methods)
    for method, module in (("bo", "botorch"), ("pgpe", "evotorch"), ("cma", "cma"), ("ars", "sb3_contrib")):
        if method in methods and importlib.util.find_spec(module) is None:
            parser.error(f"--methods {method} needs {module} (pip install 'sb3-rsm[peers]')")
    return tasks, methods


def publish(text: str, out_file: Path, report: Path | None) -> None:
    """Write a report to the benchmark's OUT, then to ``--report PATH`` when given and to standard output
    (:func:`envs._pages.publish_page`)."""
    out_file.write_text(text)
    publish_page(text, report)


def main(argv: list[str] | None = None) -> None:
    share_log_folder()
    parser = argparse.ArgumentParser(prog="python -m benchmarks.untuned", description=__doc__.splitlines()[0])
    parser.add_argument("--tasks", nargs="+", default=None, help=f"default: {DEFAULT_TASKS}; opt-in: {OPT_IN_TASKS}")
    parser.add_argument("--methods", nargs="+", choices=METHODS, default=None, help="default: all but bo")
    parser.add_argument(
        "--seeds", type=int, default=None, help=f"per cell (default {SEEDS}, {NOISY_SEEDS} on {sorted(NOISY)})"
    )
    parser.add_argument("--first-seed", type=int, default=FIRST_SEED)
    parser.add_argument("--final-episodes", type=int, default=FINAL_EPISODES, help="fresh episodes of a final score")
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--tuned", type=Path, default=None, help="a peers raw results file: the tuned fast references")
    parser.add_argument("--with-tuned", action="store_true", help="run the fast entries here, on the same seeds")
    parser.add_argument("--quick", action="store_true", help=f"{QUICK_TASKS}, 2 seeds, {QUICK_BATCHES} batches")
    parser.add_argument("--out", type=Path, default=Path(os.environ.get("SB3_RSM_UNTUNED", "/tmp/sb3_rsm_untuned")))
    parser.add_argument("--report-only", action="store_true", help="rewrite OUT/untuned.md from OUT/untuned_raw.json")
    parser.add_argument("--report", type=Path, default=None, help="also write the Markdown report here")
    args = parser.parse_args(argv)
    command = recorded_command("benchmarks.untuned", argv if argv is not None else sys.argv[1:])
    raw_path = args.out / "untuned_raw.json"
    if args.report_only:
        raw = json.loads(raw_path.read_text())
        header = f"## Untuned: every method at its library's defaults\n\n`{raw['command'].strip()}` ({raw['wall']})"
    else:
        if args.seeds is not None and args.seeds < 1:
            parser.error(f"--seeds must be >= 1, got {args.seeds}")
        if args.final_episodes < 1:
            parser.error(f"--final-episodes must be >= 1, got {args.final_episodes}")
        known, defaults = (*DEFAULT_TASKS, *OPT_IN_TASKS), QUICK_TASKS if args.quick else DEFAULT_TASKS
        tasks, methods = checked_selection(parser, args.tasks, args.methods, known, defaults, DEFAULT_METHODS)
        seeds = args.seeds or (2 if args.quick else None)
        episodes = min(args.final_episodes, 10) if args.quick else args.final_episodes
        jobs = plan(tasks, methods, seeds, args.first_seed, episodes, args.quick, args.with_tuned)
        args.out.mkdir(parents=True, exist_ok=True)
        runs = run_missing(jobs, args.out, args.workers, run_stored)
        cpu = sum(r["seconds"] for r in runs if r and "seconds" in r) / 3600
        wall = f"{cpu:.1f} CPU-hours of runs"
        tuned: dict[str, Any] = {}
        if args.tuned is not None:
            tuned = {
                t: dict(v, source=str(args.tuned))
                for t, v in tuned_reference(group_runs(json.loads(args.tuned.read_text()))).items()
            }
        raw = dict(command=command, wall=wall, tasks=tasks, starts=start_scores(tasks, episodes), tuned=tuned, runs=runs)
        raw_path.write_text(json.dumps(raw))
        header = f"## Untuned: every method at its library's defaults\n\n`{command.strip()}` ({wall})"
    header += scored_on(raw["runs"], "seeds")
    publish(report_text(raw, header), args.out / "untuned.md", args.report)


if __name__ == "__main__":
    main(sys.argv[1:])
