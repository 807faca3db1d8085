"""play.py: a headless rollout writes a valid .rrd with the documented entities; bad inputs fail clearly."""

import shutil
import subprocess
import sys
from pathlib import Path

import pytest
import rerun.chunk
from hydra import compose, initialize_config_dir

import play

CONFIG_DIR = str(Path(__file__).resolve().parents[1] / "tasks")


def config(*overrides: str):
    with initialize_config_dir(config_dir=CONFIG_DIR, version_base=None):
        return compose(config_name="config", overrides=list(overrides))


def entity_paths(rrd: Path) -> set[str]:
    return {str(chunk.entity_path) for chunk in rerun.chunk.RrdReader(rrd).stream()}


@pytest.fixture(scope="module")
def recording(tmp_path_factory) -> Path:
    rrd = tmp_path_factory.mktemp("play") / "out.rrd"
    play.play(config("task=tac_loco", "env.num_envs=2", "sim.device=cpu", "play.steps=30", "play.policy=zero",
                     f"play.rrd={rrd}"))  # fmt: skip
    return rrd


def test_recording_holds_robot_tactile_and_force_entities(recording):
    paths = entity_paths(recording)
    for expected in ("/world/env_0/base", "/world/env_0/object", "/world/env_0/external_force",
                     "/tactile/env_0/raw", "/tactile/env_0/normalized", "/series/env_0/external_force/magnitude",
                     "/series/env_0/grasp_force/left", "/series/env_0/gripper_width", "/events/env_0"):  # fmt: skip
        assert expected in paths, expected


@pytest.mark.skipif(shutil.which("rerun") is None, reason="the rerun CLI is not on PATH")
def test_rerun_verifies_the_recording(recording):
    result = subprocess.run(["rerun", "rrd", "verify", str(recording)], capture_output=True, text=True)
    assert result.returncode == 0, result.stderr


def test_missing_checkpoint_and_unknown_policy_name_the_choices(tmp_path):
    with pytest.raises(FileNotFoundError, match=r"neither a built-in policy \['zero', 'random'\]"):
        play.play(config("task=stand", "env.num_envs=1", "sim.device=cpu", "play.steps=1",
                         f"play.policy={tmp_path / 'missing.pt'}", f"play.rrd={tmp_path / 'x.rrd'}"))  # fmt: skip


def test_unwritable_output_path_is_reported(tmp_path):
    with pytest.raises(PermissionError, match="does not exist or is not writable"):
        play.play(config("task=stand", "env.num_envs=1", "sim.device=cpu", "play.steps=1",
                         f"play.rrd={tmp_path / 'no_such_dir' / 'x.rrd'}"))  # fmt: skip


def test_unknown_override_is_rejected_by_hydra():
    result = subprocess.run([sys.executable, "play.py", "play.stepz=3"], capture_output=True, text=True,
                            cwd=Path(__file__).resolve().parents[1])  # fmt: skip
    assert result.returncode != 0 and "stepz" in result.stderr


def test_usd_animation_has_time_sampled_bodies(tmp_path):
    from pxr import Usd

    usd = tmp_path / "rollout.usda"
    play.play(config("task=stand", "env.num_envs=1", "sim.device=cpu", "play.steps=5", f"play.rrd={tmp_path / 'r.rrd'}",
                     f"play.usd={usd}"))  # fmt: skip
    stage = Usd.Stage.Open(str(usd))
    base = stage.GetPrimAtPath("/World/env_0/base")
    assert base.IsValid() and stage.GetEndTimeCode() == 4
    assert len(base.GetAttribute("xformOp:translate").GetTimeSamples()) == 5
    assert stage.GetPrimAtPath("/World/env_0/object").IsValid()


def test_play_runs_a_training_checkpoint_and_its_exported_policy(tmp_path):
    import train

    checkpoint = train.train(config("task=tac_loco", "env.num_envs=2", "sim.device=cpu", "train.max_iterations=1",
                                    f"train.log_dir={tmp_path}", "train.run_name=run"))  # fmt: skip
    for policy in (checkpoint, checkpoint.parent / "exported" / "policy.pt"):
        rrd = tmp_path / f"{policy.stem}.rrd"
        play.play(config("task=tac_loco", "env.num_envs=2", "sim.device=cpu", "play.steps=5", f"play.policy={policy}",
                         f"play.rrd={rrd}"))  # fmt: skip
        assert "/world/env_0/base" in entity_paths(rrd)
