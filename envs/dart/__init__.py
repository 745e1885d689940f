"""The dart thrower of Lawrence (2009), section 3.2: ``Dart0-v0``, ``Dart1-v0``, ``Dart2-v0``.

See :mod:`envs.dart.dart_env` for the task, its noise model, sensors and calibration, and :mod:`envs.dart.arm` for
the arm's model and the dynamics regression its sensors use.
"""

from envs.dart.arm import DEFAULT_KNOTS, fit_dart_dynamics
from envs.dart.dart_env import EXPLORATION_STD, GOOD_KNOTS, DartEnv

__all__ = ["DEFAULT_KNOTS", "EXPLORATION_STD", "GOOD_KNOTS", "DartEnv", "fit_dart_dynamics"]
