"""benchmarks/miss_model.py: the miss's slope from the memory, and the chain-rule gradient of E[-d^2], checked by
seeded Monte Carlo against the closed form of a linear miss (with a planted wrong variant that must fail)."""

import numpy as np
import pytest

from tests.benchmark_modules import load_benchmark

miss_model = load_benchmark("miss_model")

DIM = 4
J = np.array([0.3, -0.2, 0.1, 0.05])
G = np.array([0.05, 0.1, -0.08, 0.02])
C = 0.4  # the miss's slope in the release offset


def linear_trials(rng, n, alpha, noise=0.05):
    """d = alpha + J z + C r + (G z) r + noise, z ~ N(0, I), r ~ N(0, 1)."""
    z, r = rng.standard_normal((n, DIM)), rng.standard_normal(n)
    return z, r, alpha + z @ J + C * r + (z @ G) * r + noise * rng.standard_normal(n)


def exact_gradient(alpha):
    """d/dm of E[-d^2] with z -> z + m at m = 0: -2 E[d (J + G r)] = -2 (alpha J + C G) (E r = 0, E r^2 = 1)."""
    return -2 * (alpha * J + C * G)


def test_slopes_recovered_despite_a_different_intercept_per_update():
    rng, memory = np.random.default_rng(0), miss_model.MissModel(size=6, min_updates=5)
    for k in range(4):
        memory.add(*linear_trials(rng, 12, alpha=0.1 * k))
    assert memory.slopes() is None  # fewer than min_updates
    for k in range(4, 8):  # the deque keeps the last 6
        memory.add(*linear_trials(rng, 12, alpha=0.1 * k))
    assert len(memory.updates) == 6
    slope, interaction = memory.slopes()
    np.testing.assert_allclose(slope, J, atol=0.03)
    np.testing.assert_allclose(interaction, G, atol=0.03)


def test_gradient_is_unbiased_for_a_linear_miss_and_needs_the_interaction():
    rng, alpha, estimates, without_interaction = np.random.default_rng(1), 0.15, [], []
    for _ in range(400):
        memory = miss_model.MissModel(size=6, min_updates=6)
        for _ in range(6):
            memory.add(*linear_trials(rng, 12, alpha))
        slope, interaction = memory.slopes()
        _, r, d = linear_trials(rng, 12, alpha)
        estimates.append(miss_model.miss_gradient(slope, interaction, r, d))
        without_interaction.append(miss_model.miss_gradient(slope, 0 * interaction, r, d))
    estimates, exact = np.array(estimates), exact_gradient(alpha)
    se = estimates.std(axis=0, ddof=1) / np.sqrt(len(estimates))
    assert np.all(np.abs(estimates.mean(axis=0) - exact) < 4 * se + 0.002)
    wrong = np.array(without_interaction).mean(axis=0)  # -2 alpha J: misses -2 C G
    assert np.max(np.abs(wrong - exact) / se) > 8


def test_memory_settings_are_checked():
    with pytest.raises(ValueError, match="min_updates"):
        miss_model.MissModel(size=3, min_updates=4)
