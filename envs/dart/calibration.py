"""Score statistics of the dart tasks around a policy: how much exploration and environment noise move the score.

``python -m envs.dart.calibration`` prints the table quoted in :mod:`envs.dart.dart_env`.
"""

import numpy as np

from envs.dart.dart_env import DEFAULT_KNOTS, EXPLORATION_STD, GOOD_KNOTS, DartEnv

__all__ = ["SETTINGS", "score_statistics", "trial_scores"]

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
    rows = []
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


if __name__ == "__main__":
    for name, policy in (("good policy (GOOD_KNOTS)", GOOD_KNOTS), ("default policy (DEFAULT_KNOTS)", DEFAULT_KNOTS)):
        print(f"{name}, exploration std {EXPLORATION_STD} rad per knot, 2000 trials per row")
        print(format_table(score_statistics(policy)))
        print()
