"""RayVecEnv gives exactly what DummyVecEnv gives, through actor faults, make_vec_env, rl-zoo3 and the experiments.

One local Ray runtime (2 CPUs, no dashboard; ``tests/conftest.py``) serves the test process. Starting an actor costs
a few seconds (it imports MuJoCo, SB3 and torch), so each test builds few of them and checks many things on each.
"""

from __future__ import annotations

import itertools
import json
import os
import subprocess
import sys
import textwrap
import time
import warnings
from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np
import pytest
from stable_baselines3.common.env_util import make_vec_env
from stable_baselines3.common.monitor import Monitor
from stable_baselines3.common.vec_env import DummyVecEnv

import envs  # noqa: F401  (registers the ids)
from envs._mujoco.ray_vec_env import MISSING_RAY, ActorFailedError, RayVecEnv
from envs.dart import GOOD_KNOTS
from tests.test_dart_vec_env import assert_same_step
from tests.toy_envs import TargetChainEnv

ROOT = Path(__file__).resolve().parents[1]
NO_RAY = "needs Ray: pip install 'sb3-rsm[distributed]'"


pytestmark = pytest.mark.xdist_group("ray")  # one process runs the Ray tests (tests/conftest.py)


@pytest.fixture(scope="module")
def ray_runtime(ray_runtime: Any) -> Any:
    """The session's Ray runtime (``tests/conftest.py``), with this module's environment functions and wrappers sent
    to the actors by value."""
    from ray import cloudpickle

    cloudpickle.register_pickle_by_value(sys.modules[__name__])
    yield ray_runtime
    cloudpickle.unregister_pickle_by_value(sys.modules[__name__])


class SlowStep(gym.Wrapper):
    """Waits ``delay`` seconds in every step, so that an actor can be killed while it steps."""

    def __init__(self, env: gym.Env, delay: float = 0.05):
        super().__init__(env)
        self.delay = delay

    def step(self, action):
        time.sleep(self.delay)
        return self.env.step(action)


class FailOnce(gym.Wrapper):
    """Raises in its ``at``-th step and hangs in its ``hang_at``-th, once each (the first process to get there
    writes a marker file), and raises on an action beyond 1e3 always: transient faults and the environment's own
    error."""

    def __init__(self, env: gym.Env, marker: str, at: int, hang_at: int):
        super().__init__(env)
        self.marker, self.at, self.hang_at, self.steps = marker, at, hang_at, 0

    def step(self, action):
        self.steps += 1
        if np.any(np.abs(action) > 1e3):
            raise ValueError("action beyond 1e3")
        if self.steps in (self.at, self.hang_at) and not os.path.exists(f"{self.marker}{self.steps}"):
            Path(f"{self.marker}{self.steps}").touch()
            if self.steps == self.at:
                raise ConnectionError("simulator connection lost")
            time.sleep(600)
        return self.env.step(action)


def _chain(n_decisions: int) -> gym.Env:
    return TargetChainEnv(n_decisions=n_decisions, noise_std=0.1, with_sensors=True)


def _pair(setup: str, n_envs: int, envs_per_actor: int) -> tuple[DummyVecEnv, RayVecEnv]:
    """The same environments and seeds in a DummyVecEnv and a RayVecEnv."""
    if setup == "chain":  # trials of 3 and 2 decisions: the actors' environments reset on different steps
        fns = [lambda k=k: Monitor(_chain(3 if k % 2 else 2)) for k in range(n_envs)]
        dummy, ray_env = DummyVecEnv(fns), RayVecEnv(fns, envs_per_actor=envs_per_actor)
        dummy.seed(11)
        ray_env.seed(11)
        return dummy, ray_env
    kwargs = {"envs_per_actor": envs_per_actor}
    return make_vec_env(setup, n_envs=n_envs, seed=11), make_vec_env(
        setup, n_envs=n_envs, seed=11, vec_env_cls=RayVecEnv, vec_env_kwargs=kwargs
    )


def _actions(setup: str, rng: np.random.Generator, n_envs: int) -> np.ndarray:
    if setup == "Dart2-v0":
        return (GOOD_KNOTS + 0.02 * rng.standard_normal((n_envs, 9))).astype(np.float32)
    return rng.normal(1.0, 0.5, size=(n_envs, 2))


# --- no Ray needed ---------------------------------------------------------------------------------------------


def test_bad_arguments_name_the_argument() -> None:
    fns = [lambda: gym.make("Cannon0-v0")]
    for kwargs, name in (
        ({"envs_per_actor": 0}, "envs_per_actor"),
        ({"max_restarts": -2}, "max_restarts"),
        ({"timeout": 0}, "timeout"),
        ({"nthread": -1}, "nthread"),
    ):
        with pytest.raises(ValueError, match=name):
            RayVecEnv(fns, **kwargs)
    with pytest.raises(ValueError, match="env_fns"):
        RayVecEnv([])


