from typing import ClassVar

from sb3_rsm.common.episodic import EpisodicPolicyGradient


class RSM(EpisodicPolicyGradient):
    """Policy gradients with a linear response-surface model as control variate (thesis chapter 4).

    Estimators: ``"rsm"`` (Alg. 4.1, time-variant Alg. 4.3 when a trial has several decisions;
    the default) and ``"rsm_sensor"`` (Alg. 5.2: the response surface also regresses on the
    environment's encoded sensors, ``sensor_ridge`` / ``sensor_penalty`` limiting the bias).
    Every other argument is that of :class:`~sb3_rsm.common.episodic.EpisodicPolicyGradient`.
    """

    estimators: ClassVar[tuple[str, ...]] = ("rsm", "rsm_sensor")
    default_estimator: ClassVar[str] = "rsm"
