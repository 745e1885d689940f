"""The checks behind the quadruped's calibration tables (``docs/environments.md``, Quadruped: calibration).

* :func:`hill_climb`: finite-difference hill climbing from a gait, showing that faster gaits lie nearby
  (how :data:`~envs.quadruped.gait.FAST_ACTION` was found).
* :func:`exploration_spread` / :func:`noise_spread`: how much exploration noise and the Quadruped2/3 noise
  perturb the score around a policy, for the calibration table.
* :func:`encoding_statistics` / :func:`encoding_table`: for Quadruped2/3 and each sensor encoding, the R^2 of the
  score and of the distance on the sensors at a fixed policy, and the largest R^2 of one feature on the exploration
  (:mod:`envs._mujoco.encoding_stats`).

``python -m envs.quadruped.calibration [--rows VARIANT:ENCODING ...] [--trials N]`` prints the R^2 table (every row
of :data:`ENCODING_ROWS` at 300 trials takes about 10 minutes) and ``python -m envs.quadruped.calibration --noise
[--trials N]`` the noise table (200 trials, about a minute), each as a Markdown page headed by its own command line;
``--report PATH`` also writes the page (``docs/results/quadruped_noise.md`` and ``docs/results/quadruped_feet.md``,
which ``docs/environments.md`` includes).
"""

from __future__ import annotations

import argparse
import functools
import sys
from collections.abc import Sequence
from pathlib import Path
from typing import NamedTuple

import numpy as np

from envs._mujoco.encoding_stats import Estimate, collect_trials, encoding_report
from envs._pages import publish_page, recorded_command
from envs.quadruped.env import EXPLORATION_STD, QuadrupedEnv
from envs.quadruped.gait import FAST_ACTION, default_action
from envs.quadruped.sensors import ENCODINGS

__all__ = [
    "ClimbResult",
    "calibration_table",
    "encoding_statistics",
    "encoding_table",
    "exploration_spread",
    "hill_climb",
    "main",
    "noise_spread",
    "trial_scores",
]

POLICIES = {"initial": default_action(), "good": FAST_ACTION}


def trial_scores(env: QuadrupedEnv, actions: np.ndarray, seeds: np.ndarray | None = None) -> np.ndarray:
    """The score of one trial per action (each trial reset with its seed), holding the action fixed all trial.

    :param env: a quadruped environment (any variant).
    :param actions: ``(n, 24)`` gait parameters.
    :param seeds: ``(n,)`` reset seeds (default ``0 .. n-1``).
    :return: ``(n,)`` scores (m).
    """
    actions = np.atleast_2d(actions)
    seeds = np.arange(len(actions)) if seeds is None else np.asarray(seeds)
    scores = np.empty(len(actions))
    for i, (action, seed) in enumerate(zip(actions, seeds, strict=True)):
        env.reset(seed=int(seed))
        done = False
        while not done:
            _, _, terminated, truncated, info = env.step(action)
            done = terminated or truncated
        scores[i] = info["score"]
    return scores


class ClimbResult(NamedTuple):
    """Policies and noise-free scores along a hill climb (``policies[0]`` is the start)."""

    policies: np.ndarray
    scores: np.ndarray


def hill_climb(
    start: np.ndarray, n_iter: int = 20, n_pairs: int = 24, sigma: float = 0.05, step: float = 0.1, seed: int = 0
) -> ClimbResult:
    """Antithetic finite-difference hill climbing on ``Quadruped0``.

    Each iteration scores ``pi +- sigma eps`` for ``n_pairs`` Gaussian directions, estimates the gradient by
    ``sum (f+ - f-) eps`` and moves ``step`` (rad, Euclidean) along it.

    :param start: the starting gait parameters.
    :param n_iter: iterations.
    :param n_pairs: antithetic pairs per iteration.
    :param sigma: perturbation size (rad).
    :param step: step length (rad).
    :param seed: seed of the directions.
    """
    env = QuadrupedEnv(variant=0, record_streams=False)
    rng = np.random.default_rng(seed)
    pi = np.asarray(start, dtype=np.float64).copy()
    policies, scores = [pi.copy()], [trial_scores(env, pi)[0]]
    for _ in range(n_iter):
        eps = rng.standard_normal((n_pairs, pi.size))
        f = trial_scores(env, np.concatenate([pi + sigma * eps, pi - sigma * eps]))
        grad = (f[:n_pairs] - f[n_pairs:]) @ eps
        pi = pi + step * grad / max(np.linalg.norm(grad), 1e-12)
        policies.append(pi.copy())
        scores.append(trial_scores(env, pi)[0])
    env.close()
    return ClimbResult(np.array(policies), np.array(scores))