def test_without_ray_the_error_names_the_extra(monkeypatch) -> None:
    monkeypatch.setitem(sys.modules, "ray", None)  # `import ray` raises ImportError
    with pytest.raises(ImportError, match=r"^RayVecEnv needs Ray: pip install 'sb3-rsm\[distributed\]'$"):
        RayVecEnv([lambda: gym.make("Cannon0-v0")])
    from sb3_rsm.zoo import _ray_vec_env_args

    monkeypatch.setattr("importlib.util.find_spec", lambda name, *a: None if name == "ray" else object())
    with pytest.raises(SystemExit):
        _ray_vec_env_args("train", ["--vec-env", "ray"])


@pytest.mark.slow
def test_sb3_rsm_and_envs_import_without_ray(tmp_path) -> None:
    script = "import sys; sys.modules['ray'] = None\nimport sb3_rsm, envs, envs._mujoco, sb3_rsm.zoo\n"
    script += "from envs._mujoco import RayVecEnv\nRayVecEnv([lambda: None])\n"
    env = {**os.environ, "PYTHONPATH": os.pathsep.join([str(ROOT), os.environ.get("PYTHONPATH", "")])}
    result = subprocess.run([sys.executable, "-c", script], cwd=tmp_path, env=env, capture_output=True, text=True)
    assert result.returncode == 1
    assert result.stderr.strip().splitlines()[-1] == f"ImportError: {MISSING_RAY}"


def test_zoo_options_reach_the_ray_vec_env() -> None:
    from sb3_rsm.zoo import _ray_vec_env_args

    args = ["--env", "Cannon1-v0", "--vec-env=ray", "--ray-address", "auto", "--envs-per-actor", "3", "-n", "5"]
    assert _ray_vec_env_args("train", args) == (["--env", "Cannon1-v0", "-n", "5"], {"address": "auto", "envs_per_actor": 3})
    assert _ray_vec_env_args("train", ["--vec-env", "subproc"]) == (["--vec-env", "subproc"], None)
    assert _ray_vec_env_args("enjoy", ["--env", "Cannon1-v0"]) == (["--env", "Cannon1-v0"], None)
    for bad in (["--envs-per-actor", "2"], ["--vec-env", "ray", "--envs-per-actor", "0"]):
        with pytest.raises(SystemExit) as exit_info:
            _ray_vec_env_args("train", bad)
        assert exit_info.value.code == 2


# --- the VecEnv contract ----------------------------------------------------------------------------------------


@pytest.mark.slow
@pytest.mark.filterwarnings("ignore:The render mode is None")
@pytest.mark.parametrize("setup", ["Dart2-v0", "chain"])
def test_steps_resets_seeds_and_attributes_equal_dummy(ray_runtime, setup) -> None:
    """Two actors of 3 + 2 darts, one actor of 5 toys: every step, reset and reseed gives DummyVecEnv's
    observations, rewards, dones and infos (``info["sensors"]``, ``info["score"]``, ``terminal_observation``,
    Monitor's episodes), and attribute access across the actors keeps the order of the indices asked for."""
    n_envs = 5
    dummy, ray_env = _pair(setup, n_envs, envs_per_actor=3 if setup == "Dart2-v0" else 5)
    expected = ["BatchedRolloutVecEnv"] * 2 if setup == "Dart2-v0" else ["DummyVecEnv"]
    assert ray_env.num_envs == n_envs and ray_env.group_kinds == expected and ray_env.restarts == [0] * len(expected)
    assert (ray_env.observation_space, ray_env.action_space) == (dummy.observation_space, dummy.action_space)
    rng = np.random.default_rng(0)
    seen: set[str] = set()
    for _ in range(2):
        np.testing.assert_array_equal(dummy.reset(), ray_env.reset())
        assert str(ray_env.reset_infos) == str(dummy.reset_infos)
        for _ in range(4):
            actions = _actions(setup, rng, n_envs)
            a, b = dummy.step(actions), ray_env.step(actions)
            assert_same_step(a, b)
            assert str(ray_env.reset_infos) == str(dummy.reset_infos)
            assert all(info["sensors"].flags.writeable for info in b[3])  # Ray would hand out read-only arrays
            seen |= {key for info in b[3] for key in info}
        dummy.seed(3)
        ray_env.seed(3)
    assert {"sensors", "terminal_observation", "episode", *(["score"] if setup == "Dart2-v0" else [])} <= seen
    # attribute access: set on two actors' environments, read back in the order asked
    name = "sensor_noise_std" if setup == "Dart2-v0" else "noise_std"
    before = dummy.get_attr(name, [1])[0]
    ray_env.set_attr(name, 0.5, indices=[4, 0])
    dummy.set_attr(name, 0.5, indices=[4, 0])
    assert ray_env.get_attr(name, [4, 1, 0]) == [0.5, before, 0.5]
    assert ray_env.has_attr(name) and not ray_env.has_attr("no_such_attribute")
    assert ray_env.env_is_wrapped(Monitor) == [True] * n_envs
    # a method that changes the environments' state (here: reseeds two of them); the next step shows it
    for got, expected in zip(ray_env.env_method("reset", seed=4, indices=[3, 2]),
                             dummy.env_method("reset", seed=4, indices=[3, 2]), strict=True):  # fmt: skip
        np.testing.assert_array_equal(got[0], expected[0])
    for got, expected in zip(ray_env.get_images(), dummy.get_images(), strict=True):  # None without a render mode
        np.testing.assert_array_equal(got, expected)
    actions = _actions(setup, rng, n_envs)
    assert_same_step(dummy.step(actions), ray_env.step(actions))  # the changes act in both
    ray_env.close()
    ray_env.close()  # idempotent
    with pytest.raises(RuntimeError, match="closed"):
        ray_env.step(actions)
    dummy.close()


