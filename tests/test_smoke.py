"""Smoke tests: the README's commands, the benchmarks and the film scripts run end to end on tiny inputs.

Each runs in a subprocess (as a user would start it) from the repository root, with this checkout first on
``PYTHONPATH`` (the venv may have another checkout installed), and must exit 0 and print its key line.
"""

from __future__ import annotations

import functools
import os
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
TIMEOUT = 300  # seconds; a few at most on an idle core, but the CI machine is shared


def _env() -> dict[str, str]:
    env = dict(os.environ)
    env["PYTHONPATH"] = os.pathsep.join([str(ROOT), *filter(None, [env.get("PYTHONPATH")])])
    env.setdefault("MUJOCO_GL", "egl")
    env.setdefault("OMP_NUM_THREADS", "1")
    return env


def _run(*args: str | Path) -> str:
    """Run ``python args...`` from the repository root; return its stdout after checking the exit code."""
    result = subprocess.run(
        [sys.executable, *map(str, args)], cwd=ROOT, env=_env(), capture_output=True, text=True, timeout=TIMEOUT
    )
    assert result.returncode == 0, f"exit code {result.returncode}\nstdout:\n{result.stdout}\nstderr:\n{result.stderr}"
    return result.stdout


@functools.cache
def _rendering_unavailable() -> str | None:
    """Why MuJoCo cannot render offscreen here (``None`` if it can)."""
    code = "import mujoco; mujoco.Renderer(mujoco.MjModel.from_xml_string('<mujoco/>'), 8, 8).close()"
    result = subprocess.run([sys.executable, "-c", code], env=_env(), capture_output=True, text=True, timeout=60)
    if result.returncode == 0:
        return None
    lines = result.stderr.strip().splitlines()
    return lines[-1] if lines else f"exit code {result.returncode}"


def _is_png(path: Path) -> bool:
    return path.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_quickstart_writes_tensorboard_logs_and_the_plot(tmp_path):
    out = _run("-m", "sb3_rsm.quickstart", "--seeds", "2", "--out", tmp_path)
    assert "Cannon1-v0: exact optimum E[d^2] =" in out
    for estimator in ("baseline", "rsm", "natural_rsm", "natural_sensor"):
        assert f"  {estimator} " in out
        assert list((tmp_path / "tb" / f"{estimator}_1").glob("events.out.tfevents.*")), estimator
    assert f"wrote {tmp_path / 'learning_curves.png'} and TensorBoard logs in {tmp_path / 'tb'}" in out
    assert _is_png(tmp_path / "learning_curves.png")


def test_estimators_demo(tmp_path):
    report = tmp_path / "demo.md"
    out = _run("-m", "sb3_rsm.estimators.demo", "--report", report, "--runs", "50")
    assert "12 trials per batch, 50 batches, seed 0" in out
    assert "natural_sensor: tr Cov (MC) =" in out
    for method in ("reinforce", "baseline", "rsm", "natural_rsm", "rsm_sensor"):
        assert f"\n{method} " in out
    text = report.read_text()
    heading = "## The estimators against the thesis's variance formulas\n\n"
    assert text.startswith(heading + "`python -m sb3_rsm.estimators.demo --runs 50`\n")
    assert "\n| `rsm_sensor` | Sigma a | " in text and "\n| with intercept: " in text


def test_benchmark_estimators():
    out = _run("-m", "benchmarks.estimators", "--repeat", "1")
    assert "median of 1 repeats" in out
    assert "methods under 1000 us per call at (20, 10, 24, 8)" in out


def test_benchmark_step_rules(tmp_path):
    report = tmp_path / "step_rules.md"
    out = _run("-m", "benchmarks.step_rules", "--seeds", "1", "--report", report, "--workers", "1")
    assert "5 trials x 30 steps, 1 seeds" in out
    for estimator in ("baseline", "rsm"):
        assert f"{estimator:8s} best plain / best adaptive excess:" in out
    text = report.read_text()
    assert text.startswith("## Fixed-length against plain steps on Cannon0\n\n`python -m benchmarks.step_rules --seeds 1`\n")
    assert "\n| (35 deg, 90 m/s), baseline | " in text and "\n| (35 deg, 90 m/s), rsm | " in text


