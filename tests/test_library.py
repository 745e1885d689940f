"""sb3-rsm as a library: where the hyperparameter files are found, and clear errors for a user's mistakes."""

from __future__ import annotations

import shutil
from pathlib import Path

import numpy as np
import pytest
import yaml

from sb3_rsm.config import CONFIG_DIR, config_file, zoo_entry
from sb3_rsm.experiments.registry import PROFILES, experiments_for
from sb3_rsm.experiments.sweep import plan_sweep
from sb3_rsm.zoo import main as zoo_main

ROOT = Path(__file__).resolve().parents[1]


def _copy_configs(folder: Path) -> Path:
    for path in CONFIG_DIR.glob("*.yml"):
        shutil.copy(path, folder / path.name)
    return folder


# --- the hyperparameter files ---------------------------------------------------------------------------------


def test_a_checkout_reads_its_top_level_zoo_configs():
    """The one copy in the repository; the wheel's copy (sb3_rsm/zoo_configs) is tested in test_wheel.py."""
    assert CONFIG_DIR == ROOT / "zoo_configs"
    assert not (ROOT / "sb3_rsm" / "zoo_configs").exists()  # a stale copy would shadow the files edited
    assert config_file("rsm", "fast") == ROOT / "zoo_configs" / "fast" / "rsm.yml"


def test_a_missing_entry_or_key_is_a_config_error_not_a_default(tmp_path):
    """A config without the entry or key an experiment needs is an error, not a silently filled-in default."""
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


# --- silent acceptance -> clear errors -----------------------------------------------------------------------


def test_a_one_entry_initial_mean_for_a_two_parameter_policy_is_an_error():
    import envs  # noqa: F401
    from sb3_rsm import RSM

    with pytest.raises(ValueError, match=r"initial_mean must be a float or have 2 entries .* got 1: \[35\.0\]"):
        RSM("ConstantPolicy", "Cannon1-v0", policy_kwargs=dict(initial_mean=[35.0]))
    with pytest.raises(ValueError, match="exploration_std must be a float or have 2 entries"):
        RSM("ConstantPolicy", "Cannon1-v0", policy_kwargs=dict(exploration_std=[0.3]))
    model = RSM("ConstantPolicy", "Cannon1-v0", policy_kwargs=dict(initial_mean=35.0))  # a float is broadcast
    np.testing.assert_array_equal(model.policy.mean, [35.0, 35.0])


def test_a_model_file_loads_only_through_the_class_that_saved_it(tmp_path):
    import envs  # noqa: F401
    from sb3_rsm import RSM, NaturalPG

    path = tmp_path / "rsm_model"
    RSM("ConstantPolicy", "Cannon0-v0", n_trials=4, seed=0).save(path)
    with pytest.raises(ValueError, match=r"NaturalPG\.load.*saved by RSM \(estimator 'rsm'\).*load it with RSM\.load"):
        NaturalPG.load(path)
    assert RSM.load(path).estimator == "rsm"


def test_learn_after_load_without_env_names_the_fix(tmp_path):
    import envs  # noqa: F401
    from sb3_rsm import REINFORCE

    path = tmp_path / "model"
    REINFORCE("ConstantPolicy", "Cannon0-v0", n_trials=4, seed=0).save(path)
    model = REINFORCE.load(path)
    with pytest.raises(ValueError, match=r"no environment; give one to REINFORCE\.load\(path, env=\.\.\.\) or call set_env"):
        model.learn(8)


def test_n_envs_that_do_not_divide_n_trials_warn_with_both_numbers():
    import warnings

    from stable_baselines3.common.env_util import make_vec_env

    import envs  # noqa: F401
    from sb3_rsm import REINFORCE

    with pytest.warns(UserWarning, match=r"n_envs=4 does not divide n_trials=5: .* runs 8 trials and uses 5"):
        model = REINFORCE("ConstantPolicy", make_vec_env("Cannon0-v0", n_envs=4, seed=0), n_trials=5, seed=0)
    model.learn(150)
    assert model._n_updates == 19  # 8 trials (timesteps) per update: 150 // 8 + 1, not 30
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        REINFORCE("ConstantPolicy", make_vec_env("Cannon0-v0", n_envs=4, seed=0), n_trials=8, seed=0)