# --- faults ----------------------------------------------------------------------------------------------------


@pytest.mark.slow
def test_learning_run_survives_an_actor_killed_mid_round(ray_runtime) -> None:
    """``ray.kill`` of an actor while it steps: the actor is restarted, its calls replayed, the round re-run; the
    learning run counts the same trials and ends at the same policy mean as an undisturbed run (DummyVecEnv,
    the same seeds). The sensor estimator reads ``info["sensors"]`` from both actors."""
    import ray

    from sb3_rsm import RSM

    kw = {"estimator": "rsm_sensor", "n_trials": 8, "learning_rate": 0.5, "seed": 0}
    kw |= {"exploration_std": [1.0, 2.0], "policy_kwargs": {"initial_mean": [35.0, 90.0]}}
    updates = 5
    runs = {}
    for name in ("dummy", "ray"):
        vec_env_kwargs = {"envs_per_actor": 2} if name == "ray" else None
        venv = make_vec_env("Cannon1-v0", n_envs=4, seed=0, wrapper_class=SlowStep,
                            vec_env_cls=RayVecEnv if name == "ray" else None, vec_env_kwargs=vec_env_kwargs)  # fmt: skip
        if name == "ray":
            step_async, rounds = venv.step_async, itertools.count()

            def kill_in_round_five(actions, step_async=step_async, rounds=rounds, venv=venv):
                step_async(actions)
                if next(rounds) == 5:  # the actors are stepping (each step waits 50 ms)
                    ray.kill(venv.actors[1])

            venv.step_async = kill_in_round_five
        model = RSM("ConstantPolicy", venv, **kw)
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always")
            model.learn(updates * 8)
        restarts = [str(w.message) for w in caught if "RayVecEnv" in str(w.message)]
        assert len(restarts) == (name == "ray")
        runs[name] = (model.num_trials, model.num_timesteps, model.policy.mean.copy())
        if name == "ray":
            assert restarts[0].startswith("RayVecEnv: sub-environments 2-3 (actor 1) failed in step (ActorDiedError")
            assert venv.restarts == [0, 1]
            ((actor, method, error),) = venv.faults
            assert (actor, method) == (1, "step") and error.startswith("ActorDiedError")
        venv.close()
    assert runs["ray"][:2] == runs["dummy"][:2] == (updates * 8, updates * 8)
    np.testing.assert_array_equal(runs["ray"][2], runs["dummy"][2])
    assert not np.array_equal(runs["ray"][2], [35.0, 90.0])


