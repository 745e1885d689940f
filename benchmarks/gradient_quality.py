"""Gradient accuracy of the sensor-memory estimators against the thesis's in-batch forms.

Run ``python -m benchmarks.gradient_quality [--tasks ...] [--batches B] [--seed S] [--along-runs] [--configs ...]``;
``--reuse-steps 0 0.5 2`` runs only the study of ``reuse=3`` (:func:`reuse_study`). ``--report PATH`` also writes
the Markdown tables to PATH, headed by the command that produced them (without ``--report``), as the pages under
``docs/results/`` are made.

Fixed policies (the zoo configs' initial plan, and half-way to a known good plan): ``K_MAX + B`` consecutive
batches of the thesis's n trials are collected by the algorithms' own trial collection
(:func:`sb3_rsm.experiments.gradient_quality.collect_batches`). Every configuration is applied to the same
last B batches, the memory variants with the K batches before each one in their memory, exactly as
``sensor_memory=K`` does in training (:func:`sb3_rsm.common.sensor_memory.options_with_memory`). The
``outcome memory`` rows (tasks that report ``info["outcome"]``) fit the outcome on those K batches as
``outcome_memory=K`` does and take the chain-rule gradient on the evaluated batch.

``--along-runs``: the batches of real learning runs (REINFORCE's baseline with ``sensor_memory=10`` on the
zoo's settings), so the memory holds trials of older policies; the reference at each step's policy comes
from ``REF_BATCHES`` extra batches there.

Reference gradient: the cannon's exact gradient (Gauss-Hermite); elsewhere ``rsm_sensor`` on all the other
batches at the same policy pooled (unbiased when the sensors are independent of the exploration, and far
less noisy than a batch). Errors are in exploration-std units z = sigma * g. The table gives, per
configuration, the variance-reduction ratio MSE(baseline) / MSE(configuration) (above 1: more accurate
than REINFORCE's optimal baseline) and the mean cosine with the reference.
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path
from typing import Any

import numpy as np

from benchmarks.common import recorded_command, share_log_folder
from sb3_rsm.common.outcome_memory import OutcomeMemory, outcome_estimate
from sb3_rsm.common.sensor_features import expand_sensors
from sb3_rsm.common.sensor_memory import SensorMemory, options_with_memory
from sb3_rsm.config import zoo_entry
from sb3_rsm.estimators import estimate, estimator_spec
from sb3_rsm.experiments.gradient_quality import collect_batches, partly_learned_policy

TASKS = ["Cannon1-v0", "Dart1-v0", "Dart2-v0", "Quadruped2-v0", "Quadruped3-v0"]
K_MAX = 10
REF_BATCHES = 12
# (label, estimator, options, memory K); "zoo" options are the rsm.yml / natural_pg.yml entry's.
CONFIGS: list[tuple[str, str, dict[str, Any], int]] = [
    ("baseline", "baseline", {}, 0),
    ("rsm", "rsm", {}, 0),
    ("rsm_sensor (zoo)", "rsm_sensor", {"zoo": "rsm"}, 0),
    ("natural_sensor (zoo)", "natural_sensor", {"zoo": "natural_pg"}, 0),
    ("rsm ridge=loo", "rsm", {"ridge": "loo"}, 0),
    ("baseline + memory 5", "baseline", {}, 5),
    ("baseline + memory 10", "baseline", {}, 10),
    ("rsm ridge=loo + memory 10", "rsm", {"ridge": "loo"}, 10),
    ("rsm_sensor + memory 10", "rsm_sensor", {}, 10),
    ("rsm_sensor loo + memory 10", "rsm_sensor", {"ridge": "loo", "sensor_ridge": "loo"}, 10),
    ("natural_sensor ridge=loo + memory 10", "natural_sensor", {"ridge": "loo"}, 10),
    ("baseline + memory 10, quadratic sensors", "baseline", {"sensor_features": "quadratic"}, 10),
    (
        "rsm_sensor loo + memory 10, quadratic sensors",
        "rsm_sensor",
        {"ridge": "loo", "sensor_ridge": "loo", "sensor_features": "quadratic"},
        10,
    ),
    # the extensions beyond the thesis; "mirrored" rows run on batches collected in antithetic pairs (the same number of
    # trials, rounded down to even)
    ("reinforce mirrored", "reinforce", {"mirrored": True}, 0),
    ("rsm mirrored", "rsm", {"mirrored": True}, 0),
    ("rsm mirrored ridge=loo", "rsm", {"mirrored": True, "ridge": "loo"}, 0),
    ("mean_baseline", "mean_baseline", {}, 0),
    ("mean_baseline cross_fit", "mean_baseline", {"cross_fit": True}, 0),
    ("baseline cross_fit", "baseline", {"cross_fit": True}, 0),
    ("rsm cross_fit", "rsm", {"cross_fit": True}, 0),
    ("rsm quadratic", "rsm", {"quadratic": "diag"}, 0),
    ("rsm quadratic ridge=loo", "rsm", {"quadratic": "diag", "ridge": "loo"}, 0),
    ("natural_rsm quadratic ridge=loo", "natural_rsm", {"quadratic": "diag", "ridge": "loo"}, 0),
    ("rsm mirrored quadratic ridge=loo", "rsm", {"mirrored": True, "quadratic": "diag", "ridge": "loo"}, 0),
    # outcome_memory (it reads info["outcome"], not only the score): the chain rule through the outcome fitted on the
    # K batches before, with the slope depending on the first q sensor features; n/a on tasks without an outcome
    *((f"outcome memory 6, q = {q}", "outcome", {"outcome_interactions": q}, 6) for q in (0, 1, 2)),
]
_ZOO_OPTIONS = ("ridge", "sensor_ridge", "sensor_penalty")


def task_settings(env_id: str) -> dict[str, Any]:
    entry = zoo_entry("rsm", env_id)
    d = len(entry["policy_kwargs"]["initial_mean"])
    std = np.broadcast_to(np.asarray(entry["exploration_std"], dtype=np.float64), (d,)).copy()
    return {
        "theta": np.asarray(entry["policy_kwargs"]["initial_mean"], dtype=np.float64),
        "std": std,
        "n": int(entry["n_trials"]),
        "resample": entry.get("resample", "trial"),
    }


def options_of(env_id: str, options: dict[str, Any]) -> dict[str, Any]:
    if "zoo" not in options:
        return options
    entry = zoo_entry(options["zoo"], env_id)
    return {k: entry[k] for k in _ZOO_OPTIONS if k in entry}


def exact_reference(env_id: str, theta: np.ndarray, std: np.ndarray) -> np.ndarray:
    import gymnasium as gym

    import envs  # noqa: F401
    from envs.cannon import expected_score_grad

    env = gym.make(env_id).unwrapped
    return expected_score_grad(theta, env.total_cov(np.diag(std**2)), env.target_distance)


def pooled_reference(batches: list, skip: int, std: np.ndarray) -> np.ndarray:
    psi, rewards, sensors = (np.concatenate([b[k] for j, b in enumerate(batches) if j != skip]) for k in range(3))
    return estimate("rsm_sensor", psi, rewards, np.diag(std**-2), sensors, sensor_ridge=1e-6)


def errors_of(
    env_id: str,
    batches: list,
    references: np.ndarray,
    stds: list[np.ndarray],
    first: int,
    mirrored_batches: list | None = None,
    configs: list[str] | None = None,
    outcomes: list[np.ndarray] | None = None,
) -> dict[str, tuple[np.ndarray, np.ndarray]]:
    """Squared error and cosine (z units) of every configuration on batches[first:], memories from the ones before.

    The ``mirrored`` configurations are applied to ``mirrored_batches`` (independent of ``batches``, so the same
    references serve); ``configs`` keeps only the labels listed (and always "baseline", the ratios' reference);
    the outcome rows need the batches' ``outcomes`` (n/a without)."""
    out = {}
    for label, method, raw_options, K in CONFIGS:
        if configs is not None and label not in configs and label != "baseline":
            continue
        if method == "outcome":
            gradients = outcome_gradients(batches, outcomes, stds, first, K, raw_options["outcome_interactions"])
            out[label] = squared_errors_and_cosines(gradients, references[first:], stds[first:])
            continue
        options = dict(options_of(env_id, raw_options))
        source = mirrored_batches if options.get("mirrored") else batches
        if source is None:
            continue
        # algorithm options, not the estimator's: the memory's sensor features and decay
        features = options.pop("sensor_features", "linear")
        decay = options.pop("sensor_memory_decay", 1.0)

        def expand(b: tuple | None, features: str = features) -> tuple | None:  # None: a slot that is not evaluated
            return None if b is None else (b[0], b[1], expand_sensors(b[2], features))

        expanded, source = [expand(b) for b in batches], [expand(b) for b in source]
        per_batch: list[np.ndarray] = []
        applicable = True
        for b in range(first, len(batches)):
            memory = SensorMemory(K, decay)
            for j in range(max(0, b - K), b):
                memory.add(*expanded[j], std=stds[j])
            psi, rewards, sensors = source[b]
            std = stds[b]
            opts = options_with_memory(memory, method, options)
            uses_sensors = estimator_spec(method).needs_sensors or opts.get("sensor_prior_mean") is not None
            try:
                g = estimate(method, psi, rewards, np.diag(std**-2), sensors if uses_sensors else None, **opts)
            except ValueError:  # e.g. too few trials for this estimator with these options: not applicable
                applicable = False
                break
            per_batch.append(g * psi.shape[1] / std**2 if estimator_spec(method).natural else g)  # F = T Sigma_e^-1
        out[label] = squared_errors_and_cosines(np.array(per_batch) if applicable else None, references[first:], stds[first:])
    return out


def outcome_gradients(
    batches: list, outcomes: list[np.ndarray] | None, stds: list[np.ndarray], first: int, K: int, q: int
) -> np.ndarray | None:
    """The ``outcome_memory=K`` gradient (per parameter) of each batch from ``first`` on, as training computes it;
    None when the task reports no outcome, has fewer than q sensor features or one trial has several decisions."""
    if outcomes is None or batches[0][2].shape[1] < q or batches[0][0].shape[1] != 1:
        return None
    gradients = []
    for b in range(first, len(batches)):
        memory = OutcomeMemory(K, K, q)
        for j in range(max(0, b - K), b):
            memory.add(batches[j][0][:, 0] * stds[j] ** 2, batches[j][2], outcomes[j])
        slopes = memory.fit(stds[b])
        if slopes is None:
            return None
        estimate_b = outcome_estimate(slopes, batches[b][2], outcomes[b], stds[b], natural=False, mirrored=False)
        gradients.append(estimate_b.gradient)
    return np.array(gradients)


def squared_errors_and_cosines(
    gradients: np.ndarray | None, references: np.ndarray, stds: list[np.ndarray]
) -> tuple[np.ndarray, np.ndarray]:
    """Per batch, |z - z_ref|^2 and the cosine of z with z_ref, in exploration-std units (nan: not applicable)."""
    if gradients is None:
        return np.array([np.nan]), np.array([np.nan])
    z, z_ref = np.array(stds) * gradients, np.array(stds) * references
    cos = np.sum(z * z_ref, axis=1) / np.maximum(np.linalg.norm(z, axis=1) * np.linalg.norm(z_ref, axis=1), 1e-300)
    return np.sum((z - z_ref) ** 2, axis=1), cos


def fixed_policy(
    env_id: str, policy: str, n_batches: int, seed: int, configs: list[str] | None = None
) -> dict[str, tuple[np.ndarray, np.ndarray]]:
    s = task_settings(env_id)
    theta = s["theta"]
    if policy == "partly learned":
        family = "cannon" if env_id.startswith("Cannon") else "dart" if env_id.startswith("Dart") else "quadruped"
        total_cov = None
        if family == "cannon":
            import gymnasium as gym

            import envs  # noqa: F401

            total_cov = gym.make(env_id).unwrapped.total_cov(np.diag(s["std"] ** 2))
        theta = partly_learned_policy(family, theta, total_cov)
    with_outcomes = has_outcome(env_id) and s["resample"] == "trial"
    n_collected = K_MAX + n_batches
    batches = collect_batches(env_id, {}, theta, s["std"], s["n"], n_collected, s["resample"], seed, outcomes=with_outcomes)
    outcomes = [b[3] for b in batches] if with_outcomes else None
    batches = [b[:3] for b in batches]
    mirrored = None
    if any(o.get("mirrored") and (configs is None or label in configs) for label, _, o, _ in CONFIGS):
        even = s["n"] - s["n"] % 2
        # only the evaluated batches: no memory row is mirrored
        mirrored = [None] * K_MAX + collect_batches(
            env_id, {}, theta, s["std"], even, n_batches, s["resample"], seed + 1, True
        )
    if env_id.startswith("Cannon"):
        references = np.tile(exact_reference(env_id, theta, s["std"]), (len(batches), 1))
    else:
        references = np.array([pooled_reference(batches, j, s["std"]) for j in range(len(batches))])
    return errors_of(env_id, batches, references, [s["std"]] * len(batches), K_MAX, mirrored, configs, outcomes)


def has_outcome(env_id: str) -> bool:
    import gymnasium as gym

    import envs  # noqa: F401

    return bool(getattr(gym.make(env_id).unwrapped, "outcome_dim", 0))


# (label, estimator, options); every "reuse" row sees the REUSE_K batches drawn along a path of steps towards theta
REUSE_K = 3
REUSE_CONFIGS: list[tuple[str, str, dict[str, Any], bool]] = [
    ("baseline", "baseline", {}, False),
    ("baseline reuse 3", "baseline", {}, True),
    ("baseline cross_fit reuse 3", "baseline", {"cross_fit": True}, True),
    ("rsm ridge=loo", "rsm", {"ridge": "loo"}, False),
    ("rsm ridge=loo reuse 3", "rsm", {"ridge": "loo"}, True),
    ("rsm cross_fit ridge=loo reuse 3", "rsm", {"ridge": "loo", "cross_fit": True}, True),
    ("rsm quadratic ridge=loo reuse 3", "rsm", {"ridge": "loo", "quadratic": "diag"}, True),
]


def reuse_study(env_id: str, step: float, n_batches: int, seed: int) -> tuple[dict[str, tuple[np.ndarray, np.ndarray]], float]:
    """Importance-sampled reuse (``reuse=3``) when the earlier steps were ``step`` exploration stds long, and the
    reused trials' mean effective sample size.

    Before each evaluated batch at the initial policy theta, REUSE_K batches are drawn at theta - k step sigma u
    (k = 1 .. K, u a fixed random unit direction in std units): the trials the last K steps of a run that moved
    straight towards theta would leave. Step 0 is reuse at the same policy (weights 1)."""
    from sb3_rsm.common.reuse import TrialReuse

    s = task_settings(env_id)
    theta, std = s["theta"], s["std"]
    direction = np.random.default_rng(seed).standard_normal(theta.size)
    direction /= np.linalg.norm(direction)
    batches = collect_batches(env_id, {}, theta, std, s["n"], n_batches, s["resample"], seed)
    if env_id.startswith("Cannon"):
        references = np.tile(exact_reference(env_id, theta, std), (n_batches, 1))
    else:
        references = np.array([pooled_reference(batches, j, std) for j in range(n_batches)])
    old = {
        k: collect_batches(env_id, {}, theta - k * step * std * direction, std, s["n"], n_batches, s["resample"], seed + k)
        for k in range(1, REUSE_K + 1)
    }
    out: dict[str, tuple[list, list]] = {label: ([], []) for label, *_ in REUSE_CONFIGS}
    ess = []
    for b, (psi, rewards, _) in enumerate(batches):
        memory = TrialReuse(REUSE_K)
        for k in range(REUSE_K, 0, -1):
            memory.add(*old[k][b], theta=theta - k * step * std * direction, std=std)
        reused = memory.trials(theta, std, psi.shape[1])
        ess.append(memory.effective_size)
        for label, method, options, with_reuse in REUSE_CONFIGS:
            extra = {"reuse_trials": reused} if with_reuse else {}
            g = estimate(method, psi, rewards, np.diag(std**-2), **options, **extra)
            z, z_ref = std * g, std * references[b]
            out[label][0].append(float(np.sum((z - z_ref) ** 2)))
            out[label][1].append(float(z @ z_ref / max(np.linalg.norm(z) * np.linalg.norm(z_ref), 1e-300)))
    return {label: (np.array(sq), np.array(cos)) for label, (sq, cos) in out.items()}, float(np.mean(ess))


def along_runs(
    env_id: str, n_runs: int, seed: int, configs: list[str] | None = None
) -> dict[str, tuple[np.ndarray, np.ndarray]]:
    """Batches of learning runs; the reference at each step's policy from fresh batches there."""
    from sb3_rsm.config import model_from_config

    merged: dict[str, list] = {}
    for run in range(n_runs):
        model, n_timesteps = model_from_config("reinforce", env_id, seed=seed + run, sensor_memory=10)
        batches, thetas = [], []
        original_train = model.train

        def train(model=model, batches=batches, thetas=thetas, original_train=original_train) -> None:
            batches.append(model.trial_buffer.arrays())
            thetas.append(model.policy.mean.copy())
            original_train()

        model.train = train  # type: ignore[method-assign]
        model.learn(n_timesteps)
        s = task_settings(env_id)
        references = []
        for k, theta in enumerate(thetas):
            if env_id.startswith("Cannon"):
                references.append(exact_reference(env_id, theta, s["std"]))
            else:
                extra = collect_batches(env_id, {}, theta, s["std"], s["n"], REF_BATCHES, s["resample"], seed + 7919 * k)
                references.append(pooled_reference(extra, -1, s["std"]))
        result = errors_of(env_id, batches, np.array(references), [s["std"]] * len(batches), 1, configs=configs)
        for label, (sq, cos) in result.items():
            merged.setdefault(label, []).append((sq, cos))
    return {
        label: (np.concatenate([p[0] for p in parts]), np.concatenate([p[1] for p in parts]))
        for label, parts in merged.items()
    }


def report(title: str, result: dict[str, tuple[np.ndarray, np.ndarray]], seed: int) -> str:
    """The Markdown table of one measurement: per configuration the ratio, its 95 % bootstrap interval and the
    mean cosine."""
    base = result["baseline"][0]
    rng = np.random.default_rng(seed)
    picks = rng.integers(0, base.size, size=(400, base.size))
    lines = [f"### {title} ({base.size} batches)", "", "| configuration | MSE(baseline)/MSE | 95% CI | mean cosine |"]
    lines.append("|---|---|---|---|")
    for label, (sq, cos) in result.items():
        if np.isnan(sq).any():
            why = "no outcome, fewer sensor features than q, or several decisions" if label.startswith("outcome") else ""
            lines.append(f"| {label} | n/a ({why or 'the estimator does not run with these options at this n'}) | | |")
            continue
        boot = base[picks].mean(axis=1) / sq[picks].mean(axis=1)
        low, high = np.percentile(boot, [2.5, 97.5])
        lines.append(f"| {label} | {base.mean() / sq.mean():.2f} | {low:.2f}-{high:.2f} | {cos.mean():.2f} |")
    return "\n".join(lines) + "\n"


def main(argv: list[str] | None = None) -> None:
    share_log_folder()
    argv = list(sys.argv[1:] if argv is None else argv)
    parser = argparse.ArgumentParser(prog="python -m benchmarks.gradient_quality", description=__doc__.split("\n\n")[0])
    parser.add_argument("--tasks", nargs="+", default=TASKS)
    parser.add_argument("--batches", type=int, default=60, help="evaluated batches per fixed policy")
    parser.add_argument("--seed", type=int, default=1000)
    parser.add_argument("--along-runs", type=int, default=0, metavar="RUNS", help="also measure along RUNS learning runs")
    parser.add_argument("--policies", nargs="+", default=["initial", "partly learned"])
    parser.add_argument("--configs", nargs="+", default=None, metavar="LABEL", help="only these rows (and baseline)")
    parser.add_argument(
        "--reuse-steps", nargs="+", type=float, default=None, metavar="STDS", help="only the reuse study, at these steps"
    )
    parser.add_argument("--report", type=Path, default=None, help="also write the Markdown tables here")
    args = parser.parse_args(argv)
    begin = time.perf_counter()
    tables: list[str] = []

    def emit(table: str) -> None:
        print("\n" + table, end="", flush=True)
        tables.append(table)

    if args.reuse_steps is not None:
        for env_id in args.tasks:
            for step in args.reuse_steps:
                start = time.perf_counter()
                result, ess = reuse_study(env_id, step, args.batches, args.seed)
                n_reused = REUSE_K * task_settings(env_id)["n"]
                title = (
                    f"{env_id}, reuse after steps of {step} stds: {n_reused} trials reused, mean ESS {ess:.1f}, "
                    f"{time.perf_counter() - start:.0f} s"
                )
                emit(report(title, result, args.seed))
    else:
        for env_id in args.tasks:
            for policy in args.policies:
                start = time.perf_counter()
                result = fixed_policy(env_id, policy, args.batches, args.seed, args.configs)
                emit(report(f"{env_id}, {policy} policy, {time.perf_counter() - start:.0f} s", result, args.seed))
            if args.along_runs:
                start = time.perf_counter()
                result = along_runs(env_id, args.along_runs, args.seed, args.configs)
                title = f"{env_id}, along {args.along_runs} learning runs, {time.perf_counter() - start:.0f} s"
                emit(report(title, result, args.seed))
    if args.report is not None:
        command = recorded_command("benchmarks.gradient_quality", argv, dropped=("--report",))
        header = f"`{command}` (wall time {time.perf_counter() - begin:.0f} s, seed {args.seed})\n"
        args.report.parent.mkdir(parents=True, exist_ok=True)
        args.report.write_text(header + "".join("\n" + t for t in tables))


if __name__ == "__main__":
    main()
