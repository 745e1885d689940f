"""The dart thrower of Lawrence (2009), section 3.2: ``Dart0-v0``, ``Dart1-v0``, ``Dart2-v0``.

See :mod:`envs.dart.dart_env` for the task, its noise model, sensors and calibration.
"""

from envs.dart.dart_env import (
    DEFAULT_KNOTS,
    EXPLORATION_STD,
    GOOD_KNOTS,
    DartEnv,
    fit_dart_dynamics,
)

__all__ = ["DEFAULT_KNOTS", "EXPLORATION_STD", "GOOD_KNOTS", "DartEnv", "fit_dart_dynamics"]
