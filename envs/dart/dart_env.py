"""The dart thrower of Lawrence (2009), section 3.2, simulated with MuJoCo: ``Dart0-v0``, ``Dart1-v0``, ``Dart2-v0``.

## Description

A planar three-link arm (upper arm, forearm, hand; hinges at shoulder, elbow and wrist) throws a dart at a board.
The segments are uniform rods of human-like size; the shoulder is fixed above the floor and the board's plane lies in
front of it. Nothing collides (the floor and the board are drawn only). The model is ``assets/dart_arm.xml``; the
simulator runs MuJoCo's semi-implicit Euler integrator at dt = 1 ms. Its dimensions, gains, noise levels and the
measurements behind them are in ``docs/environments.md`` (Dart thrower: calibration).

One episode is one policy trial and has a single ``step``: the action fixes the desired path of every joint, a
cubic spline from the fixed cocked posture through three knots at 1/15, 2/15 and 1/5 s (the nominal release),
see :mod:`envs.dart.path`. A PD controller with actuator noise tracks the path (eq. 3.5), the dart is released
from the hand tip at the release time, with the tip's position and velocity, and flies without drag to the
board's plane (closed form, :mod:`envs.dart.flight`). After the last knot the path continues straight with its
end velocity, which matters only for late releases in Dart2.

| id | environment noise | sensors (``info["sensors"]``, length) |
|---|---|---|
| ``Dart0-v0`` | none | none (0) |
| ``Dart1-v0`` | OU actuator noise (additive, multiplicative); noisy angle sensors | velocity prediction error on RBFs (9) |
| ``Dart2-v0`` | as Dart1, plus release-time noise (sigma = 0.01 s) | powers of the release-time offset (3) |

Exploration noise is the algorithm's business; the environment executes the action it is given.

## Action Space

``Box(low, high, (9,), float32)``: the knots in radians, joint-major (shoulder 1..3, elbow 1..3, wrist 1..3),
i.e. the thesis's ``a`` with the block-diagonal ``Phi_t`` (its printed form has a typo). Bounds are the joints'
ranges, shoulder [-1.5, 3.0], elbow [-0.1, 2.8], wrist [-1.4, 1.4]. Angles are relative to the parent segment,
zero is the arm stretched horizontally towards the board, positive lifts the segment. Any finite action is
executed (knots more than pi beyond a joint's range are clipped there, they saturate the torque anyway);
non-finite actions raise ``ValueError``.

## Observation Space

``Box(-inf, inf, (7,), float32)``: the thesis's 7-dimensional state, joint angles (rad), joint velocities
(rad/s) and time (s). ``reset`` returns the cocked posture at rest at t = 0; the terminal ``step`` returns the
state at the release.

## Rewards

The reward of the single step is the trial's score ``-min(d, MISS_CAP)^2`` (m^2), ``d`` the vertical distance
between where the dart crosses the board's plane and the bull's-eye, with ``MISS_CAP`` = 1 m: the thesis's
``-d^2`` (section 3.2) for every throw that lands within a metre, and -1 for the rest. A dart that never gets to
the board (released backwards, or landing on the floor first) and a diverged simulation also score
``-MISS_CAP^2 = -1``, the worst score, so scores lie in [-1, 0]. The cap is below the bull's-eye's height, so a
dart that just clears the floor at the board's plane already scores -1, like one that lands just short: the score
is continuous in the action and the release time, only bounded.

## Starting State

Deterministic: the cocked posture shoulder 0.35, elbow 2.0, wrist 0.7 rad (hand behind the head), at rest.

## Episode End

The episode terminates after its only step (the release). It is never truncated.

## Information

Every ``step``'s ``info`` holds ``"sensors"`` (1-D float64, length ``env.sensor_dim``), ``"score"``,
``"miss"`` (signed vertical miss in m, capped at +-1 m, -1 when the board is not reached), ``"outcome"`` (the
miss as a length-1 array, ``env.outcome_dim`` = 1: the score is always ``-outcome[0]**2``), ``"reached_board"``,
``"diverged"``, ``"release_time"``, ``"release_position"`` and ``"release_velocity"`` (world frame, m and m/s),
and in Dart1/Dart2 the raw streams ``"sensed_qpos"`` (noisy angles at every 1 ms sample from 0 to the release)
and ``"commanded_torque"`` (the noise-free PD torques at those samples), so other encodings can be computed.

## Sensors (thesis section 5.3)

``sensor_encoding`` picks the features (``info["sensors"]``); the raw streams stay in ``info`` whatever it is.

* ``"vpe"`` (Dart1's default): the velocity prediction error of eq. 5.6-5.8. The sensed angles are
  differentiated by a Savitzky-Golay filter (9 samples, quadratic), the next velocity is predicted from the sensed
  state and the commanded torque with the eq. 5.7 regression (:func:`envs.dart.arm.fit_dart_dynamics`, fitted once per process
  at first use from MuJoCo's exact ``M^-1``, ``M^-1 g``, ``M^-1 c`` at states of noisy trials around the default
  policy; ``dynamics="exact"`` swaps in MuJoCo's dynamics), and each joint's error curve is projected on
  ``n_rbf`` = 3 unit-peak Gaussians (centres 1/30, 1/10, 1/6 s, width 1/30 s), joint-major: 9 features. Only the
  samples up to the release enter (in Dart2 their number varies with the release time).
* ``"release"`` (Dart2's default, the thesis's Dart2 sensor, sections 5.3.2 and 5.5): ``r, r^2, r^3`` with
  ``r = (t_release - 0.2 s) / 0.01 s`` the standardised release offset (``release_degree`` = 3 powers). The
  agent does not control the release time, so the features are independent of the action by construction; the
  miss is far from linear in the release time (an early release throws low and short), and the powers capture
  that. ``release_degree=1`` leaves the release time alone as the one feature (the thesis's wording; the
  experiments' thesis protocol uses it).
* ``"release+vpe"`` (Dart2 only): the offset ``t_release - 0.2`` (s) and then the 9 velocity errors (10
  features).

How much of the score and the miss each encoding explains, and its correlation with the exploration:
``docs/environments.md`` (the dart's sensor encodings; ``python -m envs.dart.calibration`` prints the table).

## Vectorised use

:class:`envs._mujoco.BatchedRolloutVecEnv` runs the trials of all its sub-environments in batched
``mujoco.rollout`` calls and vectorises the planning and sensor encoding over the batch, with results
bit-identical to ``DummyVecEnv`` (``benchmarks/trials.py`` measures it). Every trial is simulated to the latest
possible release (0.2 s; 0.24 s in Dart2) so that all trials of a variant have the same length.

## Arguments

``gymnasium.make("Dart1-v0", render_mode="rgb_array", n_rbf=3, dynamics="regression",
sensor_noise_std=0.002, actuator_noise_scale=1.0, width=480, height=360)``; ``variant`` is set by the id.
``render()`` draws the arm's current posture offscreen (``MUJOCO_GL=egl`` or ``osmesa``);
``scripts/film_dart.py`` films a whole throw.

## Version History

* v0: initial version (MuJoCo port of the thesis's SD/Fast model).
"""

