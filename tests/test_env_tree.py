"""Hydra's env tree: every plain setting of a task's env config has a command-line key that reaches the built env
in train.py, play.py and evaluate.py; mistakes are named before anything is built; checkpoints keep their tree."""

import json
import subprocess
import sys
from pathlib import Path

import pytest
import torch
from hydra import compose, initialize_config_dir
from hydra.errors import ConfigCompositionException

import play
import tac_loco.launch
import train
from tac_loco.env_tree import apply_env_tree, env_cfg_transform, env_tree, env_tree_changes, env_tree_differences
from tac_loco.eval import evaluation
from tac_loco.launch import make_task_env, task_env_cfg, task_file_ids
from tac_loco.run_checks import RunConfigError

ROOT = Path(__file__).resolve().parents[1]
TASK_ID = "TacLoco-Go2-WX250s-Tactile-v0"
WEIGHT = "env.rewards.manip.terms.force_moderation.weight"
PULL_RANGE = "env.events.object_pull.params.threshold_range"
DURATION_RANGE = "env.commands.ee_position.params.duration_range"
OVERRIDES = (f"{WEIGHT}=-0.01", f"{PULL_RANGE}=[9,9.5]", f"{DURATION_RANGE}=[3,6]", "env.episode_length_s=15")
"""A reward weight, an event range, a command range and the episode length, as a user types them."""


def config(*overrides: str):
    with initialize_config_dir(config_dir=str(ROOT / "tasks"), version_base=None):
        return compose(config_name="config", overrides=["sim.device=cpu", *overrides])


def assert_overrides_reached(env) -> None:
    """``OVERRIDES`` in the managers' term configs and in what the terms drew at the reset."""
    assert env.reward_manager.cfg["manip"].terms["force_moderation"].weight == -0.01
    assert env.event_manager.cfg["object_pull"].params["threshold_range"] == (9.0, 9.5)
    assert env.command_manager.cfg["ee_position"].params["duration_range"] == (3.0, 6.0)
    assert env.max_episode_length_s == 15.0
    threshold = env.event_manager.get_term("object_pull").threshold
    duration = env.command_manager.get_term("ee_position").duration
    assert bool(((threshold >= 9.0) & (threshold <= 9.5)).all()), threshold
    assert bool(((duration >= 3.0) & (duration <= 6.0)).all()), duration


class Captured:
    """``make_task_env`` that keeps the env it built."""

    def __init__(self) -> None:
        self.env = None

    def __call__(self, *args, **kwargs):
        self.env = make_task_env(*args, **kwargs)
        return self.env


def test_overrides_reach_the_built_env():
    env = make_task_env(TASK_ID, 4, "cpu", seed=0, cfg_transform=env_cfg_transform(config(*OVERRIDES)))
    assert_overrides_reached(env)


def test_play_builds_the_env_with_the_overrides(tmp_path, monkeypatch):
    captured = Captured()
    monkeypatch.setattr(play, "make_task_env", captured)
    play.play(config("env.num_envs=2", "play.steps=1", f"play.rrd={tmp_path / 'out.rrd'}", *OVERRIDES))
    assert_overrides_reached(captured.env)


def test_evaluate_runs_an_ablation_with_a_changed_range(monkeypatch):
    captured = Captured()
    monkeypatch.setattr(evaluation, "make_task_env", captured)
    overrides = [override for override in OVERRIDES if not override.startswith("env.episode_length_s")]
    summary = evaluation.evaluate(
        config("env.num_envs=2", "eval.episodes=2", "eval.traces=1", "env.episode_length_s=0.2", *overrides)
    )
    assert summary["episodes"] == 2
    assert captured.env.max_episode_length_s == 0.2
    assert captured.env.command_manager.cfg["ee_position"].params["duration_range"] == (3.0, 6.0)


def test_unknown_env_key_is_named():
    with pytest.raises(ConfigCompositionException, match="env.rewards.manip.terms.nope"):
        config("env.rewards.manip.terms.nope.weight=1")
    added = config("+env.rewards.manip.terms.force_moderation.nope=1")  # Hydra lets "+" add a key; we do not
    with pytest.raises(RunConfigError, match=r"env\.rewards\.manip\.terms\.force_moderation\.nope is not a setting"):
        env_cfg_transform(added)


