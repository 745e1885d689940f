"""Helpers the benchmarks share: one SB3 log folder per run, and the 95 % interval of a mean over seeds.

SB3's logger makes a fresh ``/tmp/SB3-<timestamp>`` folder for every ``learn()`` that has no log folder of its own,
thousands per benchmark. :func:`share_log_folder` points them all, in this process and in the workers it starts
afterwards, at one temporary folder (unless ``SB3_LOGDIR`` is already set), removed at exit if it stayed empty.
"""

from __future__ import annotations

import atexit
import contextlib
import math
import os
import tempfile
from collections.abc import Sequence

import numpy as np

from envs import _pages as pages


def share_log_folder() -> str:
    """Set ``SB3_LOGDIR`` to one fresh temporary folder unless it is set; return it."""
    if "SB3_LOGDIR" not in os.environ:
        folder = os.environ["SB3_LOGDIR"] = tempfile.mkdtemp(prefix="sb3_rsm_benchmarks_")
        atexit.register(_remove_if_empty, folder)
    return os.environ["SB3_LOGDIR"]


def _remove_if_empty(folder: str) -> None:
    with contextlib.suppress(OSError):  # not empty, or already gone
        os.rmdir(folder)


def ci95(x: Sequence[float] | np.ndarray) -> tuple[float, float]:
    """Mean and t-based 95 % CI half-width over the finite values (:func:`sb3_rsm.experiments.verdicts.mean_estimate`;
    ``nan`` half-width for fewer than two)."""
    from sb3_rsm.experiments.verdicts import mean_estimate

    e = mean_estimate(x)
    return e.mean, (e.half_width if e.n > 1 else math.nan)


def recorded_command(module: str, argv: Sequence[str], dropped: Sequence[str] = ("--out", "--workers", "--report")) -> str:
    """``python -m module argv`` without the options that do not change a benchmark's results
    (:func:`envs._pages.recorded_command`; by default ``--out``, ``--workers`` and ``--report``)."""
    return pages.recorded_command(module, argv, dropped)