def exploration_spread(policy: np.ndarray, sigma_e: float = EXPLORATION_STD, n: int = 200, seed: int = 0) -> float:
    """Standard deviation of noise-free (``Quadruped0``) scores of actions drawn from ``N(policy, sigma_e^2 I)``."""
    env = QuadrupedEnv(variant=0, record_streams=False)
    rng = np.random.default_rng(seed)
    actions = policy + sigma_e * rng.standard_normal((n, len(policy)))
    spread = float(trial_scores(env, actions).std())
    env.close()
    return spread


def noise_spread(policy: np.ndarray, n: int = 200, seed: int = 0, noise_scale: float = 1.0) -> tuple[float, float]:
    """Mean and standard deviation of ``Quadruped2`` scores of the fixed ``policy`` (environment noise only)."""
    env = QuadrupedEnv(variant=2, noise_scale=noise_scale, record_streams=False)
    scores = trial_scores(env, np.tile(policy, (n, 1)), seed + np.arange(n))
    env.close()
    return float(scores.mean()), float(scores.std())


def calibration_table(policies: dict[str, np.ndarray], sigma_e: float = EXPLORATION_STD, n: int = 200) -> str:
    """The noise calibration table of ``docs/environments.md``, as Markdown."""
    env = QuadrupedEnv(variant=0, record_streams=False)
    lines = [
        f"| policy | noise-free score | std, exploration sigma_e = {sigma_e:g} | Quadruped2 mean | Quadruped2 std |",
        "|---|---|---|---|---|",
    ]
    for name, policy in policies.items():
        f0 = trial_scores(env, policy)[0]
        mean, std = noise_spread(policy, n)
        lines.append(f"| {name} | {f0:.2f} | {exploration_spread(policy, sigma_e, n):.3f} | {mean:.2f} | {std:.3f} |")
    env.close()
    return "\n".join(lines)


def encoding_statistics(
    variant: int, encoding: str, policy: np.ndarray, n_trials: int = 300, seed: int = 0, n_boot: int = 200
) -> dict[str, Estimate]:
    """:func:`~envs._mujoco.encoding_stats.encoding_report` of one encoding at one policy (Quadruped2 or 3).

    The exploring trials use ``EXPLORATION_STD`` (the zoo configs' value), drawn afresh at every decision as the
    zoo's ``resample: step``; in Quadruped3 each feature is regressed on the trial's summed eligibilities (24
    columns, so the chance level stays ``24 / N`` instead of ``240 / N``). The outcome is the distance
    (``x_position`` at the end), which equals the score except in a diverged trial.
    """
    make = functools.partial(QuadrupedEnv, variant, sensor_encoding=encoding, record_streams=False)
    fixed = collect_trials(make, policy, n_trials, 0.0, seed=seed, outcome_key="x_position")
    exploring = collect_trials(make, policy, n_trials, EXPLORATION_STD, seed=seed + 10 * n_trials, outcome_key="x_position")
    n_decisions = exploring.psi.shape[1] // len(policy)
    exploring = exploring._replace(psi=exploring.psi.reshape(len(exploring.psi), n_decisions, -1).sum(axis=1))
    return encoding_report(fixed, exploring, n_boot)


