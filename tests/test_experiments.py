"""The experiments runner end to end: tiny profile, resume, retries and failures, atomic files, the Ray backend."""

from __future__ import annotations

import dataclasses
import json
import os
import warnings
from pathlib import Path

import pytest

from sb3_rsm.experiments.backends import run_jobs
from sb3_rsm.experiments.cli import main
from sb3_rsm.experiments.pipeline import reproduce
from sb3_rsm.experiments import sweep
from sb3_rsm.experiments.registry import PROFILES, Task, experiments_for
from sb3_rsm.experiments.storage import ResultStore, read_json, write_json_atomic
from sb3_rsm.experiments.sweep import plan_sweep

TINY = PROFILES["tiny"]
_MARKERS = "SB3_RSM_TEST_MARKERS"  # folder where the flaky executor remembers its first attempts


def _quiet(*_args: object) -> None:
    pass


def _cannon_jobs(figures=("4.3",)):
    plan = plan_sweep(experiments_for(list(figures)), TINY, gradient=False, unavailable={})
    return plan, plan.run_jobs()


def test_tiny_profile_end_to_end(tmp_path):
    """Figures 4.3 and 5.3 (all cannon): curves, PNGs, the claims table, the optimum and the gradient table."""
    main(["--figures", "4.3", "5.3", "--profile", "tiny", "--out", str(tmp_path), "--workers", "2", "--no-progress"])
    report = (tmp_path / "report.md").read_text()
    for figure in ("fig4_3.png", "fig5_3.png"):
        assert (tmp_path / figure).stat().st_size > 10_000
    assert "## Figure 4.3" in report and "## Figure 5.3" in report
    assert "The RSM gradient estimator outperforms the baseline on cannon0" in report
    assert "sensor data become more pronounced" in report
    assert "eq. 3.3 closely approximates it" in report
    assert "## Gradient quality" in report and "| cannon1, 2 Sigma_u | initial |" in report
    assert "Projected cost of the **full** profile" in report
    runs = list(tmp_path.glob("runs/*/run_*.json"))
    plan, jobs = _cannon_jobs(("4.3", "5.3"))
    assert len(runs) == len(jobs) and len(plan.cells) == 19  # 4 + 16, less the cannon1 baseline 4.3 and 5.3 share
    result = json.loads(runs[0].read_text())
    assert len(result["scores"]) == TINY.max_updates and len(result["values"]) == TINY.max_updates + 1
    assert not list(tmp_path.glob("**/*.tmp"))


def test_resume_runs_only_missing_results(tmp_path):
    _, jobs = _cannon_jobs()
    store = ResultStore(tmp_path)
    first = run_jobs(jobs, store, workers=2, progress=False)
    assert first.succeeded == len(jobs) == 12
    store.path(jobs[0]).unlink()  # lost
    store.path(jobs[5]).write_text('{"seed": 0, "scores": [1.0')  # torn write of a killed process
    store.path(jobs[7]).write_text(json.dumps({"seed": jobs[7].seed, "scores": [0.0]}))  # wrong length
    (store.path(jobs[3]).parent / ".run_00003.json.abc.tmp").write_text("partial")  # a killed writer's temp file
    again = run_jobs(jobs, store, workers=2, progress=False)
    assert (again.submitted, again.succeeded, again.skipped) == (3, 3, 9)
    assert all(store.is_done(j) for j in jobs)
    assert run_jobs(jobs, store, workers=2, progress=False).submitted == 0


def test_interrupted_sweep_keeps_finished_runs(tmp_path):
    """A sweep killed mid-way (here: after a KeyboardInterrupt in the main loop) keeps what it wrote."""
    _, jobs = _cannon_jobs()
    store = ResultStore(tmp_path)
    with pytest.raises(KeyboardInterrupt):
        run_jobs(jobs, store, workers=1, progress=False, execute=interrupt_midway)
    done = sum(store.is_done(j) for j in jobs)
    assert 1 <= done < len(jobs)
    again = run_jobs(jobs, store, workers=2, progress=False)
    assert again.submitted == len(jobs) - done and all(store.is_done(j) for j in jobs)


def interrupt_midway(job):
    """Executor for the interruption test: the eighth job raises KeyboardInterrupt in the main process."""
    if job.run == 1 and job.estimator == "rsm" and "cannon1" in job.cell_id:
        raise KeyboardInterrupt  # pickled back to the main loop, which re-raises it
    return job.execute()


