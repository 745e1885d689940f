"""Where do the thesis's dart1 statements hold together? Gradient accuracy against Dart1's actuator-noise scale.

Run ``python -m research.noise_sweep [--scales 0 0.125 0.25 0.5 1 2] [--batches B] [--seed S] [--policies ...]
[--env-kwargs JSON] [--report PATH]``; it prints a Markdown page headed by its command line, and ``--report PATH``
also writes it there (``docs/results/noise_sweep_dart1.md``, which ``docs/environments.md`` includes).

For each ``actuator_noise_scale`` (the factor on the stationary stds of the multiplicative and additive OU
noise, ``gym.make("Dart1-v0", actuator_noise_scale=s)``; the sensed angles' noise is left alone) and each fixed
policy (the zoo's initial plan, and half-way to ``GOOD_KNOTS``), B batches of the thesis's 12 trials are
collected by the algorithms' own trial collection, and every estimator is applied in-batch (no sensor memory,
the thesis's forms) to the same batches. The reference gradient is ``rsm_sensor`` on all the other batches
pooled, as in ``python -m benchmarks.gradient_quality``; errors are in exploration-std units. Columns:

* ``expl R^2``: the share of the score's variance the exploration explains (R^2 of a linear fit of the score
  on psi over all trials); the thesis's RSM helps only where it is large (section 4.4);
* ``x / y``: MSE(y) / MSE(x), the variance-reduction ratio of x over y (above 1: x is more accurate), with
  the paired bootstrap 95 % interval over batches;
* a second table: each estimator's mean cosine with the reference (all a normalised step uses).

Verdicts (gradient accuracy as the proxy for the learning curves; "yes" when the interval lies above 1, "no"
when it lies below, "~" otherwise):

* figure 4.7 (dart1): RSM slightly better than the baseline, ``rsm / baseline``; and the natural trend,
  ``natural_rsm / natural_baseline``;
* figures 5.6 and 5.7 (dart1): the sensor estimators better than the others, ``rsm_sensor`` over
  ``baseline`` and ``rsm``, ``natural_sensor`` over ``natural_baseline`` and ``natural_rsm``.
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np

from benchmarks.common import recorded_command
from benchmarks.gradient_quality import options_of, pooled_reference, task_settings
from sb3_rsm.estimators import estimate, estimator_spec
from sb3_rsm.experiments.gradient_quality import collect_batches, partly_learned_policy, summarize_ratio

ENV_ID = "Dart1-v0"
# (label, estimator, options); "zoo" options are the rsm.yml / natural_pg.yml entry's
CONFIGS: list[tuple[str, str, dict[str, Any]]] = [
    ("baseline", "baseline", {}),
    ("rsm", "rsm", {}),
    ("natural_baseline", "natural_baseline", {}),
    ("natural_rsm", "natural_rsm", {}),
    ("rsm_sensor", "rsm_sensor", {"zoo": "rsm"}),
    ("natural_sensor", "natural_sensor", {"zoo": "natural_pg"}),
]
# (x, y): the table's MSE(y) / MSE(x) columns
COMPARISONS = [
    ("rsm", "baseline"),
    ("natural_rsm", "natural_baseline"),
    ("rsm_sensor", "baseline"),
    ("rsm_sensor", "rsm"),
    ("natural_sensor", "natural_baseline"),
    ("natural_sensor", "natural_rsm"),
]


def errors_and_cosines(batches: list, references: np.ndarray, std: np.ndarray) -> dict[str, tuple[np.ndarray, np.ndarray]]:
    """Squared error and cosine with the reference (z units) of every configuration on every batch."""
    out = {}
    for label, method, raw_options in CONFIGS:
        options = options_of(ENV_ID, raw_options)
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


def sweep(policy: str, scales: list[float], n_batches: int, seed: int, env_kwargs: dict[str, Any]) -> list[str]:
    """The Markdown lines of one policy's two tables (each level's row is also printed to standard error as it comes)."""
    s = task_settings(ENV_ID)
    theta = s["theta"] if policy == "initial" else partly_learned_policy("dart", s["theta"])
    lines = [f"### {ENV_ID} {json.dumps(env_kwargs) if env_kwargs else ''}, {policy} policy", ""]
    lines += [f"n = {s['n']}, {n_batches} batches per level; the last column is the level's wall time (s).", ""]
    header = " | ".join(f"{x} / {y}" for x, y in COMPARISONS)
    lines += [f"| scale | expl R^2 | {header} | 4.7 | 5.6/5.7 | s |", "|---" * (len(COMPARISONS) + 5) + "|"]
    cosine_rows = []
    for scale in scales:
        start = time.perf_counter()
        kwargs = {**env_kwargs, "actuator_noise_scale": scale}
        batches = collect_batches(ENV_ID, kwargs, theta, s["std"], s["n"], n_batches, s["resample"], seed)
        references = np.array([pooled_reference(batches, j, s["std"]) for j in range(len(batches))])
        result = errors_and_cosines(batches, references, s["std"])
        ratios = {(x, y): summarize_ratio(result[y][0], result[x][0], seed) for x, y in COMPARISONS}
        cells = " | ".join(f"{r[0]:.2f} ({r[1]:.2f}-{r[2]:.2f})" for r in ratios.values())
        thesis_4_7 = "/".join(verdict(ratios[c]) for c in COMPARISONS[:2])
        thesis_5_x = "/".join(verdict(ratios[c]) for c in COMPARISONS[2:])
        seconds = time.perf_counter() - start
        row = f"| {scale:g} | {exploration_r2(batches):.2f} | {cells} | {thesis_4_7} | {thesis_5_x} | {seconds:.0f} |"
        lines.append(row)
        print(row, file=sys.stderr, flush=True)
        cosine_rows.append(f"| {scale:g} | " + " | ".join(f"{result[label][1].mean():.2f}" for label, _, _ in CONFIGS) + " |")
    lines += ["", f"Mean cosine with the reference ({policy} policy):", ""]
    lines += ["| scale | " + " | ".join(label for label, _, _ in CONFIGS) + " |", "|---" * (len(CONFIGS) + 1) + "|"]
    return lines + cosine_rows


def main(argv: Sequence[str] | None = None) -> str:
    """Print the page (and write it to ``--report PATH`` when given); return it."""
    given = list(sys.argv[1:] if argv is None else argv)
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0] if __doc__ else None)
    scales = [0.0, 0.125, 0.25, 0.5, 1.0, 2.0]
    parser.add_argument("--scales", nargs="+", type=float, default=scales, help="actuator_noise_scale values")
    parser.add_argument("--batches", type=int, default=200, help="batches of n trials per level and policy")
    parser.add_argument("--seed", type=int, default=1000)
    parser.add_argument("--policies", nargs="+", default=["initial", "partly learned"], choices=["initial", "partly learned"])
    parser.add_argument("--env-kwargs", type=json.loads, default={}, help="other gym.make keywords, e.g. '{\"n_rbf\": 1}'")
    parser.add_argument("--report", type=Path, default=None, help="also write the Markdown page here")
    args = parser.parse_args(given)
    lines = [
        f"## {ENV_ID}: gradient accuracy against the actuator-noise level",
        "",
        f"`{recorded_command('research.noise_sweep', given)}`; `x / y` is MSE(y) / MSE(x) (above 1: x is more accurate), "
        "with the paired bootstrap 95 % interval over batches; `expl R^2` is the share of the score's variance the "
        "exploration explains; 4.7 and 5.6/5.7 give the verdicts (yes, no, ~) of the comparisons the module docstring "
        "lists.",
    ]
    for policy in args.policies:
        lines += ["", *sweep(policy, args.scales, args.batches, args.seed, args.env_kwargs)]
    text = "\n".join(lines) + "\n"
    if args.report is not None:
        args.report.write_text(text)
    print(text, end="")
    return text


if __name__ == "__main__":
    main()
