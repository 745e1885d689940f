"""research/noise_sweep.py's page: ``--report PATH`` writes what it prints, headed by its command line."""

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
