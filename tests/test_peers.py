"""Smoke test of benchmarks/peers.py: one tiny-budget run per method, then the table and the plot."""

import importlib.util
import math
import sys
from pathlib import Path

import numpy as np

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
