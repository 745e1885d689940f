"""benchmarks/final_plans.py: a dart score splits into the squared noise-free miss and the noise's share, and only
runs scored on fresh episodes are read."""

import importlib.util
import sys
from pathlib import Path

import gymnasium as gym
import numpy as np
import pytest

_BENCHMARKS = Path(__file__).resolve().parents[1] / "benchmarks"
sys.path.insert(0, str(_BENCHMARKS))  # final_plans imports valley_exploration, which imports peers
_spec = importlib.util.spec_from_file_location("final_plans", _BENCHMARKS / "final_plans.py")
final_plans = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(final_plans)


def _run(task="Dart1-v0", label="a", seed=0, final=-0.01, theta=None, episodes=200):
    theta = final_plans.INITIAL if theta is None else theta
    return dict(task=task, label=label, seed=seed, final=final, final_episodes=episodes, final_theta=list(theta))


def test_the_shares_add_up_to_the_score_and_the_bias_is_dart0s_score():
    plan = final_plans.INITIAL + 0.05 * np.arange(9) / 9
    parts = final_plans.decompose([_run(final=-0.02), _run(final=-0.03, theta=plan)])
    env = gym.make("Dart0-v0")
    for i, p in enumerate([final_plans.INITIAL, plan]):
        env.reset(seed=0)
        reward = env.step(p.astype(np.float32))[1]  # Dart0's score is -d^2 of its one noise-free throw
        np.testing.assert_allclose(parts["bias"][i], -reward, rtol=1e-9)
    np.testing.assert_allclose(parts["noise"], parts["score"] + parts["bias"])
    np.testing.assert_allclose(parts["distance"], [0.0, np.linalg.norm(plan - final_plans.INITIAL)])
    assert parts["bias"][0] > 0.01  # the initial plan misses by tens of centimetres


def test_only_dart_runs_scored_on_fresh_episodes_are_read():
    raw = [_run(), _run(task="Cannon1-v0"), _run(episodes=0), dict(_run(), final_theta=None), _run(label="b")]
    groups = final_plans.dart_runs(raw)
    assert sorted(groups) == [("Dart1-v0", "a"), ("Dart1-v0", "b")] and len(groups[("Dart1-v0", "a")]) == 1
    with pytest.raises(ValueError, match="--final-episodes"):
        final_plans.dart_runs(raw[1:4])


def test_table_has_a_row_per_configuration_with_its_worst_runs():
    groups = final_plans.dart_runs([_run(seed=s, final=-0.01 * (s + 1)) for s in range(4)] + [_run(label="b")])
    text = final_plans.table(groups)
    rows = [line for line in text.splitlines() if line.startswith("| Dart1-v0")]
    assert len(rows) == 2 and "| a | 4 | -0.025 |" in rows[0]
    assert rows[0].rstrip(" |").split("| ")[-1].startswith("-0.04 = ")  # the worst run first
