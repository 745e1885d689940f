"""The dart sensor encodings have the two properties of thesis section 5.3 (and the noise is calibrated as documented).

1. Nearly uncorrelated with the exploration: regressing each feature on the eligibilities Psi = (a - pi) / sigma^2
   explains no more than chance.
2. Correlated with the noise-induced score perturbation: at a fixed action, a linear fit on the features explains
   much of the variance of the miss (at the good policy) and of the score (at the default policy, where the score
   is locally linear in the miss).
"""

import numpy as np
import pytest

from envs.dart import DEFAULT_KNOTS, EXPLORATION_STD, GOOD_KNOTS, DartEnv
from envs.dart.calibration import encoding_statistics, trial_scores

N_TRIALS = 300


def r_squared(y: np.ndarray, x: np.ndarray) -> float:
    design = np.column_stack([np.ones(len(x)), x])
    coef = np.linalg.lstsq(design, y, rcond=None)[0]
    return float(1.0 - np.var(y - design @ coef) / np.var(y))


def run_trials(env: DartEnv, policy: np.ndarray, n: int, explore: bool, seed: int) -> dict[str, np.ndarray]:
    env.reset(seed=seed)
    rng = np.random.default_rng(seed + 1)
    out: dict[str, list] = {"sensors": [], "miss": [], "score": [], "psi": []}
    for _ in range(n):
        eps = EXPLORATION_STD * rng.standard_normal(9) if explore else np.zeros(9)
        env.reset()
        _, score, _, _, info = env.step(policy + eps)
        out["sensors"].append(info["sensors"])
        out["miss"].append(info["miss"])
        out["score"].append(score)
        out["psi"].append(eps / EXPLORATION_STD**2)
    return {k: np.array(v) for k, v in out.items()}


@pytest.mark.parametrize("variant", [1, 2])
def test_encoding_is_uncorrelated_with_exploration(variant: int) -> None:
    trials = run_trials(DartEnv(variant), GOOD_KNOTS, N_TRIALS, explore=True, seed=10)
    s, psi = trials["sensors"], trials["psi"]
    r2 = np.array([r_squared(s[:, j], psi) for j in range(s.shape[1])])
    corr = np.corrcoef(np.column_stack([psi, s]).T)[:9, 9:]
    chance = 9 / (N_TRIALS - 1)
    print(f"\nDart{variant}: R^2(feature | Psi) per feature {np.round(r2, 3)} (chance {chance:.3f})")
    print(f"Dart{variant}: max |corr(feature, Psi_i)| {np.abs(corr).max():.3f}")
    # Seed sweep (seeds 10, 20, ..., 100): max R^2 0.048 +- 0.013 (Dart1, at most 0.065) and 0.035 +- 0.006 (Dart2),
    # mean R^2 0.032 +- 0.009 and 0.026 +- 0.004 (chance 0.030), max |corr| 0.151 +- 0.016 and 0.133 +- 0.020 (at most
    # 0.174). The limits are the sweep's mean plus about 4 standard deviations (3 for the mean R^2: twice chance); for
    # independent Gaussian features they are also about the 99.9 % quantiles of chance (max R^2 of 9 features 0.108,
    # max |corr| of 81 pairs 0.25).
    assert r2.max() < 0.10 and r2.mean() < 2 * chance
    assert np.abs(corr).max() < 0.22


@pytest.mark.parametrize("variant", [1, 2])
def test_encoding_explains_the_noise_induced_perturbation(variant: int) -> None:
    env = DartEnv(variant)
    good = run_trials(env, GOOD_KNOTS, N_TRIALS, explore=False, seed=20)
    default = run_trials(env, DEFAULT_KNOTS, N_TRIALS, explore=False, seed=30)
    r2_miss = r_squared(good["miss"], good["sensors"])
    r2_score = r_squared(default["score"], default["sensors"])
    print(f"\nDart{variant}, fixed action: R^2(miss | sensors) at the good policy {r2_miss:.3f}")
    print(f"Dart{variant}, fixed action: R^2(score | sensors) at the default policy {r2_score:.3f}")
    assert r2_miss > 0.5 and r2_score > 0.4
    if variant == 2:  # the release time alone already explains a large part
        r2_release = r_squared(good["miss"], good["sensors"][:, :1])
        print(f"Dart2: R^2(miss | release time) {r2_release:.3f}")
        assert r2_release > 0.3


