"""The trial buffer: n complete trials at one policy, ready for a gradient estimator."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

__all__ = ["TrialBuffer", "TrialRecorder"]


@dataclass
class TrialRecorder:
    """One trial in progress in one sub-environment: a row per decision."""

    eligibilities: list[np.ndarray] = field(default_factory=list)  # psi_t, (d,) each
    rewards: list[float] = field(default_factory=list)  # r_t: reward from decision t to the next
    env_steps: int = 0

    def decide(self, eligibility: np.ndarray) -> None:
        self.eligibilities.append(eligibility)
        self.rewards.append(0.0)

    def reward(self, value: float) -> None:
        self.rewards[-1] += value
        self.env_steps += 1


class TrialBuffer:
    """Holds ``n_trials`` complete trials: eligibilities, per-decision rewards, encoded sensors and (when the
    environment reports one, for ``outcome_memory``) the outcome whose negated square is the score.

    Trials with fewer decisions than the longest are padded with zero eligibility
    and zero reward, which leaves every estimator's sums unchanged.

    :param n_trials: trials per update
    :param n_params: d, the number of policy parameters
    """

    def __init__(self, n_trials: int, n_params: int):
        self.n_trials = n_trials
        self.n_params = n_params
        self.reset()

    def reset(self) -> None:
        self._psi: list[np.ndarray] = []
        self._rewards: list[np.ndarray] = []
        self._sensors: list[np.ndarray] = []
        self._outcomes: list[np.ndarray | None] = []
        self.psi_cov: np.ndarray | None = None

    @property
    def size(self) -> int:
        return len(self._psi)

    @property
    def full(self) -> bool:
        return self.size >= self.n_trials

    def add(self, trial: TrialRecorder, sensors: np.ndarray, outcome: np.ndarray | None = None) -> None:
        if self.full:
            raise RuntimeError("TrialBuffer is full; call reset() before adding more trials")
        self._psi.append(np.asarray(trial.eligibilities, dtype=np.float64).reshape(-1, self.n_params))
        self._rewards.append(np.asarray(trial.rewards, dtype=np.float64))
        self._sensors.append(np.asarray(sensors, dtype=np.float64).reshape(-1))
        self._outcomes.append(None if outcome is None else np.asarray(outcome, dtype=np.float64).reshape(-1))

    def arrays(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """psi (n, T, d), rewards (n, T) and sensors (n, d_s) of the stored trials."""
        n, T = self.size, max(len(r) for r in self._rewards)
        psi, rewards = np.zeros((n, T, self.n_params)), np.zeros((n, T))
        for i, (p, r) in enumerate(zip(self._psi, self._rewards, strict=True)):
            psi[i, : len(r)], rewards[i, : len(r)] = p, r
        sensor_dims = {s.size for s in self._sensors}
        if len(sensor_dims) != 1:
            raise ValueError(f"info['sensors'] changed length between trials: {sorted(sensor_dims)}")
        return psi, rewards, np.stack(self._sensors)

    def outcomes(self) -> np.ndarray:
        """The outcomes (n, p) of the stored trials."""
        if any(y is None for y in self._outcomes):
            raise ValueError("a trial in the buffer has no outcome (info['outcome'])")
        return np.stack(self._outcomes)  # type: ignore[arg-type]

    @property
    def scores(self) -> np.ndarray:
        return np.array([r.sum() for r in self._rewards])
