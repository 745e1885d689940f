"""Learning makes the quadruped clearly faster: a short RSM hill climb (sb3_rsm, thesis Alg. 4.1) from the slow default."""

import numpy as np
from stable_baselines3.common.env_util import make_vec_env

from envs._mujoco.batched_vec_env import BatchedRolloutVecEnv
from envs.quadruped import QuadrupedEnv
from envs.quadruped.calibration import trial_scores
from envs.quadruped.env import EXPLORATION_STD
from envs.quadruped.gait import default_action
from sb3_rsm import RSM


def test_rsm_learns_a_faster_gait_on_quadruped0():
    n_trials, n_updates = 30, 6
    venv = make_vec_env(
        QuadrupedEnv, n_envs=10, seed=0, env_kwargs={"record_streams": False}, vec_env_cls=BatchedRolloutVecEnv
    )
    model = RSM(
        "ConstantPolicy",
        venv,
        estimator="rsm",
        n_trials=n_trials,
        exploration_std=EXPLORATION_STD,
        learning_rate=10.0,  # normalised steps of 10 exploration stds (0.1 rad)
        policy_kwargs={"initial_mean": default_action()},
        seed=0,
    )
    model.learn(n_trials * n_updates)
    before, after = trial_scores(QuadrupedEnv(0, record_streams=False), np.stack([default_action(), model.policy.mean]))
    print(f"\nRSM, {n_updates} updates of {n_trials} trials: {before:.2f} m -> {after:.2f} m per trial")
    assert after > 3.0 * before
    venv.close()