@pytest.mark.parametrize(
    ("entry", "module", "overrides"),
    [
        ("train", tac_loco.launch, ()),
        ("play", play, ("play.rrd=out.rrd",)),
        ("evaluate", evaluation, ()),
    ],
)
def test_wrong_type_is_named_before_anything_is_built(entry, module, overrides, monkeypatch):
    def refuse(*args, **kwargs):
        raise AssertionError("the env was built")

    monkeypatch.setattr(module, "make_task_env", refuse)
    run = {"train": train.train, "play": play.play, "evaluate": evaluation.evaluate}[entry]
    message = (
        r"env\.events\.object_pull\.params\.threshold_range=5 has type int; expected a list of floats like the "
        r"default \[0\.5, 10\.0\]"
    )
    with pytest.raises(RunConfigError, match=message):
        run(config(f"{PULL_RANGE}=5", *overrides))


def test_wrong_types_name_the_key_the_value_and_the_expected_type():
    cases = {
        "env.episode_length_s=abc": r"env\.episode_length_s='abc' has type str; expected float like the default 8\.5",
        "env.scene.physics.decimation=2.5": r"decimation=2\.5 has type float; expected int like the default 4",
        "env.actions.legs.clip=[1,2,3]": r"clip=\[1, 2, 3\] has type list; expected a list of 2 floats or null",
        f"{WEIGHT}=true": r"weight=True has type bool; expected float",
    }
    for override, message in cases.items():
        with pytest.raises(RunConfigError, match=message):
            env_cfg_transform(config(override))


def test_the_tree_is_the_factories_plain_data_and_applies_as_a_no_op():
    for name, task_id in task_file_ids(ROOT / "tasks" / "task").items():
        cfg, fresh = task_env_cfg(task_id), task_env_cfg(task_id)
        tree = env_tree(cfg)
        assert config(f"task={name}").env.keys() == {*tree, "num_envs"}, name
        apply_env_tree(cfg, tree)
        assert cfg == fresh and cfg.scene.robot is not fresh.scene.robot, name  # equal, not rebuilt from fresh
    tree = env_tree(task_env_cfg(TASK_ID))
    assert "func" not in tree["rewards"]["manip"]["terms"]["slip"]  # functions stay in Python
    assert "mjcf_path" not in tree["scene"]["robot"]  # and so do file paths
    assert "seed" not in tree and not {"num_envs", "device"} & set(tree["scene"])  # set by the run


def test_edits_keep_the_config_types_and_rerun_their_checks():
    cfg = task_env_cfg(TASK_ID)
    gains = env_tree(cfg)["scene"]["robot"]["actuators"]["legs"]["stiffness"]
    apply_env_tree(cfg, {"actions": {"legs": {"clip": [-1, 1]}},
                         "scene": {"robot": {"actuators": {"legs": {"stiffness": [30] * len(gains)}}}}})
    assert cfg.actions["legs"].clip == (-1.0, 1.0)
    assert cfg.scene.robot.actuators["legs"].stiffness == (30.0,) * len(gains)  # a frozen dataclass, replaced
    with pytest.raises(RunConfigError, match=r"env\.scene\.robot\.actuators\.legs\.joint_names: .* 12 values for 1"):
        apply_env_tree(cfg, {"scene": {"robot": {"actuators": {"legs": {"joint_names": ["FL_hip_joint"]}}}}})
    with pytest.raises(RunConfigError, match=r"env\.scene\.num_envs is not in the env tree: env\.num_envs sets it"):
        apply_env_tree(cfg, {"scene": {"num_envs": 3}})


def test_differences_name_each_key_with_both_values():
    trained = {"episode_length_s": 8.5, "events": {"pull": {"params": {"range": [0, 1]}}}}
    current = {"episode_length_s": 15.0, "events": {"pull": {"params": {"range": [0, 1]}}, "push": {"mode": "reset"}}}
    assert env_tree_differences(trained, current) == [
        "env.episode_length_s: trained 8.5, here 15.0",
        "env.events.push: trained absent, here a mapping",
    ]


def test_changes_map_each_changed_leaf_to_its_value_and_leave_out_removed_keys():
    default = {"episode_length_s": 8.5, "events": {"pull": {"params": {"range": [0, 1], "gone": 2}}}}
    current = {"episode_length_s": 15.0, "events": {"pull": {"params": {"range": [10, 10]}}, "push": {"mode": "reset"}}}
    assert env_tree_changes(default, current) == {
        "env.episode_length_s": 15.0,
        "env.events.pull.params.range": [10, 10],
        "env.events.push": {"mode": "reset"},
    }
    assert env_tree_changes(current, current) == {}


