"""The experiments runner end to end: tiny profile, resume, retries and failures, atomic files, the Ray backend."""

from __future__ import annotations

import dataclasses
import json
import os
import re
import warnings
from pathlib import Path

import numpy as np
import pytest

from sb3_rsm.experiments import sweep
from sb3_rsm.experiments.backends import run_jobs
from sb3_rsm.experiments.claims import claims_for
from sb3_rsm.experiments.cli import main
from sb3_rsm.experiments.pipeline import reproduce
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
    summary = report.split("## Summary of verdicts", 1)[1].split("\n## ", 1)[0]
    marks = ("holds", "**does not hold**", "_inconclusive at this run count_")
    for claim in claims_for({"4.3", "5.3"}):  # every claim is judged, whatever the tiny runs say
        row = next(r for r in summary.splitlines() if f"| {claim.label} |" in r)
        _, _, verdict, cause = row.split(" | ")
        assert verdict.startswith(marks), row
        # a claim that does not hold names a cause or says "not explained"; the others leave the column empty
        assert bool(cause.rstrip(" |")) == verdict.startswith("**does not hold**"), row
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


@pytest.mark.xdist_group("ray")
def test_ray_backend_on_a_running_runtime(ray_runtime, tmp_path):
    """The Ray backend runs on the runtime it finds (the session's), and leaves it running."""
    import ray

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
    assert ray.is_initialized()


def test_a_bad_learning_rate_is_a_config_error_of_its_cell(tmp_path):
    """Caught when the sweep is planned (listed as not run), not inside every run of the cell."""
    import shutil

    from sb3_rsm.config import CONFIG_DIR

    for path in CONFIG_DIR.glob("*.yml"):
        shutil.copy(path, tmp_path / path.name)
    text = (tmp_path / "reinforce.yml").read_text()
    (tmp_path / "reinforce.yml").write_text(text.replace("learning_rate:", "learning_rate: '1e-3' #", 1))
    plan = plan_sweep(experiments_for(["4.3"]), TINY, gradient=False, unavailable={}, config_dir=tmp_path)
    assert plan.config_errors and all("learning_rate" in why for why in plan.config_errors.values())
    assert plan.not_run == plan.config_errors


