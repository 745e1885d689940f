"""``python -m benchmarks.tuned``: the choice on design seeds, the held-out plan, resuming, the shared job files
and the report's verdict."""

import json

import pytest

from benchmarks import tuned, untuned
from benchmarks.peers import methods as adapters
from benchmarks.peers.methods import ARS_GRID, CMA_GRID
from benchmarks.peers.protocol import Job


def _run(task, method, seed, final, config=None, label=None):
    job = Job(task, method, config or {}, seed)
    return dict(task=task, method=method, label=label or job.label, config=config or {}, seed=seed, trials=[0, 10],
                score=[-10.0, final], final=final, final_episodes=0, final_theta=[0.0], seconds=0.1,
                error=None)  # fmt: skip


def _planted_screen() -> list[dict]:
    """CMA-ES: sigma0=3 best on average, though sigma0=1 has the single best seed; ARS: the last grid point best,
    one with a diverged seed that would be best on its finite ones; sb3-rsm: fast:rsm best."""
    runs = [_run("Cannon1-v0", "cma", s, f, dict(sigma0=1.0)) for s, f in ((0, -1.0), (1, -9.0))]
    runs += [_run("Cannon1-v0", "cma", s, f, dict(sigma0=3.0)) for s, f in ((0, -4.0), (1, -4.0))]
    for i, config in enumerate(ARS_GRID):
        runs += [_run("Cannon1-v0", "ars", s, -10.0 + i, config) for s in (0, 1)]
    runs[-4]["final"] = float("nan")  # the next-to-last grid point: one diverged run
    runs[-3]["final"] = 100.0
    runs += [_run("Cannon1-v0", f"fast:{a}", s, f) for a, f in (("reinforce", -3.0), ("rsm", -2.0)) for s in (0, 1)]
    return runs


def test_the_choice_is_the_best_design_seed_mean():
    choices = tuned.choose(_planted_screen())["Cannon1-v0"]
    assert choices["cma"]["label"] == "cma(sigma0=3)" and choices["cma"]["score"] == -4.0
    assert choices["cma"]["screened"] == len(CMA_GRID) and choices["cma"]["seeds"] == [0, 1]
    assert choices["ars"]["config"] == ARS_GRID[-1] and choices["ars"]["screened"] == len(ARS_GRID)
    assert choices["fast"]["label"] == "fast:rsm" and choices["fast"]["method"] == "fast:rsm"


def test_the_screen_runs_each_grid_on_the_design_seeds_and_the_held_out_seeds_are_others():
    tasks = ["Cannon1-v0", "Dart1-v0", "Quadruped2-v0", "Swimmer-v5"]
    screen = tuned.screen_plan(tasks, ["fast", "ars", "cma", "pgpe", "ppo"], 200)
    for task in tasks:
        jobs = [j for j in screen if j.task == task]
        assert {j.seed for j in jobs} == set(range(5 if task.startswith("Quadruped") else 10))
        for method in ("ars", "cma", "pgpe", "ppo"):
            configs = [j.config for j in jobs if j.method == method and j.seed == 0]
            assert configs == tuned.grid(task, method)
    assert len([j for j in screen if j.task == "Cannon1-v0" and j.method == "ars" and j.seed == 0]) == len(ARS_GRID)
    assert not [j for j in screen if j.task == "Swimmer-v5" and j.method in ("pgpe", "ppo")]  # as the peers run
    choices = tuned.choose([dict(_run(j.task, j.method, j.seed, 0.0, j.config), label=j.label) for j in screen])
    held = tuned.held_out_plan(choices, tasks, 200)
    for task in tasks:
        held_seeds = {j.seed for j in held if j.task == task}
        assert held_seeds == set(range(50_000, 50_000 + (40 if task in ("Dart1-v0", "Quadruped2-v0") else 10)))
        assert not held_seeds & {j.seed for j in screen if j.task == task}
        assert {j.label for j in held if j.task == task} == {c["label"] for c in choices[task].values()}
    assert {j.final_episodes for j in held if j.task in ("Dart1-v0", "Swimmer-v5")} == {200}
    assert {j.final_episodes for j in held if j.task == "Cannon1-v0"} == {0}


def _paths(out, jobs):
    fingerprint = untuned.defaults_fingerprint()
    return {untuned.job_path(out, j, fingerprint): j for j in jobs}


def test_the_fast_runs_are_the_untuned_benchmarks_and_the_peers_runs_are_apart_from_them(tmp_path):
    task = "Dart1-v0"
    untuned_jobs = _paths(tmp_path, untuned.plan([task], ["cma", "ars", "pgpe", "bo"], None, 50_000, 200, False, True))
    screen = tuned.screen_plan([task], list(tuned.METHODS), 200)
    labels: dict[str, list[str]] = {}
    for j in screen:
        if j.label not in labels.setdefault(tuned.family(j.method), []):
            labels[tuned.family(j.method)].append(j.label)
    for pick in (0, -1):  # every method's first grid point chosen, then its last
        chosen = {options[pick] for options in labels.values()}
        runs = [dict(_run(j.task, j.method, j.seed, float(j.label in chosen), j.config), label=j.label) for j in screen]
        held = _paths(tmp_path, tuned.held_out_plan(tuned.choose(runs), [task], 200))
        assert {j.label for j in held.values()} == chosen
        fast = {p for p, j in held.items() if j.method.startswith("fast:")}
        assert fast and fast <= set(untuned_jobs)  # read from an untuned OUT that ran --with-tuned
        shared = {p for p in set(held) & set(untuned_jobs) if p not in fast}
        # BO's untuned run is its grid's first point with the same adapter: the one peer run the two share
        assert all(held[p].method == "bo" and held[p] == untuned_jobs[p] for p in shared) and bool(shared) == (pick == 0)
        assert untuned.RUNNERS["bo"] is adapters.RUNNERS["bo"]
        for p, j in held.items():
            if j.method in ("cma", "ars", "pgpe", "ppo"):
                assert p not in untuned_jobs and p.parent.name == j.label.replace(" ", "") != j.method