def test_cfg_job_prints_the_agent_and_env_trees():
    result = subprocess.run(
        [sys.executable, str(ROOT / "train.py"), "task=tac_loco_proprio", "agent.algorithm.beta_steps=77",
         "env.episode_length_s=15", "--cfg", "job"],
        capture_output=True, text=True, timeout=300, check=True,
    )
    out = result.stdout
    assert "\nagent:\n" in out and "beta_steps: 77" in out and "history_encoder_dims" in out
    assert "\nenv:\n" in out and "episode_length_s: 15" in out and "threshold_range:" in out
    assert "force_moderation:" in out and "num_envs: null" in out and "func:" not in out


@pytest.fixture(scope="module")
def trained(tmp_path_factory) -> Path:
    """A one-iteration run trained with env and agent overrides; its last checkpoint."""
    overrides = (f"{WEIGHT}=-0.01", "env.episode_length_s=12", "env.observations.policy.terms.joint_vel.scale=0.1",
                 "agent.algorithm.beta_steps=123")
    log_dir = tmp_path_factory.mktemp("logs")
    return train.train(config("env.num_envs=2", "train.max_iterations=1", f"train.log_dir={log_dir}",
                              "train.export=false", *overrides))


def resume(checkpoint: Path, monkeypatch, *overrides: str):
    """Resume ``checkpoint`` for one iteration with ``overrides`` typed on the command line; the env it built and
    the resumed run's checkpoint."""
    captured = Captured()
    monkeypatch.setattr(tac_loco.launch, "make_task_env", captured)
    monkeypatch.setattr(train, "_command_line_overrides", lambda: list(overrides))
    resumed = train.train(config("env.num_envs=2", "train.max_iterations=1", f"train.resume={checkpoint}",
                                 "train.export=false", *overrides))
    return captured.env, torch.load(resumed, weights_only=False)["infos"]["config"]


def test_the_run_keeps_its_env_tree(trained):
    saved = torch.load(trained, weights_only=False)["infos"]["config"]
    assert saved["env"]["rewards"]["manip"]["terms"]["force_moderation"]["weight"] == -0.01
    assert "weight: -0.01" in (trained.parent / "config.yaml").read_text()


def test_resume_rebuilds_the_env_with_the_saved_tree(trained, monkeypatch):
    env, saved = resume(trained, monkeypatch)
    assert env.reward_manager.cfg["manip"].terms["force_moderation"].weight == -0.01
    assert env.max_episode_length_s == 12.0
    assert saved["agent"]["algorithm"]["beta_steps"] == 123  # and the learner with the saved agent tree


def test_an_override_on_resume_wins_over_the_saved_tree(trained, monkeypatch):
    overrides = (f"{WEIGHT}=-0.02", "agent.algorithm.beta_steps=7", "train.fresh_envs=true")
    env, saved = resume(trained, monkeypatch, *overrides)
    assert env.reward_manager.cfg["manip"].terms["force_moderation"].weight == -0.02
    assert env.max_episode_length_s == 12.0  # the keys not overridden stay the checkpoint's
    assert saved["env"]["rewards"]["manip"]["terms"]["force_moderation"]["weight"] == -0.02
    assert saved["agent"]["algorithm"]["beta_steps"] == 7


def test_an_exact_resume_refuses_other_env_settings_but_takes_the_printed_ones(trained, monkeypatch):
    """Its env state holds values built from the settings (the reward manager's scaled weights): they would hold in
    part only. The resume command train.py prints repeats the run's overrides, which are the saved values."""
    with pytest.raises(RunConfigError, match=rf"would undo part of {WEIGHT}.*train\.fresh_envs=true"):
        resume(trained, monkeypatch, f"{WEIGHT}=-0.02")
    env, _ = resume(trained, monkeypatch, f"{WEIGHT}=-0.01")
    assert env.reward_manager.cfg["manip"].terms["force_moderation"].weight == -0.01


def test_export_builds_the_env_the_checkpoint_was_trained_in(trained, tmp_path):
    from tac_loco.export import export_checkpoint

    spec = json.loads(export_checkpoint(trained, tmp_path)["spec"].read_text())
    scales = {(t["group"], t["name"]): t["scale"] for segment in spec["input"]["segments"] for t in segment["terms"]}
    assert scales["policy", "joint_vel"] == pytest.approx(0.1) and scales["history", "joint_vel"] == 0.05


def test_a_policy_acting_in_another_env_says_where_it_differs(trained, capsys):
    from tac_loco.rl.checkpoint import runner_from_checkpoint

    runner_from_checkpoint(trained, make_task_env(TASK_ID, 1, "cpu", seed=0))
    err = capsys.readouterr().err
    assert f"{WEIGHT}: trained -0.01, here -0.005" in err and "env.episode_length_s: trained 12, here 8.5" in err
