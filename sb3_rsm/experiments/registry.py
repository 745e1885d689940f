"""The thesis's learning-curve figures as declared experiments.

Every figure of chapters 4 and 5 (Lawrence 2009) is an :class:`Experiment`: a figure id, one
:class:`Panel` per sub-plot (a task, the hill-climbing protocol, the estimators it compares). A
:class:`Cell` is one (task, estimator, protocol) combination; panels of different figures that
name the same cell share its runs (e.g. the baseline on cannon1 appears in figures 4.3 and 5.3).

Protocols follow the text: cannon 5 trials x 30 steps (sections 4.2.1, 4.2.2, 5.2.3), dart 12
trials x 30 steps (4.4, 5.5), quadruped 30 trials (quadruped0/2) or 20 trials (quadruped1/3, a
new action every 0.3 s, i.e. 10 decisions per trial) x 20 steps (4.4, 5.5).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

__all__ = [
    "EXPERIMENTS",
    "PROFILES",
    "Cell",
    "Experiment",
    "Panel",
    "Profile",
    "Protocol",
    "Task",
    "experiments_for",
    "protocol_for",
]


@dataclass(frozen=True)
class Task:
    """One environment as a figure panel sees it.

    :param env_id: the registered Gymnasium id (its zoo-config key)
    :param label: short name used in plots and the report (the thesis's, e.g. ``cannon1``)
    :param family: ``"cannon"``, ``"dart"`` or ``"quadruped"`` (selects run counts and defaults)
    :param env_kwargs: extra ``gym.make`` keywords, as sorted ``(name, value)`` pairs (hashable)
    :param target: score that counts as "reached" for the trials-to-target statistic; ``None`` on the
        cannon, whose target is derived from the exact optimum (E[d^2] within twice the optimum)
    """

    env_id: str
    label: str
    family: str
    env_kwargs: tuple[tuple[str, Any], ...] = ()
    target: float | None = None

    @property
    def kwargs(self) -> dict[str, Any]:
        return dict(self.env_kwargs)

    @property
    def is_cannon(self) -> bool:
        return self.family == "cannon"


@dataclass(frozen=True)
class Protocol:
    """The hill-climbing protocol of a panel.

    :param n_trials: policy trials per hill-climbing step (the thesis's n)
    :param n_updates: hill-climbing steps per run
    :param resample: ``"trial"`` (one decision per trial) or ``"step"`` (a new action every env step)
    """

    n_trials: int
    n_updates: int
    resample: str = "trial"


@dataclass(frozen=True)
class Cell:
    """One learning curve: an estimator on a task under a protocol (the unit whose runs are stored)."""

    task: Task
    protocol: Protocol
    estimator: str


@dataclass(frozen=True)
class Panel:
    """One sub-plot: a task, its protocol and the estimators it compares (plot order)."""

    task: Task
    protocol: Protocol
    estimators: tuple[str, ...]
    title: str = ""  # the panel's title when the task's label is not enough (figure 5.3's noise levels)

    @property
    def heading(self) -> str:
        return self.title or self.task.label

    def cell(self, estimator: str) -> Cell:
        return Cell(self.task, self.protocol, estimator)

    @property
    def cells(self) -> tuple[Cell, ...]:
        return tuple(self.cell(e) for e in self.estimators)


@dataclass(frozen=True)
class Experiment:
    """One thesis figure.

    :param figure: the figure number as printed (``"4.3"``)
    :param caption: what the figure shows (own words)
    :param section: where the thesis describes it
    :param panels: the sub-plots, in the thesis's order
    """

    figure: str
    caption: str
    section: str
    panels: tuple[Panel, ...]

    @property
    def slug(self) -> str:
        return "fig" + self.figure.replace(".", "_")


@dataclass(frozen=True)
class Profile:
    """How much of the protocol to run.

    :param name: profile name on the command line
    :param runs: hill-climbing runs per cell, per task family
    :param gradient_batches: repeated batches per policy in the gradient-quality study, per family
    :param max_updates: cap on the hill-climbing steps (``None``: the thesis's protocol); only ``tiny`` uses it
    """

    name: str
    runs: dict[str, int]
    gradient_batches: dict[str, int]
    max_updates: int | None = None
    description: str = ""

    def protocol(self, protocol: Protocol) -> Protocol:
        if self.max_updates is None or protocol.n_updates <= self.max_updates:
            return protocol
        return Protocol(protocol.n_trials, self.max_updates, protocol.resample)


# --- tasks ----------------------------------------------------------------------------------------------------
# Targets for "trials to reach": dart -0.01 m^2 (10 cm RMS miss; the Dart2 noise floor is about -0.05, so
# -0.08 there), quadruped 1 m per 3-s trial (twice the default gait's 0.5 m).
CANNON0 = Task("Cannon0-v0", "cannon0", "cannon")
CANNON1 = Task("Cannon1-v0", "cannon1", "cannon")
DART = tuple(Task(f"Dart{v}-v0", f"dart{v}", "dart", target=-0.08 if v == 2 else -0.01) for v in range(3))
QUADRUPED = tuple(Task(f"Quadruped{v}-v0", f"quadruped{v}", "quadruped", target=1.0) for v in range(4))

#: figure 5.3's actuator-noise levels (multiples of Sigma_u); 1.0 is plain cannon1 and shares its cells
NOISE_LEVELS: tuple[float, ...] = (0.1, 0.5, 1.0, 2.0)


def cannon1_with_noise(scale: float) -> Task:
    """Cannon1 with ``scale`` times its actuator covariance (figure 5.3)."""
    if scale == 1.0:
        return CANNON1
    return Task("Cannon1-v0", f"cannon1, {scale:g} Sigma_u", "cannon", (("actuator_noise_scale", float(scale)),))


CANNON_PROTOCOL = Protocol(n_trials=5, n_updates=30)
DART_PROTOCOL = Protocol(n_trials=12, n_updates=30)
QUADRUPED_PROTOCOLS = {
    0: Protocol(n_trials=30, n_updates=20),
    1: Protocol(n_trials=20, n_updates=20, resample="step"),
    2: Protocol(n_trials=30, n_updates=20),
    3: Protocol(n_trials=20, n_updates=20, resample="step"),
}


def protocol_for(task: Task) -> Protocol:
    """The thesis's protocol for ``task``."""
    if task.family == "cannon":
        return CANNON_PROTOCOL
    if task.family == "dart":
        return DART_PROTOCOL
    return QUADRUPED_PROTOCOLS[int(task.env_id.removeprefix("Quadruped")[0])]


STANDARD = ("baseline", "rsm")
NATURAL = ("natural_baseline", "natural_rsm")
NATURAL_SENSOR_SET = ("baseline", "natural_baseline", "natural_rsm", "natural_sensor")
RSM_SENSOR_SET = ("baseline", "rsm", "rsm_sensor")


def _dart(variants: tuple[int, ...], estimators: tuple[str, ...]) -> tuple[Panel, ...]:
    return tuple(Panel(DART[v], DART_PROTOCOL, estimators) for v in variants)


def _quadruped(variants: tuple[int, ...], estimators: tuple[str, ...]) -> tuple[Panel, ...]:
    return tuple(Panel(QUADRUPED[v], QUADRUPED_PROTOCOLS[v], estimators) for v in variants)


EXPERIMENTS: dict[str, Experiment] = {
    e.figure: e
    for e in (
        Experiment(
            "4.3",
            "Baseline vs RSM gradient estimators on cannon0 and cannon1",
            "4.2.1",
            (Panel(CANNON0, CANNON_PROTOCOL, STANDARD), Panel(CANNON1, CANNON_PROTOCOL, STANDARD)),
        ),
        Experiment(
            "4.5",
            "Natural baseline vs natural RSM on cannon0 and cannon1",
            "4.2.2",
            (Panel(CANNON0, CANNON_PROTOCOL, NATURAL), Panel(CANNON1, CANNON_PROTOCOL, NATURAL)),
        ),
        Experiment("4.7", "Baseline vs RSM on dart0, dart1, dart2", "4.4", _dart((0, 1, 2), STANDARD)),
        Experiment("4.8", "Natural baseline vs natural RSM on dart0, dart1, dart2", "4.4", _dart((0, 1, 2), NATURAL)),
        Experiment(
            "4.9",
            "Baseline vs RSM on quadruped0-3 (time-variant forms on quadruped1/3)",
            "4.4",
            _quadruped((0, 1, 2, 3), STANDARD),
        ),
        Experiment("4.10", "Natural baseline vs natural RSM on quadruped0-3", "4.4", _quadruped((0, 1, 2, 3), NATURAL)),
        Experiment(
            "5.3",
            "Baseline, natural baseline, natural RSM and natural sensor on cannon1 with 0.1, 0.5, 1 and 2 Sigma_u",
            "5.2.3",
            tuple(
                Panel(cannon1_with_noise(s), CANNON_PROTOCOL, NATURAL_SENSOR_SET, f"cannon1, {s:g} Sigma_u")
                for s in NOISE_LEVELS
            ),
        ),
        Experiment(
            "5.6",
            "Baseline, natural baseline, natural RSM and natural sensor on dart1 and dart2",
            "5.5",
            _dart((1, 2), NATURAL_SENSOR_SET),
        ),
        Experiment("5.7", "Baseline, RSM and RSM with sensor data on dart1 and dart2", "5.5", _dart((1, 2), RSM_SENSOR_SET)),
        Experiment(
            "5.8",
            "(a) baseline, natural baseline, natural RSM, natural sensor on quadruped2; "
            "(b, c) baseline, RSM, RSM with sensor data on quadruped2 and quadruped3",
            "5.5",
            (*_quadruped((2,), NATURAL_SENSOR_SET), *_quadruped((2, 3), RSM_SENSOR_SET)),
        ),
    )
}


PROFILES: dict[str, Profile] = {
    p.name: p
    for p in (
        Profile(
            "tiny",
            runs={"cannon": 3, "dart": 2, "quadruped": 1},
            gradient_batches={"cannon": 6, "dart": 4, "quadruped": 3},
            max_updates=4,
            description="seconds: a smoke test of the whole pipeline (4 hill-climbing steps, a few runs)",
        ),
        Profile(
            "quick",
            runs={"cannon": 300, "dart": 30, "quadruped": 6},
            gradient_batches={"cannon": 400, "dart": 60, "quadruped": 24},
            description="the thesis's protocol with fewer runs (its cost: --list, from the runs already on disk)",
        ),
        Profile(
            "full",
            runs={"cannon": 1000, "dart": 500, "quadruped": 100},
            gradient_batches={"cannon": 2000, "dart": 200, "quadruped": 60},
            description="the thesis's run counts (1000 cannon, 500 dart, 100 quadruped runs per curve; its cost: "
            "--list, from the runs already on disk)",
        ),
    )
}


def experiments_for(figures: list[str] | None) -> tuple[Experiment, ...]:
    """The experiments of the given figure ids (all when ``None``), in registry order.

    :param figures: figure ids such as ``["4.3", "5.3"]``; ``"cannon"``, ``"dart"`` and ``"quadruped"`` select
        every figure on that task family
    """
    if not figures:
        return tuple(EXPERIMENTS.values())
    chosen: list[Experiment] = []
    for name in figures:
        name = name.removeprefix("fig").replace("_", ".")
        if name in EXPERIMENTS:
            matches = [EXPERIMENTS[name]]
        else:
            matches = [e for e in EXPERIMENTS.values() if any(p.task.family == name for p in e.panels)]
            if not matches:
                raise ValueError(f"unknown figure {name!r}; choose from {', '.join(EXPERIMENTS)}, cannon, dart, quadruped")
        chosen += [m for m in matches if m not in chosen]
    return tuple(e for e in EXPERIMENTS.values() if e in chosen)
