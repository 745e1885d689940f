"""The cannon's analytic statements (section 3.1.2): the exact optimum against the eq. 3.3 approximation.

For both variants at d0 = 1000 m, with the thesis's exploration included in the noise (the learner's
expected score is over u ~ N(pi, Sigma_e [+ Sigma_u])), compare :func:`envs.cannon.optimal_policy` (exact,
Gauss-Hermite) with :func:`envs.cannon.eq33_optimum` (the truncated Taylor expansion) and check the
thesis's three statements: a single optimum at 45 degrees; eq. 3.3 close to it; the optimum off the
noise-free curve of eq. 3.2. (Cannon0's Sigma_e equals Sigma_u, so its row is also the setting of section
3.1.2 itself: actuator noise Sigma_u and no exploration.)
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from sb3_rsm.experiments.verdicts import HOLDS, NOT_HOLDS

__all__ = ["CannonOptimumRow", "cannon_optima"]

TARGET_DISTANCE = 1000.0
_ANGLE_TOLERANCE = 1e-3  # deg
_SPEED_TOLERANCE = 0.05  # m/s: "close" for eq. 3.3 (the exact optimum moves by about 0.5 m/s with the noise)
_RELATIVE_GAP = 1e-3  # E[d^2] at the eq. 3.3 point within 0.1 % of the optimum


@dataclass(frozen=True)
class CannonOptimumRow:
    """One variant: exact and approximate optimum and the statements' verdicts."""

    setting: str
    total_cov_diag: tuple[float, float]
    exact: tuple[float, float]
    exact_miss: float
    eq33: tuple[float, float]
    eq33_miss: float
    noise_free_speed: float
    verdicts: tuple[tuple[str, str, str], ...]  # (statement, measured, verdict)


def cannon_optima() -> list[CannonOptimumRow]:
    """One row per noise setting."""
    from envs.cannon import G0, SIGMA_E, eq33_optimum, expected_score, optimal_policy, total_noise_cov

    settings = [
        ("cannon0: Sigma_e (= Sigma_u of section 3.1.2)", total_noise_cov(0, SIGMA_E[0])),
        ("cannon1: Sigma_e + Sigma_u", total_noise_cov(1, SIGMA_E[1])),
    ]
    rows = []
    for setting, cov in settings:
        exact = optimal_policy(cov, TARGET_DISTANCE)
        approx = eq33_optimum(cov, TARGET_DISTANCE)
        approx_miss = -float(expected_score(approx, cov, TARGET_DISTANCE))
        exact_miss = -exact.value
        noise_free = float(np.sqrt(TARGET_DISTANCE * G0 / np.sin(2 * np.deg2rad(exact.policy[0]))))
        angle_off = abs(exact.policy[0] - 45.0)
        speed_gap = abs(exact.policy[1] - approx[1])
        miss_gap = approx_miss / exact_miss - 1.0
        off_curve = abs(exact.policy[1] - noise_free)
        verdicts = (
            (
                "a single optimum at 45 deg",
                f"angle {exact.policy[0]:.4f} deg",
                HOLDS if angle_off < _ANGLE_TOLERANCE else NOT_HOLDS,
            ),
            (
                "eq. 3.3 closely approximates it",
                f"speed {approx[1]:.3f} vs {exact.policy[1]:.3f} m/s; E[d^2] +{100 * miss_gap:.3f} %",
                HOLDS if speed_gap < _SPEED_TOLERANCE and miss_gap < _RELATIVE_GAP else NOT_HOLDS,
            ),
            (
                "the optimum is not on the noise-free curve (eq. 3.2)",
                f"{exact.policy[1]:.3f} vs {noise_free:.3f} m/s",
                HOLDS if off_curve > 1e-3 else NOT_HOLDS,
            ),
        )
        rows.append(
            CannonOptimumRow(
                setting,
                (float(cov[0, 0]), float(cov[1, 1])),
                (float(exact.policy[0]), float(exact.policy[1])),
                exact_miss,
                (float(approx[0]), float(approx[1])),
                approx_miss,
                noise_free,
                verdicts,
            )
        )
    return rows
