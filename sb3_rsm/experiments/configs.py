"""Hyperparameters of a cell: the zoo config of the algorithm that offers the estimator, or a default.

The step sizes and exploration of every (algorithm, task) pair live in ``zoo_configs/<algo>.yml`` (the
rl-zoo3 format, keyed by env id). :func:`resolve` picks the :data:`sb3_rsm.ALGOS` class whose
``estimators`` contain the cell's estimator, reads its entry for the task, and overrides what the
figure's protocol fixes: ``estimator``, ``n_trials``, ``n_timesteps`` (trials x steps x env steps per
trial), ``resample`` and the policy (``ConstantPolicy``: the action is the trial's open-loop plan).

Where an entry (or one of the keys the experiments need: ``learning_rate``, ``exploration_std``,
``policy_kwargs.initial_mean``) is missing, :func:`default_hyperparameters` fills it in and the report flags it. The
defaults are the package's own settings: the cannon's Sigma_e of section 3.1.1 and the initial policy
(35 deg, 90 m/s) of the quickstart; the dart's and quadruped's recommended exploration
(``EXPLORATION_STD``) and default initial plans. The natural sensor estimator needs n >= d + 1 + d_s
trials without priors (dart: 19-20 > 12, quadruped2: 33 > 30), so its default carries small ridge
priors (1 % of the data's weight per coefficient).
"""

from __future__ import annotations

import inspect
import json
import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from sb3_rsm import ALGOS
from sb3_rsm.experiments.registry import Cell
from sb3_rsm.zoo import CONFIG_DIR, learning_rate_from_config, load_config  # CONFIG_DIR: zoo_configs/<algo>.yml

__all__ = ["CONFIG_DIR", "ResolvedConfig", "algo_for", "default_hyperparameters", "resolve"]


# rl-zoo3 keys that are not constructor arguments, or that the protocol fixes
_PROTOCOL_KEYS = {"n_timesteps", "policy", "estimator", "n_trials", "resample", "n_envs"}
_ZOO_ONLY_KEYS = {
    "normalize",
    "env_wrapper",
    "frame_stack",
    "callback",
    "vec_env_wrapper",
    "monitor_kwargs",
    "eval_env_kwargs",
    "normalize_kwargs",
    "env_kwargs",
}
_RUNNER_KEYS = {"verbose", "tensorboard_log", "seed", "device", "env", "_init_setup_model", "monitor_wrapper"}
_REQUIRED = ("learning_rate", "exploration_std")


def _family_defaults(family: str, env_id: str) -> dict[str, Any]:
    if family == "cannon":
        from envs.cannon import SIGMA_E

        variant = int(env_id[len("Cannon")])
        std = np.sqrt(np.diag(SIGMA_E[variant])).tolist()
        # Cannon0: steps of 0.25 exploration stds; Cannon1's exploration is 10x smaller: 8 stds, decaying
        return dict(learning_rate=0.25 if variant == 0 else "lin_8.0", exploration_std=std, initial_mean=[35.0, 90.0])
    if family == "dart":
        from envs.dart import DEFAULT_KNOTS, EXPLORATION_STD

        return dict(learning_rate="lin_2.0", exploration_std=EXPLORATION_STD, initial_mean=DEFAULT_KNOTS.tolist())
    if family == "quadruped":
        from envs.quadruped.env import EXPLORATION_STD
        from envs.quadruped.gait import default_action

        return dict(learning_rate="lin_3.0", exploration_std=EXPLORATION_STD, initial_mean=default_action().tolist())
    raise ValueError(f"unknown task family {family!r}")


def default_hyperparameters(cell: Cell) -> dict[str, Any]:
    """The fallback hyperparameters of ``cell`` (see the module docstring)."""
    base = _family_defaults(cell.task.family, cell.task.env_id)
    params: dict[str, Any] = {
        "learning_rate": base["learning_rate"],
        "exploration_std": base["exploration_std"],
        "step_rule": "normalized",
        "policy_kwargs": {"initial_mean": base["initial_mean"]},
    }
    if cell.estimator == "natural_sensor" and cell.task.family != "cannon":
        std = float(np.mean(base["exploration_std"]))
        params["ridge"] = 0.01 * cell.protocol.n_trials / std**2  # E|psi_k|^2 = 1 / std^2 per trial
        params["sensor_ridge"] = 0.01 * cell.protocol.n_trials
    return params


