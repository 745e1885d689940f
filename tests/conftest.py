"""Test-session set-up that must happen before any test module imports mujoco."""

import os

# MuJoCo picks its OpenGL backend when first imported; CI has no display, and EGL works headless.
if not os.environ.get("DISPLAY"):
    os.environ.setdefault("MUJOCO_GL", "egl")

# SB3's logger makes a fresh /tmp/SB3-<timestamp> folder for every learn() without a log folder (thousands per
# test run); one shared folder for the session keeps the machine's temp directory clean.
if "SB3_LOGDIR" not in os.environ:
    import tempfile

    os.environ["SB3_LOGDIR"] = tempfile.mkdtemp(prefix="sb3_rsm_tests_")