from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any, Self

import mujoco
import numpy as np
from gymnasium import spaces
from gymnasium.utils import EzPickle

from envs._checks import check_count, check_nonnegative, check_variant
from envs._mujoco.dynamics import ExactDynamics, JointDynamics
from envs._mujoco.ou_noise import OUParams, ou_from_normals
from envs._mujoco.pd_control import NoisyPDActuation
from envs._mujoco.segment_env import SegmentMujocoEnv, SegmentPlan
from envs._mujoco.sensors import GaussianRBFs, SavitzkyGolayDifferentiator, VelocityErrorEncoder
from envs.dart.arm import (
    ADDITIVE_NOISE,
    ASSET_PATH,
    COCKED_POSTURE,
    JOINTS,
    KNOT_TIMES,
    MULTIPLICATIVE_NOISE,
    N_KNOTS,
    NOMINAL_RELEASE_TIME,
    RELEASE_CLIP,
    RELEASE_TIME_STD,
    fit_dart_dynamics,
)
from envs.dart.flight import Flight, fly_to_board
from envs.dart.path import SplinePath

__all__ = [
    "BOARD_CENTRE_HEIGHT",
    "BOARD_DISTANCE",
    "DEFAULT_ENCODINGS",
    "ENCODINGS",
    "EXPLORATION_STD",
    "GOOD_KNOTS",
    "MISS_CAP",
    "SENSOR_NOISE_STD",
    "DartEnv",
    "release_features",
]

