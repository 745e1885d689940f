"""Tests of the shared MuJoCo machinery in ``envs._mujoco`` on small stand-alone models."""

import gymnasium as gym
import mujoco
import numpy as np
import pytest
from gymnasium import spaces
from stable_baselines3.common.vec_env import DummyVecEnv

from envs._mujoco import (
    BatchedRolloutVecEnv,
    BatchRollout,
    ExactDynamics,
    GaussianRBFs,
    NoisyPDActuation,
    OUParams,
    RegressionDynamics,
    SavitzkyGolayDifferentiator,
    SegmentMujocoEnv,
    pd_actuator_xml,
    quadratic_features,
    sample_ou,
    trajectory_diverged,
    velocity_prediction_error,
)


def two_link_xml(limits: str = "-100 100") -> str:
    return f"""
<mujoco>
  <option timestep="0.002"/>
  <worldbody>
    <body name="a" pos="0 0 1">
      <joint name="j1" axis="0 1 0" actuatorfrcrange="{limits}"/>
      <geom type="capsule" fromto="0 0 0 0.4 0 0" size="0.03" mass="1.5" contype="0" conaffinity="0"/>
      <body name="b" pos="0.4 0 0">
        <joint name="j2" axis="0 1 0" actuatorfrcrange="{limits}"/>
        <geom type="capsule" fromto="0 0 0 0.3 0 0" size="0.03" mass="0.7" contype="0" conaffinity="0"/>
      </body>
    </body>
  </worldbody>
  {pd_actuator_xml(["j1", "j2"], [300.0, 80.0], [12.0, 3.0])}
</mujoco>"""


@pytest.fixture(scope="module")
def arm() -> mujoco.MjModel:
    return mujoco.MjModel.from_xml_string(two_link_xml())


# ------------------------------------------------------------------------------------------------- OU noise
def test_ou_stationary_moments_and_exact_autocorrelation() -> None:
    params = OUParams(rate=8.0, stationary_std=np.array([0.5, 2.0]), mean=np.array([0.0, 1.0]))
    dt = 0.01
    x = sample_ou(np.random.default_rng(0), params, 200_000, 2, dt)
    np.testing.assert_allclose(x.mean(axis=0), [0.0, 1.0], atol=0.05)
    np.testing.assert_allclose(x.std(axis=0), [0.5, 2.0], rtol=0.03)
    for lag in (1, 10, 25):
        corr = np.corrcoef(x[:-lag, 0], x[lag:, 0])[0, 1]
        assert corr == pytest.approx(np.exp(-params.rate * dt * lag), abs=0.02)
    # stationary from the first sample: the spread across many paths does not grow
    paths = np.stack([sample_ou(np.random.default_rng(s), params, 30, 2, dt)[:, 0] for s in range(3000)])
    np.testing.assert_allclose(paths.std(axis=0)[[0, 29]], 0.5, rtol=0.08)
    assert params.sigma == pytest.approx(np.array([0.5, 2.0]) * 4.0)  # sigma = std * sqrt(2 lambda)


def test_ou_draws_a_fixed_number_of_normals() -> None:
    a, b = np.random.default_rng(1), np.random.default_rng(1)
    sample_ou(a, OUParams(3.0, 1.0), 50, 3, 0.001)
    b.standard_normal((50, 3))
    assert a.standard_normal() == b.standard_normal()


# ---------------------------------------------------------------------------------------- PD actuation
def test_two_actuators_realise_eq_3_5_exactly(arm: mujoco.MjModel) -> None:
    pd = NoisyPDActuation(arm)
    assert pd.joints == ("j1", "j2")
    np.testing.assert_allclose(pd.kp, [300.0, 80.0])
    np.testing.assert_allclose(pd.kv, [12.0, 3.0])
    rng = np.random.default_rng(0)
    d = mujoco.MjData(arm)
    for _ in range(20):
        q, qdot, q_des = rng.normal(size=2), rng.normal(size=2) * 3, rng.normal(size=2)
        zeta, xi = rng.normal(size=2) * 0.3, rng.normal(size=2) * 5
        d.qpos[:], d.qvel[:] = q, qdot
        d.ctrl[:] = pd.controls(q_des[None], zeta[None], xi[None])[0]
        mujoco.mj_forward(arm, d)
        expected = (1 + zeta) * (pd.kp * (q_des - q) - pd.kv * qdot) + xi
        np.testing.assert_allclose(d.qfrc_actuator, np.clip(expected, -100, 100), rtol=1e-12, atol=1e-9)
        np.testing.assert_allclose(pd.applied_torque(q_des, q, qdot, zeta, xi), d.qfrc_actuator, rtol=1e-12, atol=1e-9)


