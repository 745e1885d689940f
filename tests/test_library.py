"""sb3-rsm as a library: where the hyperparameter files are found, and clear errors for a user's mistakes."""

from __future__ import annotations

import shutil
from pathlib import Path

import pytest
import yaml

from sb3_rsm.experiments.registry import PROFILES, experiments_for
from sb3_rsm.experiments.sweep import plan_sweep
from sb3_rsm.zoo import CONFIG_DIR, config_file, main as zoo_main, zoo_entry

ROOT = Path(__file__).resolve().parents[1]


def _copy_configs(folder: Path) -> Path:
    for path in CONFIG_DIR.glob("*.yml"):
        shutil.copy(path, folder / path.name)
    return folder


# --- the hyperparameter files ---------------------------------------------------------------------------------


def test_a_checkout_reads_its_top_level_zoo_configs():
    """The one copy in the repository; the wheel's copy (sb3_rsm/zoo/configs) is tested in test_wheel.py."""
    assert CONFIG_DIR == ROOT / "zoo_configs"
    assert not (ROOT / "sb3_rsm" / "zoo" / "configs").exists()  # a stale copy would shadow the files edited
    assert config_file("rsm", "fast") == ROOT / "zoo_configs" / "fast" / "rsm.yml"


def test_a_missing_entry_or_key_is_a_config_error_not_a_default(tmp_path):
    """The experiments used to fill in default hyperparameters (a mark in report.md only)."""
    folder = _copy_configs(tmp_path)
    reinforce = yaml.safe_load((folder / "reinforce.yml").read_text())
    del reinforce["Cannon0-v0"]
    (folder / "reinforce.yml").write_text(yaml.safe_dump(reinforce))
    rsm = yaml.safe_load((folder / "rsm.yml").read_text())
    del rsm["Cannon1-v0"]["exploration_std"]
    del rsm["Cannon0-v0"]["policy_kwargs"]
    (folder / "rsm.yml").write_text(yaml.safe_dump(rsm))
    plan = plan_sweep(experiments_for(["4.3"]), PROFILES["tiny"], gradient=False, unavailable={}, config_dir=folder)
    errors = plan.config_errors
    assert set(errors) == {"cannon0 / baseline", "cannon0 / rsm", "cannon1 / rsm"}, errors
    assert "no Cannon0-v0 entry" in errors["cannon0 / baseline"]
    assert "lacks policy_kwargs.initial_mean" in errors["cannon0 / rsm"]
    assert "lacks exploration_std" in errors["cannon1 / rsm"]
    assert len(plan.cells) == 1  # Cannon1 / baseline still runs


def test_a_missing_config_file_or_folder_is_an_error(tmp_path):
    folder = _copy_configs(tmp_path)
    (folder / "rsm.yml").unlink()
    plan = plan_sweep(experiments_for(["4.3"]), PROFILES["tiny"], gradient=False, unavailable={}, config_dir=folder)
    assert set(plan.config_errors) == {"cannon0 / rsm", "cannon1 / rsm"}
    assert all("no hyperparameter file" in why and "rsm.yml" in why for why in plan.config_errors.values())
    with pytest.raises(FileNotFoundError, match="no hyperparameter folder"):
        plan_sweep(experiments_for(["4.3"]), PROFILES["tiny"], gradient=False, unavailable={}, config_dir=tmp_path / "no")


def test_zoo_entry_names_the_file_when_the_env_has_no_entry():
    with pytest.raises(KeyError, match=r"rsm\.yml has no entry 'CartPole-v1'; it has Cannon0-v0"):
        zoo_entry("rsm", "CartPole-v1")


# --- command-line mistakes: one line naming the argument, exit code 2 (argparse's convention) --------------------


def _exit_code_and_error(capsys, run) -> tuple[int, str]:
    with pytest.raises(SystemExit) as info:
        run()
    err = capsys.readouterr().err.strip().splitlines()
    return info.value.code, err[-1] if err else ""


@pytest.mark.parametrize(
    ("argv", "message"),
    [
        (["train", "--env", "NoSuchEnv-v0"], "argument --env: unknown environment 'NoSuchEnv-v0'"),
        (["train", "--algo", "rsm", "--env", "CartPole-v1"], "argument --env: rsm.yml has no entry 'CartPole-v1'"),
        (["enjoy", "--env", "NoSuchEnv-v0"], "argument --env: unknown environment"),
        (["nosuchscript"], "unknown script 'nosuchscript'"),
    ],
)
def test_zoo_command_line_mistakes(capsys, argv, message):
    code, error = _exit_code_and_error(capsys, lambda: zoo_main(argv))
    assert code == 2
    assert message in error and error.startswith("python -m sb3_rsm.zoo")


# --- documentation inside the repository ---------------------------------------------------------------------


def test_docs_are_in_the_repository_and_nothing_links_outside_it():
    for name in ("estimators.md", "environments.md"):
        assert (ROOT / "docs" / name).stat().st_size > 5_000
    text_files = [*ROOT.glob("*.md"), *ROOT.glob("docs/*.md")]
    for folder in ("sb3_rsm", "envs", "tests", "benchmarks", "scripts", "zoo_configs"):
        text_files += [p for p in (ROOT / folder).rglob("*") if p.suffix in (".py", ".md", ".yml", ".sh")]
    marker = "shared/" + "spec"  # split so this file does not match itself
    offenders = [str(p.relative_to(ROOT)) for p in text_files if marker in p.read_text(errors="ignore")]
    assert not offenders
    readme = (ROOT / "README.md").read_text()
    assert "(docs/estimators.md)" in readme and "(docs/environments.md)" in readme