BOARD_DISTANCE = 2.37
"""Horizontal distance from the shoulder to the board's plane (m)."""
BOARD_CENTRE_HEIGHT = 1.73
"""Height of the bull's-eye above the floor (m)."""
MISS_CAP = 1.0
"""Misses are capped at this distance (m); a throw that never reaches the board (or diverges) scores -MISS_CAP^2.

Below the bull's-eye's height (1.73 m), so a dart that lands on the floor just short of the board scores what one
just above the floor at the board's plane scores: the score is continuous in the action and the release time."""

GOOD_KNOTS = np.array([0.335693, 0.389715, 0.39691, 1.827189, 1.69863, 1.118296, 0.589296, 0.241712, -0.237999])
"""A noise-free policy that hits the bull's-eye (found by :func:`scipy.optimize.brentq` from the default)."""

SENSOR_NOISE_STD = 0.002
"""Standard deviation of the sensed joint angles (rad), independent per sample and joint (Dart1, Dart2)."""
EXPLORATION_STD = 0.01
"""Recommended per-knot exploration standard deviation (rad) for the algorithms' configs."""

ENCODINGS: tuple[str, ...] = ("vpe", "release", "release+vpe")
"""Sensor encodings (``sensor_encoding``): see the module docstring's Sensors section."""
DEFAULT_ENCODINGS = {0: "none", 1: "vpe", 2: "release"}
"""The default encoding of each variant (Dart0 senses nothing)."""

_QVEL_LIMIT = 500.0  # rad/s; far beyond any throw, so only unstable physics reaches it
_SG_WINDOW = 9


def release_features(release_time: float, degree: int = 3) -> np.ndarray:
    """Powers ``r, r^2, .., r^degree`` of the standardised release offset ``r = (t - 0.2 s) / RELEASE_TIME_STD``.

    Independent of the action (the agent does not control the release time), and a polynomial in it captures the
    miss's non-linear dependence on it (thesis sections 5.3.2 and 5.5).
    """
    r = (release_time - NOMINAL_RELEASE_TIME) / RELEASE_TIME_STD
    return r ** np.arange(1, degree + 1, dtype=np.float64)


@dataclass(frozen=True)
class ThrowPlan(SegmentPlan):
    """Planned throws of a batch (batch axis first), from :meth:`DartEnv.plan` to :meth:`DartEnv.read_out`.

    :param release_time: ``(B,)`` release times (s).
    :param q_des: ``(B, n_max + 1, 3)`` desired joint angles at the samples (rad).
    :param sensor_noise: ``(B, n_max + 1, 3)`` noise of the sensed angles (rad); ``None`` in Dart0.
    """

    release_time: np.ndarray
    q_des: np.ndarray
    sensor_noise: np.ndarray | None