def test_the_report_names_the_best_method_and_whether_it_is_apart(tmp_path):
    screen = _planted_screen()
    held = [_run("Cannon1-v0", "cma", s, -4.0 + 0.1 * (s % 2), dict(sigma0=3.0)) for s in range(50_000, 50_010)]
    held += [_run("Cannon1-v0", "cma", s, 50.0, dict(sigma0=1.0)) for s in range(50_000, 50_010)]  # not chosen
    held += [_run("Cannon1-v0", "ars", s, -6.0 + 0.1 * (s % 3), ARS_GRID[-1]) for s in range(50_000, 50_010)]
    held += [_run("Cannon1-v0", "fast:rsm", s, -1.0 + 0.2 * (s % 2)) for s in range(50_000, 50_010)]
    raw = dict(tasks=["Cannon1-v0"], screen=screen, held_out=held)
    text = tuned.report_text(raw, "## header")
    row = next(line for line in text.splitlines() if line.startswith("| Cannon1-v0 | 0-1 |"))
    assert "**-0.9 ± 0.075** (`fast:rsm`; fast entry (docs/tuning.md))" in row
    assert "(`cma(sigma0=3)`; 2 screened)" in row and "(`ars(learning_rate=3, delta_std=2)`; 6 screened)" in row
    assert row.endswith("| sb3-rsm; apart from CMA-ES (p = 2.7e-19) |")
    # the short table: the best peer is CMA-ES (-3.95), not ARS (-5.9), nor the unchosen sigma0=1 runs at +50
    summary = next(line for line in text.splitlines() if line.startswith("| Cannon1-v0 | -0.9 ± 0.075"))
    assert summary == (
        "| Cannon1-v0 | -0.9 ± 0.075 (`fast:rsm`) | CMA-ES -3.95 ± 0.038 (`cma(sigma0=3)`, 2) | "
        "sb3-rsm; apart from CMA-ES (p = 2.7e-19) |"
    )
    held[-1]["final"] = -30.0  # one bad seed: sb3-rsm still first by its mean, the intervals now overlap
    row = next(line for line in tuned.report_text(raw, "").splitlines() if line.startswith("| Cannon1-v0 | 0-1 |"))
    assert row.split("|")[-2].startswith(" sb3-rsm; overlaps CMA-ES (p = 0.")
    assert "| Cannon1-v0 | CMA-ES | **`cma(sigma0=3)`** | -4 ± 0 | 0-1 | 0 |" in text
    assert "| Cannon1-v0 | ARS | `ars(learning_rate=3, delta_std=1)` | 100 | 0-1 | 1 |" in text


@pytest.mark.slow
def test_quick_run_resumes_and_report_only_rewrites_it(tmp_path, monkeypatch):
    out = tmp_path / "t"
    argv = ["--quick", "--tasks", "Cannon1-v0", "--methods", "fast", "cma", "--workers", "1", "--out", str(out)]
    tuned.main([*argv, "--report", str(tmp_path / "page.md")])
    text = (out / "tuned.md").read_text()
    assert (tmp_path / "page.md").read_text() == text and text.startswith("## Tuned")
    assert "`python -m benchmarks.tuned --quick --tasks Cannon1-v0 --methods fast cma` (" in text.splitlines()[2]
    raw = json.loads((out / "tuned_raw.json").read_text())
    assert {r["seed"] for r in raw["screen"]} == {0, 1} and {r["seed"] for r in raw["held_out"]} == {50_000, 50_001}
    assert all(r["error"] is None for r in raw["screen"] + raw["held_out"])
    assert len(raw["held_out"]) == 2 * 2  # the chosen fast entry and CMA-ES configuration, 2 seeds each
    ran: list = []
    run_tuned = tuned.run_tuned
    monkeypatch.setattr(tuned, "run_tuned", lambda job: ran.append(job.label) or run_tuned(job))
    tuned.main(argv)
    assert ran == [] and (out / "tuned.md").read_text() == text  # every run on disk: nothing runs
    stored = sorted((out / "jobs" / "Cannon1-v0" / "cma(sigma0=1)").glob("*.json"))
    stored[0].unlink()
    tuned.main(argv)
    assert ran == ["cma(sigma0=1)"] and (out / "tuned.md").read_text() == text  # the same seed, the same run
    tuned.main(["--report-only", "--out", str(out)])
    assert (out / "tuned.md").read_text() == text