def test_torque_limit_clamps_the_sum(arm: mujoco.MjModel) -> None:
    m = mujoco.MjModel.from_xml_string(two_link_xml("-5 5"))
    pd = NoisyPDActuation(m)
    d = mujoco.MjData(m)
    d.ctrl[:] = pd.controls(np.array([[1.0, -1.0]]), np.array([[0.5, 0.5]]))[0]
    mujoco.mj_forward(m, d)
    np.testing.assert_allclose(d.qfrc_actuator, [5.0, -5.0])
    np.testing.assert_allclose(pd.commanded_torque(np.array([1.0, -1.0]), np.zeros(2), np.zeros(2)), [5.0, -5.0])


def test_wrong_actuator_layout_is_rejected() -> None:
    xml = two_link_xml().replace('gaintype="affine" gainprm="0 -300 -12"', 'gaintype="affine" gainprm="0 -299 -12"')
    with pytest.raises(ValueError, match=r"do not realise eq\. 3\.5"):
        NoisyPDActuation(mujoco.MjModel.from_xml_string(xml))


# ------------------------------------------------------------------------------------------------ rollouts
def test_rollout_equals_mj_step_and_is_thread_independent(arm: mujoco.MjModel) -> None:
    pd = NoisyPDActuation(arm)
    rng = np.random.default_rng(0)
    n_batch, n_steps = 6, 120
    d = mujoco.MjData(arm)
    runner1, runner2 = BatchRollout(arm, nthread=1), BatchRollout(arm, nthread=2)
    initial = np.stack(
        [
            runner1.layout.make(0.0, rng.normal(size=2), rng.normal(size=2), runner1.layout.state_of(arm, d))
            for _ in range(n_batch)
        ]
    )
    controls = pd.controls(rng.normal(size=(n_batch, n_steps, 2)), 0.1 * rng.normal(size=(n_batch, n_steps, 2)))
    states1, _ = runner1.run(initial, controls)
    states2, _ = runner2.run(initial, list(controls))
    np.testing.assert_array_equal(states1, states2)
    for b in (0, 5):  # reference: a Python loop of mj_step
        mujoco.mj_setState(arm, d, initial[b], mujoco.mjtState.mjSTATE_FULLPHYSICS)
        for t in range(n_steps):
            d.ctrl[:] = controls[b, t]
            mujoco.mj_step(arm, d)
            np.testing.assert_array_equal(runner1.layout.state_of(arm, d), states1[b, t])
    # shorter sequences are padded; their own steps are unaffected
    short, _ = runner1.run(initial[:2], [controls[0, :50], controls[1]])
    np.testing.assert_array_equal(short[0, :50], states1[0, :50])
    np.testing.assert_array_equal(short[1], states1[1])
    assert not trajectory_diverged(states1[0], runner1.layout, 0.0, arm.opt.timestep)
    runner1.close()
    runner2.close()


def test_divergence_detection(arm: mujoco.MjModel) -> None:
    layout = BatchRollout(arm).layout
    dt = arm.opt.timestep
    states = np.zeros((10, layout.size))
    states[:, layout.time] = dt * np.arange(1, 11)
    assert not trajectory_diverged(states, layout, 0.0, dt)
    frozen = states.copy()
    frozen[6:, layout.time] = frozen[5, layout.time]  # MuJoCo warned: the rollout stopped
    assert trajectory_diverged(frozen, layout, 0.0, dt)
    bad = states.copy()
    bad[3, layout.qpos.start] = np.nan
    assert trajectory_diverged(bad, layout, 0.0, dt)
    fast = states.copy()
    fast[4, layout.qvel.start] = 1e4
    assert trajectory_diverged(fast, layout, 0.0, dt, qvel_limit=100.0)
    assert not trajectory_diverged(fast, layout, 0.0, dt, qvel_limit=100.0, n_valid=4)


