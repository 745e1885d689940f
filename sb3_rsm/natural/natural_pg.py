from typing import ClassVar

from sb3_rsm.common.episodic import EpisodicPolicyGradient


class NaturalPG(EpisodicPolicyGradient):
    """Natural policy gradients (F^-1 grad V) with baselines, response surfaces and sensors.

    Estimators: ``"natural"`` (eq. 2.15 with the empirical Fisher), ``"natural_baseline"``,
    ``"natural_rsm"`` (Alg. 4.2 / time-variant 4.4; the default) and ``"natural_sensor"``
    (Alg. 5.1: the score regressed on eligibilities, a constant and the sensors). These need
    n T >= d trials (``natural_sensor``: n >= d + 1 + d_s without priors).
    Every other argument is that of :class:`~sb3_rsm.common.episodic.EpisodicPolicyGradient`.
    """

    estimators: ClassVar[tuple[str, ...]] = ("natural", "natural_baseline", "natural_rsm", "natural_sensor")
    default_estimator: ClassVar[str] = "natural_rsm"
