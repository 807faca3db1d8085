"""play.py: a headless rollout writes a valid .rrd with the documented entities; without a display it records to
a file and says where; bad inputs fail in seconds naming the key and leave an existing recording as it was."""

import shutil
import subprocess
import sys
import time
from pathlib import Path

import pytest
import rerun.chunk
from hydra import compose, initialize_config_dir

import play
from tac_loco.policies import PolicyError
from tac_loco.run_checks import RunConfigError

CONFIG_DIR = str(Path(__file__).resolve().parents[1] / "tasks")


def config(*overrides: str):
    with initialize_config_dir(config_dir=CONFIG_DIR, version_base=None):
        return compose(config_name="config", overrides=list(overrides))


def entity_paths(rrd: Path) -> set[str]:
    return {str(chunk.entity_path) for chunk in rerun.chunk.RrdReader(rrd).stream()}


@pytest.fixture(scope="module")
def recording(tmp_path_factory) -> Path:
    rrd = tmp_path_factory.mktemp("play") / "out.rrd"
    play.play(
        config(
            "task=tac_loco", "env.num_envs=2", "sim.device=cpu", "play.steps=30", "play.policy=zero", f"play.rrd={rrd}"
        )
    )
    return rrd


def test_recording_holds_robot_tactile_and_force_entities(recording):
    paths = entity_paths(recording)
    for expected in (
        "/world/env_0/base",
        "/world/env_0/object",
        "/world/env_0/external_force",
        "/tactile/env_0/raw",
        "/tactile/env_0/normalized",
        "/series/env_0/external_force/magnitude",
        "/series/env_0/grasp_force/left",
        "/series/env_0/gripper_width",
        "/events/env_0",
    ):
        assert expected in paths, expected


def test_the_go2_only_task_plays_and_records_only_what_its_scene_has(tmp_path):
    rrd = tmp_path / "go2.rrd"
    play.play(config("task=go2_flat", "env.num_envs=2", "sim.device=cpu", "play.steps=5", "play.policy=zero",
                     f"play.rrd={rrd}"))
    paths = entity_paths(rrd)
    assert {"/world/env_0/base", "/series/env_0/base_velocity/x", "/series/env_0/base_velocity/x_command"} <= paths
    assert not [path for path in paths if path.startswith(("/series/env_0/ee", "/series/env_0/grasp", "/tactile"))]


@pytest.mark.skipif(shutil.which("rerun") is None, reason="the rerun CLI is not on PATH")
def test_rerun_verifies_the_recording(recording):
    result = subprocess.run(["rerun", "rrd", "verify", str(recording)], capture_output=True, text=True, check=False)
    assert result.returncode == 0, result.stderr


def test_missing_checkpoint_names_the_key_and_the_choices(tmp_path):
    with pytest.raises(PolicyError, match=r"play\.policy=.*neither a built-in policy \['zero', 'random'\]"):
        play.play(
            config(
                "task=stand",
                "env.num_envs=1",
                "sim.device=cpu",
                "play.steps=1",
                f"play.policy={tmp_path / 'missing.pt'}",
                f"play.rrd={tmp_path / 'x.rrd'}",
            )
        )


@pytest.mark.parametrize(
    ("override", "message"),
    [
        ("play.rrd=/no/such/dir/x.rrd", r"play\.rrd=.*does not exist"),
        ("play.usd=/no/such/dir/x.usda", r"play\.usd=.*does not exist"),
        ("play.steps=0", r"play\.steps=0 must be >= 1"),
        ("play.spawn=false", r"play\.spawn=false with play\.rrd=null would record nothing"),
    ],
)
def test_bad_keys_fail_in_seconds_naming_the_key(override, message):
    start = time.monotonic()
    with pytest.raises(RunConfigError, match=message):
        play.play(config("task=stand", "env.num_envs=1", "sim.device=cpu", override))
    assert time.monotonic() - start < 5.0, "the check must come before the env build"


def test_existing_recording_survives_a_policy_that_fails_to_load(tmp_path):
    rrd = tmp_path / "keep.rrd"
    rrd.write_bytes(b"an earlier recording")
    broken = tmp_path / "broken.pt"
    broken.write_bytes(b"not a checkpoint")
    with pytest.raises(PolicyError, match=r"play\.policy=.*broken\.pt.*could not be loaded"):
        play.play(
            config(
                "task=stand",
                "env.num_envs=1",
                "sim.device=cpu",
                "play.steps=1",
                f"play.policy={broken}",
                f"play.rrd={rrd}",
            )
        )
    assert rrd.read_bytes() == b"an earlier recording"
    assert sorted(path.name for path in tmp_path.iterdir()) == ["broken.pt", "keep.rrd"]


def test_without_a_display_play_records_to_a_file_and_says_where(tmp_path, monkeypatch, capsys):
    monkeypatch.delenv("DISPLAY", raising=False)
    monkeypatch.delenv("WAYLAND_DISPLAY", raising=False)
    monkeypatch.chdir(tmp_path)
    rrd = play.play(config("task=stand", "env.num_envs=1", "sim.device=cpu", "play.steps=2"))
    assert rrd == tmp_path / "stand_play.rrd" and "/world/env_0/base" in entity_paths(rrd)
    captured = capsys.readouterr()
    assert f"recording to {rrd} instead" in captured.err and f"recording in {rrd}" in captured.out


def test_unknown_override_is_rejected_by_hydra():
    result = subprocess.run(
        [sys.executable, "play.py", "play.stepz=3"],
        capture_output=True,
        text=True,
        cwd=Path(__file__).resolve().parents[1],
        check=False,
    )
    assert result.returncode != 0 and "stepz" in result.stderr


def test_usd_animation_has_time_sampled_bodies(tmp_path):
    from pxr import Usd

    usd = tmp_path / "rollout.usda"
    play.play(
        config(
            "task=stand",
            "env.num_envs=1",
            "sim.device=cpu",
            "play.steps=5",
            f"play.rrd={tmp_path / 'r.rrd'}",
            f"play.usd={usd}",
        )
    )
    stage = Usd.Stage.Open(str(usd))
    base = stage.GetPrimAtPath("/World/env_0/base")
    assert base.IsValid() and stage.GetEndTimeCode() == 4
    assert len(base.GetAttribute("xformOp:translate").GetTimeSamples()) == 5
    assert stage.GetPrimAtPath("/World/env_0/object").IsValid()


def test_play_runs_a_training_checkpoint_and_its_exported_policy(tmp_path):
    import train

    checkpoint = train.train(
        config(
            "task=tac_loco",
            "env.num_envs=2",
            "sim.device=cpu",
            "train.max_iterations=1",
            f"train.log_dir={tmp_path}",
            "train.run_name=run",
        )
    )
    for policy in (checkpoint, checkpoint.parent / "exported" / "policy.pt"):
        rrd = tmp_path / f"{policy.stem}.rrd"
        play.play(
            config(
                "task=tac_loco",
                "env.num_envs=2",
                "sim.device=cpu",
                "play.steps=5",
                f"play.policy={policy}",
                f"play.rrd={rrd}",
            )
        )
        assert "/world/env_0/base" in entity_paths(rrd)
