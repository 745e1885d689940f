"""sb3-rsm against peers (sb3-contrib ARS, pycma CMA-ES, SB3 PPO, BoTorch BO) at equal trial budgets.

One trial = one episode, and every method gets the thesis protocol's trial budget on each task (cannon 150 =
5 x 30, dart 360 = 12 x 30, Quadruped0/2 600 = 30 x 20, Quadruped1/3 400 = 20 x 20 trials of 10 segments each,
Swimmer-v5 500 = the zoo config's 5e5 steps). On Quadruped1/3 the peers' plan is the same in every segment (their
observation is constant), as is sb3-rsm's policy mean; only sb3-rsm's exploration is drawn anew per segment.

Scores. A policy's score is the score of its MEAN (no exploration): on the cannon the exact expected score under
the environment's noise only, ``expected_score(theta, total_noise_cov(variant, 0))`` (the zoo configs' own
objective includes the exploration noise, which differs between methods, so it is left out for everyone); on
noise-free tasks one episode; on noisy tasks (Dart1/2, Quadruped2/3) the mean of 20 episodes with seeds
10_000..10_019; on Swimmer-v5 (random initial state) 5 episodes with seeds 10_000..10_004. The current policy
mean is snapshotted after every update of every method and evaluated on a common grid of trial counts (21
points, 0..budget): the point at t trials is the latest mean whose update used <= t trials.
With ``--final-episodes N`` the final policy mean of every run on those tasks is also scored on N episodes with
seeds 20_000.. (disjoint from the curve's), and the tables rank by that. On Quadruped2 near a good gait one
episode's distance has a standard deviation of about 1.1 m, so the 20-episode score of one policy is off by about
0.22 m (measured against 400 episodes): as much as the spread between seeds, which hides the methods' differences.
On the darts the 20 fixed seeds are a common offset instead: they score every final policy better than fresh
episodes do (Dart2: -0.025 against -0.044 for 200 fresh episodes, for sb3-rsm and ARS alike), but their error varies
little between policies (7.6e-5 on Dart1, 6.6e-4 on Dart2, against 1000 episodes), so they rank policies correctly.

Parameterisation. On the open-loop tasks every method searches the same vector, the action plan theta, in units
of the task's exploration standard deviation s (the zoo config's ``exploration_std``): the peers act in
z = theta / s through :class:`ScaledPlanEnv`, whose observation is the constant [1.0] (the tasks' own
observations carry no information for an open-loop plan, and on Quadruped2 they are noisy) and whose action z is
executed as theta = s * z (the action box is scaled alike, so clipping is unchanged). Hence

* ARS: ``ARS("LinearPolicy", ...)`` (no bias) on the constant observation: action = W[:, 0] = z, exactly the plan;
  ``zero_policy=False`` and W set to the zoo config's ``initial_mean / s`` before learning; ``n_delta = n // 2``
  directions (n = the thesis's trials per step), ``n_top = n_delta``, 2 n_delta trials per update, no other
  episodes. ``delta_std`` (in units of s, 1 = the task's exploration std) and ``learning_rate`` are tuned on a
  small grid; the best grid point (by mean final score, on the same seeds) is reported, which favours ARS.
* CMA-ES: pycma over theta with ``x0 = initial_mean``, ``CMA_stds = s`` and ``sigma0`` from a grid {1, 3},
  default population; every candidate is one trial; the reported policy is ``xmean``.
* PPO: ``PPO("MlpPolicy", ...)`` on one-step episodes of :class:`ScaledPlanEnv`; ``n_steps = batch_size = n``,
  5 epochs, the action net's weight zeroed and its bias set to ``initial_mean / s`` and ``log_std = 0`` (so the
  Gaussian starts at the initial plan with the task's exploration std); the learning rate from a grid. The
  current policy is PPO's deterministic action.
* BO (BoTorch, issue #18): batches of the thesis's n trials (q = n), the first batch the initial plan plus n - 1
  scrambled Sobol points of a box, the initial plan +- w exploration stds clipped to the action space
  (``BO_HALF_WIDTHS``: a bound a user would set; both widths contain the good policies the other methods find).
  After every batch a ``SingleTaskGP`` (inputs normalised to the box, outcomes standardised, ``fit_gpytorch_mll``)
  is fitted to all trials so far, and the reported policy is the evaluated plan with the best posterior mean. On
  the cannon and the dart the next batch maximises qLogNoisyExpectedImprovement or qUpperConfidenceBound (beta 4;
  64 QMC samples, 2 restarts from 64 raw samples, 50 L-BFGS-B iterations, all q points jointly). On the quadrupeds
  (d = 24, 400-600 trials) a TuRBO-style trust region instead (:class:`TurboState`: side 0.8 of the unit box,
  doubled after 3 improving batches, halved after ceil(d / n) failing ones, restarted below 0.5^7), centred on the
  recommended plan and stretched by the GP's lengthscales; the batch is Thompson sampling on 2400 candidates that
  perturb about 20 coordinates of the centre. The grid is w x acquisition (``bo_grid``).
* sb3-rsm: all three ``zoo_configs/<algo>.yml`` entries (reinforce, rsm, natural_pg; the thesis's protocol)
  and all three ``zoo_configs/fast/<algo>.yml`` entries (the adaptive step rule, tuned for the fewest trials on
  seeds 100-109, not on the reported seeds 0-4), as configured; the best per task is marked, all are listed.

Swimmer-v5: linear policies u = W obs without bias for sb3-rsm (its zoo config), ARS (rl-zoo3's Swimmer
settings: n_delta = n_top = 1, learning_rate 0.02, delta_std 0.01, plus a small grid) and CMA-ES over the 16
weights (x0 = 0, sigma0 from a grid). PPO is omitted there (its zoo run is 1e6 steps of an MLP, not a linear
policy, and would dominate the benchmark's wall time).

Hopper-v5 (opt-in: only when ``--tasks`` names it; issue #14's stretch, the ARS paper's task): 2000 episodes,
counted as episodes because their length varies, for ``fast:reinforce`` (its zoo entry) and ARS with rl-zoo3's Hopper
settings (8 directions, the best 4, step 0.01, noise 0.025, ``alive_bonus_offset=-1``). Both use linear policies on
``VecNormalize``d observations and train without the alive bonus (sb3-rsm through ``healthy_reward=0``). A snapshot is
[W, observation mean, observation variance], and the Evaluator normalises as ``VecNormalize`` does. Scores are the
true reward on 5 episodes (the curve) and ``--final-episodes`` fresh ones. ARS runs one ``learn`` call per update (16
episodes), since its loop counts steps; sb3-rsm stops through the callback. CMA-ES, PPO and BO are not offered there.

Usage::

    python benchmarks/peers.py --quick                       # cannon + Dart0, 3 seeds, a few minutes
    python benchmarks/peers.py --seeds 5 --workers 2         # the nine thesis tasks
    python benchmarks/peers.py --tasks Swimmer-v5 --seeds 3  # the linear-policy task (slow)
    python benchmarks/peers.py --methods bo --seeds 5        # Bayesian optimisation alone (opt-in: slow)
    python benchmarks/peers.py --report-only --join A B --out AB  # one report of two blocks of seeds run apart

Writes OUT/peers.md (the tables), OUT/peers_<task>.png (curves with 95 % bands) and OUT/peers_raw.json
(every run's curve); OUT defaults to $SB3_RSM_PEERS or /tmp/sb3_rsm_peers.
"""

from __future__ import annotations

