"""The batched-rollout VecEnv gives exactly what SB3's DummyVecEnv gives on the dart tasks."""

import gymnasium as gym
import numpy as np
import pytest
from stable_baselines3.common.env_util import make_vec_env
from stable_baselines3.common.vec_env import DummyVecEnv, VecEnv

import envs  # noqa: F401  (registers the ids)
from envs._mujoco import BatchedRolloutVecEnv, SubprocBatchedVecEnv
from envs.dart import GOOD_KNOTS


def assert_same_step(a: tuple, b: tuple) -> None:
    for x, y in zip(a[:3], b[:3], strict=True):
        np.testing.assert_array_equal(x, y)
    for info_a, info_b in zip(a[3], b[3], strict=True):
        assert info_a.keys() == info_b.keys()
        for key, value in info_a.items():
            if key == "episode":  # Monitor's wall-clock time differs
                assert value["r"] == info_b[key]["r"] and value["l"] == info_b[key]["l"]
            elif isinstance(value, np.ndarray):
                np.testing.assert_array_equal(value, info_b[key], err_msg=key)
            else:
                assert value == info_b[key], key


@pytest.mark.parametrize("env_id", ["Dart0-v0", "Dart1-v0", "Dart2-v0"])
@pytest.mark.parametrize(("nthread", "chunks_per_thread"), [(1, 1), (2, 1), (2, 3)])
def test_batched_equals_dummy(env_id: str, nthread: int, chunks_per_thread: int) -> None:
    n_envs = 5
    dummy = make_vec_env(env_id, n_envs=n_envs, seed=11)
    kwargs = {"nthread": nthread, "chunks_per_thread": chunks_per_thread}
    batched = make_vec_env(env_id, n_envs=n_envs, seed=11, vec_env_cls=BatchedRolloutVecEnv, vec_env_kwargs=kwargs)
    assert isinstance(batched, VecEnv) and batched.num_envs == n_envs
    np.testing.assert_array_equal(dummy.reset(), batched.reset())
    rng = np.random.default_rng(0)
    for _ in range(3):
        actions = (GOOD_KNOTS + 0.02 * rng.standard_normal((n_envs, 9))).astype(np.float32)
        step_dummy, step_batched = dummy.step(actions), batched.step(actions)
        assert_same_step(step_dummy, step_batched)
        assert all(done for done in step_batched[2])  # single-step trials: auto-reset every step
        assert all("terminal_observation" in info and "score" in info for info in step_batched[3])
    # reseeding through the VecEnv interface works the same way
    dummy.seed(3)
    batched.seed(3)
    np.testing.assert_array_equal(dummy.reset(), batched.reset())
    assert_same_step(dummy.step(actions), batched.step(actions))
    dummy.close()
    batched.close()


def test_action_changing_wrapper_falls_back_to_the_same_result() -> None:
    """A wrapper that changes the action makes the env re-plan from rewound noise: still equal to DummyVecEnv."""

    def make() -> gym.Env:
        return gym.wrappers.TransformAction(gym.make("Dart1-v0"), lambda a: a + 0.01, gym.make("Dart1-v0").action_space)

    dummy, batched = DummyVecEnv([make, make]), BatchedRolloutVecEnv([make, make])
    dummy.seed(1)
    batched.seed(1)
    dummy.reset()
    batched.reset()
    actions = np.tile(GOOD_KNOTS, (2, 1))
    for _ in range(2):
        assert_same_step(dummy.step(actions), batched.step(actions))


def test_sb3_algorithm_runs_on_the_batched_vec_env() -> None:
    from stable_baselines3 import PPO

    vec_env = make_vec_env("Dart1-v0", n_envs=4, seed=0, vec_env_cls=BatchedRolloutVecEnv)
    model = PPO("MlpPolicy", vec_env, n_steps=4, batch_size=16, n_epochs=1, seed=0, device="cpu")
    model.learn(total_timesteps=16)
    assert model.num_timesteps == 16
    vec_env.close()


