"""One SB3 log folder per benchmark run instead of one per learning run.

SB3's logger makes a fresh ``/tmp/SB3-<timestamp>`` folder for every ``learn()`` that has no log folder of its own,
thousands per benchmark. :func:`share_log_folder` points them all, in this process and in the workers it starts
afterwards, at one temporary folder (unless ``SB3_LOGDIR`` is already set), removed at exit if it stayed empty.
"""

from __future__ import annotations

import atexit
import contextlib
import os
import tempfile


def share_log_folder() -> str:
    if "SB3_LOGDIR" not in os.environ:
        folder = os.environ["SB3_LOGDIR"] = tempfile.mkdtemp(prefix="sb3_rsm_benchmarks_")
        atexit.register(_remove_if_empty, folder)
    return os.environ["SB3_LOGDIR"]


def _remove_if_empty(folder: str) -> None:
    with contextlib.suppress(OSError):  # not empty, or already gone
        os.rmdir(folder)