def test_skipped_updates_are_counted_and_the_warning_filters_restored():
    """A run whose steps are all non-finite (sgd with learning_rate 1e308 on the cannon's gradients of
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


# --- verdicts of the thesis's own claims, --report-only and --list on synthetic results ----------------------------

_FIG43 = (
    "The RSM gradient estimator outperforms the baseline on cannon0",
    "The RSM gradient estimator outperforms the baseline on cannon1",
    "The cannon1 improvement is relatively poor",
)


def _write_synthetic_4_3(out: Path, gains: dict[tuple[str, str], float], noise: float) -> int:
    """Tiny-profile run files of figure 4.3 whose exact values V(theta) rise linearly by ``500 * gain`` (the baseline's
    gain is 1); each run of each cell is shifted by its own N(0, (500 noise)^2). The effect of rsm over the baseline
    is then (gain - 1) / 2 (the AUC of a linear curve is its midpoint). Returns the number of files written."""
    plan = plan_sweep(experiments_for(["4.3"]), TINY, gradient=False, unavailable={})
    store = ResultStore(out)
    rng = np.random.default_rng(0)
    written = 0
    for cell, cell_plan in plan.cells.items():
        gain = gains.get((cell.task.label, cell.estimator), 1.0)
        for run in range(plan.runs(cell)):
            job = cell_plan.job(run)
            values = -1000.0 + 500.0 * gain * np.linspace(0.0, 1.0, job.n_updates + 1) + 500.0 * noise * rng.normal()
            data = {"seed": job.seed, "scores": values[1:].tolist(), "values": values.tolist(), "thetas": []}
            store.save(job, {**data, "seconds": 0.1, "skipped_updates": 0})
            written += 1
    return written


@pytest.mark.parametrize(
    ("gains", "noise", "verdicts"),
    [
        # effects +0.3 on cannon0 and +0.1 on cannon1, as the thesis says
        ({("cannon0", "rsm"): 1.6, ("cannon1", "rsm"): 1.2}, 0.005, ("holds", "holds", "holds")),
        # RSM loses on cannon0 and gains most on cannon1
        ({("cannon0", "rsm"): 0.8, ("cannon1", "rsm"): 1.6}, 0.005, ("does not hold", "holds", "does not hold")),
        # the same effects as the first case buried in run-to-run noise (3 runs per curve)
        ({("cannon0", "rsm"): 1.6, ("cannon1", "rsm"): 1.2}, 5.0, ("inconclusive",) * 3),
    ],
    ids=["as in the thesis", "reversed", "too noisy"],
)
def test_report_only_judges_the_thesis_claims(tmp_path, capsys, monkeypatch, gains, noise, verdicts):
    """``--report-only`` runs nothing and judges the real claims of figure 4.3 on planted results: the verdicts reach
    the command's output, the report's summary and the figure's claim table."""
    from sb3_rsm.experiments import pipeline

    written = _write_synthetic_4_3(tmp_path, gains, noise)
    monkeypatch.setattr(pipeline, "run_jobs", lambda *args, **kwargs: pytest.fail("--report-only ran jobs"))
    main(["--figures", "4.3", "--profile", "tiny", "--out", str(tmp_path), "--report-only", "--no-gradient", "--no-progress"])
    assert len(list(tmp_path.glob("runs/*/run_*.json"))) == written == 12  # nothing ran
    sweeps = read_json(tmp_path / "sweeps.json")
    assert sweeps[-1]["backend"] == "report only" and sweeps[-1]["jobs_run"] == 0
    printed = [line for line in capsys.readouterr().out.splitlines() if line.startswith("   4.3  ")]
    assert len(printed) == 3
    marks = {"holds": "holds", "does not hold": "**does not hold**", "inconclusive": "_inconclusive at this run count_"}
    report = (tmp_path / "report.md").read_text()
    summary = report.split("## Summary of verdicts", 1)[1].split("\n## ", 1)[0]
    for text, line, verdict in zip(_FIG43, printed, verdicts, strict=True):
        assert text in line
        assert line.split("  ")[-1].split(" (")[0] == verdict, line
        row = next(r for r in summary.splitlines() if text in r)
        assert row.split(" | ")[2].split(" (")[0] == marks[verdict], row
        assert row.endswith("| not explained |" if verdict == "does not hold" else "|  |"), row  # --no-gradient: no causes
    if noise < 0.1:  # the planted effects, measured (the noise adds an SE of 0.004 to each)
        section = report.split("## Figure 4.3", 1)[1]
        for task in ("cannon0", "cannon1"):
            found = re.search(rf"rsm better than baseline on {task}: effect ([-+.0-9]+) \[", section)
            assert found and float(found[1]) == pytest.approx((gains[(task, "rsm")] - 1.0) / 2.0, abs=0.02)


def test_list_prints_the_plan_and_what_is_done_and_writes_nothing(tmp_path, capsys, monkeypatch):
    written = _write_synthetic_4_3(tmp_path, {}, 0.005)
    next(tmp_path.glob("runs/cannon0__baseline__*/run_00000.json")).unlink()
    before = sorted(p.relative_to(tmp_path) for p in tmp_path.rglob("*"))
    main(["--list", "--figures", "4.3", "--profile", "tiny", "--out", str(tmp_path), "--no-gradient"])
    out = capsys.readouterr().out.splitlines()
    assert [line.split(":")[0] for line in out[:3]] == [f"profile {name}" for name in PROFILES]
    assert out[0] == f"profile tiny: {TINY.description}; runs {TINY.runs}"
    assert "figure 4.3: Baseline vs RSM gradient estimators on cannon0 and cannon1" in out
    plan_line = "tiny, normalized step: {} curves, {} jobs, {} already in " + str(tmp_path)
    assert plan_line.format(4, 12, written - 1) in out  # 2 tasks x 2 estimators x 3 runs
    assert not any(line.startswith("not run:") for line in out)
    assert sorted(p.relative_to(tmp_path) for p in tmp_path.rglob("*")) == before  # no report, no sweeps.json
    # the gradient study adds 2 policies x 2 tasks; an unavailable task drops its jobs and is listed with the reason
    main(["--list", "--figures", "4.3", "--profile", "tiny", "--out", str(tmp_path)])
    assert plan_line.format(4, 16, written - 1) in capsys.readouterr().out.splitlines()
    monkeypatch.setattr(sweep, "check_available", lambda tasks: {"Cannon1-v0": "ImportError: test"})
    main(["--list", "--figures", "4.3", "--profile", "tiny", "--out", str(tmp_path)])
    out = capsys.readouterr().out.splitlines()
    assert plan_line.format(2, 8, 5) in out and "not run: Cannon1-v0: ImportError: test" in out
    assert sorted(p.relative_to(tmp_path) for p in tmp_path.rglob("*")) == before
