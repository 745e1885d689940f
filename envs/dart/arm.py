"""The dart thrower's arm (thesis section 3.2): its MuJoCo model, starting posture, knots and actuator noise, and
the eq. 5.7 dynamics regression that the velocity-prediction-error sensors predict with.

:mod:`envs.dart.dart_env` builds the task on these; :func:`fit_dart_dynamics` needs only the arm, so it lives here
rather than beside the environment that uses it.
"""

import functools
from pathlib import Path

import mujoco
import numpy as np

from envs._mujoco.dynamics import RegressionDynamics
from envs._mujoco.ou_noise import OUParams, sample_ou
from envs._mujoco.pd_control import NoisyPDActuation
from envs._mujoco.rollout import BatchRollout
from envs.dart.path import SplinePath

__all__ = [
    "ADDITIVE_NOISE",
    "ASSET_PATH",
    "COCKED_POSTURE",
    "DEFAULT_KNOTS",
    "JOINTS",
    "KNOT_TIMES",
    "MULTIPLICATIVE_NOISE",
    "NOMINAL_RELEASE_TIME",
    "N_KNOTS",
    "RELEASE_CLIP",
    "RELEASE_TIME_STD",
    "fit_dart_dynamics",
]

ASSET_PATH = Path(__file__).with_name("assets") / "dart_arm.xml"
JOINTS = ("shoulder", "elbow", "wrist")

NOMINAL_RELEASE_TIME = 0.2
"""Nominal release time (s); the last knot is placed there."""
N_KNOTS = 3
KNOT_TIMES = NOMINAL_RELEASE_TIME * np.arange(1, N_KNOTS + 1) / N_KNOTS
COCKED_POSTURE = np.array([0.35, 2.0, 0.7])
"""Fixed starting posture (shoulder, elbow, wrist; rad), at rest."""
DEFAULT_KNOTS = np.array([0.32, 0.42, 0.44, 1.80, 1.77, 1.12, 0.58, 0.27, -0.23])
"""The default initial policy (knots joint-major: shoulder 1..3, elbow 1..3, wrist 1..3)."""
MULTIPLICATIVE_NOISE = OUParams(rate=10.0, stationary_std=0.2)
"""zeta of eq. 3.5 (dimensionless), per joint, Dart1 and Dart2."""
ADDITIVE_NOISE = OUParams(rate=10.0, stationary_std=np.array([4.0, 2.0, 0.4]))
"""xi of eq. 3.5 (N m), per joint, Dart1 and Dart2."""
RELEASE_TIME_STD = 0.01
"""Standard deviation of the release time in Dart2 (s), thesis section 3.2; truncated at 4 standard deviations."""
RELEASE_CLIP = 4.0
"""The release time is truncated at this many standard deviations."""


@functools.lru_cache(maxsize=1)
def fit_dart_dynamics(n_policies: int = 48, policy_std: float = 0.15, seed: int = 0) -> RegressionDynamics:
    """The eq. 5.7 regression for the arm, fitted once per process (deterministic, a fraction of a second).

    The pre-processing phase samples the states policies visit: noisy trials (Dart1 noise) of policies drawn
    around the default policy with ``policy_std`` per knot, every step up to the latest release, and fits the
    regression to MuJoCo's exact terms there.
    """
    model = mujoco.MjModel.from_xml_path(str(ASSET_PATH))
    rng = np.random.default_rng(seed)
    dt = model.opt.timestep
    n_steps = int(np.ceil((NOMINAL_RELEASE_TIME + RELEASE_CLIP * RELEASE_TIME_STD) / dt - 1e-9))
    path = SplinePath(COCKED_POSTURE, KNOT_TIMES, dt * np.arange(n_steps))
    pd = NoisyPDActuation(model, JOINTS)
    runner = BatchRollout(model)
    data = mujoco.MjData(model)
    data.qpos[:] = COCKED_POSTURE
    initial = runner.layout.state_of(model, data)
    actions = DEFAULT_KNOTS + policy_std * rng.standard_normal((n_policies, len(DEFAULT_KNOTS)))
    controls = np.stack(
        [
            pd.controls(
                path.desired(a),
                sample_ou(rng, MULTIPLICATIVE_NOISE, n_steps, 3, dt),
                sample_ou(rng, ADDITIVE_NOISE, n_steps, 3, dt),
            )
            for a in actions
        ]
    )
    states, _ = runner.run(np.tile(initial, (n_policies, 1)), controls)
    runner.close()
    # every 4th step: neighbouring states add little
    q = states[:, ::4, runner.layout.qpos].reshape(-1, 3)
    v = states[:, ::4, runner.layout.qvel].reshape(-1, 3)
    keep = np.isfinite(q).all(axis=1) & np.isfinite(v).all(axis=1)
    return RegressionDynamics.fit(model, JOINTS, q[keep], v[keep])
