"""Test-session set-up that must happen before any test module imports mujoco, and the session's shared fixtures."""

import os
from pathlib import Path
from typing import Any

import pytest

# MuJoCo picks its OpenGL backend when first imported; CI has no display, and EGL works headless.
if not os.environ.get("DISPLAY"):
    os.environ.setdefault("MUJOCO_GL", "egl")

# SB3's logger makes a fresh /tmp/SB3-<timestamp> folder for every learn() without a log folder (thousands per
# test run); one shared folder for the session keeps the machine's temp directory clean.
if "SB3_LOGDIR" not in os.environ:
    import tempfile

    os.environ["SB3_LOGDIR"] = tempfile.mkdtemp(prefix="sb3_rsm_tests_")


@pytest.fixture(scope="session")
def ray_runtime() -> Any:
    """One local Ray runtime of its own (``address="local"``: never another process's, 2 CPUs, no dashboard) for the
    test process; the toy environments go to the actors by value (the actors cannot import the test files).

    Tests that use it carry ``pytest.mark.xdist_group("ray")``: under ``pytest -n 2 --dist loadgroup`` one process
    runs them all, so the suite starts one runtime.
    """
    ray = pytest.importorskip("ray", reason="needs Ray: pip install 'sb3-rsm[distributed]'")
    from ray import cloudpickle

    from tests import toy_envs

    cloudpickle.register_pickle_by_value(toy_envs)
    # the workers import this checkout, and run at the priority of the tests (Ray's default is nice 15)
    root = str(Path(__file__).resolve().parents[1])
    workers = {"PYTHONPATH": os.pathsep.join([root, os.environ.get("PYTHONPATH", "")]), "RAY_worker_niceness": "0"}
    saved = {name: os.environ.get(name) for name in workers}
    os.environ.update(workers)
    try:
        context = ray.init(address="local", num_cpus=2, include_dashboard=False, log_to_driver=False)
    finally:
        for name, value in saved.items():
            if value is None:
                del os.environ[name]
            else:
                os.environ[name] = value
    yield context
    ray.shutdown()
    cloudpickle.unregister_pickle_by_value(toy_envs)
