"""Smoke test of benchmarks/peers.py: one tiny-budget run per method, then the table and the plot."""

import importlib.util
import itertools
import json
import math
import sys
from pathlib import Path

import numpy as np
import pytest

_PATH = Path(__file__).resolve().parents[1] / "benchmarks" / "peers.py"
_spec = importlib.util.spec_from_file_location("peers", _PATH)
peers = importlib.util.module_from_spec(_spec)
sys.modules["peers"] = peers  # dataclasses look their module up
_spec.loader.exec_module(peers)


def test_tiny_budget_runs_table_and_plot(tmp_path):
    jobs = [
        peers.Job("Cannon0-v0", "rsm:natural_pg", {}, 0, budget=20),
        peers.Job("Cannon0-v0", "rsm:rsm", {}, 1, budget=20),
        peers.Job("Cannon0-v0", "fast:reinforce", {}, 0, budget=20),
        peers.Job("Cannon0-v0", "ars", {"learning_rate": 1.0, "delta_std": 1.0}, 0, budget=20),
        peers.Job("Cannon0-v0", "cma", {"sigma0": 1.0}, 0, budget=20),
        peers.Job("Cannon0-v0", "ppo", {"learning_rate": 0.03}, 0, budget=20),
    ]
    results = peers.run_all(jobs, workers=1)
    start = peers.Evaluator("Cannon0-v0")(np.array([35.0, 90.0]))
    for r in results:
        assert r["error"] is None, r
        assert r["trials"][0] == 0 and r["trials"][-1] == 20
        assert r["score"][0] == start  # every method starts at the zoo config's initial plan
        assert all(math.isfinite(s) for s in r["score"])
    groups = peers.group_runs(results)
    table = peers.task_table("Cannon0-v0", groups["Cannon0-v0"])
    assert "best sb3-rsm" in table and "(thesis)" in table and "reinforce (fast)" in table
    assert "ars(" in table and "cma(" in table and "ppo(" in table
    summary = peers.summary_table(["Cannon0-v0"], groups).splitlines()
    assert summary[0].startswith("| task | sb3-rsm fast | sb3-rsm thesis | ARS | CMA-ES | PPO |")
    assert summary[2].startswith("| Cannon0-v0 |") and summary[2].count("**") == 2  # one winner, in bold
    peers.plot_task("Cannon0-v0", groups["Cannon0-v0"], tmp_path / "p.png")
    assert (tmp_path / "p.png").stat().st_size > 0


def test_summary_ranks_failed_runs_last_and_fast_keeps_thesis_entries():
    """A configuration with no finite final score never wins; the fast column includes the thesis entries the fast
    profile left unchanged (planned once, under ``rsm:``)."""

    def run(label, method, finals):
        return [
            dict(task="T", method=method, label=label, config={}, seed=s, trials=[0, 10], score=[0.0, f], error=None)
            for s, f in enumerate(finals)
        ]

    results = [
        *run("rsm:reinforce", "rsm:reinforce", [3.0, 3.0]),
        *run("rsm:natural_pg", "rsm:natural_pg", [5.0, 5.0]),  # the fast profile's natural_pg is this entry
        *run("fast:reinforce", "fast:reinforce", [4.0, 4.0]),
        *run("ars", "ars", [math.nan, math.nan]),
    ]
    groups = peers.group_runs(results)
    rows, best_rsm = peers.select(groups["T"])
    assert best_rsm == "rsm:natural_pg" and ("ars", "ars") in rows
    line = next(x for x in peers.summary_table(["T"], groups).splitlines() if x.startswith("| T |"))
    cells = [c.strip() for c in line.split("|")[2:-1]]
    assert cells[0] == "= thesis" and cells[1].startswith("**5") and cells[2].startswith("n/a")
    groups["T"]["fast:reinforce"]["curves"][:, -1] = 6.0
    line = next(x for x in peers.summary_table(["T"], groups).splitlines() if x.startswith("| T |"))
    assert line.split("|")[2].strip().startswith("**6")


def _synthetic_raw(tasks: list[str], methods: list[str], seeds: int = 2) -> list[dict]:
    """Raw results of the runs ``plan_jobs`` plans, with made-up rising curves (no run)."""
    rng = np.random.default_rng(0)
    out = []
    for job in peers.plan_jobs(tasks, seeds, methods):
        score = np.sort(rng.normal(-10.0, 3.0, 5)).tolist()
        thesis = (np.array(score) - 1.0).tolist()
        run = dict(task=job.task, method=job.method, label=job.label, config=job.config, seed=job.seed, error=None)
        out.append(dict(run, trials=[0, 5, 10, 15, 20], score=score, score_thesis=thesis, trials_used=20, seconds=0.01))
    return out


SUBSETS = [list(c) for k in range(1, 6) for c in itertools.combinations(("fast", "rsm", "ars", "cma", "ppo"), k)]


@pytest.mark.parametrize("methods", SUBSETS, ids="-".join)
def test_report_only_for_every_subset_of_methods(tmp_path, monkeypatch, methods):
    """Issue #17: the report (summary, task tables, plots) works for every non-empty ``--methods``; a column not run
    is ``n/a`` and every other column has a score. Cannon1's fast entries all equal the thesis's (no ``fast:`` rows).
    The plots are drawn for the single methods and all five (drawing is most of the time), else only touched."""
    tasks = ["Cannon0-v0", "Cannon1-v0"]
    if 1 < len(methods) < 5:
        monkeypatch.setattr(peers, "plot_task", lambda task, groups, path: path.write_bytes(b"-"))
    (tmp_path / "peers_raw.json").write_text(json.dumps(_synthetic_raw(tasks, methods)))
    peers.main(["--report-only", "--out", str(tmp_path)])
    text = (tmp_path / "peers.md").read_text()
    for task in tasks:
        assert f"### {task} (budget 20 trials" in text
        assert (tmp_path / f"peers_{task}.png").stat().st_size > 0
        row = next(x for x in text.splitlines() if x.startswith(f"| {task} |"))
        cells = dict(zip([m for m, _ in peers.SUMMARY_COLUMNS], [c.strip() for c in row.split("|")[2:-2]], strict=True))
        for method, cell in cells.items():
            if method not in methods:
                assert cell == "n/a", (method, row)
            elif method == "fast" and "rsm" in methods and task == "Cannon1-v0":
                assert cell == "= thesis", row
            else:
                assert cell.lstrip("*")[0] in "-0123456789", (method, row)
        assert row.count("**") == 2  # one winner


def test_fast_alone_plans_the_entries_it_shares_with_the_thesis():
    """Without ``rsm``, ``fast`` runs all three algorithms (on Cannon1 its entries all equal the thesis's)."""
    assert [j.label for j in peers.plan_jobs(["Cannon1-v0"], 1, ["fast"])] == [f"fast:{a}" for a in peers.RSM_ALGOS]
    assert [j.label for j in peers.plan_jobs(["Cannon1-v0"], 1, ["fast", "rsm"])] == [f"rsm:{a}" for a in peers.RSM_ALGOS]
    groups = peers.group_runs(_synthetic_raw(["Cannon1-v0"], ["rsm"]))
    row = peers.summary_table(["Cannon1-v0"], groups, ["rsm"]).splitlines()[2]
    assert row.split("|")[2].strip() == "n/a"  # rsm alone: no fast column, though its entries are the same
    row = peers.summary_table(["Cannon1-v0"], groups, ["fast", "rsm"]).splitlines()[2]
    assert row.split("|")[2].strip() == "= thesis"