import argparse
import importlib.util
import json
import math
import os
import time
import warnings
from concurrent.futures import ProcessPoolExecutor, as_completed
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
from quiet_logs import share_log_folder

OPEN_LOOP_TASKS = (
    "Cannon0-v0",
    "Cannon1-v0",
    "Dart0-v0",
    "Dart1-v0",
    "Dart2-v0",
    "Quadruped0-v0",
    "Quadruped2-v0",
)
MULTI_DECISION = ("Quadruped1-v0", "Quadruped3-v0")  # a new plan every 0.3 s segment (10 per trial)
THESIS_TASKS = (*OPEN_LOOP_TASKS, *MULTI_DECISION)
ALL_TASKS = (*THESIS_TASKS, "Swimmer-v5")
OPT_IN_TASKS = ("Hopper-v5",)  # only when --tasks names them (the ARS paper's task; about 10 min per run)
LINEAR_TASKS = ("Swimmer-v5", "Hopper-v5")  # linear policies u = W obs (no bias), not open-loop plans
# the policy acts on VecNormalize'd observations: a snapshot is the vector [W, observation mean, observation variance]
NORMALIZED_TASKS = ("Hopper-v5",)
EPISODE_BUDGETS = {"Hopper-v5": 2000}  # episodes of varying length: the budget counts episodes, not steps
QUICK_TASKS = ("Cannon0-v0", "Cannon1-v0", "Dart0-v0")
NOISY = {"Dart1-v0", "Dart2-v0", "Quadruped2-v0", "Quadruped3-v0"}
RSM_ALGOS = ("reinforce", "rsm", "natural_pg")
N_GRID = 20  # grid intervals: 21 evaluation points
EVAL_SEED = 10_000
FINAL_SEED = 20_000  # --final-episodes: the final policy mean's episodes, disjoint from the curve's
FRACTIONS = (0.25, 0.5, 1.0)

# peers' hyperparameter grids (open-loop tasks: in units of the task's exploration std)
ARS_GRID = [dict(learning_rate=lr, delta_std=ds) for lr in (0.3, 1.0, 3.0) for ds in (1.0, 2.0)]
CMA_GRID = [dict(sigma0=s) for s in (1.0, 3.0)]
PPO_GRID = [dict(learning_rate=lr) for lr in (0.01, 0.03, 0.1)]
SWIMMER_ARS_GRID = [dict(learning_rate=0.02, delta_std=0.01), dict(learning_rate=0.02, delta_std=0.05)]
SWIMMER_CMA_GRID = [dict(sigma0=0.1), dict(sigma0=0.3)]
# rl-zoo3's Hopper settings for ARS (the ARS paper's): 8 directions, the best 4, alive bonus cancelled
HOPPER_ARS = dict(n_delta=8, n_top=4, alive_bonus_offset=-1)
HOPPER_ARS_GRID = [dict(learning_rate=0.01, delta_std=0.025)]
LINEAR_EVAL_EPISODES = 5  # random initial states
# BO's box half-widths (in exploration stds around the initial plan, clipped to the action space): on both cannons
# +-30 deg x +-60 m/s and +-60 deg x +-120 m/s (Cannon1's std is Cannon0's / sqrt(10)); on the darts +-0.1 and
# +-0.3 rad per knot; on the quadrupeds +-0.25 and +-0.6 rad per joint (TuRBO, see _run_bo)
BO_HALF_WIDTHS = {
    "Cannon0": (30.0, 60.0),
    "Cannon1": (30 * 10**0.5, 60 * 10**0.5),
    "Dart": (10.0, 30.0),
    "Quadruped": (25.0, 60.0),
}


def bo_grid(task: str) -> list[dict[str, Any]]:
    """The BO peer's grid on a task: qLogNEI in both boxes and qUCB in the narrower one; on the quadrupeds TuRBO's
    Thompson sampling in both boxes."""
    w1, w2 = (round(w, 1) for w in next(v for k, v in BO_HALF_WIDTHS.items() if task.startswith(k)))
    if task.startswith("Quadruped"):
        return [dict(half_width=w1, acq="turbo"), dict(half_width=w2, acq="turbo")]
    return [dict(half_width=w1, acq="qlognei"), dict(half_width=w2, acq="qlognei"), dict(half_width=w1, acq="qucb")]


def default_out() -> Path:
    return Path(os.environ.get("SB3_RSM_PEERS", "/tmp/sb3_rsm_peers"))


# ---------------------------------------------------------------------------------------------------------------------
# Task set-up: configs, budgets, evaluation
# ---------------------------------------------------------------------------------------------------------------------
def zoo_config(algo: str, env_id: str, profile: str = "thesis") -> dict[str, Any]:
    from sb3_rsm.zoo import zoo_entry

    return zoo_entry(algo, env_id, profile)


def steps_per_trial(env_id: str) -> int:
    """Environment steps per trial: Swimmer's 1000, the multi-decision quadrupeds' 10 segments, else 1."""
    if env_id in EPISODE_BUDGETS:
        raise ValueError(f"{env_id}'s episodes vary in length: count its trials, not its steps")
    return 1000 if env_id.startswith("Swimmer") else (10 if env_id in MULTI_DECISION else 1)


def budget(env_id: str) -> int:
    """Trials per run: the zoo config's n_timesteps in episodes (the same for the three algorithms' files), or
    ``EPISODE_BUDGETS``'s."""
    if env_id in EPISODE_BUDGETS:
        return EPISODE_BUDGETS[env_id]
    return int(float(zoo_config("natural_pg", env_id)["n_timesteps"])) // steps_per_trial(env_id)


def normalized_snapshot(weights: np.ndarray, vec_env: Any) -> np.ndarray:
    """A linear policy on normalised observations as one vector: [W, observation mean, observation variance]."""
    rms = vec_env.obs_rms
    return np.concatenate([np.asarray(weights, dtype=np.float64).ravel(), rms.mean, rms.var])


def policy_snapshot(model: Any, env_id: str) -> np.ndarray:
    """What :class:`Evaluator` scores for an sb3-rsm model: its policy mean, with the observation statistics on
    ``NORMALIZED_TASKS``."""
    if env_id in NORMALIZED_TASKS:
        return normalized_snapshot(model.policy.mean, model.get_vec_normalize_env())
    return model.policy.mean


def task_info(env_id: str) -> dict[str, Any]:
    """Initial plan, exploration std and trials per step n of an open-loop task (from the natural_pg config)."""
    cfg = zoo_config("natural_pg", env_id)
    import gymnasium as gym

    import envs  # noqa: F401

    env = gym.make(env_id)
    d = int(np.prod(env.action_space.shape))
    std = np.broadcast_to(np.asarray(cfg["exploration_std"], dtype=np.float64), (d,)).copy()
    init = np.asarray(cfg.get("policy_kwargs", {}).get("initial_mean", np.zeros(d)), dtype=np.float64)
    env.close()
    return dict(std=std, initial=init, n=int(cfg["n_trials"]), d=d)


