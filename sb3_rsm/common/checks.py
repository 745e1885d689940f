"""Checks that turn a user's silent mistake into a clear error or warning (kept apart from the algorithm code)."""

from __future__ import annotations

import warnings
from typing import Any

__all__ = ["check_loaded_estimator", "require_env", "warn_surplus_trials"]


def _offering_classes(base: type[Any], estimator: str) -> list[str]:
    """Names of ``base``'s subclasses (at any depth) whose own ``estimators`` contain ``estimator``."""
    names: list[str] = []
    stack: list[type[Any]] = list(base.__subclasses__())
    while stack:
        cls = stack.pop()
        stack.extend(cls.__subclasses__())
        if estimator in getattr(cls, "estimators", ()) and cls.__name__ not in names:
            names.append(cls.__name__)
    return sorted(names)


def check_loaded_estimator(cls: Any, base: type[Any], model: Any, path: Any) -> None:
    """Refuse a model file saved by another algorithm class (its estimator is not one ``cls`` offers).

    The estimator names of the classes are disjoint, so the saved estimator tells which class wrote the file.
    """
    estimator = getattr(model, "estimator", None)
    if estimator in cls.estimators:
        return
    saved_by = " or ".join(_offering_classes(base, str(estimator))) or "another class"
    raise ValueError(
        f"{cls.__name__}.load({str(path)!r}): the file was saved by {saved_by} (estimator {estimator!r}), which "
        f"{cls.__name__} does not offer (it offers {', '.join(cls.estimators)}); load it with {saved_by}.load"
    )


def require_env(model: Any) -> None:
    """``learn`` needs an environment: a model loaded without ``env=`` has none (SB3 would fail an assert)."""
    if model.env is None:
        name = type(model).__name__
        raise ValueError(
            f"{name}.learn: the model has no environment; give one to {name}.load(path, env=...) or call set_env(env)"
        )


def warn_surplus_trials(n_envs: int, n_trials: int, resample: str) -> None:
    """Each update runs trials on all ``n_envs`` side by side; the surplus of the last round is dropped but counted."""
    if n_trials % n_envs == 0:
        return
    per_update = -(-n_trials // n_envs) * n_envs
    steps = "" if resample == "trial" else " (and those of trials cut off by the update)"
    warnings.warn(
        f"n_envs={n_envs} does not divide n_trials={n_trials}: the sub-environments run trials side by side, so an "
        f"update of one-step trials runs {per_update} trials and uses {n_trials}; the surplus is dropped, but its "
        f"steps{steps} count against learn()'s total_timesteps. Choose n_trials a multiple of n_envs.",
        stacklevel=3,
    )
