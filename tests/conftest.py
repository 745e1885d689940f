"""Test-session set-up that must happen before any test module imports mujoco."""

import os

# MuJoCo picks its OpenGL backend when first imported; CI has no display, and EGL works headless.
if not os.environ.get("DISPLAY"):
    os.environ.setdefault("MUJOCO_GL", "egl")