def flaky(job):
    """Executor for the failure test: run 0 of cannon0/rsm always fails, its run 1 fails once."""
    if "cannon0__rsm" in job.cell_id:
        if job.run == 0:
            raise RuntimeError("injected failure")
        marker = Path(os.environ[_MARKERS]) / "flaky"
        if job.run == 1 and not marker.exists():
            marker.touch()
            raise RuntimeError("injected flaky failure")
    return job.execute()


def dies_once(job):
    """Executor for the broken-pool test: the worker running run 1 of cannon0/rsm dies, the first time."""
    marker = Path(os.environ[_MARKERS]) / "died"
    if "cannon0__rsm" in job.cell_id and job.run == 1 and not marker.exists():
        marker.touch()
        os._exit(3)  # a segfault or the OOM killer, as far as the pool can tell
    return job.execute()


def test_crashing_runs_are_retried_once_and_reported(tmp_path, monkeypatch):
    monkeypatch.setenv(_MARKERS, str(tmp_path / "markers"))
    (tmp_path / "markers").mkdir()
    out = tmp_path / "out"
    outcome = reproduce(
        experiments_for(["4.3"]), TINY, out, workers=2, gradient=False, progress=False, execute=flaky, log=_quiet
    )
    summary = outcome.summary
    failed_key = next(k for k in summary.failed)
    assert summary.failed == [failed_key] and "cannon0__rsm" in failed_key and failed_key.endswith("run_00000")
    assert failed_key in summary.retried  # retried once before being given up
    store = ResultStore(out)
    records = list(store.failures())
    assert len(records) == 1 and records[0]["attempts"] == 2 and "injected failure" in records[0]["error"]
    retried = read_json(out / failed_key.replace("run_00000", "run_00001.json"))
    assert retried is not None and retried["attempts"] == 2  # succeeded on the retry
    report = outcome.report.read_text()
    assert "Jobs that failed twice" in report and failed_key in report
    # a rerun retries the failed job (it is not finished) and, once it succeeds, clears the failure record
    monkeypatch.delenv(_MARKERS)
    again = reproduce(experiments_for(["4.3"]), TINY, out, workers=1, gradient=False, progress=False, log=_quiet)
    assert again.summary.submitted == 1 and not list(store.failures())


def test_dead_worker_breaks_the_pool_and_the_sweep_goes_on(tmp_path, monkeypatch):
    monkeypatch.setenv(_MARKERS, str(tmp_path))
    _, jobs = _cannon_jobs()
    store = ResultStore(tmp_path / "out")
    summary = run_jobs(jobs, store, workers=2, progress=False, execute=dies_once)
    assert (tmp_path / "died").exists() and not summary.failed  # the jobs in flight were retried
    assert any("cannon0__rsm" in k and k.endswith("run_00001") for k in summary.retried)
    assert all(store.is_done(j) for j in jobs)


def test_atomic_write_replaces_whole_files(tmp_path):
    path = tmp_path / "a" / "b.json"
    write_json_atomic(path, {"x": 1})
    write_json_atomic(path, {"x": [2] * 1000})
    assert read_json(path) == {"x": [2] * 1000}
    assert [p.name for p in path.parent.iterdir()] == ["b.json"]
    path.write_text("{not json")
    assert read_json(path) is None and read_json(tmp_path / "missing.json") is None


def test_unavailable_tasks_are_reported_not_run(tmp_path, monkeypatch):
    why = {"Dart1-v0": "ImportError: not finished yet"}
    plan = plan_sweep(experiments_for(["5.7"]), TINY, gradient=True, unavailable=why)
    assert all(job.env_id != "Dart1-v0" for job in plan.all_jobs())
    assert any(job.env_id == "Dart2-v0" for job in plan.run_jobs())
    assert "NoSuchTask-v0" in sweep.check_available([Task("NoSuchTask-v0", "nosuch", "dart")])
    # the whole pipeline with both dart tasks missing: nothing runs, the report says why
    monkeypatch.setattr(sweep, "check_available", lambda tasks: {**why, "Dart2-v0": "ImportError: also not yet"})
    outcome = reproduce(experiments_for(["5.7"]), TINY, tmp_path, gradient=False, progress=False, log=_quiet)
    report = outcome.report.read_text()
    assert outcome.summary.submitted == 0
    assert "not run (dart1, dart2 unavailable)" in report and "ImportError: not finished yet" in report
    assert (tmp_path / "fig5_7.png").exists()


