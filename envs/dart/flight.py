"""The dart's ballistic flight from the hand tip to the board's plane, in closed form (Lawrence 2009, section 3.2)."""

from typing import NamedTuple

import numpy as np

__all__ = ["Flight", "fly_to_board"]


class Flight(NamedTuple):
    """Where a released dart meets the board's plane.

    :param reached: whether it gets there (moving towards the board and still above the floor).
    :param miss: signed vertical miss ``z_hit - z_board`` (m); ``nan`` when not reached.
    :param flight_time: time from release to the board's plane (s); ``inf`` when not reached.
    :param hit_height: height at the board's plane (m); ``nan`` when not reached.
    """

    reached: bool
    miss: float
    flight_time: float
    hit_height: float


def fly_to_board(
    position: np.ndarray, velocity: np.ndarray, board_x: float, board_z: float, gravity: float, floor_z: float = 0.0
) -> Flight:
    """Projectile motion without drag from a release ``position`` / ``velocity`` (x forward, z up; m, m/s).

    The dart reaches the board's plane ``x = board_x`` at ``T = (board_x - x0) / vx`` if it moves towards it.
    Its height ``z(t) = z0 + vz t - g t^2 / 2`` is concave, so it stays above the floor on ``[0, T]`` exactly when
    it is still above the floor at ``T``; otherwise it lands first and never reaches the board.
    """
    x0, z0 = float(position[0]), float(position[-1])
    vx, vz = float(velocity[0]), float(velocity[-1])
    if not (np.isfinite([x0, z0, vx, vz]).all() and vx > 0.0 and x0 < board_x and z0 > floor_z):
        return Flight(False, float("nan"), float("inf"), float("nan"))
    t = (board_x - x0) / vx
    z = z0 + vz * t - 0.5 * gravity * t * t
    if z < floor_z:
        return Flight(False, float("nan"), float("inf"), float("nan"))
    return Flight(True, z - board_z, t, z)
