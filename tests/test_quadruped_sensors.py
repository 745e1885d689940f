"""Sensor encodings of Quadruped2/3 (thesis 5.3): the two properties of a good encoding, and the raw streams."""

import numpy as np
import pytest

from envs._mujoco.sensors import GaussianRBFs
from envs.quadruped import QuadrupedEnv
from envs.quadruped.env import EXPLORATION_STD
from envs.quadruped.gait import default_action

N_TRIALS = 400


def adjusted_r2(y: np.ndarray, x: np.ndarray) -> np.ndarray:
    """Adjusted R^2 of the least-squares fit of each column of ``y`` on ``[1, x]`` (about 0 for unrelated data)."""
    n, p = x.shape
    a = np.column_stack([np.ones(n), x])
    coef, *_ = np.linalg.lstsq(a, y, rcond=None)
    r2 = 1.0 - ((y - a @ coef) ** 2).sum(0) / ((y - y.mean(0)) ** 2).sum(0)
    return 1.0 - (1.0 - r2) * (n - 1) / (n - p - 1)


def trials(env, actions, seeds):
    scores, sensors = [], []
    for action, seed in zip(actions, seeds, strict=True):
        env.reset(seed=int(seed))
        _, _, _, _, info = env.step(action)
        scores.append(info["score"])
        sensors.append(info["sensors"])
    return np.array(scores), np.array(sensors)


def f_test_p_value(y: np.ndarray, x: np.ndarray) -> np.ndarray:
    """p-value of the F-test that the least-squares fit of each column of ``y`` on ``[1, x]`` explains nothing."""
    from scipy import stats

    n, p = x.shape
    r2 = 1.0 - (1.0 - adjusted_r2(y, x)) * (n - p - 1) / (n - 1)
    return stats.f.sf(r2 / p / ((1.0 - r2) / (n - p - 1)), p, n - p - 1)


def foot_force_statistics(seed: int, n_trials: int = N_TRIALS) -> dict[str, np.ndarray]:
    """R^2 and F-test p-values of the foot forces against the score's noise and against the exploration."""
    env = QuadrupedEnv(2, record_streams=False)
    policy = default_action()
    first = 100_000 * seed
    # Environment noise only: how much of the score's spread the sensors explain.
    f_noise, s_noise = trials(env, np.tile(policy, (n_trials, 1)), first + np.arange(n_trials))
    # Exploration plus noise: how much of each sensor the agent's own exploration explains.
    eps = EXPLORATION_STD * np.random.default_rng(seed).standard_normal((n_trials, 24))
    f_expl, s_expl = trials(env, policy + eps, first + 5000 + np.arange(n_trials))
    return {
        "score_on_sensors": adjusted_r2(f_noise, s_noise),
        "score_on_sensors_p": f_test_p_value(f_noise, s_noise),
        "sensors_on_exploration": adjusted_r2(s_expl, eps),
        "sensors_on_exploration_p": f_test_p_value(s_expl, eps),
        "score_on_exploration": adjusted_r2(f_expl, eps),
        "score_on_both": adjusted_r2(f_expl, np.column_stack([eps, s_expl])),
    }


def test_foot_force_encoding_properties():
    """Uncorrelated with the exploration noise, correlated with the noise-induced score perturbation.

    Seed sweep 0-5 at 400 trials: score ~ sensors adjusted R^2 0.05-0.34 (F-test p <= 6e-4; the spread comes from
    rare stumbles, z up to 8, which the forces explain); sensors ~ exploration mean adjusted R^2 -0.03..0.02, per
    feature F-test p >= 0.04 (chance); score ~ exploration 0.15-0.28 rising to 0.29-0.40 with the sensors added.
    At 120 trials the same statistics swing from 0.00 to 0.56 between seeds, so the test uses 400.
    """
    stats = foot_force_statistics(seed=0)
    print("\nQuadruped2 feet: " + "; ".join(f"{k} {np.round(v, 4)}" for k, v in stats.items()))
    assert stats["score_on_sensors_p"] < 0.01
    # 8 features: none beyond chance at the 0.1 % level (Bonferroni), and no systematic excess on average.
    assert stats["sensors_on_exploration_p"].min() > 1e-3
    assert stats["sensors_on_exploration"].mean() < 0.03
    assert stats["score_on_both"] > stats["score_on_exploration"] + 0.05


def test_foot_forces_reproduce_from_raw_stream_and_accumulate_over_segments():
    action = default_action()
    single = QuadrupedEnv(2)
    single.reset(seed=3)
    _, _, _, _, info = single.step(action)
    times = single.dt * np.arange(single.trial_steps)
    basis = GaussianRBFs.evenly_spaced(3.0, 2).basis(times)
    weight = single.model.body_subtreemass[1] * 9.81
    expected = (info["foot_force"].T @ basis / (weight * basis.sum(0))).reshape(-1)
    np.testing.assert_allclose(info["sensors"], expected, rtol=1e-10)
    assert 0.15 < info["sensors"].mean() < 0.35  # each foot carries about a quarter of the weight on average
    multi = QuadrupedEnv(3)
    multi.reset(seed=3)
    partial = []
    for _ in range(multi.n_decisions):
        _, _, _, _, step_info = multi.step(action)
        partial.append(step_info["sensors"])
    np.testing.assert_allclose(partial[-1], info["sensors"], atol=1e-9)
    assert np.all(np.diff(np.array(partial), axis=0) >= -1e-12)  # forces are >= 0: the sums only grow
    assert step_info["score"] == pytest.approx(info["score"], abs=1e-6)