ENCODING_ROWS: tuple[tuple[int, str], ...] = (*((2, e) for e in ENCODINGS), (3, "feet"), (3, "phase"))
"""(variant, encoding) rows of the R^2 table: at a fixed policy Quadruped3's trials equal Quadruped2's (same seeds),
so only its chance level differs, and it is measured for the default and the ``"phase"`` encoding."""


def encoding_table(n_trials: int = 300, seed: int = 0, rows: tuple[tuple[int, str], ...] = ENCODING_ROWS) -> str:
    """The Markdown R^2 table of ``docs/environments.md`` (the quadruped's sensor encodings; rows also printed to
    standard error as they come)."""
    lines = [
        f"| task | encoding (d_s) | policy | R^2 score | R^2 distance | max R^2 on Psi (chance {24 / n_trials:.3f}) |",
        "|---|---|---|---|---|---|",
    ]
    for variant, encoding in rows:
        d_s = QuadrupedEnv(variant, sensor_encoding=encoding, record_streams=False).sensor_dim
        for name, policy in POLICIES.items():
            r = encoding_statistics(variant, encoding, policy, n_trials, seed)
            row = f"| Quadruped{variant} | {encoding} ({d_s}) | {name} | {r['score']} | {r['outcome']} | {r['chance']} |"
            lines.append(row)
            print(row, file=sys.stderr, flush=True)
    return "\n".join(lines)


def _row(text: str) -> tuple[int, str]:
    """``"2:feet"`` -> ``(2, "feet")``, a row of :func:`encoding_table`."""
    variant, _, encoding = text.partition(":")
    if variant not in ("2", "3") or encoding not in ENCODINGS:
        raise argparse.ArgumentTypeError(f"expected 2:ENCODING or 3:ENCODING with ENCODING in {ENCODINGS}, got {text!r}")
    return int(variant), encoding


def main(argv: Sequence[str] | None = None) -> str:
    """Print the noise page (``--noise``) or the R^2 page, and write it to ``--report PATH`` when given; return it."""
    given = list(sys.argv[1:] if argv is None else argv)
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0] if __doc__ else None)
    parser.add_argument("--noise", action="store_true", help="the noise table instead of the R^2 table")
    parser.add_argument("--trials", type=int, default=None, help="trials per cell (default 200 with --noise, else 300)")
    parser.add_argument("--rows", nargs="+", type=_row, default=list(ENCODING_ROWS), help="R^2 rows, e.g. 2:feet 3:phase")
    parser.add_argument("--report", type=Path, default=None, help="also write the Markdown page here")
    args = parser.parse_args(given)
    command = recorded_command("envs.quadruped.calibration", given)
    if args.noise:
        n = 200 if args.trials is None else args.trials
        d = default_action()
        policies = {"default": d, "halfway to FAST_ACTION": 0.5 * (d + FAST_ACTION), "FAST_ACTION": FAST_ACTION}
        heading = "## Quadruped: noise calibration"
        about = (
            f'scores in m, {n} trials per cell. "Exploration" is the spread of noise-free (Quadruped0) scores of '
            "actions drawn from `N(pi, sigma_e^2 I)`; the Quadruped2 columns are the scores of the fixed policy `pi` "
            "under the environment's noise."
        )
        table = calibration_table(policies, n=n)
    else:
        n = 300 if args.trials is None else args.trials
        heading = "## Quadruped: sensor encodings"
        about = (
            f"{n} trials at each fixed policy (environment noise only) and {n} exploring with std {EXPLORATION_STD} "
            "(drawn afresh at every decision in Quadruped3, regressed there on their sum over the trial); +- bootstrap "
            'standard errors; "initial" is `default_action()`, "good" `FAST_ACTION`.'
        )
        table = encoding_table(n, rows=tuple(args.rows))
    text = f"{heading}\n\n`{command}`; {about}\n\n{table}\n"
    return publish_page(text, args.report)


if __name__ == "__main__":
    main()
