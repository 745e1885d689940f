"""Constructor argument checks shared by the MuJoCo tasks: a wrong value is a ValueError naming the argument."""

from __future__ import annotations

from typing import Any

import numpy as np

__all__ = ["check_count", "check_nonnegative", "check_variant"]


def check_variant(variant: Any, allowed: tuple[int, ...]) -> int:
    """An integer variant in ``allowed`` (a bool is refused: ``True`` would pass as 1)."""
    if isinstance(variant, bool) or not isinstance(variant, int | np.integer) or int(variant) not in allowed:
        raise ValueError(f"variant must be one of {', '.join(map(str, allowed))}, got {variant!r}")
    return int(variant)


def check_nonnegative(name: str, value: Any) -> float:
    """A finite number >= 0 (a noise standard deviation or scale)."""
    try:
        number = float(value)
    except (TypeError, ValueError):
        raise ValueError(f"{name} must be a finite number >= 0, got {value!r}") from None
    if isinstance(value, bool) or not np.isfinite(number) or number < 0:
        raise ValueError(f"{name} must be a finite number >= 0, got {value!r}")
    return number


def check_count(name: str, value: Any, minimum: int = 1) -> int:
    """An integer >= ``minimum`` (a number of basis functions, say)."""
    if isinstance(value, bool) or not isinstance(value, int | np.integer) or value < minimum:
        raise ValueError(f"{name} must be an integer >= {minimum}, got {value!r}")
    return int(value)
