"""Score statistics of the dart tasks around a policy, and how much of the noise each sensor encoding explains.

``python -m envs.dart.calibration [--trials N] [--seed S] [--report PATH]`` prints both tables as one Markdown page, headed
by its own command line; ``--report docs/results/dart_calibration.md`` writes the page that ``docs/environments.md``
(Dart thrower: calibration) includes:

* :func:`score_statistics`: how much exploration and environment noise move the score;
* :func:`encoding_table`: for Dart1 and Dart2 and each encoding, the R^2 of the score and of the miss on the sensors
  at a fixed policy, and the largest R^2 of one feature on the exploration (:mod:`envs._mujoco.encoding_stats`).
"""

import argparse
import functools
import sys
from collections.abc import Sequence
from pathlib import Path

import numpy as np

from envs._mujoco.encoding_stats import Estimate, collect_trials, encoding_report
from envs._pages import publish_page, recorded_command
from envs.dart.arm import DEFAULT_KNOTS
from envs.dart.dart_env import ENCODINGS, EXPLORATION_STD, GOOD_KNOTS, DartEnv

__all__ = [
    "ENCODING_ROWS",
    "SETTINGS",
    "encoding_statistics",
    "encoding_table",
    "main",
    "report",
    "score_statistics",
    "trial_scores",
]

ENCODING_ROWS: tuple[tuple[int, str], ...] = ((1, "vpe"), *((2, e) for e in ENCODINGS))
"""(variant, encoding) rows of the encoding table: Dart1's default ``"vpe"``, then every Dart2 encoding."""
POLICIES = {"initial": DEFAULT_KNOTS, "good": GOOD_KNOTS}

SETTINGS: tuple[tuple[str, int, bool], ...] = (
    ("Dart0, exploration only", 0, True),
    ("Dart1, environment noise only", 1, False),
    ("Dart1, both", 1, True),
    ("Dart2, environment noise only", 2, False),
    ("Dart2, both", 2, True),
)
"""(label, variant, explore) rows of the table."""


def trial_scores(
    policy: np.ndarray, variant: int, explore: bool, n_trials: int, seed: int = 0, exploration_std: float = EXPLORATION_STD
) -> tuple[np.ndarray, np.ndarray]:
    """Scores and signed misses of ``n_trials`` trials of ``policy`` (actions ``N(policy, exploration_std^2 I)``)."""
    env = DartEnv(variant)
    env.reset(seed=seed)
    rng = np.random.default_rng(seed + 1000)
    scores, misses = np.empty(n_trials), np.empty(n_trials)
    for i in range(n_trials):
        action = policy + (exploration_std * rng.standard_normal(len(policy)) if explore else 0.0)
        env.reset()
        _, score, _, _, info = env.step(action)
        scores[i], misses[i] = score, info["miss"]
    env.close()
    return scores, misses


def score_statistics(policy: np.ndarray, n_trials: int = 2000, seed: int = 0) -> list[dict[str, float | str]]:
    """Mean and standard deviation of the score, and the RMS and spread of the miss, for each of :data:`SETTINGS`."""
    rows: list[dict[str, float | str]] = []
    for label, variant, explore in SETTINGS:
        scores, misses = trial_scores(policy, variant, explore, n_trials, seed)
        rows.append(
            {
                "setting": label,
                "mean_score": float(scores.mean()),
                "std_score": float(scores.std()),
                "rms_miss": float(np.sqrt(np.mean(misses**2))),
                "std_miss": float(misses.std()),
            }
        )
    return rows


def format_table(rows: list[dict[str, float | str]]) -> str:
    """A Markdown table of :func:`score_statistics` rows."""
    lines = ["| setting | mean score | std score | RMS miss (m) | std miss (m) |", "|---|---|---|---|---|"]
    for r in rows:
        cells = f"{r['mean_score']:.5f} | {r['std_score']:.5f} | {r['rms_miss']:.4f} | {r['std_miss']:.4f}"
        lines.append(f"| {r['setting']} | {cells} |")
    return "\n".join(lines)


def encoding_statistics(
    variant: int, encoding: str, policy: np.ndarray, n_trials: int = 2000, seed: int = 0, n_boot: int = 200
) -> dict[str, Estimate]:
    """:func:`~envs._mujoco.encoding_stats.encoding_report` of one encoding at one policy.

    The fixed-policy trials use seeds ``seed, seed + 1, ..``; the exploring ones (``EXPLORATION_STD``, the zoo
    configs' value) another range.
    """
    make = functools.partial(DartEnv, variant, sensor_encoding=encoding)
    fixed = collect_trials(make, policy, n_trials, 0.0, seed=seed, outcome_key="miss")
    exploring = collect_trials(make, policy, n_trials, EXPLORATION_STD, seed=seed + 10 * n_trials, outcome_key="miss")
    return encoding_report(fixed, exploring, n_boot)


def encoding_table(n_trials: int = 2000, seed: int = 0) -> str:
    """The Markdown R^2 table of ``docs/environments.md`` (the dart's sensor encodings)."""
    lines = [
        f"| task | encoding (d_s) | policy | R^2 score | R^2 miss | max R^2 on Psi (chance {9 / n_trials:.4f}) |",
        "|---|---|---|---|---|---|",
    ]
    for variant, encoding in ENCODING_ROWS:
        d_s = DartEnv(variant, sensor_encoding=encoding).sensor_dim
        for name, policy in POLICIES.items():
            r = encoding_statistics(variant, encoding, policy, n_trials, seed)
            lines.append(f"| Dart{variant} | {encoding} ({d_s}) | {name} | {r['score']} | {r['outcome']} | {r['chance']} |")
    return "\n".join(lines)


def report(command: str, n_trials: int = 2000, seed: int = 0) -> str:
    """The Markdown page of both tables: a ``## `` heading, then ``command`` (the line that reproduces the page)."""
    parts = [
        "## Dart thrower: score statistics and sensor encodings",
        "",
        f"`{command}`; {n_trials} trials per row, scores with the 1 m miss cap, exploration std {EXPLORATION_STD} rad "
        'per knot; "initial" is `DEFAULT_KNOTS`, "good" `GOOD_KNOTS`.',
    ]
    for name, policy in (("good policy (`GOOD_KNOTS`)", GOOD_KNOTS), ("initial policy (`DEFAULT_KNOTS`)", DEFAULT_KNOTS)):
        parts += ["", f"Score statistics, {name}:", "", format_table(score_statistics(policy, n_trials, seed))]
    parts += [
        "",
        f"R^2 of the sensors: {n_trials} trials at each fixed policy (environment noise only) and {n_trials} exploring;",
        "+- bootstrap standard errors:",
        "",
        encoding_table(n_trials, seed),
    ]
    return "\n".join(parts) + "\n"


def main(argv: Sequence[str] | None = None) -> str:
    """Print the page (and write it to ``--report PATH`` when given); return it."""
    given = list(sys.argv[1:] if argv is None else argv)
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0] if __doc__ else None)
    parser.add_argument("--trials", type=int, default=2000, help="trials per row (default 2000)")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--report", type=Path, default=None, help="also write the Markdown page here")
    args = parser.parse_args(given)
    command = recorded_command("envs.dart.calibration", given)
    text = report(command, args.trials, args.seed)
    return publish_page(text, args.report)


if __name__ == "__main__":
    main()