@dataclass(frozen=True)
class ResolvedConfig:
    """The constructor keywords of one cell and where they came from.

    :param algo: the :data:`sb3_rsm.ALGOS` key
    :param kwargs: JSON-able keywords (``learning_rate`` may be ``"lin_X"``), without the protocol's
    :param env_kwargs: ``gym.make`` keywords (the config's, overridden by the task's)
    :param source: the file and key used, or ``"default"``
    :param notes: what was filled in or dropped (shown in the report)
    """

    algo: str
    kwargs: dict[str, Any]
    env_kwargs: dict[str, Any]
    source: str
    notes: tuple[str, ...] = field(default_factory=tuple)

    @property
    def is_default(self) -> bool:
        return self.source == "default" or bool(self.notes)

    def canonical(self) -> str:
        """A stable JSON text of everything that changes results (for the cell's id)."""
        return json.dumps({"algo": self.algo, "kwargs": self.kwargs, "env_kwargs": self.env_kwargs}, sort_keys=True)


def algo_for(estimator: str) -> str:
    """The :data:`sb3_rsm.ALGOS` key of the class that offers ``estimator``."""
    for name, cls in ALGOS.items():
        if estimator in cls.estimators:
            return name
    raise ValueError(f"no algorithm in sb3_rsm.ALGOS offers estimator {estimator!r}")


def _zoo_entry(algo: str, env_id: str, config_dir: Path) -> tuple[dict[str, Any] | None, str]:
    path = config_dir / f"{algo}.yml"
    if not path.is_file():
        return None, f"no {path.name}"
    data = load_config(path)
    if env_id not in data:
        return None, f"no {env_id} entry in {path.name}"
    return dict(data[env_id] or {}), f"{config_dir.name}/{path.name}[{env_id}]"


def _jsonable(value: Any) -> Any:
    if isinstance(value, np.ndarray):
        return value.tolist()
    if isinstance(value, np.generic):
        return value.item()
    if isinstance(value, dict):
        return {str(k): _jsonable(v) for k, v in value.items()}
    if isinstance(value, list | tuple):
        return [_jsonable(v) for v in value]
    return value


def _evaluate(text: Any, what: str) -> Any:
    """rl-zoo3 writes ``policy_kwargs`` as Python text (``"dict(initial_mean=[35, 90])"``)."""
    if not isinstance(text, str):
        return text
    import envs  # lets a config name envs.dart.DEFAULT_KNOTS and the like

    try:
        return eval(text, {"__builtins__": {}, "dict": dict, "list": list, "np": np, "envs": envs, "math": math})
    except Exception as exc:  # a config error should name the key, not crash the sweep
        raise ValueError(f"{what}: cannot evaluate {text!r}: {exc}") from exc


def resolve(cell: Cell, config_dir: Path | None = None) -> ResolvedConfig:
    """The hyperparameters of ``cell`` (see the module docstring)."""
    config_dir = CONFIG_DIR if config_dir is None else config_dir
    algo = algo_for(cell.estimator)
    entry, source = _zoo_entry(algo, cell.task.env_id, config_dir)
    defaults = default_hyperparameters(cell)
    notes: list[str] = []
    if entry is None:
        notes.append(f"{source}: default hyperparameters used")
        kwargs = defaults
        env_kwargs: dict[str, Any] = {}
        source = "default"
    else:
        env_kwargs = dict(_evaluate(entry.pop("env_kwargs", None), "env_kwargs") or {})
        accepted = set(inspect.signature(ALGOS[algo].__init__).parameters) - _RUNNER_KEYS - _PROTOCOL_KEYS
        kwargs = {}
        for key, value in entry.items():
            if key in _PROTOCOL_KEYS:
                continue  # fixed by the figure's protocol
            if key in accepted:
                kwargs[key] = _evaluate(value, key) if key == "policy_kwargs" else value
            else:
                notes.append(f"ignored {key}={value!r}")
        for key in _REQUIRED:
            if key not in kwargs:
                kwargs[key] = defaults[key]
                notes.append(f"{key} missing: default {defaults[key]!r}")
        learning_rate_from_config(kwargs["learning_rate"])  # a bad value is a config error here, not in every run
        policy_kwargs = dict(kwargs.get("policy_kwargs") or {})
        if "initial_mean" not in policy_kwargs:
            policy_kwargs["initial_mean"] = defaults["policy_kwargs"]["initial_mean"]
            notes.append("initial_mean missing: default")
        kwargs["policy_kwargs"] = policy_kwargs
        # natural_sensor cannot run on fewer than d + 1 + d_s trials without a prior on either block
        if "ridge" in defaults and not (kwargs.get("ridge") or kwargs.get("sensor_ridge")):
            for key in ("ridge", "sensor_ridge"):
                kwargs[key] = defaults[key]
                notes.append(f"{key} missing: default {defaults[key]:.3g}")
    env_kwargs.update(cell.task.kwargs)
    return ResolvedConfig(algo, _jsonable(kwargs), _jsonable(env_kwargs), source, tuple(notes))
