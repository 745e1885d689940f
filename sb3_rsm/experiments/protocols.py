"""The experiments' protocols: how a figure's cells are configured beyond what ``zoo_configs/`` says.

``default`` is the experiments as they are: a cell's hyperparameters are its zoo entry's, under the step rule
``--step-rule`` picks. ``thesis`` reads the thesis's text where the zoo entries made a choice of their own:

* the step: "we estimate the gradient, take a step in that direction" (section 3.2), a plain step
  theta += lr g; its entries are the plain profile's (``zoo_configs/plain/``, rates tuned per estimator and task);
* the priors: "Leave one out cross-validation can be used to determine the appropriate prior" (section 4.3.1),
  so every prior strength an estimator's algorithm takes is ``"loo"``: Lambda_rho (``ridge``) of Algorithms
  4.1-4.4, and Lambda, lambda, lambda_S (``ridge``, ``sensor_ridge``, ``sensor_penalty``) of Algorithms 5.1 and
  5.2, on Cannon1 too. The baselines' per-decision constants take no prior (``ridge="loo"`` spares them, so it
  would choose nothing), and an entry's prior strengths that the cell's estimator does not read (a class's entry
  serves all its estimators) are left out, so a cell records only the priors it uses;
* Dart2's sensor: "the sensor data for dart2 was the release time" (section 5.5): one feature, the
  standardised release offset (``gym.make("Dart2-v0", release_degree=1)``) instead of its three powers. Only
  the sensor estimators read it; the rest of Dart2's cells get the same keyword, so that the gradient-quality
  study of the task (which builds the environment once for all its estimators) measures what the curves run;
* the noise levels: a table of ``gym.make`` keywords per task (:attr:`ExperimentProtocol.noise`), today's
  levels written out, so that a level the thesis implies can be set in one place (``docs/deviations.md``,
  Noise levels). A task's own keywords (figure 5.3's ``actuator_noise_scale``) take precedence.

Each protocol's cells are stored under their own ids (the thesis protocol's say ``thesis``), and the
pipeline writes its figures and report with the protocol's suffix (``report_thesis.md``, ``figN_M_thesis.png``).
"""

from __future__ import annotations

import json
from dataclasses import dataclass, field, replace
from types import MappingProxyType
from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:
    from collections.abc import Mapping

    from sb3_rsm.experiments.registry import Cell

__all__ = [
    "DEFAULT_PROTOCOL",
    "PRIOR_OPTIONS",
    "PROTOCOLS",
    "PROTOCOL_CHOICES",
    "ExperimentProtocol",
    "ResolvedConfig",
    "protocol_named",
]

LOO = "loo"
#: the estimators' prior strengths: Lambda_rho / Lambda (``ridge``), lambda (``sensor_ridge``), lambda_S (``sensor_penalty``)
PRIOR_OPTIONS: tuple[str, ...] = ("ridge", "sensor_ridge", "sensor_penalty")


@dataclass(frozen=True)
class ResolvedConfig:
    """The constructor keywords of one cell and where they came from (what a protocol transforms; built by
    :func:`sb3_rsm.experiments.configs.resolve`).

    :param algo: the :data:`sb3_rsm.ALGOS` key
    :param kwargs: JSON-able keywords (``learning_rate`` may be ``"lin_X"``), without the protocol's
    :param env_kwargs: ``gym.make`` keywords (the config's, overridden by the task's)
    :param source: the file and key used
    :param notes: what was dropped (shown in the report)
    """

    algo: str
    kwargs: dict[str, Any]
    env_kwargs: dict[str, Any]
    source: str
    notes: tuple[str, ...] = field(default_factory=tuple)

    @property
    def is_default(self) -> bool:
        """Whether anything of the entry was left out (the report flags the cell)."""
        return bool(self.notes)

    def canonical(self) -> str:
        """A stable JSON text of everything that changes results (for the cell's id)."""
        return json.dumps({"algo": self.algo, "kwargs": self.kwargs, "env_kwargs": self.env_kwargs}, sort_keys=True)


def _frozen(table: dict[str, dict[str, Any]]) -> Mapping[str, Mapping[str, Any]]:
    return MappingProxyType({key: MappingProxyType(dict(value)) for key, value in table.items()})