def test_benchmark_trials(tmp_path):
    report = tmp_path / "trials.md"
    out = _run("-m", "benchmarks.trials", "--reps", "1", "--report", report, "--tasks", "Dart0-v0", "Quadruped0-v0")
    assert "Dart: 12 trials per batch, 1 interleaved rounds" in out
    assert "\nDart0-v0 " in out and "\nQuadruped0-v0 " in out
    assert "Dart1-v0" not in out and "Quadruped1-v0" not in out
    text = report.read_text()
    command = "python -m benchmarks.trials --reps 1 --tasks Dart0-v0 Quadruped0-v0"
    assert text.startswith(f"## Wall time of batches of trials\n\n`{command}`\n")
    assert "\n| Dart0-v0 | " in text and "\n| Quadruped0-v0 | " in text


def test_benchmark_gradient_quality():
    out = _run("-m", "benchmarks.gradient_quality", "--tasks", "Cannon1-v0", "--batches", "2", "--policies", "initial")
    assert "### Cannon1-v0, initial policy" in out
    assert "| baseline | 1.00 |" in out  # the reference row against itself
    outcome_row = next(line for line in out.splitlines() if line.startswith("| outcome memory 6, q = 2 |"))
    assert "n/a" not in outcome_row  # Cannon1 reports its miss, and has the two sensor features q = 2 needs


def test_benchmark_gradient_quality_report(tmp_path):
    report = tmp_path / "results" / "gradient_quality.md"
    args = ("--tasks", "Cannon1-v0", "--batches", "2", "--policies", "initial", "--configs", "rsm ridge=loo")
    out = _run("-m", "benchmarks.gradient_quality", *args[:4], "--report", report, *args[4:])
    text = report.read_text()
    command = (
        "python -m benchmarks.gradient_quality --tasks Cannon1-v0 --batches 2 --policies initial --configs 'rsm ridge=loo'"
    )
    assert text.startswith(f"`{command}` (wall time ")  # the command as run, without --report
    assert "--report" not in text
    assert "### Cannon1-v0, initial policy" in text and "\n| rsm ridge=loo | " in text
    assert text.split("\n", 1)[1] in out  # the same tables as printed


def test_benchmark_sensor_memory(tmp_path):
    report = tmp_path / "sensor_memory.md"
    out = _run(
        *("-m", "benchmarks.sensor_memory"),
        *("--tasks", "Cannon1-v0", "--seeds", "100", "102", "--workers", "1"),
        *("--variants", "baseline", "baseline + memory 10"),
        *("--extra", 'decaying|reinforce|{"learning_rate": "lin_2.0", "step": 0.5}'),
        *("--episodes", "3", "--report", report),
    )
    assert "Seeds 100-101, final policy means scored on 3 episodes from seed 5000000;" in out
    text = report.read_text()
    command = (
        "python -m benchmarks.sensor_memory --tasks Cannon1-v0 --seeds 100 102 --variants baseline "
        '\'baseline + memory 10\' --extra \'decaying|reinforce|{"learning_rate": "lin_2.0", "step": 0.5}\' --episodes 3'
    )
    assert text.startswith("## Learning with the sensor memory: Cannon1-v0\n\n")
    assert text.splitlines()[2] == f"`{command}`"  # quoted for the shell, without --workers and --report
    assert text.strip() in out  # the same page as printed
    assert "| paired difference (p) |" in out
    assert "\n| decaying | " in out
    assert "### Cannon1-v0" in out
    assert "\n| baseline + memory 10 | " in out


@pytest.mark.parametrize(
    ("script", "args", "line"),
    [
        ("film_dart.py", ("--arm-frames", "2", "--flight-frames", "1"), "3 frames of Dart0, good policy"),
        ("film_quadruped.py", ("--frames", "2"), "2 frames of Quadruped0, default gait"),
    ],
)
def test_film_script(tmp_path, script, args, line):
    why = _rendering_unavailable()
    if why is not None:
        pytest.skip(f"MuJoCo cannot render offscreen here: {why}")
    path = tmp_path / "strip.png"
    out = _run(f"scripts/{script}", path, *args, "--width", "64", "--height", "48")
    assert f"{path}: {line}" in out
    assert _is_png(path)