@pytest.mark.slow
def test_transient_and_own_errors_and_the_restart_limit(ray_runtime, tmp_path) -> None:
    """A transient exception in a step, and a step past ``timeout``, are re-run on a restarted actor (same results
    as DummyVecEnv); an error the environment raises again on the fresh actor is raised as DummyVecEnv raises it,
    and the VecEnv goes on; the fault after ``max_restarts`` restarts stops with an error naming the
    sub-environment."""
    marker = str(tmp_path / "marker_")
    fns = [lambda: gym.make("Cannon1-v0"), lambda: FailOnce(gym.make("Cannon1-v0"), marker, at=3, hang_at=5)]
    dummy = DummyVecEnv([lambda: gym.make("Cannon1-v0")] * 2)
    ray_env = RayVecEnv(fns, envs_per_actor=1, max_restarts=3, timeout=10.0)
    dummy.seed(5)
    ray_env.seed(5)
    np.testing.assert_array_equal(dummy.reset(), ray_env.reset())
    rng = np.random.default_rng(1)
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        for _ in range(6):
            actions = _actions("Cannon1-v0", rng, 2)
            assert_same_step(dummy.step(actions), ray_env.step(actions))
    messages = [str(w.message) for w in caught if "RayVecEnv" in str(w.message)]
    assert len(messages) == 2
    assert all(m.startswith("RayVecEnv: sub-environment 1 (actor 1) failed in step (") for m in messages)
    assert "(ConnectionError: simulator connection lost); restart 1" in messages[0]
    assert "(GetTimeoutError: " in messages[1] and "; restart 2, replaying" in messages[1]
    assert ray_env.restarts == [0, 2]

    bad = _actions("Cannon1-v0", rng, 2)
    bad[1, 0] = 1e4
    with pytest.warns(RuntimeWarning, match="ValueError"), pytest.raises(ValueError, match=r"^action beyond 1e3$"):
        ray_env.step(bad)
    assert ray_env.restarts == [0, 3]  # the error recurred on the restarted actor: the environment's own
    for venv in (dummy, ray_env):  # the VecEnv goes on
        venv.seed(8)
    np.testing.assert_array_equal(dummy.reset(), ray_env.reset())
    assert_same_step(dummy.step(actions), ray_env.step(actions))

    _kill(ray_env.actors[1])
    with pytest.raises(ActorFailedError, match=r"^RayVecEnv: sub-environment 1 \(actor 1\) failed in step after 3 restarts"):
        ray_env.step(actions)
    ray_env.close()


def _kill(actor: Any) -> None:
    """``ray.kill`` and wait until the actor is gone (the kill is asynchronous)."""
    import ray

    ray.kill(actor)
    for _ in range(600):
        try:
            ray.get(actor.describe.remote())
        except ray.exceptions.RayActorError:
            return
        time.sleep(0.05)
    raise AssertionError("the killed actor still answers")


# --- make_vec_env users: the experiments' runner, rl-zoo3 -----------------------------------------------------------


@pytest.mark.slow
def test_the_experiments_runner_gives_the_same_run_on_ray(ray_runtime) -> None:
    from sb3_rsm.experiments.runner import HillClimbingJob, run_hill_climbing

    kwargs = {"learning_rate": 0.5, "exploration_std": [1.0, 2.0], "policy_kwargs": {"initial_mean": [35, 90]}}
    job = HillClimbingJob("c", "Cannon1-v0", "{}", "rsm", "rsm", json.dumps(kwargs), 5, 3, "trial", 0, 7, exact_value=True)
    local, remote = run_hill_climbing(job), run_hill_climbing(job, vec_env_cls=RayVecEnv)
    for key in ("scores", "thetas", "values", "skipped_updates"):
        assert remote[key] == local[key], key


@pytest.mark.slow
def test_zoo_train_with_vec_env_ray(ray_runtime, tmp_path) -> None:
    """``python -m sb3_rsm.zoo train --vec-env ray`` on the module's cluster trains the model that ``--vec-env
    dummy`` trains, with the keywords given on the command line."""
    address = ray_runtime.address_info["address"]
    logs = tmp_path / "logs"
    script = textwrap.dedent(
        f"""
        import envs._mujoco.ray_vec_env as module
        from sb3_rsm import RSM
        from sb3_rsm.zoo import main

        made, init = [], module.RayVecEnv.__init__
        def spy(self, env_fns, **kwargs):
            made.append((len(env_fns), kwargs))
            init(self, env_fns, **kwargs)
        module.RayVecEnv.__init__ = spy
        common = ["train", "--algo", "rsm", "--env", "Cannon1-v0", "-n", "10", "--seed", "0", "-f", "{logs}"]
        common += ["--hyperparams", "n_envs:2", "--eval-freq", "-1"]
        main([*common, "--vec-env", "ray", "--ray-address", "{address}", "--envs-per-actor", "2"])
        main([*common, "--vec-env", "dummy"])
        means = [RSM.load(f"{logs}/rsm/Cannon1-v0_{{k}}/Cannon1-v0.zip").policy.mean.tolist() for k in (1, 2)]
        print("MADE", made)
        print("MEANS", means[0] == means[1], means[0] != [35.0, 90.0])
        """
    )
    env = {**os.environ, "PYTHONPATH": os.pathsep.join([str(ROOT), os.environ.get("PYTHONPATH", "")])}
    result = subprocess.run([sys.executable, "-c", script], cwd=tmp_path, env=env, capture_output=True, text=True, timeout=300)
    assert result.returncode == 0, result.stderr[-3000:]
    assert f"MADE [(2, {{'address': '{address}', 'envs_per_actor': 2}})]" in result.stdout, result.stdout[-3000:]
    assert "MEANS True True" in result.stdout