@dataclass(frozen=True, eq=False)
class ExperimentProtocol:
    """What a protocol sets in every cell, on top of the zoo entry.

    :param name: the ``--protocol`` value
    :param description: one line for ``--list`` and the report
    :param step_rule: the step rule every cell takes (its config folder, ``configs.STEP_RULES``); ``None``: the
        one ``--step-rule`` chooses
    :param loo_priors: estimator -> the prior options set to ``"loo"``; with ``loo_priors`` given, the other prior
        options (:data:`PRIOR_OPTIONS`) of an entry are dropped (no prior)
    :param noise: env id -> ``gym.make`` keywords of every cell on that task (the noise levels)
    :param sensors: env id -> ``gym.make`` keywords of every cell on that task (the sensor encoding)
    """

    name: str
    description: str
    step_rule: str | None = None
    loo_priors: Mapping[str, tuple[str, ...]] = field(default_factory=lambda: MappingProxyType({}))
    noise: Mapping[str, Mapping[str, Any]] = field(default_factory=lambda: _frozen({}))
    sensors: Mapping[str, Mapping[str, Any]] = field(default_factory=lambda: _frozen({}))

    @property
    def is_default(self) -> bool:
        return self.name == DEFAULT_PROTOCOL

    def env_kwargs(self, env_id: str) -> dict[str, Any]:
        """The keywords this protocol adds to ``env_id``'s ``gym.make`` (noise, then sensors)."""
        return {**self.noise.get(env_id, {}), **self.sensors.get(env_id, {})}

    def apply(self, config: ResolvedConfig, cell: Cell) -> ResolvedConfig:
        """``config`` (a zoo entry resolved for ``cell``) with this protocol's settings; the default returns it as is.

        Order of the environment's keywords: the entry's, then the protocol's, then the task's own (figure 5.3's
        noise levels), so a panel's level is never overridden.
        """
        if self.is_default:
            return config
        kwargs = dict(config.kwargs)
        if self.loo_priors:
            kwargs = {k: v for k, v in kwargs.items() if k not in PRIOR_OPTIONS}
        for option in self.loo_priors.get(cell.estimator, ()):
            kwargs[option] = LOO
        env_kwargs = {**config.env_kwargs, **self.env_kwargs(cell.task.env_id), **cell.task.kwargs}
        return replace(config, kwargs=kwargs, env_kwargs=env_kwargs, source=f"{config.source} + {self.name} protocol")


DEFAULT_PROTOCOL = "default"

PROTOCOLS: dict[str, ExperimentProtocol] = {
    p.name: p
    for p in (
        ExperimentProtocol(DEFAULT_PROTOCOL, "the zoo entries as they are, under the --step-rule chosen"),
        ExperimentProtocol(
            "thesis",
            "the thesis's text: plain steps (zoo_configs/plain/), every prior by leave-one-out, Dart2's release time "
            "as its one sensor",
            step_rule="sgd",
            loo_priors=MappingProxyType(
                {
                    "rsm": ("ridge",),
                    "natural_rsm": ("ridge",),
                    "rsm_sensor": PRIOR_OPTIONS,
                    "natural_sensor": PRIOR_OPTIONS,
                }
            ),
            # today's levels (the environments' defaults), written out: docs/deviations.md, Noise levels
            noise=_frozen(
                {
                    "Cannon1-v0": {"actuator_noise_scale": 1.0},
                    "Dart1-v0": {"actuator_noise_scale": 1.0},
                    "Dart2-v0": {"actuator_noise_scale": 1.0},
                    # kept by the in-batch sweeps (docs/results/noise_sweep_quadruped2*.md, ..._quadruped3.md): no
                    # level makes quadruped2's statements hold, and 1 is one of the levels where quadruped3's do
                    "Quadruped2-v0": {"noise_scale": 1.0},
                    "Quadruped3-v0": {"noise_scale": 1.0},
                }
            ),
            sensors=_frozen({"Dart2-v0": {"release_degree": 1}}),
        ),
    )
}

#: ``--protocol``
PROTOCOL_CHOICES: tuple[str, ...] = tuple(PROTOCOLS)


def protocol_named(name: str | ExperimentProtocol | None) -> ExperimentProtocol:
    """The protocol called ``name`` (``None``: the default)."""
    if isinstance(name, ExperimentProtocol):
        return name
    if name is None:
        return PROTOCOLS[DEFAULT_PROTOCOL]
    if name not in PROTOCOLS:
        raise ValueError(f"protocol must be one of {PROTOCOL_CHOICES}, got {name!r}")
    return PROTOCOLS[name]
