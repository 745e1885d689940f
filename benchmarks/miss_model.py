"""Prototype (beyond the thesis, not in the package): Dart2's gradient from a model of the signed miss.

Run ``python benchmarks/miss_model.py --seeds 600 --first-seed 1000 --workers 2 --final-episodes 1000`` to learn
Dart2-v0 with the fast ``natural_pg`` entry, its gradient replaced from the ``--first-update``-th update on by the
one below, and score it as ``benchmarks/peers.py`` does (the other options are peers.py's; the output directory
holds the same files). ``--final-seed 5000000`` scores on the screening block instead of the benchmark's.

The score is -d^2 of the vertical miss d, which the environment reports (``info["miss"]``) but no estimator of
the package reads. The miss is close to linear in the exploration, while its square is not, and the slope of the
miss changes slowly from one update to the next, while its mean does not. So the last ``--memory`` K updates'
trials fit d on [one intercept per update, z, r, r^2, r^3, z r] (z the exploration in std units, r the standardised
release offset; a ridge on all but the intercepts), which gives the slope at each release time, dd/dz(r) = J + G r.
The gradient per exploration std is the chain rule with the current batch's own misses,
g = -2 mean_i d_i (J + G r_i): the memory never holds the current batch, so J, G and d_i are independent. Before
the memory is full enough the entry's own estimator runs (without sensor memory, whose fit would see the miss).
It is biased by the drift of the plan over the memory's updates, and it uses more than the score, which the peers
do not get; docs/peers.md gives its runs.
"""

from __future__ import annotations

import argparse
import sys
from collections import deque
from dataclasses import replace
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
import peers

RELEASE_POWERS = 3  # the sensor encoding's powers of the release offset (Dart2's default)


def design(z: np.ndarray, r: np.ndarray, n_updates: int, update: int) -> np.ndarray:
    """Rows [one-hot intercept of the update, z, r, r^2, r^3, z r] of one update's trials."""
    intercepts = np.zeros((len(r), n_updates))
    intercepts[:, update] = 1.0
    powers = np.column_stack([r**k for k in range(1, RELEASE_POWERS + 1)])
    return np.hstack([intercepts, z, powers, z * r[:, None]])


class MissModel:
    """The last ``size`` updates' trials (z in std units, release offsets r, signed misses d) and the miss's
    slope dd/dz(r) = J + G r fitted on them.

    :param size: K, how many updates are remembered
    :param min_updates: no fit before the memory holds this many updates
    :param ridge: the ridge on every coefficient but the intercepts, relative to the mean information of all
    """

    def __init__(self, size: int = 6, min_updates: int = 5, ridge: float = 1e-3):
        if not 1 <= min_updates <= size:
            raise ValueError(f"need 1 <= min_updates <= size, got {min_updates=} and {size=}")
        self.size, self.min_updates, self.ridge = size, min_updates, ridge
        self.updates: deque[tuple[np.ndarray, np.ndarray, np.ndarray]] = deque(maxlen=size)

    def add(self, z: np.ndarray, r: np.ndarray, d: np.ndarray) -> None:
        self.updates.append((np.asarray(z, float), np.asarray(r, float), np.asarray(d, float)))

    def slopes(self) -> tuple[np.ndarray, np.ndarray] | None:
        """(J, G), each (dim,), or None while the memory holds fewer than ``min_updates`` updates."""
        if len(self.updates) < self.min_updates:
            return None
        K, dim = len(self.updates), self.updates[0][0].shape[1]
        X = np.vstack([design(z, r, K, k) for k, (z, r, _) in enumerate(self.updates)])
        d = np.concatenate([d for _, _, d in self.updates])
        normal = X.T @ X
        penalty = np.full(X.shape[1], self.ridge * float(np.mean(np.diag(normal))))
        penalty[:K] = 0.0
        coefficients = np.linalg.solve(normal + np.diag(penalty), X.T @ d)
        return coefficients[K : K + dim], coefficients[K + dim + RELEASE_POWERS :]


def miss_gradient(J: np.ndarray, G: np.ndarray, r: np.ndarray, d: np.ndarray) -> np.ndarray:
    """Gradient of E[-d^2] per exploration std: -2 mean_i d_i (J + G r_i)."""
    return -2.0 * np.mean(d[:, None] * (J[None, :] + r[:, None] * G[None, :]), axis=0)


def install(size: int, min_updates: int, ridge: float) -> None:
    """Patch the dart environment (its sensors gain the signed miss as a last column, which the patched
    estimator call strips) and the algorithm's estimator call, for the learning runs of this process and of the
    worker processes it forks."""
    from envs.dart.dart_env import DartEnv
    from sb3_rsm.common import episodic

    env_init, env_step = DartEnv.__init__, DartEnv.step

    def init(self, *args, **kwargs):
        env_init(self, *args, **kwargs)
        self.sensor_dim += 1

    def step(self, action):
        obs, reward, terminated, truncated, info = env_step(self, action)
        info["sensors"] = np.append(info["sensors"], info["miss"])
        return obs, reward, terminated, truncated, info

    DartEnv.__init__, DartEnv.step = init, step
    estimate_with_stats = episodic.estimate_with_stats
    algorithm = episodic.EpisodicPolicyGradient
    train = algorithm.train

    def patched_train(self):
        patched_estimate.model = self  # the estimator call below needs the exploration std and the memory
        train(self)

    def patched_estimate(method, psi, rewards, psi_cov, sensors=None, **options):
        model = patched_estimate.model
        if not hasattr(model, "miss_model"):  # one memory per learning run
            model.miss_model = MissModel(size, min_updates, ridge)
        memory = model.miss_model
        std = model.policy.exploration_std
        z, r, d = psi[:, 0, :] * std, sensors[:, 0], sensors[:, -1]  # psi = z / std (one decision per trial)
        stats = estimate_with_stats(method, psi, rewards, psi_cov, sensors[:, :-1], **options)
        slopes = memory.slopes()
        if slopes is not None:
            g = miss_gradient(*slopes, r, d)
            stats = replace(stats, gradient=std * g if method in episodic.NATURAL_METHODS else g / std)
        memory.add(z, r, d)
        return stats

    algorithm.train, episodic.estimate_with_stats = patched_train, patched_estimate


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0], add_help=False)
    parser.add_argument("--memory", type=int, default=6, help="K: the updates whose trials fit the slope")
    parser.add_argument("--first-update", type=int, default=6, help="the first update that uses the model")
    parser.add_argument("--ridge", type=float, default=1e-3)
    parser.add_argument("--final-seed", type=int, default=peers.FINAL_SEED)
    args, rest = parser.parse_known_args(argv)
    if not 2 <= args.first_update <= args.memory + 1:
        parser.error(f"--first-update must be in 2..--memory + 1, got {args.first_update}")
    install(args.memory, args.first_update - 1, args.ridge)
    peers.FINAL_SEED = args.final_seed
    import sb3_rsm.zoo as zoo

    entry = zoo.zoo_entry

    def without_sensor_memory(algo, env_id, profile="thesis"):
        config = entry(algo, env_id, profile)
        return {**config, "sensor_memory": 0} if env_id == "Dart2-v0" else config

    zoo.zoo_entry = without_sensor_memory
    peers.main(["--tasks", "Dart2-v0", "--methods", "fast", "--labels", "fast:natural_pg", *rest])


if __name__ == "__main__":
    main()
