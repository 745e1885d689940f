"""Tiny environments for testing the algorithms' plumbing."""

from __future__ import annotations

from typing import Any

import gymnasium as gym
import numpy as np
from gymnasium import spaces


class TargetChainEnv(gym.Env):
    """T decisions per trial; decision t earns -(a_t - target_t)^2 (+ optional Gaussian noise).

    A multi-decision task with a known optimum (every action at its target), for the
    time-variant estimators. Sensors (optional) report the reward noise exactly.
    """

    def __init__(self, n_decisions: int = 3, noise_std: float = 0.0, with_sensors: bool = False):
        super().__init__()
        self.n_decisions, self.noise_std = n_decisions, noise_std
        self.targets = np.linspace(1.0, 2.0, 2)
        self.action_space = spaces.Box(-10.0, 10.0, shape=(2,), dtype=np.float64)
        self.observation_space = spaces.Box(0.0, 1.0, shape=(1,), dtype=np.float64)
        self.sensor_dim = 1 if with_sensors else 0
        self.decisions_per_trial = n_decisions
        self._t = 0
        self._noise_sum = 0.0

    def _obs(self) -> np.ndarray:
        return np.array([self._t / self.n_decisions])

    def reset(self, *, seed: int | None = None, options: dict[str, Any] | None = None):
        super().reset(seed=seed)
        self._t, self._noise_sum = 0, 0.0
        return self._obs(), {"sensors": np.zeros(self.sensor_dim)}

    def step(self, action: np.ndarray):
        noise = self.noise_std * self.np_random.standard_normal()
        self._noise_sum += noise
        reward = -float(np.sum((np.asarray(action) - self.targets * (1 + self._t)) ** 2)) + noise
        self._t += 1
        done = self._t >= self.n_decisions
        info = {"sensors": np.full(self.sensor_dim, self._noise_sum)}
        return self._obs(), reward, done, False, info


class FaultyEnv(gym.Wrapper):
    """Makes the reward (or the sensors) of the ``bad_trial``-th trial non-finite."""

    def __init__(self, env: gym.Env, bad_trial: int, where: str = "reward"):
        super().__init__(env)
        self.bad_trial, self.where, self._trial = bad_trial, where, 0
        self.sensor_dim = getattr(env.unwrapped, "sensor_dim", 0)

    def step(self, action):
        obs, reward, terminated, truncated, info = self.env.step(action)
        if self._trial == self.bad_trial:
            if self.where == "reward":
                reward = float("nan")
            else:
                info = {**info, "sensors": np.full_like(info["sensors"], np.inf)}
        if terminated or truncated:
            self._trial += 1
        return obs, reward, terminated, truncated, info


class _OneStepPlanEnv(gym.Env):
    """One-step trials of a 2-D plan a with the target (1, -0.5); no random stream, no observation to speak of."""

    def __init__(self):
        super().__init__()
        self.target = np.array([1.0, -0.5])
        self.action_space = spaces.Box(-10.0, 10.0, shape=(2,), dtype=np.float64)
        self.observation_space = spaces.Box(0.0, 1.0, shape=(1,), dtype=np.float64)

    def reset(self, *, seed: int | None = None, options: dict[str, Any] | None = None):
        super().reset(seed=seed)
        return np.zeros(1), {}


class SensedBumpsEnv(_OneStepPlanEnv):
    """One-step trials; score -|a - target|^2 + 0.5 s_1 - 0.3 s_2 with s = (cos 17 a_1, sin 13 a_2) reported as sensors.

    Deterministic (no random stream of its own), so a saved and reloaded model continues exactly; the sensors
    explain fast ripples of the score, which is what the sensor memory learns.
    """

    sensor_dim = 2

    def step(self, action: np.ndarray):
        a = np.asarray(action, dtype=np.float64)
        sensors = np.array([np.cos(17 * a[0]), np.sin(13 * a[1])])
        score = -float(np.sum((a - self.target) ** 2)) + 0.5 * sensors[0] - 0.3 * sensors[1]
        return np.zeros(1), score, True, False, {"sensors": sensors, "score": score}


class MissEnv(_OneStepPlanEnv):
    """One-step trials scored -|y|^2 of a 2-D outcome y = (a - target) (1 + 0.5 s) with the sensor s = cos(17 a_1).

    Declares ``outcome_dim`` and reports ``info["outcome"]`` = y, for ``outcome_memory``; deterministic, so a saved
    and reloaded model continues exactly. ``score_offset`` breaks the score = -|y|^2 contract (for the error test).
    """

    sensor_dim = 1
    outcome_dim = 2

    def __init__(self, score_offset: float = 0.0):
        super().__init__()
        self.score_offset = score_offset

    def step(self, action: np.ndarray):
        a = np.asarray(action, dtype=np.float64)
        s = np.cos(17 * a[1])
        y = (a - self.target) * (1 + 0.5 * s)
        score = -float(y @ y) + self.score_offset
        return np.zeros(1), score, True, False, {"sensors": np.array([s]), "outcome": y, "score": score}
