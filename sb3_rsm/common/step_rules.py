"""How an estimated gradient becomes a step of the policy parameters.

Plain steps theta += lr * g are the thesis's hill-climbing. A step of fixed
length in exploration-std units (``"normalized"``) makes the step size
independent of the gradient's scale, which on the cannon leaves far less error
for the same number of updates; ``"adam"`` is offered for completeness.
"""

from __future__ import annotations

import numpy as np

__all__ = ["STEP_RULES", "ascent_direction", "limit_step"]

STEP_RULES = ("sgd", "normalized", "adam")


def ascent_direction(gradient: np.ndarray, std: np.ndarray, natural: bool, rule: str) -> np.ndarray:
    """The direction the optimizer follows (it multiplies by the learning rate).

    For ``"normalized"``, the gradient is expressed in the coordinates z = theta / std, where
    Gaussian exploration is isotropic: a plain gradient g becomes std * g and a natural gradient
    (Sigma_e g) becomes g / std. The step is a unit vector in z, i.e. ``lr`` exploration stds long.
    """
    if rule != "normalized":
        return gradient
    z_gradient = gradient / std if natural else gradient * std
    norm = float(np.linalg.norm(z_gradient))
    return std * z_gradient / norm if norm > 0 else np.zeros_like(gradient)


def limit_step(step: np.ndarray, std: np.ndarray, max_step: float | None) -> np.ndarray:
    """Trust region: shorten ``step`` to at most ``max_step`` exploration stds (None: no limit)."""
    if max_step is None:
        return step
    length = float(np.linalg.norm(step / std))
    return step * (max_step / length) if length > max_step else step
