"""The statements the thesis makes about its learning-curve figures, as checkable comparisons.

Each :class:`Claim` quotes (in paraphrase) one sentence of sections 4.2.1, 4.2.2, 4.4, 5.2.3 or 5.5 and
turns it into comparisons between cells (an estimator on a task):

- :class:`Compare`: A is better / worse than B on one task (paired per-run effect size, see
  :mod:`sb3_rsm.experiments.verdicts`);
- :class:`CompareGains`: the effect of A over B is larger on one task than on another ("the biggest gains
  on dart0", "especially on dart2", "the gains grow with the actuator noise").

A claim with several comparisons holds when all of them do.
"""

from __future__ import annotations

from dataclasses import dataclass

from sb3_rsm.experiments.registry import (
    CANNON0,
    CANNON1,
    DART,
    NOISE_LEVELS,
    QUADRUPED,
    Cell,
    Task,
    cannon1_with_noise,
    protocol_for,
)

__all__ = ["CLAIMS", "Claim", "Compare", "CompareGains", "claims_for"]


@dataclass(frozen=True)
class Compare:
    """``a`` versus ``b`` on one task; ``expectation`` is a key of :data:`~sb3_rsm.experiments.verdicts.EXPECTATIONS`."""

    a: Cell
    b: Cell
    expectation: str = "better"

    @property
    def cells(self) -> tuple[Cell, ...]:
        return (self.a, self.b)

    def describe(self) -> str:
        return f"{self.a.estimator} {self.expectation.replace('_', ' ')} than {self.b.estimator} on {self.a.task.label}"


@dataclass(frozen=True)
class CompareGains:
    """The effect of ``first.a`` over ``first.b`` exceeds that of ``second.a`` over ``second.b``."""

    first: Compare
    second: Compare

    @property
    def cells(self) -> tuple[Cell, ...]:
        return (*self.first.cells, *self.second.cells)

    def describe(self) -> str:
        return (
            f"gain of {self.first.a.estimator} over {self.first.b.estimator} larger on {self.first.a.task.label} "
            f"than on {self.second.a.task.label}"
        )


@dataclass(frozen=True)
class Claim:
    """One statement of the thesis about a figure.

    :param figure: the figure it is about
    :param section: where the thesis says it
    :param text: the statement (paraphrased closely)
    :param parts: the comparisons that must all hold
    """

    figure: str
    section: str
    text: str
    parts: tuple[Compare | CompareGains, ...]

    @property
    def cells(self) -> tuple[Cell, ...]:
        return tuple(dict.fromkeys(c for p in self.parts for c in p.cells))


def _cmp(task: Task, a: str, b: str, expectation: str = "better") -> Compare:
    protocol = protocol_for(task)
    return Compare(Cell(task, protocol, a), Cell(task, protocol, b), expectation)


def _gains(first: Task, second: Task, a: str, b: str) -> CompareGains:
    return CompareGains(_cmp(first, a, b), _cmp(second, a, b))


D0, D1, D2 = DART
Q0, Q1, Q2, Q3 = QUADRUPED
_LOW, _HIGH = cannon1_with_noise(NOISE_LEVELS[0]), cannon1_with_noise(NOISE_LEVELS[-1])