# ------------------------------------------------------------------------------------------------ dynamics
def test_regression_is_exact_where_the_dynamics_are_quadratic() -> None:
    xml = """<mujoco><worldbody><body pos="0 0 1"><joint name="s" type="slide" axis="1 0 1" damping="0.3"/>
             <geom size="0.1" mass="2"/></body></worldbody></mujoco>"""
    m = mujoco.MjModel.from_xml_string(xml)
    rng = np.random.default_rng(0)
    model = RegressionDynamics.fit(m, ["s"], rng.uniform(-1, 1, (200, 1)), rng.uniform(-2, 2, (200, 1)))
    q, v, tau = rng.uniform(-1, 1, (50, 1)), rng.uniform(-2, 2, (50, 1)), rng.normal(size=(50, 1))
    np.testing.assert_allclose(model.acceleration(q, v, tau), ExactDynamics(m, ["s"]).acceleration(q, v, tau), atol=1e-6)


def test_exact_dynamics_match_mujoco_and_regression_is_close(arm: mujoco.MjModel) -> None:
    rng = np.random.default_rng(1)
    q, v, tau = rng.uniform(-1, 1, (30, 2)), rng.uniform(-3, 3, (30, 2)), rng.normal(size=(30, 2))
    exact = ExactDynamics(arm, ["j1", "j2"]).acceleration(q, v, tau)
    m = mujoco.MjModel.from_xml_string(two_link_xml())
    m.opt.disableflags |= int(mujoco.mjtDisableBit.mjDSBL_ACTUATION)
    d = mujoco.MjData(m)
    for k in range(len(q)):
        d.qpos[:], d.qvel[:], d.qfrc_applied[:] = q[k], v[k], tau[k]
        mujoco.mj_forward(m, d)
        np.testing.assert_allclose(exact[k], d.qacc, rtol=1e-9, atol=1e-9)
    fitted = RegressionDynamics.fit(arm, ["j1", "j2"], rng.uniform(-1, 1, (1500, 2)), rng.uniform(-3, 3, (1500, 2)))
    error = np.abs(fitted.acceleration(q, v, tau) - exact)
    assert np.median(error / np.abs(exact).mean(axis=0)) < 0.1


def test_quadratic_features() -> None:
    f = quadratic_features(np.array([[2.0, 3.0]]))
    np.testing.assert_allclose(f, [[1, 2, 3, 4, 6, 9]])


# ------------------------------------------------------------------------------------------------- sensors
def test_savitzky_golay_is_exact_for_quadratics() -> None:
    dt = 0.01
    t = dt * np.arange(40)
    q = np.stack([1 + 2 * t - 3 * t**2, np.full_like(t, 0.5)], axis=1)
    v = SavitzkyGolayDifferentiator(dt, window=7)(q)
    np.testing.assert_allclose(v[:, 0], 2 - 6 * t, atol=1e-9)
    np.testing.assert_allclose(v[:, 1], 0.0, atol=1e-9)