def test_velocity_prediction_error_encoding():
    feet_vpe = QuadrupedEnv(2, sensor_encoding="feet+vpe")
    vpe = QuadrupedEnv(2, sensor_encoding="vpe", n_rbf=1)
    assert feet_vpe.sensor_dim == 8 + 32 and vpe.sensor_dim == 16
    quiet = QuadrupedEnv(2, sensor_encoding="vpe", n_rbf=1, noise_scale=0.0)
    policy = default_action()
    s_noisy = trials(vpe, [policy] * 4, range(4))[1]
    s_quiet = trials(quiet, [policy], [0])[1]
    assert np.isfinite(s_noisy).all() and s_noisy.shape == (4, 16)
    # Actuator noise moves the errors away from the noise-free trial's (contacts and regression error only), which
    # does not depend on the seed. Seed sweep (8 sets of 4 trials, seeds 0-31): the mean move is 307 +- 29 (at least
    # 276) against a noise-free mean |e| of 107; the limit is that mean less 4 standard deviations.
    np.testing.assert_array_equal(trials(quiet, [policy], [7])[1], s_quiet)
    spread = np.abs(s_noisy - s_quiet).mean()
    print(f"\nvelocity prediction errors: noise-free mean |e| {np.abs(s_quiet).mean():.1f}, noise moves them by {spread:.1f}")
    assert spread > 190.0
    _, info = feet_vpe.reset(seed=0)
    _, _, _, _, info = feet_vpe.step(policy)
    assert info["sensors"].shape == (40,) and np.isfinite(info["sensors"]).all()


def test_bad_encoding_arguments():
    with pytest.raises(ValueError, match="sensor_encoding must be one of"):
        QuadrupedEnv(2, sensor_encoding="gyro")
    with pytest.raises(ValueError, match="n_rbf must be an integer >= 1"):
        QuadrupedEnv(2, n_rbf=0)
    with pytest.raises(ValueError, match="noise_scale must be a finite number >= 0"):
        QuadrupedEnv(2, noise_scale=-1.0)
    assert QuadrupedEnv(0, sensor_encoding="vpe").sensor_dim == 0  # no sensors without noise


def test_phase_encoding_is_the_force_at_the_gait_frequency():
    env = QuadrupedEnv(2, sensor_encoding="phase")
    env.reset(seed=2)
    _, _, _, _, info = env.step(default_action())
    times = env.dt * np.arange(env.trial_steps)
    weight = env.model.body_subtreemass[1] * 9.81
    w = 2 * np.pi / 0.3
    forces = info["foot_force"]
    expected = np.concatenate([forces.T @ np.cos(w * times), forces.T @ np.sin(w * times)]) / (weight * len(times))
    assert env.sensor_dim == 8
    np.testing.assert_allclose(info["sensors"], expected, rtol=1e-10, atol=1e-15)


# Seeded encoding_statistics(2, "feet", default_action(), 150 trials): value and bootstrap standard error.
PINNED_FEET = {"score": (0.339, 0.133), "outcome": (0.339, 0.133), "chance": (0.162, 0.049)}


def test_default_encoding_r2_is_pinned():
    """R^2 of the distance on the foot forces at the default gait, and their chance-level R^2 on the exploration."""
    from envs.quadruped.calibration import encoding_statistics

    stats = encoding_statistics(2, "feet", default_action(), n_trials=150, seed=0, n_boot=50)
    print("\nQuadruped2, feet: " + ", ".join(f"{k} {v}" for k, v in stats.items()))
    for key, (value, se) in PINNED_FEET.items():
        assert stats[key].value == pytest.approx(value, abs=3 * se), key


def test_the_noise_calibration_report_is_a_page_headed_by_its_command(tmp_path, capsys):
    """``python -m envs.quadruped.calibration --noise --report PATH`` writes the printed page: a ``## `` heading, then
    the command line without ``--report``; ``--rows`` takes only rows the R^2 table knows."""
    from envs.quadruped import calibration

    page = tmp_path / "noise.md"
    text = calibration.main(["--noise", "--trials", "2", f"--report={page}"])
    lines = page.read_text().splitlines()
    assert page.read_text() == text == capsys.readouterr().out
    assert lines[0] == "## Quadruped: noise calibration" and lines[1] == ""
    assert lines[2].startswith("`python -m envs.quadruped.calibration --noise --trials 2`;")
    assert [line.split(" | ")[0] for line in lines[-3:]] == ["| default", "| halfway to FAST_ACTION", "| FAST_ACTION"]
    with pytest.raises(SystemExit):
        calibration.main(["--rows", "2:nothing"])