def test_ray_backend_local_runtime(tmp_path):
    pytest.importorskip("ray")
    _, jobs = _cannon_jobs()
    jobs = [j for j in jobs if j.run == 0]
    store = ResultStore(tmp_path)
    summary = run_jobs(jobs, store, backend="ray", workers=2, progress=False)
    assert summary.succeeded == len(jobs) == 4 and not summary.failed
    assert all(store.is_done(j) for j in jobs)
    local = ResultStore(tmp_path / "local")
    run_jobs(jobs, local, workers=2, progress=False)
    for job in jobs:  # the same seeds give the same runs on either backend
        assert store.load(job)["scores"] == local.load(job)["scores"]


def test_a_bad_learning_rate_is_a_config_error_of_its_cell(tmp_path):
    """Caught when the sweep is planned (listed as not run), not inside every run of the cell."""
    import shutil

    from sb3_rsm.zoo import CONFIG_DIR

    for path in CONFIG_DIR.glob("*.yml"):
        shutil.copy(path, tmp_path / path.name)
    text = (tmp_path / "reinforce.yml").read_text()
    (tmp_path / "reinforce.yml").write_text(text.replace("learning_rate:", "learning_rate: '1e-3' #", 1))
    plan = plan_sweep(experiments_for(["4.3"]), TINY, gradient=False, unavailable={}, config_dir=tmp_path)
    assert plan.config_errors and all("learning_rate" in why for why in plan.config_errors.values())
    assert plan.not_run == plan.config_errors


def test_skipped_updates_are_counted_and_the_warning_filters_restored():
    """Issue #16: a run whose steps are all non-finite (sgd with learning_rate 1e308 on the cannon's gradients of
    about 1e4) records every update as skipped; the process's warning filters are left as they were."""
    from sb3_rsm.experiments.runner import HillClimbingJob, run_hill_climbing

    kwargs = dict(learning_rate=1e308, step_rule="sgd", exploration_std=[1.0, 2.0], policy_kwargs=dict(initial_mean=[35, 90]))
    job = HillClimbingJob("c", "Cannon0-v0", "{}", "reinforce", "reinforce", json.dumps(kwargs), 3, 4, "trial", 0, 0)
    filters = list(warnings.filters)
    result = run_hill_climbing(job)
    assert warnings.filters == filters
    assert result["skipped_updates"] == 4 and result["thetas"][-1] == [35, 90]
    fine = run_hill_climbing(dataclasses.replace(job, kwargs=json.dumps({**kwargs, "learning_rate": 1e-5})))
    assert fine["skipped_updates"] == 0 and fine["thetas"][-1] != [35, 90]


def test_report_shows_skipped_updates_and_nonfinite_estimates(tmp_path):
    """The per-cell count of skipped updates reaches the curve table of ``--report-only``; the gradient study records
    its non-finite estimates per method (none on the cannon) and leaves the warning filters alone."""
    from sb3_rsm.experiments.gradient_quality import run_gradient_quality
    from sb3_rsm.experiments.report import _nonfinite_line

    plan = plan_sweep(experiments_for(["4.3"]), TINY, gradient=True, unavailable={})
    store = ResultStore(tmp_path)
    jobs = plan.run_jobs()
    run_jobs(jobs, store, workers=1, progress=False)
    data = read_json(store.path(jobs[0]))
    assert data["skipped_updates"] == 0
    store.save(jobs[0], {**data, "skipped_updates": 2})
    main(["--figures", "4.3", "--profile", "tiny", "--out", str(tmp_path), "--report-only", "--no-progress"])
    report = (tmp_path / "report.md").read_text()
    assert "updates skipped (non-finite step) |" in report
    assert report.count("| 2 (in 1 runs) |") == 1 and report.count(" | 0 |") >= 3
    gradient_job = next(j for j in plan.all_jobs() if j.key.startswith("gradient/"))
    filters = list(warnings.filters)
    gradient = run_gradient_quality(gradient_job)
    assert warnings.filters == filters
    assert gradient["nonfinite"] == dict.fromkeys(json.loads(gradient_job.estimators), 0)
    assert _nonfinite_line([gradient]) == "Non-finite estimates: none."
    assert _nonfinite_line([{**gradient, "nonfinite": {"rsm": 3}}]).endswith(f"rsm: 3 of {gradient['n_batches']}.")
