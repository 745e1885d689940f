"""benchmarks/quiet_logs.py: one shared SB3 log folder, made only when SB3_LOGDIR is unset, removed when empty."""

import os

from tests.benchmark_modules import load_benchmark

quiet_logs = load_benchmark("quiet_logs")


def test_shares_one_folder_and_keeps_a_given_one(monkeypatch, tmp_path):
    monkeypatch.setenv("SB3_LOGDIR", str(tmp_path))
    assert quiet_logs.share_log_folder() == str(tmp_path)  # a folder already set is kept
    monkeypatch.delenv("SB3_LOGDIR")
    folder = quiet_logs.share_log_folder()
    assert os.path.isdir(folder) and os.environ["SB3_LOGDIR"] == folder
    assert quiet_logs.share_log_folder() == folder  # the second call reuses it
    quiet_logs._remove_if_empty(folder)
    assert not os.path.exists(folder)
