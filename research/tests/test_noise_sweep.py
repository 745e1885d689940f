"""research/noise_sweep.py's page: ``--report PATH`` writes what it prints, headed by its command line."""

import pytest

from research import noise_sweep


def test_the_report_is_a_page_headed_by_its_command(tmp_path, capsys):
    page = tmp_path / "sweep.md"
    argv = ["--scales", "0", "--batches", "3", "--policies", "initial", "--report", str(page)]
    text = noise_sweep.main(argv)
    lines = page.read_text().splitlines()
    assert page.read_text() == text == capsys.readouterr().out
    assert lines[0].startswith("## ") and lines[1] == ""
    assert lines[2].startswith("`python -m research.noise_sweep --scales 0 --batches 3 --policies initial`;")
    assert any(line.startswith("| 0 | ") for line in lines)


def test_a_quadruped_sweep_has_its_claims_columns_and_the_initial_policy_only(capsys):
    """Quadruped2's verdict columns (figures 4.9/4.10, the gains without noise, 5.8), the thesis protocol's priors."""
    text = noise_sweep.main(["--task", "Quadruped2-v0", "--scales", "0.5", "--batches", "2", "--priors", "thesis"])
    capsys.readouterr()
    tables = [line for line in text.splitlines() if line.startswith(("| scale | expl", "|---", "| 0.5 | "))]
    header, separator, row = tables[:3]
    assert "`noise_scale`" in text.splitlines()[0] and "initial policy" in text and "partly learned" not in text
    assert "initial policy, priors by leave-one-out" in text
    assert header.split(" | ")[-4:] == ["4.9/4.10", "0>s", "5.8", "s |"]
    assert header.count("|") == separator.count("|") == row.count("|")
    assert row.split(" | ")[-3] == "-/-"  # no level 0 in the sweep: no gain without noise to compare with
    with pytest.raises(SystemExit):
        noise_sweep.main(["--task", "Quadruped3-v0", "--policies", "partly learned"])