def test_exact_dynamics_option_gives_a_similar_encoding() -> None:
    regression, exact = DartEnv(1, dynamics="regression"), DartEnv(1, dynamics="exact")
    a = run_trials(regression, GOOD_KNOTS, 40, explore=False, seed=5)
    b = run_trials(exact, GOOD_KNOTS, 40, explore=False, seed=5)
    np.testing.assert_array_equal(a["miss"], b["miss"])  # same noise, same physics
    noise_spread = a["sensors"].std(axis=0)
    model_gap = np.abs(a["sensors"] - b["sensors"]).mean(axis=0)
    print(f"\nregression vs exact dynamics: mean |gap| / spread {np.round(model_gap / noise_spread, 2)}")
    assert np.all(model_gap < noise_spread)
    assert r_squared(b["miss"], b["sensors"]) > 0.5


def test_environment_noise_perturbs_the_score_at_least_as_much_as_exploration() -> None:
    """The calibration claim of the module docstring, on fewer trials."""
    n = 600
    explore, _ = trial_scores(GOOD_KNOTS, 0, True, n, seed=1)
    dart1, _ = trial_scores(GOOD_KNOTS, 1, False, n, seed=1)
    dart2, _ = trial_scores(GOOD_KNOTS, 2, False, n, seed=1)
    print(f"\nstd of the score at the good policy: exploration {explore.std():.5f}", end=", ")
    print(f"Dart1 noise {dart1.std():.5f}, Dart2 noise {dart2.std():.5f}")
    assert dart1.std() >= explore.std() and dart2.std() >= 5 * explore.std()
    assert -dart1.mean() >= -explore.mean()


# Seeded values of envs.dart.calibration.encoding_statistics(variant, default encoding, DEFAULT_KNOTS, 500 trials),
# each with its bootstrap standard error: the docstring's R^2 table at a quarter of its size.
PINNED = {
    1: {"score": (0.781, 0.020), "outcome": (0.788, 0.019), "chance": (0.036, 0.013)},
    2: {"score": (0.851, 0.019), "outcome": (0.940, 0.007), "chance": (0.021, 0.014)},
}


@pytest.mark.parametrize("variant", [1, 2])
def test_default_encoding_r2_is_pinned(variant: int) -> None:
    """R^2 of the score and the miss on the default encoding at the initial policy, and its chance-level R^2 on Psi."""
    stats = encoding_statistics(variant, DartEnv(variant).sensor_encoding, DEFAULT_KNOTS, n_trials=500, seed=0, n_boot=50)
    print(f"\nDart{variant}: " + ", ".join(f"{k} {v}" for k, v in stats.items()))
    for key, (value, se) in PINNED[variant].items():
        assert stats[key].value == pytest.approx(value, abs=3 * se), key
    assert stats["score"].value > 0.6  # the encoding explains most of the score at the initial policy
    assert stats["chance"].value < 3 * 9 / 500


def test_the_calibration_report_is_a_page_headed_by_its_command(tmp_path, monkeypatch, capsys):
    """``python -m envs.dart.calibration --report PATH`` writes the printed page: a ``## `` heading, then the command
    line without ``--report`` (cut down to one setting, one encoding and one policy to stay fast)."""
    from envs.dart import calibration

    monkeypatch.setattr(calibration, "SETTINGS", (("Dart1, both", 1, True),))
    monkeypatch.setattr(calibration, "ENCODING_ROWS", ((1, "vpe"),))
    monkeypatch.setattr(calibration, "POLICIES", {"good": GOOD_KNOTS})
    page = tmp_path / "dart.md"
    text = calibration.main(["--trials", "12", "--report", str(page)])
    lines = page.read_text().splitlines()
    assert page.read_text() == text == capsys.readouterr().out
    assert lines[0].startswith("## ") and lines[1] == ""
    assert lines[2].startswith("`python -m envs.dart.calibration --trials 12`;")
    assert "| Dart1, both |" in text and "| Dart1 | vpe (9) | good |" in text