def test_velocity_prediction_error_vanishes_for_the_true_model(arm: mujoco.MjModel) -> None:
    """Semi-implicit Euler updates v with the acceleration at the old state: eq. 5.8 is exact without noise."""
    pd = NoisyPDActuation(arm)
    runner = BatchRollout(arm)
    d = mujoco.MjData(arm)
    n_steps = 100
    t = arm.opt.timestep * np.arange(n_steps + 1)
    q_des = np.stack([0.5 * np.sin(6 * t), 0.8 * np.cos(4 * t)], axis=1)
    states, _ = runner.run(runner.layout.state_of(arm, d)[None], pd.controls(q_des[:n_steps])[None])
    q = np.vstack([np.zeros(2), states[0, :, runner.layout.qpos]])
    v = np.vstack([np.zeros(2), states[0, :, runner.layout.qvel]])
    tau = pd.commanded_torque(q_des, q, v)
    err = velocity_prediction_error(q, v, tau, ExactDynamics(arm, ["j1", "j2"]), arm.opt.timestep)
    assert np.abs(err).max() < 1e-9 and np.abs(np.diff(v, axis=0)).max() > 0.01
    pushed = velocity_prediction_error(q, v, tau - 1.0, ExactDynamics(arm, ["j1", "j2"]), arm.opt.timestep)
    assert np.abs(pushed[1:]).min() > 1e-4  # an unexplained torque shows up in every step


def test_rbf_projection() -> None:
    rbfs = GaussianRBFs.evenly_spaced(1.0, 4)
    np.testing.assert_allclose(rbfs.centres, [0.125, 0.375, 0.625, 0.875])
    assert rbfs.width == pytest.approx(0.125)
    times = np.linspace(0, 1, 101)
    curves = np.stack([np.ones_like(times), times], axis=1)
    proj = rbfs.project(curves, times)
    assert proj.shape == (8,)
    np.testing.assert_allclose(proj[:4], rbfs.basis(times).sum(axis=0))  # joint-major
    np.testing.assert_allclose(proj[4:], times @ rbfs.basis(times))


# ----------------------------------------------------------------------------- segment env + batched VecEnv
class TwoSegmentArm(SegmentMujocoEnv):
    """A toy multi-decision task: two 0.1 s segments per trial, noisy PD to the action's target posture."""

    def __init__(self) -> None:
        super().__init__(mujoco.MjModel.from_xml_string(two_link_xml()))
        self.pd = NoisyPDActuation(self.model)
        self.action_space = spaces.Box(-1.0, 1.0, (2,), np.float32)
        self.observation_space = spaces.Box(-np.inf, np.inf, (4,), np.float64)
        self._state = self.layout.state_of(self.model, self.data)
        self._segment = 0

    def reset(self, *, seed=None, options=None):
        super().reset(seed=seed)
        mujoco.mj_resetData(self.model, self.data)
        self._state, self._segment = self.layout.state_of(self.model, self.data), 0
        return np.zeros(4), {}

    def plan_segment(self, action):
        n = 50
        zeta = sample_ou(self.np_random, OUParams(10.0, 0.2), n, 2, self.model.opt.timestep)
        return self._state, self.pd.controls(np.tile(action, (n, 1)), zeta)

    def finish_segment(self, states, sensordata):
        self._state, self._segment = states[-1].copy(), self._segment + 1
        obs = np.concatenate([states[-1, self.layout.qpos], states[-1, self.layout.qvel]])
        return obs, float(-np.sum(obs[:2] ** 2)), self._segment == 2, False, {"sensors": np.zeros(0)}


def test_multi_segment_env_batched_equals_dummy() -> None:
    dummy, batched = DummyVecEnv([TwoSegmentArm] * 3), BatchedRolloutVecEnv([TwoSegmentArm] * 3, nthread=2)
    dummy.seed(4)
    batched.seed(4)
    np.testing.assert_array_equal(dummy.reset(), batched.reset())
    rng = np.random.default_rng(0)
    for step in range(5):
        actions = rng.uniform(-1, 1, (3, 2)).astype(np.float32)
        a, b = dummy.step(actions), batched.step(actions)
        for x, y in zip(a[:3], b[:3], strict=True):
            np.testing.assert_array_equal(x, y)
        assert all(b[2]) == (step % 2 == 1)
        for ia, ib in zip(a[3], b[3], strict=True):
            if "terminal_observation" in ia:
                np.testing.assert_array_equal(ia["terminal_observation"], ib["terminal_observation"])


def test_unwrapped_type_check() -> None:
    with pytest.raises(TypeError, match="CartPoleEnv is not a SegmentMujocoEnv"):
        BatchedRolloutVecEnv([lambda: gym.make("CartPole-v1")])