class DartEnv(SegmentMujocoEnv, EzPickle):
    """See the module docstring.

    :param variant: 0, 1 or 2 (``Dart0-v0`` .. ``Dart2-v0``).
    :param render_mode: ``None`` or ``"rgb_array"``.
    :param n_rbf: Gaussian RBFs per joint for the velocity-prediction-error encoding (Dart1, Dart2).
    :param dynamics: ``"regression"`` (eq. 5.7, the thesis's model) or ``"exact"`` (MuJoCo's) for eq. 5.8.
    :param sensor_noise_std: standard deviation of the sensed joint angles (rad).
    :param actuator_noise_scale: factor on the stationary standard deviations of zeta and xi (Dart1, Dart2).
    :param width: rendered image width.
    :param height: rendered image height.
    :param sensor_encoding: ``"vpe"``, ``"release"`` or ``"release+vpe"`` (Dart2 only for the last two); ``None``
        picks the variant's default, ``"vpe"`` for Dart1 and ``"release"`` for Dart2.
    :param release_degree: number of powers of the release offset in the ``"release"`` encoding; 1 gives the release
        time alone as the one sensor, ``r = (t_release - 0.2 s) / 0.01 s`` (the thesis's words for Dart2's sensor,
        section 5.5: "the sensor data for dart2 was the release time"; ``gym.make("Dart2-v0", release_degree=1)``).
    """

    metadata = {"render_modes": ["rgb_array"], "render_fps": 30}

    def __init__(
        self,
        variant: int = 0,
        render_mode: str | None = None,
        n_rbf: int = 3,
        dynamics: str = "regression",
        sensor_noise_std: float = SENSOR_NOISE_STD,
        actuator_noise_scale: float = 1.0,
        width: int = 480,
        height: int = 360,
        sensor_encoding: str | None = None,
        release_degree: int = 3,
    ) -> None:
        EzPickle.__init__(
            self,
            variant,
            render_mode,
            n_rbf,
            dynamics,
            sensor_noise_std,
            actuator_noise_scale,
            width,
            height,
            sensor_encoding,
            release_degree,
        )
        variant = check_variant(variant, (0, 1, 2))
        n_rbf = check_count("n_rbf", n_rbf)
        sensor_noise_std = check_nonnegative("sensor_noise_std", sensor_noise_std)
        actuator_noise_scale = check_nonnegative("actuator_noise_scale", actuator_noise_scale)
        if dynamics not in ("regression", "exact"):
            raise ValueError(f"dynamics must be 'regression' or 'exact', got {dynamics!r}")
        if sensor_encoding is None:
            sensor_encoding = DEFAULT_ENCODINGS[variant]
        if sensor_encoding not in (*ENCODINGS, "none"):
            raise ValueError(f"sensor_encoding must be one of {ENCODINGS}, got {sensor_encoding!r}")
        if variant == 1 and "release" in sensor_encoding:
            raise ValueError(f"only Dart2 has a noisy release time to sense, got {sensor_encoding!r} for Dart{variant}")
        if int(release_degree) < 1:
            raise ValueError(f"release_degree must be positive, got {release_degree!r}")
        model = mujoco.MjModel.from_xml_path(str(ASSET_PATH))
        super().__init__(model, render_mode=render_mode, width=width, height=height, camera="side")
        self.variant = int(variant)
        self.pd = NoisyPDActuation(model, JOINTS)
        self.dt = float(model.opt.timestep)
        self.gravity = float(-model.opt.gravity[2])
        self._tip = model.site("tip").id
        self._jac = np.empty((3, model.nv))
        self._shoulder = model.body("upper_arm").pos.copy()
        self.board_x = float(self._shoulder[0] + BOARD_DISTANCE)

        max_release = NOMINAL_RELEASE_TIME + (RELEASE_CLIP * RELEASE_TIME_STD if variant == 2 else 0.0)
        self.n_max = int(np.ceil(max_release / self.dt - 1e-9))
        self.sample_times = self.dt * np.arange(self.n_max + 1)
        self.path = SplinePath(COCKED_POSTURE, KNOT_TIMES, self.sample_times)

        self.noisy = variant >= 1
        self.sensor_noise_std = float(sensor_noise_std)
        scale = float(actuator_noise_scale)
        self.multiplicative_noise = MULTIPLICATIVE_NOISE._replace(stationary_std=scale * MULTIPLICATIVE_NOISE.stationary_std)
        self.additive_noise = ADDITIVE_NOISE._replace(stationary_std=scale * ADDITIVE_NOISE.stationary_std)
        self.sensor_encoding = sensor_encoding if self.noisy else "none"  # Dart0 senses nothing
        self.release_degree = int(release_degree)
        self.encoder: VelocityErrorEncoder | None = None
        if "vpe" in self.sensor_encoding:
            dyn: JointDynamics = fit_dart_dynamics() if dynamics == "regression" else ExactDynamics(model, JOINTS)
            rbfs = GaussianRBFs.evenly_spaced(NOMINAL_RELEASE_TIME, n_rbf)
            self.encoder = VelocityErrorEncoder(dyn, rbfs, SavitzkyGolayDifferentiator(self.dt, _SG_WINDOW))
        n_release = {"release": self.release_degree, "release+vpe": 1}.get(self.sensor_encoding, 0)
        self.sensor_dim: int = n_release + (self.encoder.dim if self.encoder is not None else 0)
        """Length of ``info["sensors"]``."""
        self.outcome_dim: int = 1
        """Length of ``info["outcome"]``: the signed miss, whose negated square is the score."""

        ranges = model.jnt_range[[model.joint(j).id for j in JOINTS]]
        self._knot_low = np.repeat(ranges[:, 0] - np.pi, N_KNOTS)
        self._knot_high = np.repeat(ranges[:, 1] + np.pi, N_KNOTS)
        self.action_space = spaces.Box(
            low=np.repeat(ranges[:, 0], N_KNOTS).astype(np.float32),
            high=np.repeat(ranges[:, 1], N_KNOTS).astype(np.float32),
            dtype=np.float32,
        )
        self.observation_space = spaces.Box(-np.inf, np.inf, shape=(7,), dtype=np.float32)

        mujoco.mj_resetData(model, self.data)
        self.data.qpos[:] = COCKED_POSTURE
        self._initial_state = self.layout.state_of(model, self.data)
        self._rbf_basis = None if self.encoder is None else self.encoder.rbfs.basis(self.sample_times)
        # environments with equal configurations are vectorised together
        self.batch_key = (variant, n_rbf, dynamics, self.sensor_noise_std, scale, self.sensor_encoding, self.release_degree)
        self.last_trial: dict[str, Any] | None = None

    # -------------------------------------------------------------------------------------------- gym interface
    def reset(self, *, seed: int | None = None, options: dict[str, Any] | None = None) -> tuple[np.ndarray, dict]:
        """Start a trial in the cocked posture; ``seed`` seeds the actuator, sensor and release-time noise."""
        super().reset(seed=seed, options=options)
        self.data.qpos[:] = COCKED_POSTURE
        self.data.qvel[:] = 0.0
        self.data.mocap_pos[:] = self.model.body("dart").pos
        return self._observation(COCKED_POSTURE, np.zeros(3), 0.0), {}

    @classmethod
    def plan(cls, envs: Sequence[Self], actions: Sequence[np.ndarray]) -> ThrowPlan:
        """The throws of environments of one configuration: desired paths, noise, release times and controls.

        Every environment draws from its own generator, in the order: multiplicative-noise normals, additive-noise
        normals, sensor noise, release-time offset. The arithmetic is elementwise over the batch.
        """
        env0 = envs[0]
        n_batch, n_steps, dt = len(envs), env0.n_max, env0.dt
        release = np.full(n_batch, NOMINAL_RELEASE_TIME)
        zeta = xi = sensor_noise = None
        if env0.noisy:
            w = np.empty((n_batch, n_steps, 6))  # normals of zeta (first 3 columns) and xi
            sensor_noise = np.empty((n_batch, n_steps + 1, 3))
            for b, env in enumerate(envs):
                rng = env.np_random
                w[b, :, :3] = rng.standard_normal((n_steps, 3))
                w[b, :, 3:] = rng.standard_normal((n_steps, 3))
                sensor_noise[b] = rng.standard_normal((n_steps + 1, 3))
                if env.variant == 2:
                    offset = min(max(rng.standard_normal(), -RELEASE_CLIP), RELEASE_CLIP)
                    release[b] += RELEASE_TIME_STD * offset
            mult, add = env0.multiplicative_noise, env0.additive_noise
            if mult.rate == add.rate:  # one filter pass for both; each path is filtered on its own anyway
                unit = ou_from_normals(w, OUParams(mult.rate, 1.0), dt)
                zeta, xi = mult.mean + mult.stationary_std * unit[..., :3], add.mean + add.stationary_std * unit[..., 3:]
            else:
                zeta = ou_from_normals(w[..., :3].copy(), mult, dt)
                xi = ou_from_normals(w[..., 3:].copy(), add, dt)
            # a gain factor 1 + zeta below zero (a 5-sigma event) would make the controller push the wrong way
            np.maximum(zeta, -1.0, out=zeta)
            sensor_noise *= env0.sensor_noise_std
        # Knots more than pi outside a joint's range saturate its torque anyway; clipping them keeps the
        # controls of absurd actions finite (MuJoCo rejects huge controls).
        knots = np.clip(np.stack(actions), env0._knot_low, env0._knot_high).reshape(n_batch, 3, N_KNOTS)
        basis = env0.path.basis  # q_des = phi_0 q_0 + Phi_t a, written out elementwise
        q_des = np.empty((n_batch, n_steps + 1, 3))
        q_des[:] = basis[None, :, 0, None] * COCKED_POSTURE
        for k in range(N_KNOTS):
            q_des += basis[None, :, 1 + k, None] * knots[:, None, :, k]
        # every trial runs to the latest possible release: equal lengths make batched and single runs identical
        controls = env0.pd.controls(q_des[:, :n_steps], zeta, xi)
        initial_states = np.stack([env._initial_state for env in envs])
        return ThrowPlan(initial_states, controls, release, q_des, sensor_noise)

    @classmethod
    def read_out(cls, envs: Sequence[Self], plan: SegmentPlan, states: np.ndarray, sensordata: np.ndarray) -> list[Any]:
        """Release, flight, score and sensor encoding of each throw; the encoding is vectorised over the batch."""
        assert isinstance(plan, ThrowPlan)
        env0, n_batch = envs[0], len(envs)
        n_max, layout, dt = env0.n_max, env0.layout, env0.dt
        # joint states at the samples 0 .. n_max (the initial state first); qpos and qvel are adjacent
        joint_states = np.empty((n_batch, n_max + 1, 6))
        joint_states[:, 0, :3], joint_states[:, 0, 3:] = COCKED_POSTURE, 0.0
        joint_states[:, 1:] = states[:, :n_max, layout.qpos.start : layout.qvel.stop]
        # divergence up to each trial's release (trajectory_diverged, vectorised): the first bad step must come after it
        window = states[:, :n_max]
        bad = ~np.isfinite(window).all(axis=2)
        with np.errstate(invalid="ignore"):
            bad |= np.abs(window[:, :, layout.time] - dt * np.arange(1, n_max + 1)) > 1e-6 * dt + 1e-9
            bad |= (np.abs(window[:, :, layout.qvel]) > _QVEL_LIMIT).any(axis=2)
        first_bad = np.where(bad.any(axis=1), bad.argmax(axis=1), n_max)
        n_steps = [int(np.ceil(t / dt - 1e-9)) for t in plan.release_time]
        # each encoding uses the samples up to its release, 0 .. floor(t_release / dt)
        last = np.array([min(int(np.floor(t / dt + 1e-9)), n_max) for t in plan.release_time])
        features = np.zeros((n_batch, 0))
        if env0.noisy:
            assert plan.sensor_noise is not None
            qpos, qvel = joint_states[..., :3], joint_states[..., 3:]
            q_sensed = qpos + plan.sensor_noise
            tau_cmd = env0.pd.commanded_torque(plan.q_des, qpos, qvel)
            if env0.encoder is not None and env0._rbf_basis is not None:  # both exist for a sensed variant
                with np.errstate(all="ignore"):  # diverged trajectories are caught (and their features replaced) below
                    features, _ = env0.encoder.encode_batch(q_sensed, tau_cmd, last, env0._rbf_basis)
        outcomes = []
        for b, env in enumerate(envs):
            n, release_time = n_steps[b], float(plan.release_time[b])
            qpos, qvel = joint_states[b, : n + 1, :3], joint_states[b, : n + 1, 3:]
            diverged = bool(first_bad[b] < n)
            if diverged:
                q_rel, v_rel = np.nan_to_num(qpos[-1]), np.zeros(3)
                position, velocity = np.zeros(3), np.zeros(3)
                flight = Flight(False, float("nan"), float("inf"), float("nan"))
            else:
                # release between samples i and i + 1, linearly interpolated so the score is continuous in the time
                s = release_time / dt
                i = min(int(np.floor(s + 1e-9)), n)
                frac = s - i if i < n else 0.0
                j = min(i + 1, n)
                q_rel = (1.0 - frac) * qpos[i] + frac * qpos[j]
                v_rel = (1.0 - frac) * qvel[i] + frac * qvel[j]
                position, velocity = env.tip_state(q_rel, v_rel)
                flight = fly_to_board(position, velocity, env.board_x, BOARD_CENTRE_HEIGHT, env.gravity)
            # signed vertical miss, capped; a dart that never gets to the board counts as -MISS_CAP (short)
            miss = max(-MISS_CAP, min(MISS_CAP, flight.miss)) if flight.reached else -MISS_CAP
            score = -(miss**2)
            info: dict[str, Any] = {
                "score": float(score),
                "miss": miss,
                "outcome": np.array([miss], dtype=np.float64),
                "reached_board": flight.reached,
                "diverged": diverged,
                "release_time": release_time,
                "release_position": position,
                "release_velocity": velocity,
            }
            sensors = []
            if env.sensor_encoding == "release":
                sensors.append(release_features(release_time, env.release_degree))
            elif env.sensor_encoding == "release+vpe":  # the v0 encoding: the offset in seconds, then the errors
                sensors.append(np.array([release_time - NOMINAL_RELEASE_TIME]))
            if env.noisy:
                info["sensed_qpos"] = q_sensed[b, : last[b] + 1].copy()
                info["commanded_torque"] = tau_cmd[b, : last[b] + 1].copy()
                if env.encoder is not None:
                    encoded = features[b]
                    sensors.append(np.zeros(env.encoder.dim) if diverged or not np.isfinite(encoded).all() else encoded)
                if diverged:
                    info["sensed_qpos"] = np.nan_to_num(info["sensed_qpos"], posinf=0.0, neginf=0.0)
                    info["commanded_torque"] = np.nan_to_num(info["commanded_torque"], posinf=0.0, neginf=0.0)
            info["sensors"] = np.concatenate(sensors) if sensors else np.zeros(0)
            trial = {"qpos": qpos, "release_time": release_time, "flight": flight, "position": position, "velocity": velocity}
            outcomes.append((env._observation(q_rel, v_rel, release_time), float(score), info, trial, (q_rel, v_rel)))
        return outcomes

    def conclude(self, outcome: Any) -> tuple[np.ndarray, float, bool, bool, dict]:
        """Keep the throw for ``film_last_trial`` and the arm at the release for ``render``; the step's result."""
        obs, score, info, self.last_trial, (q_rel, v_rel) = outcome
        self.data.qpos[:], self.data.qvel[:] = q_rel, v_rel
        return obs, score, True, False, info

    # ----------------------------------------------------------------------------------------------- rendering
    def film_last_trial(self, n_arm: int = 8, n_flight: int = 4) -> list[np.ndarray]:
        """RGB frames of the last trial: ``n_arm`` of the throw up to the release, then ``n_flight`` of the dart.

        Works in any render mode (offscreen); the dart is drawn in the hand, then on its ballistic path up to the
        board's plane (or the floor).
        """
        if self.last_trial is None:
            raise RuntimeError("no trial to film yet: call step() first")
        trial = self.last_trial
        qpos = trial["qpos"]
        frames = []
        for i in np.linspace(0, len(qpos) - 1, n_arm).round().astype(int):
            tip, _ = self.tip_state(qpos[i], np.zeros(3))
            frames.append(self._render_with_dart(qpos[i], tip, self._hand_direction(qpos[i])))
        flight: Flight = trial["flight"]
        p0, v0 = trial["position"], trial["velocity"]
        if n_flight > 0 and np.isfinite(p0).all() and np.linalg.norm(v0) > 0:
            duration = flight.flight_time if flight.reached else self._time_to_floor(p0, v0)
            for t in np.linspace(0.0, duration, n_flight + 1)[1:]:
                pos = p0 + v0 * t + 0.5 * self.model.opt.gravity * t * t
                frames.append(self._render_with_dart(qpos[-1], pos, v0 + self.model.opt.gravity * t))
        return frames

    def _render_with_dart(self, qpos: np.ndarray, dart_pos: np.ndarray, direction: np.ndarray) -> np.ndarray:
        # the dart's capsule lies along its local x axis; turn it about -y to point along ``direction``
        angle = np.arctan2(direction[2], direction[0])
        self.data.mocap_quat[0] = [np.cos(angle / 2), 0.0, -np.sin(angle / 2), 0.0]
        return self.render_posture(qpos, mocap_pos=np.asarray(dart_pos)[None])

    def _hand_direction(self, qpos: np.ndarray) -> np.ndarray:
        angle = float(np.sum(qpos))
        return np.array([np.cos(angle), 0.0, np.sin(angle)])

    def _time_to_floor(self, p0: np.ndarray, v0: np.ndarray) -> float:
        g = self.gravity
        return float((v0[2] + np.sqrt(max(v0[2] ** 2 + 2 * g * p0[2], 0.0))) / g)

    # ------------------------------------------------------------------------------------------------- helpers
    def tip_state(self, qpos: np.ndarray, qvel: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """World position and linear velocity of the hand tip (where the dart leaves) at a joint state."""
        d = self.data
        d.qpos[:], d.qvel[:] = qpos, qvel
        mujoco.mj_kinematics(self.model, d)
        mujoco.mj_comPos(self.model, d)
        mujoco.mj_jacSite(self.model, d, self._jac, None, self._tip)
        return d.site_xpos[self._tip].copy(), self._jac @ qvel

    @staticmethod
    def _observation(qpos: np.ndarray, qvel: np.ndarray, time: float) -> np.ndarray:
        return np.concatenate([qpos, qvel, [time]]).astype(np.float32)