CLAIMS: tuple[Claim, ...] = (
    # --- figure 4.3 (section 4.2.1)
    Claim(
        "4.3", "4.2.1", "The RSM gradient estimator outperforms the baseline on cannon0", (_cmp(CANNON0, "rsm", "baseline"),)
    ),
    Claim(
        "4.3", "4.2.1", "The RSM gradient estimator outperforms the baseline on cannon1", (_cmp(CANNON1, "rsm", "baseline"),)
    ),
    Claim(
        "4.3",
        "4.2.1",
        "The cannon1 improvement is relatively poor (because of the actuator noise): RSM gains less over the "
        "baseline on cannon1 than on cannon0",
        (_gains(CANNON0, CANNON1, "rsm", "baseline"),),
    ),
    # --- figure 4.5 (section 4.2.2)
    Claim(
        "4.5",
        "4.2.2",
        "The natural RSM estimator outperforms the natural baseline (cannon0 and cannon1)",
        (_cmp(CANNON0, "natural_rsm", "natural_baseline"), _cmp(CANNON1, "natural_rsm", "natural_baseline")),
    ),
    Claim(
        "4.5",
        "4.2.2",
        "Both natural estimators perform slightly worse than their standard counterparts (cannon0 and cannon1)",
        tuple(
            _cmp(task, natural, standard, "slightly_worse")
            for task in (CANNON0, CANNON1)
            for natural, standard in (("natural_baseline", "baseline"), ("natural_rsm", "rsm"))
        ),
    ),
    # --- figure 4.7 (section 4.4)
    Claim(
        "4.7",
        "4.4",
        "On dart0 (exploration the only noise) RSM shows its biggest gains over the baseline",
        (_cmp(D0, "rsm", "baseline"), _gains(D0, D1, "rsm", "baseline"), _gains(D0, D2, "rsm", "baseline")),
    ),
    Claim(
        "4.7",
        "4.4",
        "On dart1 (actuator noise) RSM is a slight improvement over the baseline",
        (_cmp(D1, "rsm", "baseline", "slightly_better"),),
    ),
    Claim(
        "4.7",
        "4.4",
        "On dart2 (release-time noise) RSM performs substantially worse than the baseline",
        (_cmp(D2, "rsm", "baseline", "substantially_worse"),),
    ),
    # --- figure 4.8 (section 4.4)
    Claim(
        "4.8",
        "4.4",
        "A similar trend for the natural versions: natural RSM gains most over the natural baseline on dart0",
        (
            _cmp(D0, "natural_rsm", "natural_baseline"),
            _gains(D0, D1, "natural_rsm", "natural_baseline"),
            _gains(D0, D2, "natural_rsm", "natural_baseline"),
        ),
    ),
    Claim(
        "4.8",
        "4.4",
        "Natural RSM slightly outperforms the natural baseline on dart2",
        (_cmp(D2, "natural_rsm", "natural_baseline", "slightly_better"),),
    ),
    Claim(
        "4.8",
        "4.4",
        "Both natural estimators perform worse than their standard counterparts (dart0-2)",
        tuple(
            _cmp(task, natural, standard, "worse")
            for task in DART
            for natural, standard in (("natural_baseline", "baseline"), ("natural_rsm", "rsm"))
        ),
    ),
    # --- figure 4.9 (section 4.4)
    Claim(
        "4.9",
        "4.4",
        "RSM improves the learning performance on quadruped0 and quadruped1",
        (_cmp(Q0, "rsm", "baseline"), _cmp(Q1, "rsm", "baseline")),
    ),
    Claim(
        "4.9",
        "4.4",
        "RSM gives slight improvements on quadruped2 and quadruped3",
        (_cmp(Q2, "rsm", "baseline", "slightly_better"), _cmp(Q3, "rsm", "baseline", "slightly_better")),
    ),
    Claim(
        "4.9",
        "4.4",
        "The RSM gains are greater without environment noise (quadruped0 vs 2, quadruped1 vs 3)",
        (_gains(Q0, Q2, "rsm", "baseline"), _gains(Q1, Q3, "rsm", "baseline")),
    ),
    # --- figure 4.10 (section 4.4)
    Claim(
        "4.10",
        "4.4",
        "A similar trend for the natural versions: natural RSM improves on quadruped0 and quadruped1",
        (_cmp(Q0, "natural_rsm", "natural_baseline"), _cmp(Q1, "natural_rsm", "natural_baseline")),
    ),
    Claim(
        "4.10",
        "4.4",
        "... and slightly improves on quadruped2 and quadruped3",
        (
            _cmp(Q2, "natural_rsm", "natural_baseline", "slightly_better"),
            _cmp(Q3, "natural_rsm", "natural_baseline", "slightly_better"),
        ),
    ),
    # --- figure 5.3 (section 5.2.3)
    Claim(
        "5.3",
        "5.2.3",
        "The performance gains from sensor data become more pronounced as the actuator noise grows: natural sensor "
        f"gains more over natural RSM at {NOISE_LEVELS[-1]:g} Sigma_u than at {NOISE_LEVELS[0]:g} Sigma_u",
        (_gains(_HIGH, _LOW, "natural_sensor", "natural_rsm"),),
    ),
    # --- figure 5.6 (section 5.5)
    Claim(
        "5.6",
        "5.5",
        "Incorporating sensor data improves learning on dart1 and dart2 (natural sensor vs the natural estimators)",
        tuple(_cmp(task, "natural_sensor", other) for task in (D1, D2) for other in ("natural_baseline", "natural_rsm")),
    ),
    Claim(
        "5.6",
        "5.5",
        "... especially on dart2 (noisy release time, which the sensor explains away)",
        (_gains(D2, D1, "natural_sensor", "natural_rsm"),),
    ),
    # --- figure 5.7 (section 5.5)
    Claim(
        "5.7",
        "5.5",
        "Incorporating sensor data improves learning on dart1 and dart2 (RSM with sensors vs baseline and RSM)",
        tuple(_cmp(task, "rsm_sensor", other) for task in (D1, D2) for other in ("baseline", "rsm")),
    ),
    Claim("5.7", "5.5", "... especially on dart2", (_gains(D2, D1, "rsm_sensor", "rsm"),)),
    # --- figure 5.8 (section 5.5)
    Claim(
        "5.8",
        "5.5",
        "(a) Sensor data improves learning on quadruped2 (natural sensor vs the natural estimators)",
        (_cmp(Q2, "natural_sensor", "natural_baseline"), _cmp(Q2, "natural_sensor", "natural_rsm")),
    ),
    Claim(
        "5.8",
        "5.5",
        "(b, c) Sensor data improves learning on quadruped2 and quadruped3 (RSM with sensors vs baseline and RSM)",
        tuple(_cmp(task, "rsm_sensor", other) for task in (Q2, Q3) for other in ("baseline", "rsm")),
    ),
)


def claims_for(figures: set[str]) -> tuple[Claim, ...]:
    """The claims about the given figures, in thesis order."""
    return tuple(c for c in CLAIMS if c.figure in figures)
