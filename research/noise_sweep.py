"""Where do the thesis's statements about a noisy task hold together? Gradient accuracy against its noise level.

Run ``python -m research.noise_sweep [--task {Dart1-v0,Quadruped2-v0,Quadruped3-v0}] [--scales ...] [--batches B]
[--seed S] [--policies ...] [--env-kwargs JSON] [--priors {zoo,thesis}] [--report PATH]``; it prints a Markdown
page headed by its command line, and ``--report PATH`` also writes it there (``docs/results/noise_sweep_dart1.md``,
``noise_sweep_quadruped2.md`` and ``noise_sweep_quadruped3.md``, which ``docs/environments.md`` includes).

For each level of the task's noise knob and each fixed policy (the zoo's initial plan, and half-way to
``GOOD_KNOTS`` on Dart1), B batches of the thesis's n trials (the zoo entry's ``n_trials``, exploration and
``resample``) are collected by the algorithms' own trial collection, and every estimator is applied in-batch (no
sensor memory, the thesis's forms: on Quadruped3, ``resample="step"``, the time-variant ones the training applies
to the same (n, T, d) eligibilities) to the same batches. The knobs: Dart1's ``actuator_noise_scale`` (the factor on
the stationary stds of the multiplicative and additive OU noise; the sensed angles' noise is left alone), the
quadrupeds' ``noise_scale`` (the factor on all their noise, sensors included). The quadrupeds' policy is the
initial one only: half-way to ``FAST_ACTION`` is a faster gait, not a learned one of the thesis's. The reference
gradient is ``rsm_sensor`` on all the other batches pooled, as in ``python -m benchmarks.gradient_quality``;
errors are in exploration-std units. The estimators' prior strengths are the zoo entries' (``--priors thesis``:
leave-one-out for those the thesis protocol chooses so). Columns:

* ``expl R^2``: the share of the score's variance the exploration explains (R^2 of a linear fit of the score
  on psi over all trials); the thesis's RSM helps only where it is large (section 4.4);
* ``x / y``: MSE(y) / MSE(x), the variance-reduction ratio of x over y (above 1: x is more accurate), with
  the paired bootstrap 95 % interval over batches;
* on the quadrupeds, ``gain 0 / s``: the ``rsm / baseline`` and ``natural_rsm / natural_baseline`` ratios at
  level 0 over those at the row's level, with a bootstrap 95 % interval (above 1: the gain is greater without
  noise);
* a second table: each estimator's mean cosine with the reference (all a normalised step uses).

Verdicts (gradient accuracy as the proxy for the learning curves; "yes" when the interval lies above 1, "no"
when it lies below, "~" otherwise):

* figure 4.7 (dart1): RSM slightly better than the baseline, ``rsm / baseline``; and the natural trend,
  ``natural_rsm / natural_baseline``;
* figures 5.6 and 5.7 (dart1): the sensor estimators better than the others, ``rsm_sensor`` over
  ``baseline`` and ``rsm``, ``natural_sensor`` over ``natural_baseline`` and ``natural_rsm``;
* figures 4.9 and 4.10 (quadruped2/3): slight improvements of RSM, ``rsm / baseline``, and of natural RSM,
  ``natural_rsm / natural_baseline``, and (column ``0>s``) both gains greater without noise, ``gain 0 / s``;
* figure 5.8 (quadruped2/3): the sensor estimators better, ``rsm_sensor`` over ``baseline`` and ``rsm`` on
  both, and on quadruped2 ``natural_sensor`` over ``baseline``, ``natural_baseline`` and ``natural_rsm``.
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from benchmarks.common import recorded_command
from benchmarks.gradient_quality import options_of, pooled_reference, task_settings
from sb3_rsm.estimators import estimate, estimator_spec
from sb3_rsm.experiments.gradient_quality import collect_batches, partly_learned_policy, summarize_ratio
from sb3_rsm.experiments.protocols import PROTOCOLS

# (label, estimator, options); "zoo" options are the rsm.yml / natural_pg.yml entry's
CONFIGS: list[tuple[str, str, dict[str, Any]]] = [
    ("baseline", "baseline", {}),
    ("rsm", "rsm", {}),
    ("natural_baseline", "natural_baseline", {}),
    ("natural_rsm", "natural_rsm", {}),
    ("rsm_sensor", "rsm_sensor", {"zoo": "rsm"}),
    ("natural_sensor", "natural_sensor", {"zoo": "natural_pg"}),
]
_BOOTSTRAP = 400  # resamples, as summarize_ratio draws
GAINS = [("rsm", "baseline"), ("natural_rsm", "natural_baseline")]
_SENSORS_5_8 = [("rsm_sensor", "baseline"), ("rsm_sensor", "rsm")]


@dataclass(frozen=True)
class Task:
    """What the sweep asks of one task.

    :param knob: the ``gym.make`` keyword of its noise level
    :param noise: the level's name in the page's title
    :param scales: the default levels
    :param family: the :func:`partly_learned_policy` family (``None``: the initial policy only)
    :param comparisons: (x, y): the table's MSE(y) / MSE(x) columns
    :param verdicts: (column, how many of ``comparisons`` it judges, in order)
    :param gains: whether the ``gain 0 / s`` columns (and their ``0>s`` verdict, after the first) are shown
    :param skip: the :data:`CONFIGS` labels not evaluated (an estimator the task's n cannot fit)
    """

    knob: str
    noise: str
    scales: tuple[float, ...]
    family: str | None
    comparisons: tuple[tuple[str, str], ...]
    verdicts: tuple[tuple[str, int], ...]
    gains: bool = False
    skip: tuple[str, ...] = ()

    def configs(self) -> list[tuple[str, str, dict[str, Any]]]:
        return [c for c in CONFIGS if c[0] not in self.skip]


_QUADRUPED_SCALES = (0.0, 0.1, 0.25, 0.5, 1.0, 2.0)
TASKS: dict[str, Task] = {
    "Dart1-v0": Task(
        "actuator_noise_scale",
        "the actuator-noise level",
        (0.0, 0.125, 0.25, 0.5, 1.0, 2.0),
        "dart",
        (
            *GAINS,
            ("rsm_sensor", "baseline"),
            ("rsm_sensor", "rsm"),
            ("natural_sensor", "natural_baseline"),
            ("natural_sensor", "natural_rsm"),
        ),
        (("4.7", 2), ("5.6/5.7", 4)),
    ),
    "Quadruped2-v0": Task(
        "noise_scale",
        "the noise level (`noise_scale`)",
        _QUADRUPED_SCALES,
        None,
        (
            *GAINS,
            *_SENSORS_5_8,
            ("natural_sensor", "baseline"),
            ("natural_sensor", "natural_baseline"),
            ("natural_sensor", "natural_rsm"),
        ),
        (("4.9/4.10", 2), ("5.8", 5)),
        gains=True,
    ),
    "Quadruped3-v0": Task(
        "noise_scale",
        "the noise level (`noise_scale`)",
        _QUADRUPED_SCALES,
        None,
        (*GAINS, *_SENSORS_5_8),
        (("4.9/4.10", 2), ("5.8", 2)),
        gains=True,
        skip=("natural_sensor",),  # Alg. 5.1 at n = 20 has fewer trials than unknowns; figure 5.8 shows none here
    ),
}


def errors_and_cosines(
    env_id: str, batches: list, references: np.ndarray, std: np.ndarray, loo: bool = False
) -> dict[str, tuple[np.ndarray, np.ndarray]]:
    """Squared error and cosine with the reference (z units) of every configuration on every batch (``loo``: the
    prior strengths the thesis protocol sets to ``"loo"`` instead of the zoo entries')."""
    out = {}
    for label, method, raw_options in TASKS[env_id].configs():
        options = options_of(env_id, raw_options)
        if loo:
            options = dict.fromkeys(PROTOCOLS["thesis"].loo_priors.get(method, ()), "loo")
        errors, cosines = np.empty(len(batches)), np.empty(len(batches))
        spec = estimator_spec(method)
        for b, (psi, rewards, sensors) in enumerate(batches):
            g = estimate(method, psi, rewards, np.diag(std**-2), sensors if spec.needs_sensors else None, **options)
            if spec.natural:
                g = g * psi.shape[1] / std**2  # natural -> plain with F = T Sigma_e^-1
            z, z_ref = std * g, std * references[b]
            errors[b] = float(np.sum((z - z_ref) ** 2))
            cosines[b] = float(z @ z_ref / max(np.linalg.norm(z) * np.linalg.norm(z_ref), 1e-300))
        out[label] = (errors, cosines)
    return out


def exploration_r2(batches: list) -> float:
    """R^2 of a linear least-squares fit (with intercept) of the trials' scores on their eligibilities."""
    psi = np.concatenate([b[0] for b in batches]).sum(axis=1)
    score = np.concatenate([b[1] for b in batches]).sum(axis=1)
    x = np.column_stack([np.ones(len(psi)), psi])
    residual = score - x @ np.linalg.lstsq(x, score, rcond=None)[0]
    return float(1.0 - residual.var() / score.var())


def verdict(ratio: list[float]) -> str:
    return "yes" if ratio[1] > 1.0 else "no" if ratio[2] < 1.0 else "~"


def gain_ratio(at_zero: dict, here: dict, pair: tuple[str, str], seed: int) -> list[float]:
    """(MSE(y) / MSE(x)) at level 0 over the same at this level, bootstrapped independently per level: [ratio, low, high]."""
    x, y = pair
    rng = np.random.default_rng(seed)

    def boot(result: dict) -> np.ndarray:
        n = result[x][0].size
        picks = rng.integers(0, n, size=(_BOOTSTRAP, n))
        return result[y][0][picks].mean(axis=1) / result[x][0][picks].mean(axis=1)

    ratio = (at_zero[y][0].mean() / at_zero[x][0].mean()) / (here[y][0].mean() / here[x][0].mean())
    low, high = np.percentile(boot(at_zero) / boot(here), [2.5, 97.5])
    return [float(ratio), float(low), float(high)]


def header_lines(task: Task) -> list[str]:
    """The accuracy table's header and separator."""
    cells = [f"{x} / {y}" for x, y in task.comparisons] + [f"{x} gain 0 / s" for x, _ in GAINS if task.gains]
    names = [name for name, _ in task.verdicts]
    names = names[:1] + ["0>s"] * task.gains + names[1:]
    columns = ["scale", "expl R^2", *cells, *names, "s"]
    return ["| " + " | ".join(columns) + " |", "|---" * len(columns) + "|"]


def row_cells(task: Task, result: dict, at_zero: dict | None, seed: int) -> list[str]:
    """One level's ratio cells, gain cells and verdicts."""
    ratios = [summarize_ratio(result[y][0], result[x][0], seed) for x, y in task.comparisons]
    gains = [gain_ratio(at_zero, result, pair, seed) if at_zero else [float("nan")] * 3 for pair in GAINS]
    judged, start = [], 0
    for _, count in task.verdicts:
        judged.append("/".join(verdict(r) for r in ratios[start : start + count]))
        start += count
    if task.gains:
        judged.insert(1, "/".join(verdict(g) if at_zero else "-" for g in gains))
    shown = ratios + (gains if task.gains else [])
    return [f"{r[0]:.2f} ({r[1]:.2f}-{r[2]:.2f})" for r in shown] + judged


def sweep(
    env_id: str, policy: str, scales: list[float], n_batches: int, seed: int, env_kwargs: dict[str, Any], loo: bool = False
) -> list[str]:
    """The Markdown lines of one policy's two tables (each level's row is also printed to standard error as it comes)."""
    task, s = TASKS[env_id], task_settings(env_id)
    theta = s["theta"] if policy == "initial" else partly_learned_policy(task.family, s["theta"])
    priors = ", priors by leave-one-out" if loo else ""
    lines = [f"### {env_id} {json.dumps(env_kwargs) if env_kwargs else ''}, {policy} policy{priors}", ""]
    lines += [f"n = {s['n']}, {n_batches} batches per level; the last column is the level's wall time (s).", ""]
    lines += header_lines(task)
    cosine_rows, at_zero = [], None
    for scale in scales:
        start = time.perf_counter()
        kwargs = {**env_kwargs, task.knob: scale}
        batches = collect_batches(env_id, kwargs, theta, s["std"], s["n"], n_batches, s["resample"], seed)
        references = np.array([pooled_reference(batches, j, s["std"]) for j in range(len(batches))])
        result = errors_and_cosines(env_id, batches, references, s["std"], loo)
        at_zero = result if scale == 0 else at_zero
        cells = " | ".join(row_cells(task, result, at_zero, seed))
        row = f"| {scale:g} | {exploration_r2(batches):.2f} | {cells} | {time.perf_counter() - start:.0f} |"
        lines.append(row)
        print(row, file=sys.stderr, flush=True)
        cosine_rows.append(
            f"| {scale:g} | " + " | ".join(f"{result[label][1].mean():.2f}" for label, _, _ in task.configs()) + " |"
        )
    lines += ["", f"Mean cosine with the reference ({policy} policy):", ""]
    lines += [
        "| scale | " + " | ".join(label for label, _, _ in task.configs()) + " |",
        "|---" * (len(task.configs()) + 1) + "|",
    ]
    return lines + cosine_rows


def parse(given: list[str]) -> argparse.Namespace:
    """The command line, with the task's default levels and its policies checked."""
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0] if __doc__ else None)
    parser.add_argument("--task", default="Dart1-v0", choices=list(TASKS))
    parser.add_argument("--scales", nargs="+", type=float, default=None, help="levels of the task's noise knob")
    parser.add_argument("--batches", type=int, default=200, help="batches of n trials per level and policy")
    parser.add_argument("--seed", type=int, default=1000)
    parser.add_argument("--policies", nargs="+", default=None, choices=["initial", "partly learned"])
    parser.add_argument("--env-kwargs", type=json.loads, default={}, help="other gym.make keywords, e.g. '{\"n_rbf\": 1}'")
    parser.add_argument("--priors", default="zoo", choices=["zoo", "thesis"], help="thesis: by leave-one-out")
    parser.add_argument("--report", type=Path, default=None, help="also write the Markdown page here")
    args = parser.parse_args(given)
    task = TASKS[args.task]
    args.scales = list(task.scales) if args.scales is None else args.scales
    args.policies = (["initial", "partly learned"] if task.family else ["initial"]) if args.policies is None else args.policies
    if task.family is None and "partly learned" in args.policies:
        parser.error(f"{args.task} has no partly learned policy (the initial one only)")
    return args


