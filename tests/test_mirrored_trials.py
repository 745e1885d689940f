"""``mirrored=True`` in the algorithms: the collected trials are antithetic pairs, whole and on-policy.

The toy :class:`TargetChainEnv` is noise-free, so every stored trial's rewards can be recomputed from its
eligibilities (psi_t = Sigma_e^-1 (a_t - theta) gives the executed a_t): a pair whose second trial did not
execute theta - eps_t would show in its rewards, not only in its psi.
"""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest
from stable_baselines3.common.vec_env import DummyVecEnv
from test_sb3_contract import CANNON, CHAIN, CLASSES, _Check, assert_whole_and_on_policy

import envs  # noqa: F401  (registers the tasks)
from sb3_rsm import REINFORCE, RSM
from sb3_rsm.common.exploration import TrialDraws
from tests.toy_envs import TargetChainEnv


def assert_antithetic(model) -> None:
    psi, _, _ = model.trial_buffer.arrays()
    assert psi.shape[0] == model.n_trials and np.abs(psi).min() > 0  # every decision drawn, none padding
    np.testing.assert_array_equal(psi[1::2], -psi[0::2])
    assert not np.allclose(psi[2::2], psi[0:-2:2])  # the pairs themselves are independent draws


@pytest.mark.parametrize("n_envs", [1, 3])
@pytest.mark.parametrize("resample", ["trial", "step"])
@pytest.mark.parametrize("cls", CLASSES)
def test_collected_trials_are_antithetic_pairs(cls, resample, n_envs):
    """Rows 2k, 2k + 1 have psi of opposite sign at every decision, and the rewards of the actions theta +- eps_t;
    with 3 sub-environments the two trials of a pair run in different environments or one after the other."""
    env = DummyVecEnv([lambda: TargetChainEnv(3)] * n_envs)
    model = cls("ConstantPolicy", env, n_trials=6, resample=resample, mirrored=True, seed=1, **CHAIN)
    check = _Check(lambda m: (assert_antithetic(m), assert_whole_and_on_policy(m)))
    model.learn(4 * 6 * 3, callback=check)
    assert check.calls >= 4 and model._n_updates >= 4


def test_unmirrored_trials_are_not_pairs():
    """The planted check: the default collection does not produce pairs (assert_antithetic can fail)."""
    model = REINFORCE("ConstantPolicy", TargetChainEnv(3), n_trials=6, resample="step", seed=1, **CHAIN)
    failures = []

    def check(m):
        try:
            assert_antithetic(m)
        except AssertionError:
            failures.append(True)

    model.learn(2 * 6 * 3, callback=_Check(check))
    assert len(failures) == 2


def test_pair_draws_when_partners_differ_in_length():
    """A pair's second trial that runs longer than its first gets fresh draws beyond the first's length; the
    shared decisions stay mirrored, and the estimators accept the padded rows."""
    rng = np.random.default_rng(0)
    draws = TrialDraws(lambda k: rng.standard_normal((k, 2)), mirrored=True)
    plus = [draws.start(0), draws.next(0)]
    assert draws.finish(0, "short") == []
    minus = [draws.start(0), draws.next(0), draws.next(0)]
    np.testing.assert_array_equal(np.array(minus[:2]), -np.array(plus))
    assert not np.allclose(minus[2], -minus[1])
    assert draws.finish(0, "long") == ["short", "long"]


def test_odd_n_trials_is_an_error():
    with pytest.raises(ValueError, match="n_trials must be even with mirrored=True"):
        RSM("ConstantPolicy", gym.make("Cannon0-v0"), n_trials=5, mirrored=True, **CANNON)


@pytest.mark.parametrize("cls", CLASSES)
def test_save_load_keeps_mirrored_and_resumes_the_same_run(tmp_path, cls):
    """The new constructor arguments survive save/load, and the resumed run is the uninterrupted one (Cannon0 is
    noise-free)."""
    kwargs = dict(n_trials=6, mirrored=True, cross_fit=True, seed=2, **CANNON)
    if cls is not REINFORCE:
        kwargs["quadratic"] = "diag"
    straight = cls("ConstantPolicy", gym.make("Cannon0-v0"), **kwargs)
    straight.learn(4 * 6)
    first = cls("ConstantPolicy", gym.make("Cannon0-v0"), **kwargs)
    first.learn(2 * 6)
    first.save(tmp_path / "model")
    loaded = cls.load(tmp_path / "model", env=DummyVecEnv([lambda: gym.make("Cannon0-v0")]))
    assert loaded.mirrored and loaded.estimator_options["mirrored"] and loaded.estimator_options["cross_fit"]
    assert loaded.estimator_options["quadratic"] == kwargs.get("quadratic")
    loaded.learn(2 * 6, reset_num_timesteps=False)
    np.testing.assert_array_equal(loaded.policy.mean, straight.policy.mean)


def test_reuse_runs_logs_the_effective_size_and_survives_save_load(tmp_path):
    """reuse=3: from the second update on the fit sees the earlier trials (train/reuse_ess logged, at most 3 batches
    of 6); a reloaded model continues the same run (Cannon0 is noise-free). An estimator that does not read
    ``reuse_trials`` is refused."""
    from stable_baselines3.common.logger import configure

    kwargs = dict(n_trials=6, reuse=3, cross_fit=True, seed=4, **CANNON)
    straight = RSM("ConstantPolicy", gym.make("Cannon0-v0"), **kwargs)
    straight.set_logger(configure(str(tmp_path / "log"), ["csv"]))
    straight.learn(5 * 6)
    assert straight.trial_reuse.n_trials == 18 and 0 < straight.trial_reuse.effective_size <= 18
    first = RSM("ConstantPolicy", gym.make("Cannon0-v0"), **kwargs)
    first.learn(2 * 6)
    first.save(tmp_path / "model")
    loaded = RSM.load(tmp_path / "model", env=DummyVecEnv([lambda: gym.make("Cannon0-v0")]))
    loaded.learn(3 * 6, reset_num_timesteps=False)
    np.testing.assert_array_equal(loaded.policy.mean, straight.policy.mean)
    log = (tmp_path / "log" / "progress.csv").read_text()
    assert "train/reuse_ess" in log.splitlines()[0]
    with pytest.raises(ValueError, match=r"reuse=2 applies to the estimators \['baseline', 'rsm', 'rsm_sensor'\]"):
        REINFORCE("ConstantPolicy", gym.make("Cannon0-v0"), estimator="gpomdp", reuse=2, **CANNON)