class Evaluator:
    """Score of a policy mean: exact on the cannon, else the mean over fixed-seed episodes."""

    def __init__(self, env_id: str):
        import gymnasium as gym

        import envs  # noqa: F401

        self.env_id = env_id
        self.linear = env_id in LINEAR_TASKS
        self.normalized = env_id in NORMALIZED_TASKS
        if env_id.startswith("Cannon"):
            from envs.cannon import SIGMA_E, expected_score, total_noise_cov

            variant = int(env_id[6])
            cov = total_noise_cov(variant, np.zeros((2, 2)))  # the environment's noise only
            self.exact = lambda theta: float(expected_score(np.asarray(theta, dtype=np.float64), cov))
            # the thesis's objective (and sb3-rsm's): V with the thesis's exploration Sigma_e, for reference
            cov_e = total_noise_cov(variant, SIGMA_E[variant])
            self.thesis = lambda theta: float(expected_score(np.asarray(theta, dtype=np.float64), cov_e))
            return
        self.exact = self.thesis = None
        self.env = gym.make(env_id)
        self.n_episodes = LINEAR_EVAL_EPISODES if self.linear else (20 if env_id in NOISY else 1)

    def __call__(self, theta: np.ndarray, n_episodes: int | None = None, first_seed: int = EVAL_SEED) -> float:
        """The score of ``theta``: exact on the cannon, else the mean of ``n_episodes`` (default the task's)
        episodes seeded ``first_seed, first_seed + 1, ...``."""
        if self.exact is not None:
            return self.exact(theta)
        n = self.n_episodes if n_episodes is None else n_episodes
        obs_stats = None
        if self.normalized:  # [W, mean, var] (normalized_snapshot)
            n_obs = self.env.observation_space.shape[0]
            theta, mean, var = np.split(np.asarray(theta, dtype=np.float64), [-2 * n_obs, -n_obs])
            obs_stats = (mean, var)
        return float(np.mean([episode_return(self.env, theta, self.linear, first_seed + i, obs_stats) for i in range(n)]))


def episode_return(
    env: Any, theta: np.ndarray, linear: bool, seed: int | None = None, obs_stats: tuple | None = None
) -> float:
    """Undiscounted return of one episode of the plan ``theta`` (or the linear policy ``theta @ obs``), clipped to
    the action space; ``obs_stats`` = (mean, var): the policy sees observations normalised as VecNormalize does."""
    low, high = env.action_space.low, env.action_space.high
    obs, _ = env.reset(seed=seed)
    total, done = 0.0, False
    while not done:
        if obs_stats is not None:  # VecNormalize's defaults: epsilon 1e-8, clip_obs 10
            obs = np.clip((obs - obs_stats[0]) / np.sqrt(obs_stats[1] + 1e-8), -10.0, 10.0)
        act = np.asarray(theta).reshape(low.size, -1) @ obs if linear else theta
        obs, r, term, trunc, _ = env.step(np.clip(act, low, high).astype(np.float32))
        total += float(r)
        done = term or trunc
    return total


def scaled_plan_env(env_id: str, std: np.ndarray):
    """The task with a constant observation [1.0] and actions z executed as theta = std * z."""
    import gymnasium as gym
    from gymnasium import spaces

    import envs  # noqa: F401

    class ScaledPlanEnv(gym.Wrapper):
        def __init__(self, env: gym.Env):
            super().__init__(env)
            self.observation_space = spaces.Box(0.0, 2.0, (1,), np.float32)
            box = env.action_space
            self.action_space = spaces.Box((box.low / std).astype(np.float32), (box.high / std).astype(np.float32))

        def reset(self, **kwargs):
            _, info = self.env.reset(**kwargs)
            return np.ones(1, np.float32), info

        def step(self, action):
            theta = np.asarray(action, dtype=np.float64) * std
            _, r, term, trunc, info = self.env.step(theta.astype(np.float32))
            return np.ones(1, np.float32), r, term, trunc, info

    return ScaledPlanEnv(gym.make(env_id))


# ---------------------------------------------------------------------------------------------------------------------
# One run: (task, method, config, seed) -> snapshots of the policy mean -> curve on the grid
# ---------------------------------------------------------------------------------------------------------------------
@dataclass
class Job:
    task: str
    method: str  # "rsm:<algo>" (thesis configs), "fast:<algo>" (fast configs), "ars", "cma", "ppo", "bo"
    config: dict[str, Any] = field(default_factory=dict)
    seed: int = 0
    budget: int | None = None  # override (tests)
    final_episodes: int = 0  # > 0: score the final policy mean on this many fresh episodes (noisy tasks)

    @property
    def label(self) -> str:
        if not self.config:
            return self.method
        return (
            self.method
            + "("
            + ", ".join(f"{k}={v:g}" if isinstance(v, float | int) else f"{k}={v}" for k, v in self.config.items())
            + ")"
        )


def _snapshot_callback(snaps: list, get_mean, trials_of, stop_at: int | None = None):
    """Snapshots (trials so far, policy) at every rollout's start; with ``stop_at``, ends learning there."""
    from stable_baselines3.common.callbacks import BaseCallback

    class Snap(BaseCallback):
        def _on_rollout_start(self) -> None:
            snaps.append((trials_of(self.model), get_mean(self.model)))

        def _on_step(self) -> bool:
            return stop_at is None or trials_of(self.model) < stop_at

    return Snap()


