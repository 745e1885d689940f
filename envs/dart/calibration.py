"""Score statistics of the dart tasks around a policy, and how much of the noise each sensor encoding explains.

``python -m envs.dart.calibration`` prints both tables of ``docs/environments.md`` (Dart thrower: calibration; about a
minute):

* :func:`score_statistics`: how much exploration and environment noise move the score;
* :func:`encoding_table`: for Dart1 and Dart2 and each encoding, the R^2 of the score and of the miss on the sensors
  at a fixed policy, and the largest R^2 of one feature on the exploration (:mod:`envs._mujoco.encoding_stats`).
"""

import functools

import numpy as np

from envs._mujoco.encoding_stats import Estimate, collect_trials, encoding_report
from envs.dart.arm import DEFAULT_KNOTS
from envs.dart.dart_env import ENCODINGS, EXPLORATION_STD, GOOD_KNOTS, DartEnv

__all__ = ["ENCODING_ROWS", "SETTINGS", "encoding_statistics", "encoding_table", "score_statistics", "trial_scores"]

ENCODING_ROWS: tuple[tuple[int, str], ...] = ((1, "vpe"), *((2, e) for e in ENCODINGS))
"""(variant, encoding) rows of the encoding table; the first of each variant is its default."""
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
    """A fixed-width text table of :func:`score_statistics` rows."""
    lines = [f"{'setting':<32}{'mean score':>12}{'std score':>12}{'RMS miss':>10}{'std miss':>10}"]
    for r in rows:
        lines.append(
            f"{r['setting']:<32}{r['mean_score']:>12.5f}{r['std_score']:>12.5f}{r['rms_miss']:>10.4f}{r['std_miss']:>10.4f}"
        )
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


if __name__ == "__main__":
    print(f"R^2 of the sensors, 2000 trials per fixed policy and 2000 exploring (std {EXPLORATION_STD}); +- bootstrap SE")
    print(encoding_table())
    print()
    for name, policy in (("good policy (GOOD_KNOTS)", GOOD_KNOTS), ("default policy (DEFAULT_KNOTS)", DEFAULT_KNOTS)):
        print(f"{name}, exploration std {EXPLORATION_STD} rad per knot, 2000 trials per row")
        print(format_table(score_statistics(policy)))
        print()