def test_mixed_variants_and_options_in_one_batch() -> None:
    """Sub-environments of different variants / encodings are grouped, padded and still equal DummyVecEnv."""
    kwargs = [
        {"variant": 0},
        {"variant": 1},
        {"variant": 2},
        {"variant": 1, "n_rbf": 2},
        {"variant": 2, "sensor_encoding": "release+vpe"},
        {"variant": 2},
    ]
    fns = [
        lambda kw=kw: gym.make(f"Dart{kw['variant']}-v0", **{k: v for k, v in kw.items() if k != "variant"}) for kw in kwargs
    ]
    dummy, batched = DummyVecEnv(fns), BatchedRolloutVecEnv(fns, nthread=2)
    dummy.seed(8)
    batched.seed(8)
    dummy.reset()
    batched.reset()
    actions = np.tile(GOOD_KNOTS, (len(fns), 1))
    for _ in range(2):
        a, b = dummy.step(actions), batched.step(actions)
        for x, y in zip(a[:3], b[:3], strict=True):
            np.testing.assert_array_equal(x, y)
        for ia, ib in zip(a[3], b[3], strict=True):
            np.testing.assert_array_equal(ia["sensors"], ib["sensors"])
    assert [len(info["sensors"]) for info in b[3]] == [0, 9, 3, 6, 10, 3]


@pytest.mark.parametrize(("n_processes", "nthread"), [(2, 1), (3, 2)])
def test_subprocess_groups_equal_dummy(n_processes: int, nthread: int) -> None:
    """Groups in worker processes step, reset, reseed and answer attribute calls as DummyVecEnv does."""
    from stable_baselines3.common.monitor import Monitor

    n_envs = 5
    dummy = make_vec_env("Dart2-v0", n_envs=n_envs, seed=4)
    kwargs = {"n_processes": n_processes, "nthread": nthread}
    sub = make_vec_env("Dart2-v0", n_envs=n_envs, seed=4, vec_env_cls=SubprocBatchedVecEnv, vec_env_kwargs=kwargs)
    assert sub.num_envs == n_envs and len(sub._workers) == n_processes - 1
    np.testing.assert_array_equal(dummy.reset(), sub.reset())
    rng = np.random.default_rng(1)
    for _ in range(2):
        actions = (GOOD_KNOTS + 0.02 * rng.standard_normal((n_envs, 9))).astype(np.float32)
        assert_same_step(dummy.step(actions), sub.step(actions))
    dummy.seed(9)
    sub.seed(9)
    np.testing.assert_array_equal(dummy.reset(), sub.reset())
    assert_same_step(dummy.step(actions), sub.step(actions))
    # attribute access across groups keeps the order of the indices asked for
    sub.set_attr("sensor_noise_std", 0.5, indices=[4, 0])
    assert sub.get_attr("sensor_noise_std", [4, 1, 0]) == [0.5, 0.002, 0.5]
    assert sub.env_method("validate_action", GOOD_KNOTS, indices=[3])[0].shape == (9,)
    assert sub.env_is_wrapped(Monitor) == [True] * n_envs
    # an error in a worker's environment is raised in the caller, and the pipes stay usable
    bad = actions.copy()
    bad[-1, 0] = np.nan
    with pytest.raises(ValueError, match="finite"):
        sub.step(bad)
    sub.reset()
    assert len(sub.step(actions)[1]) == n_envs
    sub.close()
    sub.close()  # idempotent
    dummy.close()


def test_rsm_sensor_learns_the_same_through_worker_processes() -> None:
    """The sensor estimator reads ``info["sensors"]`` from every group: identical parameters either way."""
    from sb3_rsm import RSM

    params = []
    for cls, kwargs in ((BatchedRolloutVecEnv, {}), (SubprocBatchedVecEnv, {"n_processes": 2})):
        venv = make_vec_env("Dart1-v0", n_envs=12, seed=0, vec_env_cls=cls, vec_env_kwargs=kwargs)
        kw = {"n_trials": 12, "learning_rate": 0.5, "exploration_std": 0.01, "seed": 0}
        model = RSM("ConstantPolicy", venv, estimator="rsm_sensor", **kw)
        start = [p.detach().numpy().copy() for p in model.policy.parameters()]
        model.learn(12 * 4)
        params.append([p.detach().numpy().copy() for p in model.policy.parameters()])
        assert not all(np.array_equal(a, b) for a, b in zip(start, params[-1], strict=True)), "no update happened"
        venv.close()
    assert all(np.array_equal(a, b) for a, b in zip(*params, strict=True))