def _run_rsm(job: Job, n_trials_budget: int, snaps: list) -> None:
    from sb3_rsm.zoo import model_from_config

    profile, algo = job.method.split(":", 1)
    model, _ = model_from_config(algo, job.task, "thesis" if profile == "rsm" else profile, seed=job.seed, verbose=0)
    get_mean = lambda m: policy_snapshot(m, job.task)  # noqa: E731
    if job.task in EPISODE_BUDGETS:  # the trials of the updates so far; a rollout cut short by the stop is dropped
        trials_of, steps, stop_at = (lambda m: m.num_trials), 10**12, n_trials_budget
    else:
        per = steps_per_trial(job.task)
        trials_of, steps, stop_at = (lambda m: m.num_timesteps // per), n_trials_budget * per, None
    model.learn(steps, callback=_snapshot_callback(snaps, get_mean, trials_of, stop_at))
    snaps.append((trials_of(model), get_mean(model)))
    model.env.close()


def _run_ars(job: Job, n_trials_budget: int, snaps: list) -> None:
    import torch as th
    from sb3_contrib import ARS
    from stable_baselines3.common.env_util import make_vec_env

    import envs  # noqa: F401

    if job.task in NORMALIZED_TASKS:
        _run_ars_normalized(job, n_trials_budget, snaps)
        return
    per = steps_per_trial(job.task)
    if job.task.startswith("Swimmer"):
        env = make_vec_env(job.task, n_envs=1, seed=job.seed)
        model = ARS("LinearPolicy", env, n_delta=1, n_top=1, seed=job.seed, verbose=0, **job.config)
        get_mean = lambda m: m.policy.parameters_to_vector().astype(np.float64)  # noqa: E731
    else:
        info = task_info(job.task)
        std = info["std"]
        env = make_vec_env(lambda: scaled_plan_env(job.task, std), n_envs=1, seed=job.seed)
        n_delta = max(1, info["n"] // 2)
        model = ARS(
            "LinearPolicy", env, n_delta=n_delta, n_top=n_delta, zero_policy=False, seed=job.seed, verbose=0, **job.config
        )
        z0 = info["initial"] / std
        model.policy.load_from_vector(z0.astype(np.float32))
        model.weights = th.as_tensor(z0, dtype=model.weights.dtype, device=model.device)
        get_mean = lambda m: m.policy.parameters_to_vector().astype(np.float64) * std  # noqa: E731
    model.learn(n_trials_budget * per, callback=_snapshot_callback(snaps, get_mean, lambda m: m.num_timesteps // per))
    snaps.append((model.num_timesteps // per, get_mean(model)))
    env.close()


def _run_ars_normalized(job: Job, n_episodes_budget: int, snaps: list) -> None:
    """ARS as rl-zoo3 runs it on Hopper: ``VecNormalize`` observations, one ``learn`` call per update (2 n_delta
    episodes), since ARS's learn loop counts steps and does not stop on a callback's ``False``."""
    from sb3_contrib import ARS
    from stable_baselines3.common.env_util import make_vec_env
    from stable_baselines3.common.vec_env import VecNormalize

    env = VecNormalize(make_vec_env(job.task, n_envs=1, seed=job.seed), norm_reward=False)
    model = ARS("LinearPolicy", env, seed=job.seed, verbose=0, **HOPPER_ARS, **job.config)
    per_update, used = 2 * model.n_delta, 0
    snap = lambda: normalized_snapshot(model.policy.parameters_to_vector(), env)  # noqa: E731
    snaps.append((0, snap()))
    while used + per_update <= n_episodes_budget:
        model.learn(1, reset_num_timesteps=False)  # one update
        used += per_update
        snaps.append((used, snap()))
    env.close()


def _run_ppo(job: Job, n_trials_budget: int, snaps: list) -> None:
    import torch as th
    from stable_baselines3 import PPO
    from stable_baselines3.common.env_util import make_vec_env

    info = task_info(job.task)
    std, n = info["std"], info["n"]
    env = make_vec_env(lambda: scaled_plan_env(job.task, std), n_envs=1, seed=job.seed)
    per = steps_per_trial(job.task)
    model = PPO(
        "MlpPolicy",
        env,
        n_steps=n * per,
        batch_size=n * per,
        n_epochs=5,
        gamma=1.0,
        gae_lambda=1.0,
        ent_coef=0.0,
        seed=job.seed,
        verbose=0,
        device="cpu",
        **job.config,
    )
    with th.no_grad():
        model.policy.action_net.weight.zero_()
        model.policy.action_net.bias.copy_(th.as_tensor(info["initial"] / std))
        model.policy.log_std.zero_()
    obs = np.ones((1, 1), np.float32)

    def get_mean(m) -> np.ndarray:
        with th.no_grad():
            dist = m.policy.get_distribution(th.as_tensor(obs))
            z = dist.distribution.mean.cpu().numpy()[0].astype(np.float64)
        box = m.action_space
        return np.clip(z, box.low, box.high) * std  # PPO clips its actions to the box

    model.learn(n_trials_budget * per, callback=_snapshot_callback(snaps, get_mean, lambda m: m.num_timesteps // per))
    snaps.append((model.num_timesteps // per, get_mean(model)))
    env.close()


def _run_cma(job: Job, n_trials_budget: int, snaps: list) -> None:
    import cma
    import gymnasium as gym

    import envs  # noqa: F401

    env = gym.make(job.task)
    low = env.action_space.low
    linear = job.task in LINEAR_TASKS
    if linear:
        n_obs = env.observation_space.shape[0]
        x0, stds = np.zeros(n_obs * low.size), None
    else:
        info = task_info(job.task)
        x0, stds = info["initial"], info["std"]
    opts = {"seed": job.seed + 1, "verbose": -9}
    if stds is not None:
        opts["CMA_stds"] = stds
    es = cma.CMAEvolutionStrategy(x0, job.config["sigma0"], opts)
    used = 0
    env.reset(seed=job.seed)
    snaps.append((0, np.array(es.mean, dtype=np.float64)))
    while used + es.popsize <= n_trials_budget:  # a partial last generation could not move the mean
        xs = es.ask()
        scores = [episode_return(env, x, linear) for x in xs]
        used += len(xs)
        es.tell(xs, [-s for s in scores])
        snaps.append((used, np.array(es.mean, dtype=np.float64)))
    env.close()


def bo_box(task: str, half_width: float) -> tuple[np.ndarray, np.ndarray]:
    """The BO peer's search box: the initial plan +- ``half_width`` exploration stds, clipped to the action space."""
    import gymnasium as gym

    import envs  # noqa: F401

    info = task_info(task)
    space = gym.make(task).action_space
    low = np.maximum(info["initial"] - half_width * info["std"], space.low.astype(np.float64))
    high = np.minimum(info["initial"] + half_width * info["std"], space.high.astype(np.float64))
    return low, high


@dataclass
class TurboState:
    """TuRBO's trust region (Eriksson et al. 2019; the BoTorch tutorial's state machine): the side length (in the
    box's unit cube) doubles after ``success_tolerance`` improving batches in a row and halves after
    ``failure_tolerance`` failing ones; below ``length_min`` the region restarts at ``length_init``."""

    dim: int
    batch_size: int
    length_init: float = 0.8
    length_min: float = 0.5**7
    length_max: float = 1.6
    success_tolerance: int = 3  # the TuRBO paper's (the tutorial's 10 would never fire in 20 batches)
    success_counter: int = 0
    failure_counter: int = 0
    best_value: float = -math.inf
    restarts: int = 0
    length: float = field(init=False)
    failure_tolerance: int = field(init=False)

    def __post_init__(self) -> None:
        self.length = self.length_init
        self.failure_tolerance = math.ceil(max(4.0 / self.batch_size, self.dim / self.batch_size))

    def update(self, batch_best: float) -> None:
        if batch_best > self.best_value + 1e-3 * abs(self.best_value):
            self.success_counter, self.failure_counter = self.success_counter + 1, 0
        else:
            self.success_counter, self.failure_counter = 0, self.failure_counter + 1
        if self.success_counter == self.success_tolerance:
            self.length, self.success_counter = min(2.0 * self.length, self.length_max), 0
        elif self.failure_counter == self.failure_tolerance:
            self.length, self.failure_counter = self.length / 2.0, 0
        self.best_value = max(self.best_value, batch_best)
        if self.length < self.length_min:
            self.length, self.restarts = self.length_init, self.restarts + 1


def _fit_gp(x, y, bounds, previous=None):
    """``SingleTaskGP`` on the box-normalised inputs and standardised outcomes; the hyperparameters start from the
    previous batch's fit (``previous``) and L-BFGS-B stops after 50 iterations, which keeps the fit cheap."""
    from botorch.fit import fit_gpytorch_mll
    from botorch.models import SingleTaskGP
    from botorch.models.transforms import Normalize, Standardize
    from gpytorch.mlls import ExactMarginalLogLikelihood

    model = SingleTaskGP(x, y, input_transform=Normalize(x.shape[-1], bounds=bounds), outcome_transform=Standardize(1))
    if previous is not None:  # only the kernel's, mean's and noise's parameters (not the transforms' statistics)
        hyper = {
            k: v for k, v in previous.state_dict().items() if k.startswith(("covar_module.", "mean_module.", "likelihood."))
        }
        model.load_state_dict(hyper, strict=False)
    fit_gpytorch_mll(ExactMarginalLogLikelihood(model.likelihood, model), optimizer_kwargs={"options": {"maxiter": 50}})
    return model


def _turbo_batch(model, x, best_u, state: TurboState, q: int, rng: np.random.Generator, bounds):
    """Thompson sampling in the trust region around ``best_u`` (unit-cube coordinates), the tutorial's candidate set:
    perturb each coordinate of the centre with probability min(1, 20 / d) by a Sobol point of the region."""
    import torch as th
    from botorch.generation import MaxPosteriorSampling
    from torch.quasirandom import SobolEngine

    d = x.shape[-1]
    kernel = model.covar_module
    lengthscale = getattr(kernel, "base_kernel", kernel).lengthscale.detach().reshape(-1).numpy()
    weights = lengthscale / np.prod(lengthscale) ** (1.0 / d)  # geometric mean 1
    lo = np.clip(best_u - weights * state.length / 2.0, 0.0, 1.0)
    hi = np.clip(best_u + weights * state.length / 2.0, 0.0, 1.0)
    n_cand = min(5000, max(1000, 100 * d))
    sobol = SobolEngine(d, scramble=True, seed=int(rng.integers(2**31))).draw(n_cand).to(th.float64).numpy()
    pert = lo + (hi - lo) * sobol
    mask = rng.random((n_cand, d)) <= min(1.0, 20.0 / d)
    mask[np.nonzero(~mask.any(axis=1))[0], rng.integers(0, d, size=int((~mask.any(axis=1)).sum()))] = True
    cand_u = np.where(mask, pert, best_u)
    cand = bounds[0] + th.as_tensor(cand_u) * (bounds[1] - bounds[0])
    with th.no_grad():
        return MaxPosteriorSampling(model=model, replacement=False)(cand, num_samples=q)


def _run_bo(job: Job, n_trials_budget: int, snaps: list) -> None:
    """Bayesian optimisation in the box of :func:`bo_box`: batches of the task's n trials, the first the initial plan
    plus Sobol points; after each batch the recommended plan (the evaluated one with the best GP posterior mean)."""
    import gymnasium as gym
    import torch as th
    from botorch.acquisition import qUpperConfidenceBound
    from botorch.acquisition.logei import qLogNoisyExpectedImprovement
    from botorch.optim import optimize_acqf
    from botorch.sampling import SobolQMCNormalSampler
    from torch.quasirandom import SobolEngine

    import envs  # noqa: F401

    th.manual_seed(job.seed)
    rng = np.random.default_rng(job.seed)
    info = task_info(job.task)
    q, d = info["n"], info["d"]
    low, high = bo_box(job.task, job.config["half_width"])
    bounds = th.as_tensor(np.stack([low, high]), dtype=th.float64)
    acq = job.config.get("acq", "turbo")
    env = gym.make(job.task)
    env.reset(seed=job.seed)
    snaps.append((0, info["initial"].copy()))
    first = SobolEngine(d, scramble=True, seed=job.seed).draw(q - 1).to(th.float64)
    x = th.cat([th.as_tensor(info["initial"])[None], bounds[0] + first * (bounds[1] - bounds[0])])
    state = TurboState(d, q) if acq == "turbo" else None
    xs, ys, model = x[:0], th.zeros(0, 1, dtype=th.float64), None
    while xs.shape[0] + x.shape[0] <= n_trials_budget:
        y = th.tensor([[episode_return(env, xi.numpy(), False)] for xi in x], dtype=th.float64)
        xs, ys = th.cat([xs, x]), th.cat([ys, y])
        model = _fit_gp(xs, ys, bounds, model)
        with th.no_grad():
            mean = model.posterior(xs).mean.reshape(-1)
        best = int(th.argmax(mean))
        snaps.append((xs.shape[0], xs[best].numpy().copy()))
        if xs.shape[0] + q > n_trials_budget:
            break
        if state is not None:
            if xs.shape[0] == q:  # the initial design sets the incumbent
                state.best_value = float(y.max())
            else:
                state.update(float(y.max()))
            best_u = ((xs[best] - bounds[0]) / (bounds[1] - bounds[0])).numpy()
            x = _turbo_batch(model, xs, best_u, state, q, rng, bounds)
            continue
        sampler = SobolQMCNormalSampler(th.Size([64]), seed=int(rng.integers(2**31)))
        if acq == "qlognei":
            af = qLogNoisyExpectedImprovement(model, xs, sampler=sampler, prune_baseline=True)
        else:
            af = qUpperConfidenceBound(model, beta=job.config.get("beta", 4.0), sampler=sampler)
        x, _ = optimize_acqf(af, bounds, q=q, num_restarts=2, raw_samples=64, options={"maxiter": 50, "seed": job.seed})
        x = x.detach()
    env.close()


def run_job(job: Job) -> dict[str, Any]:
    """Run one (task, method, config, seed) and return its curve on the evaluation grid."""
    import torch as th

    th.set_num_threads(1)
    warnings.filterwarnings("ignore")
    start = time.perf_counter()
    n_budget = job.budget or budget(job.task)
    snaps: list[tuple[int, np.ndarray]] = []
    runner = {"ars": _run_ars, "cma": _run_cma, "ppo": _run_ppo, "bo": _run_bo}.get(job.method, _run_rsm)
    error = None
    try:
        runner(job, n_budget, snaps)
    except Exception as exc:  # reported per run, the benchmark goes on
        error = f"{type(exc).__name__}: {exc}"
    grid = np.unique(np.round(np.linspace(0, n_budget, N_GRID + 1)).astype(int))
    evaluate = Evaluator(job.task)
    curve, thesis, cache = [], [], {}
    for t in grid:
        eligible = [i for i, (used, _) in enumerate(snaps) if used <= t]
        if not eligible or (error is not None and t > snaps[-1][0]):  # a failed run is unknown past its last update
            curve.append(math.nan)
            thesis.append(math.nan)
            continue
        i = eligible[-1]
        if i not in cache:
            cache[i] = evaluate(snaps[i][1])
        curve.append(cache[i])
        thesis.append(evaluate.thesis(snaps[i][1]) if evaluate.thesis else math.nan)
    final, final_theta, final_episodes = curve[-1], None, 0
    if snaps and math.isfinite(final):
        final_theta = np.asarray(snaps[-1][1], dtype=np.float64).tolist()
        if job.final_episodes and evaluate.exact is None:
            final, final_episodes = evaluate(snaps[-1][1], job.final_episodes, FINAL_SEED), job.final_episodes
    return dict(
        task=job.task,
        method=job.method,
        label=job.label,
        config=job.config,
        seed=job.seed,
        trials=grid.tolist(),
        score=curve,
        score_thesis=thesis,
        final=final,
        final_episodes=final_episodes,
        final_theta=final_theta,
        trials_used=int(snaps[-1][0]) if snaps else 0,
        seconds=time.perf_counter() - start,
        error=error,
    )


# ---------------------------------------------------------------------------------------------------------------------
# Planning, aggregation, report
# ---------------------------------------------------------------------------------------------------------------------
def plan_jobs(
    tasks: list[str],
    seeds: int,
    methods: list[str],
    grid: str = "full",
    final_episodes: int = 0,
    first_seed: int = 0,
    labels: list[str] | None = None,
) -> list[Job]:
    """Every (task, method, grid point, seed) with seeds ``first_seed .. first_seed + seeds - 1``; ``grid="first"``
    keeps only each peer's first grid point, ``labels`` only the configurations with these labels (say the best
    of each method, selected on other seeds); ``final_episodes`` applies to the tasks whose score is an average
    over episodes (the noisy ones, the linear-policy tasks). On ``OPT_IN_TASKS`` only ARS and the sb3-rsm entries
    that exist run (Hopper: ``fast:reinforce``)."""
    cut = (lambda g: g[:1]) if grid == "first" else (lambda g: g)
    jobs = []
    for task in tasks:
        if task in OPT_IN_TASKS:
            specs = [(f"fast:{a}", {}) for a in RSM_ALGOS if "fast" in methods and has_entry(a, task, "fast")]
            specs += [("ars", c) for c in cut(HOPPER_ARS_GRID) if "ars" in methods]
            seed_range = range(first_seed, first_seed + seeds)
            jobs += [Job(task, m, c, s, final_episodes=final_episodes) for m, c in specs for s in seed_range]
            continue
        swimmer = task.startswith("Swimmer")
        specs = []
        if "rsm" in methods:
            specs += [(f"rsm:{a}", {}) for a in RSM_ALGOS]
        if "fast" in methods:  # (with rsm, an entry the fast profile left as the thesis's would only repeat its row)
            specs += [
                (f"fast:{a}", {})
                for a in RSM_ALGOS
                if "rsm" not in methods or zoo_config(a, task, "fast") != zoo_config(a, task)
            ]
        if "ars" in methods:
            specs += [("ars", c) for c in cut(SWIMMER_ARS_GRID if swimmer else ARS_GRID)]
        if "cma" in methods:
            specs += [("cma", c) for c in cut(SWIMMER_CMA_GRID if swimmer else CMA_GRID)]
        if "ppo" in methods and not swimmer:
            specs += [("ppo", c) for c in cut(PPO_GRID)]
        if "bo" in methods and not swimmer:
            specs += [("bo", c) for c in cut(bo_grid(task))]
        n_final = final_episodes if task in NOISY or swimmer else 0
        seed_range = range(first_seed, first_seed + seeds)
        jobs += [Job(task, m, c, s, final_episodes=n_final) for m, c in specs for s in seed_range]
    if labels is not None:
        unknown = set(labels) - {j.label for j in jobs}
        if unknown:
            raise ValueError(f"--labels: no planned configuration is labelled {sorted(unknown)}")
        jobs = [j for j in jobs if j.label in labels]
    # slow ones first so the pool's tail is short
    slow = ("Hopper", "Swimmer", "Quadruped")
    return sorted(jobs, key=lambda j: (j.task.startswith(slow), j.task.startswith("Dart")), reverse=True)


def has_entry(algo: str, env_id: str, profile: str) -> bool:
    try:
        zoo_config(algo, env_id, profile)
    except KeyError:
        return False
    return True


def ci95(x: np.ndarray) -> tuple[float, float]:
    """Mean and 95 % CI half-width over the finite values (``nan`` half-width for fewer than two)."""
    from sb3_rsm.experiments.verdicts import mean_estimate

    e = mean_estimate(x)
    return e.mean, (e.half_width if e.n > 1 else math.nan)


def final_mean(g: dict) -> float:
    """Mean final score over seeds, for ranking: ``-inf`` when no seed has one (a failed configuration never wins)."""
    finals = g["finals"][np.isfinite(g["finals"])]
    return float(finals.mean()) if finals.size else -math.inf


def start_and_target(task_groups: dict[str, dict]) -> tuple[float, float]:
    """A task's mean initial score and its target: the start plus 90 % of the best mean final score's gain."""
    start = float(np.nanmean(np.concatenate([g["curves"][:, 0] for g in task_groups.values()])))
    return start, start + 0.9 * (max(final_mean(g) for g in task_groups.values()) - start)


def group_runs(results: list[dict]) -> dict[str, dict[str, dict]]:
    """task -> label -> {method, trials, curves (seeds x grid), finals (per seed), final_episodes, thesis, errors,
    seconds (wall time per run)}. ``finals`` is the curve's last point unless the run scored its final policy mean
    on ``final_episodes`` fresh episodes (``--final-episodes``; raw files from before it lack the key)."""
    out: dict[str, dict[str, dict]] = {}
    for r in results:
        empty = dict(method=r["method"], trials=r["trials"], curves=[], finals=[], thesis=[], errors=[], seconds=[])
        empty["final_episodes"] = 0
        g = out.setdefault(r["task"], {}).setdefault(r["label"], empty)
        g["curves"].append(r["score"])
        g["finals"].append(r.get("final", r["score"][-1]))
        g["final_episodes"] = max(g["final_episodes"], r.get("final_episodes", 0))
        g["seconds"].append(r.get("seconds", math.nan))
        g["thesis"].append(r.get("score_thesis", [math.nan] * len(r["score"])))
        if r["error"]:
            g["errors"].append(r["error"])
    for task in out.values():
        for g in task.values():
            g["curves"] = np.array(g["curves"], dtype=np.float64)
            g["finals"] = np.array(g["finals"], dtype=np.float64)
            g["thesis"] = np.array(g["thesis"], dtype=np.float64)
    return out


def family(method: str) -> str:
    return "sb3-rsm" if method.startswith(("rsm:", "fast:")) else method


def display(label: str) -> str:
    """``rsm:reinforce`` -> ``sb3-rsm reinforce (thesis)``, ``fast:rsm`` -> ``sb3-rsm rsm (fast)``."""
    for prefix, profile in (("rsm:", "thesis"), ("fast:", "fast")):
        if label.startswith(prefix):
            return f"sb3-rsm {label[len(prefix) :]} ({profile})"
    return label


def select(groups: dict[str, dict]) -> tuple[list[tuple[str, str]], str | None]:
    """Rows to show: every sb3-rsm algorithm and the best grid point of each peer; and the best sb3-rsm label."""
    best: dict[str, tuple[float, str]] = {}
    rows = []
    for label, g in groups.items():
        final = final_mean(g)
        fam = family(g["method"])
        if fam == "sb3-rsm":
            rows.append((fam, label))
        if fam not in best or final > best[fam][0]:
            best[fam] = (final, label)
    rows += [(fam, best[fam][1]) for fam in ("ars", "cma", "ppo", "bo") if fam in best]
    return rows, best.get("sb3-rsm", (None, None))[1]


def _fmt(m: float, h: float) -> str:
    if not math.isfinite(m):
        return "n/a"
    return f"{m:.4g} ± {h:.2g}" if math.isfinite(h) else f"{m:.4g}"


def task_table(task: str, groups: dict[str, dict]) -> str:
    rows, best_rsm = select(groups)
    first = next(iter(groups.values()))
    trials = np.array(first["trials"])
    n_budget = int(trials[-1])
    cols = [int(np.argmin(np.abs(trials - f * n_budget))) for f in FRACTIONS]
    start, target = start_and_target(groups)
    thesis = all(np.isfinite(groups[label]["thesis"][:, -1]).all() for _, label in rows)
    n_final = max(groups[label]["final_episodes"] for _, label in rows)
    lines = [
        f"### {task} (budget {n_budget} trials; start {start:.4g})",
        "",
        "| method | "
        + " | ".join(f"after {trials[c]} ({int(100 * f)} %)" for c, f in zip(cols, FRACTIONS, strict=True))
        + (f" | final, {n_final} fresh episodes" if n_final else "")
        + f" | trials to {target:.4g} (median, seeds reaching) | seeds |"
        + " s per run |"
        + (" V with the thesis's Sigma_e, after 100 % |" if thesis else ""),
        "|---|" + "---|" * (len(cols) + 3 + thesis + bool(n_final)),
    ]
    winner = max(rows, key=lambda r: final_mean(groups[r[1]]))[1]
    for _, label in rows:
        g = groups[label]
        cells = [_fmt(*ci95(g["curves"][:, c])) for c in cols]
        if n_final:
            cells.append(_fmt(*ci95(g["finals"])))
        reach = []
        for curve in g["curves"]:
            hit = np.nonzero(np.nan_to_num(curve, nan=-np.inf) >= target)[0]
            if hit.size:
                reach.append(trials[hit[0]])
        reach_txt = f"{int(np.median(reach))} ({len(reach)}/{len(g['curves'])})" if reach else f"- (0/{len(g['curves'])})"
        name = display(label)
        if label == best_rsm:
            name += " (best sb3-rsm)"
        if label == winner:
            name = f"**{name}**"
        err = f" ({len(g['errors'])} failed)" if g["errors"] else ""
        extra = f" {_fmt(*ci95(g['thesis'][:, -1]))} |" if thesis else ""
        secs = f"{np.mean(g['seconds']):.3g}"
        lines.append(f"| {name}{err} | " + " | ".join(cells) + f" | {reach_txt} | {len(g['curves'])} | {secs} |" + extra)
    lines.append("")
    lines.append(
        f"Winner by mean final score: {display(winner)}. Target = start + 90 % of the best "
        "final mean's gain; ± = 95 % CI half-width over seeds (t distribution); s per run = mean wall time of one run "
        "(its trials, updates and evaluations, on one core)."
    )
    return "\n".join(lines)


SUMMARY_COLUMNS = (
    ("fast", "sb3-rsm fast"),
    ("rsm", "sb3-rsm thesis"),
    ("ars", "ARS"),
    ("cma", "CMA-ES"),
    ("ppo", "PPO"),
    ("bo", "BO"),
)
SUMMARY_NAMES = {"sb3-rsm": "sb3-rsm", **dict(SUMMARY_COLUMNS)}


def methods_of(groups: dict[str, dict[str, dict]]) -> list[str]:
    """The ``--methods`` a raw file was run with, as far as its labels tell (``fast`` only if some task has a
    ``fast:`` row: a task whose fast entries all equal the thesis's has none)."""
    labels = [g["method"] for task in groups.values() for g in task.values()]
    return [m for m, _ in SUMMARY_COLUMNS if any(lab == m or lab.startswith(f"{m}:") for lab in labels)]


def summary_table(tasks: list[str], groups: dict[str, dict[str, dict]], methods: list[str] | None = None) -> str:
    """One row per task: each column's best configuration by mean final score, as ``final ± CI [trials to target]``.

    The target is the task's start plus 90 % of the best final mean's gain (the same as in the task tables); a
    column's trials are the median over its seeds that reached the target (``-`` when fewer than half did).

    :param methods: the ``--methods`` run (default: :func:`methods_of` the groups); the fast column takes the
        thesis rows the fast profile left unchanged only when ``fast`` is among them. A column not run is ``n/a``.
    """
    methods = methods_of(groups) if methods is None else methods
    lines = [
        "| task | " + " | ".join(name for _, name in SUMMARY_COLUMNS) + " | best |",
        "|---|" + "---|" * (len(SUMMARY_COLUMNS) + 1),
    ]
    for task in (t for t in tasks if t in groups):
        task_groups = groups[task]
        best: dict[str, tuple[float, str]] = {}
        for label, g in task_groups.items():
            column = label.split(":", 1)[0] if ":" in label else g["method"]
            # the fast profile keeps the thesis entry of an algorithm it has no row for
            unchanged = column == "rsm" and "fast" in methods and f"fast:{label[4:]}" not in task_groups
            columns = [column, "fast"] if unchanged else [column]
            for column in columns:
                if column not in best or final_mean(g) > best[column][0]:
                    best[column] = (final_mean(g), label)
        first = next(iter(task_groups.values()))
        trials = np.array(first["trials"])
        top = max(best.values())
        _, target = start_and_target(task_groups)
        cells = []
        for column, _ in SUMMARY_COLUMNS:
            if column not in best:
                cells.append("n/a")
                continue
            if column == "fast" and "rsm" in best and best["fast"][1] == best["rsm"][1]:
                cells.append("= thesis")
                continue
            g = task_groups[best[column][1]]
            reach = [
                trials[np.nonzero(np.nan_to_num(c, nan=-np.inf) >= target)[0][0]]
                for c in g["curves"]
                if (np.nan_to_num(c, nan=-np.inf) >= target).any()
            ]
            when = f"{int(np.median(reach))}" if 2 * len(reach) >= len(g["curves"]) else "-"
            cell = f"{_fmt(*ci95(g['finals']))} [{when}]"
            cells.append(f"**{cell}**" if best[column] == top else cell)
        lines.append(f"| {task} | " + " | ".join(cells) + f" | {display(top[1])} |")
    lines += [
        "",
        "Final score of the policy mean after the whole budget, mean ± 95 % CI over seeds, [median trials to reach "
        "start + 90 % of the best column's gain]; each column shows its best configuration. With --final-episodes, "
        "a noisy task's final score is its final policy mean on that many fresh episodes (the curves keep theirs).",
    ]
    return "\n".join(lines)


def trials_to_target(curves: np.ndarray, trials: np.ndarray, target: float) -> np.ndarray:
    """Per seed, the first grid point's trial count at which the curve reaches ``target`` (``inf``: never)."""
    reached = np.nan_to_num(curves, nan=-np.inf) >= target
    return np.where(reached.any(axis=1), trials[np.argmax(reached, axis=1)], np.inf)


def median_interval(x: np.ndarray, n_boot: int = 4000, seed: int = 0) -> tuple[float, float, float]:
    """Median and a 95 % percentile-bootstrap interval over seeds; ``inf`` (never reached) is a valid value."""
    boots = np.median(np.random.default_rng(seed).choice(x, size=(n_boot, x.size)), axis=1)
    low, high = np.percentile(boots, 2.5, method="lower"), np.percentile(boots, 97.5, method="higher")
    return float(np.median(x)), float(low), float(high)


def speed_table(tasks: list[str], groups: dict[str, dict[str, dict]]) -> str:
    """Trials to reach the summary's target: per family, its configuration with the fewest (median over seeds),
    with a bootstrap interval; "first, apart" when sb3-rsm's interval lies below every peer's."""
    families = ("sb3-rsm", "ars", "cma", "ppo", "bo")
    lines = [
        "| task | target | " + " | ".join(SUMMARY_NAMES[f] for f in families) + " | sb3-rsm |",
        "|---|---|" + "---|" * (len(families) + 1),
    ]

    def text(m: float, lo: float, hi: float) -> str:
        show = lambda v: f"{v:.0f}" if math.isfinite(v) else "never"  # noqa: E731
        return f"{show(m)} [{show(lo)}-{show(hi)}]"

    for task in (t for t in tasks if t in groups):
        task_groups = groups[task]
        trials = np.array(next(iter(task_groups.values()))["trials"])
        _, target = start_and_target(task_groups)
        fastest: dict[str, tuple[float, float, float]] = {}
        for g in task_groups.values():
            interval = median_interval(trials_to_target(g["curves"], trials, target))
            fam = family(g["method"])
            if fam not in fastest or interval < fastest[fam]:
                fastest[fam] = interval
        cells = [text(*fastest[f]) if f in fastest else "n/a" for f in families]
        peers_ = [v for f, v in fastest.items() if f != "sb3-rsm"]
        own = fastest.get("sb3-rsm")
        if own is None or not peers_:
            verdict = "n/a"
        elif all(own[2] < p[1] for p in peers_):
            verdict = "first, apart"
        elif all(own[0] <= p[0] for p in peers_):
            verdict = "first, intervals overlap"
        else:
            verdict = "not first"
        lines.append(f"| {task} | {target:.4g} | " + " | ".join(cells) + f" | {verdict} |")
    lines += [
        "",
        "Trials until the policy mean first reaches start + 90 % of the best final mean's gain (the summary's "
        "target): median over seeds [95 % bootstrap interval], each method at its fastest configuration; "
        "never = not within the budget.",
    ]
    return "\n".join(lines)


def plot_task(task: str, groups: dict[str, dict], path: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    rows, best_rsm = select(groups)
    nonpositive = all(np.nanmax(groups[label]["curves"]) <= 0 for _, label in rows)  # scores are -squared misses
    fig, ax = plt.subplots(figsize=(7, 4.5))
    for fam, label in rows:
        g = groups[label]
        trials = np.array(g["trials"])
        stats = [ci95(g["curves"][:, i]) for i in range(trials.size)]
        mean = np.array([s[0] for s in stats])
        half = np.nan_to_num(np.array([s[1] for s in stats]))
        style = "-" if (fam != "sb3-rsm" or label == best_rsm) else ":"
        (line,) = ax.plot(trials, mean, style, label=display(label))
        # the t band of a few seeds can leave the seeds' range (and cross 0 on a log axis): clip it to that range
        lo_seed, hi_seed = np.nanmin(g["curves"], axis=0), np.nanmax(g["curves"], axis=0)
        lower, upper = np.maximum(mean - half, lo_seed), np.minimum(mean + half, hi_seed)
        ax.fill_between(trials, lower, upper, color=line.get_color(), alpha=0.2)
    ax.set_xlabel("trials (episodes) used")
    ax.set_ylabel("score of the current policy mean")
    ax.set_title(f"{task}: {groups[rows[0][1]]['curves'].shape[0]} seeds, 95 % CI bands (clipped to the seeds' range)")
    if nonpositive:  # -squared misses (cannon, dart): the approach to 0 on a log scale
        lo = min(np.nanmin(np.nanmean(groups[label]["curves"], axis=0)) for _, label in rows)
        ax.set_yscale("symlog", linthresh=max(abs(lo) * 1e-4, 1e-12))
    ax.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def run_all(jobs: list[Job], workers: int, progress: bool = False) -> list[dict]:
    """Run the jobs (in a process pool when ``workers > 1``); results in the jobs' order."""
    start = time.perf_counter()

    def report(done: int) -> None:
        if progress and (done == len(jobs) or done % max(1, len(jobs) // 20) == 0):
            print(f"  {done}/{len(jobs)} runs, {time.perf_counter() - start:.0f} s", flush=True)

    if workers <= 1:
        out = []
        for j in jobs:
            out.append(run_job(j))
            report(len(out))
        return out
    with ProcessPoolExecutor(max_workers=workers) as pool:
        futures = [pool.submit(run_job, j) for j in jobs]
        for done, _ in enumerate(as_completed(futures), 1):
            report(done)
        return [f.result() for f in futures]


def join_runs(directories: list[Path]) -> list[dict[str, Any]]:
    """The runs of several ``peers_raw.json`` files as one list; a (task, label, seed) run found twice is an error,
    since it would count one seed twice."""
    runs: list[dict[str, Any]] = []
    seen: dict[tuple[str, str, int], Path] = {}
    for directory in directories:
        for run in json.loads((directory / "peers_raw.json").read_text()):
            key = (run["task"], run["label"], run["seed"])
            if key in seen:
                raise ValueError(f"{key} is in both {seen[key]} and {directory}: join runs of disjoint seeds")
            seen[key] = directory
            runs.append(run)
    return runs


def main(argv: list[str] | None = None) -> None:
    share_log_folder()
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--tasks", nargs="+", default=None, help=f"default: the thesis's tasks {THESIS_TASKS}")
    parser.add_argument("--seeds", type=int, default=None, help="seeds per configuration (default 5; --quick 3)")
    parser.add_argument(
        "--methods",
        nargs="+",
        default=None,
        choices=["fast", "rsm", "ars", "cma", "ppo", "bo"],
        help="fast / rsm: sb3-rsm with zoo_configs/fast/ / the thesis protocol's zoo_configs/ (default: all but bo, "
        "whose GP refits take a few minutes per run; with --report-only: those the raw file's labels show)",
    )
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument(
        "--grid",
        choices=["full", "first"],
        default="full",
        help="peers' hyperparameter grids, or only their first point (ARS on Swimmer: rl-zoo3's)",
    )
    parser.add_argument(
        "--final-episodes",
        type=int,
        default=0,
        help="on the noisy tasks and Swimmer, score each run's final policy mean on this many episodes with seeds "
        f"from {FINAL_SEED} (disjoint from the curve's) and rank by it; 0: the curve's last point",
    )
    parser.add_argument("--first-seed", type=int, default=0, help="seeds first-seed .. first-seed + seeds - 1")
    parser.add_argument(
        "--labels",
        nargs="+",
        default=None,
        help="run only the configurations with these labels ('fast:rsm', 'rsm:reinforce', 'cma(sigma0=3)', "
        "'ars(learning_rate=1, delta_std=2)'): each method's best, chosen on seeds other than these",
    )
    parser.add_argument("--out", type=Path, default=default_out())
    parser.add_argument("--quick", action="store_true", help=f"{QUICK_TASKS}, 3 seeds")
    parser.add_argument("--report-only", action="store_true", help="redo the tables and plots from OUT/peers_raw.json")
    parser.add_argument(
        "--join",
        nargs="+",
        type=Path,
        metavar="DIR",
        help="with --report-only: first write the runs of these earlier OUT directories, together, to OUT/peers_raw.json "
        "(say, two blocks of seeds run apart)",
    )
    args = parser.parse_args(argv)
    args.out.mkdir(parents=True, exist_ok=True)
    if args.join:
        if not args.report_only:
            parser.error("--join needs --report-only")
        (args.out / "peers_raw.json").write_text(json.dumps(join_runs(args.join)))
    if args.report_only:
        results = json.loads((args.out / "peers_raw.json").read_text())
        present = list(dict.fromkeys(r["task"] for r in results))
        tasks = [t for t in (args.tasks or present) if t in present]
        seeds = len({r["seed"] for r in results})
        wall = sum(r["seconds"] for r in results)
        header = f" ({seeds} seeds; {wall / 60:.1f} min of run time in all, from {args.out / 'peers_raw.json'})\n"
    else:
        tasks = args.tasks or list(QUICK_TASKS if args.quick else THESIS_TASKS)
        seeds = args.seeds or (3 if args.quick else 5)
        args.methods = args.methods or [m for m, _ in SUMMARY_COLUMNS if m != "bo"]
        if "bo" in args.methods and importlib.util.find_spec("botorch") is None:
            print("skipping bo: botorch is not importable (pip install 'sb3-rsm[peers]')")
            args.methods = [m for m in args.methods if m != "bo"]
        if args.final_episodes < 0:
            parser.error(f"--final-episodes must be >= 0, got {args.final_episodes}")
        jobs = plan_jobs(tasks, seeds, args.methods, args.grid, args.final_episodes, args.first_seed, args.labels)
        print(f"{len(jobs)} runs on {tasks}, {seeds} seeds, {args.workers} workers -> {args.out}")
        start = time.perf_counter()
        results = run_all(jobs, args.workers, progress=True)
        wall = time.perf_counter() - start
        (args.out / "peers_raw.json").write_text(json.dumps(results))
        header = f" ({seeds} seeds; wall time {wall / 60:.1f} min on {args.workers} workers)\n"
    groups = group_runs(results)
    sections = [f"## Results against peers\n\n`python benchmarks/peers.py {' '.join(argv) if argv else ''}`".rstrip() + header]
    sections.append(summary_table(tasks, groups, args.methods))
    sections.append(speed_table(tasks, groups))
    for task in tasks:
        if task in groups:
            sections.append(task_table(task, groups[task]))
            plot_task(task, groups[task], args.out / f"peers_{task}.png")
    text = "\n\n".join(sections) + "\n"
    (args.out / "peers.md").write_text(text)
    print(text)
    for r in results:
        if r["error"]:
            print(f"FAILED {r['task']} {r['label']} seed {r['seed']}: {r['error']}")


if __name__ == "__main__":
    import sys

    main(sys.argv[1:])