def main(argv: Sequence[str] | None = None) -> str:
    """Print the page (and write it to ``--report PATH`` when given); return it."""
    given = list(sys.argv[1:] if argv is None else argv)
    args = parse(given)
    lines = [
        f"## {args.task}: gradient accuracy against {TASKS[args.task].noise}",
        "",
        f"`{recorded_command('research.noise_sweep', given)}`; `x / y` is MSE(y) / MSE(x) (above 1: x is more accurate), "
        "with the paired bootstrap 95 % interval over batches; `expl R^2` is the share of the score's variance the "
        f"exploration explains; {verdict_names(TASKS[args.task])} give the verdicts (yes, no, ~) of the comparisons the "
        "module docstring lists.",
    ]
    for policy in args.policies:
        lines += [
            "",
            *sweep(args.task, policy, args.scales, args.batches, args.seed, args.env_kwargs, args.priors == "thesis"),
        ]
    text = "\n".join(lines) + "\n"
    if args.report is not None:
        args.report.write_text(text)
    print(text, end="")
    return text


def verdict_names(task: Task) -> str:
    """The verdict columns as the page's first paragraph names them ("4.7 and 5.6/5.7")."""
    names = [name for name, _ in task.verdicts]
    names = names[:1] + ["0>s"] * task.gains + names[1:]
    return ", ".join(names[:-1]) + " and " + names[-1]


if __name__ == "__main__":
    main()
