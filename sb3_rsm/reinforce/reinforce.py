from typing import ClassVar

from sb3_rsm.common.episodic import EpisodicPolicyGradient


class REINFORCE(EpisodicPolicyGradient):
    """Likelihood-ratio policy gradients with episodic Gaussian exploration (thesis section 2.2.4).

    Estimators: ``"reinforce"`` (eq. 2.3), ``"gpomdp"`` (eq. 2.12, discount ``gamma``),
    ``"mean_baseline"`` (the average return subtracted per decision) and ``"baseline"``
    (the variance-optimal constant baseline of eq. 2.9, one per decision; the default).
    Every other argument is that of :class:`~sb3_rsm.common.episodic.EpisodicPolicyGradient`.
    """

    estimators: ClassVar[tuple[str, ...]] = ("reinforce", "gpomdp", "mean_baseline", "baseline")
    default_estimator: ClassVar[str] = "baseline"