@pytest.mark.parametrize(
    ("make", "message"),
    [
        (lambda: _dart(variant=True), "variant must be one of 0, 1, 2, got True"),
        (lambda: _dart(variant=1, sensor_noise_std=-0.1), "sensor_noise_std must be a finite number >= 0"),
        (lambda: _dart(variant=1, actuator_noise_scale=-1.0), "actuator_noise_scale must be a finite number >= 0"),
        (lambda: _dart(variant=1, n_rbf=0), "n_rbf must be an integer >= 1, got 0"),
        (lambda: _quadruped(variant=True), "variant must be one of 0, 1, 2, 3, got True"),
        (lambda: _quadruped(variant=2, n_rbf=0), "n_rbf must be an integer >= 1, got 0"),
        (lambda: _quadruped(variant=2, noise_scale=float("nan")), "noise_scale must be a finite number >= 0"),
    ],
)
def test_environment_arguments_are_checked(make, message):
    with pytest.raises(ValueError, match=message):
        make()


def _dart(**kwargs):
    from envs.dart import DartEnv

    return DartEnv(**kwargs)


def _quadruped(**kwargs):
    from envs.quadruped.env import QuadrupedEnv

    return QuadrupedEnv(**kwargs)


@pytest.mark.parametrize(
    ("module", "argv", "message"),
    [
        ("sb3_rsm.experiments.cli", ["--figures", "nosuchfig"], "argument --figures: unknown figure 'nosuchfig'"),
        ("sb3_rsm.experiments.cli", ["--workers", "0"], "argument --workers: must be >= 1, got 0"),
        ("sb3_rsm.quickstart", ["--seeds", "0"], "argument --seeds: must be >= 2"),
        ("sb3_rsm.quickstart", ["--seeds", "1"], "argument --seeds: must be >= 2"),
    ],
)
def test_experiments_and_quickstart_command_line_mistakes(capsys, tmp_path, module, argv, message):
    import importlib

    main = importlib.import_module(module).main
    code, error = _exit_code_and_error(capsys, lambda: main([*argv, "--out", str(tmp_path)]))
    assert code == 2
    assert message in error and error.startswith(f"python -m {module.removesuffix('.cli')}: error:")
    assert not any(tmp_path.iterdir())  # nothing ran


def test_the_experiments_write_inside_the_working_directory_by_default(monkeypatch):
    import importlib

    import sb3_rsm.experiments.cli as cli

    monkeypatch.delenv("SB3_RSM_EXPERIMENTS", raising=False)
    assert importlib.reload(cli).DEFAULT_OUT == Path("runs") / "experiments"


def test_cannon_video_frames_show_the_shot():
    """VecVideoRecorder (rl-zoo3's record_video) films after DummyVecEnv's automatic reset."""
    from stable_baselines3.common.env_util import make_vec_env

    import envs  # noqa: F401

    venv = make_vec_env("Cannon0-v0", n_envs=1, seed=0, env_kwargs=dict(render_mode="rgb_array"))
    venv.reset()
    blank = venv.render()
    _, _, dones, _ = venv.step(np.array([[45.0, 99.0]]))
    assert dones[0]  # the episode ended and the environment has been reset
    frame = venv.render()

    def trajectory_pixels(image):  # matplotlib's tab:blue (31, 119, 180)
        return int((np.abs(image.astype(int) - [31, 119, 180]).sum(axis=-1) < 60).sum())

    assert trajectory_pixels(blank) == 0
    assert trajectory_pixels(frame) > 100


def test_no_profile_types_a_run_time():
    """A profile's cost is what ``--list`` projects from the runs on disk: neither README's commands, the
    experiments README's profile table nor a profile's description types a wall-clock estimate."""
    import re

    from sb3_rsm.experiments.registry import PROFILES

    timing = re.compile(r"\d+(\.\d+)? ?(min|minutes|h|hours|CPU-h)\b")
    assert timing.search("about 4.5 hours on 2 cores") and timing.search("~15 min")  # the pattern catches both forms
    readme = (ROOT / "README.md").read_text().splitlines()
    table = (ROOT / "sb3_rsm" / "experiments" / "README.md").read_text().splitlines()
    for profile in ("quick", "full"):
        (command,) = [line for line in readme if f"sb3_rsm.experiments --profile {profile} --out" in line]
        (row,) = [line for line in table if line.startswith(f"| `{profile}` |")]
        for text in (command, row, PROFILES[profile].description):
            assert not timing.search(text), text
