"""The raw-action report: the share beyond the clip, the quantiles and the checkpoint's exploration std."""

from __future__ import annotations

import json

import pytest
import torch

from tac_loco.eval import action_saturation
from tac_loco.launch import make_task_env
from tac_loco.policies import PolicyError

TASK = "TacLoco-Go2-WX250s-Tactile-v0"


@pytest.fixture(scope="module")
def env():
    return make_task_env(TASK, 2, "cpu", seed=0)


def _constant_gripper(env, value: float):
    """A policy whose gripper action is ``value`` and every other action 0."""
    columns = action_saturation.term_columns(env, "gripper")

    def policy(obs):
        actions = torch.zeros(env.num_envs, env.num_actions)
        actions[:, columns] = value
        return actions

    return policy


@pytest.mark.parametrize(("value", "beyond"), [(-3.0, 1.0), (0.5, 0.0)])
def test_a_gripper_action_past_the_clip_counts_as_beyond_it(env, value: float, beyond: float):
    stats = action_saturation.raw_action_stats(env, _constant_gripper(env, value), "gripper", steps=3)
    assert stats["clip"] == [-1.0, 1.0]
    assert stats["beyond_clip"] == beyond
    assert stats["mean"] == pytest.approx(value)
    assert stats["quantiles"]["p05"] == pytest.approx(value) and stats["quantiles"]["p95"] == pytest.approx(value)


def test_an_unknown_term_is_refused_with_the_allowed_ones(env):
    with pytest.raises(ValueError, match=r"action term 'fingers' is not in this task; allowed: \[.*'gripper'"):
        action_saturation.term_columns(env, "fingers")


def test_a_training_checkpoint_gives_its_exploration_std_and_an_export_none(tmp_path):
    std = torch.arange(19, dtype=torch.float32)
    checkpoint = tmp_path / "model_5.pt"
    torch.save({"actor_state_dict": {action_saturation.STD_KEY: std}, "iter": 5}, checkpoint)
    assert action_saturation.exploration_std(str(checkpoint), slice(18, 19)) == [18.0]
    assert action_saturation.exploration_std("zero", slice(18, 19)) is None
    not_a_checkpoint = tmp_path / "policy.pt"
    torch.save({"weights": std}, not_a_checkpoint)
    assert action_saturation.exploration_std(str(not_a_checkpoint), slice(18, 19)) is None


def test_the_command_prints_one_line_per_policy(capsys):
    rows = action_saturation.main(["zero", "--task", TASK, "--steps", "2", "--num-envs", "2"])
    printed = [json.loads(line) for line in capsys.readouterr().out.splitlines()]  # stdout holds only the rows
    assert printed == rows and len(rows) == 1
    assert rows[0]["policy"] == "zero" and rows[0]["beyond_clip"] == 0.0 and rows[0]["exploration_std"] is None


@pytest.mark.parametrize(("argv", "message"), [
    (["zero", "--steps", "0"], "--steps must be >= 1"),
    (["no_such_policy.pt"], "POLICY='no_such_policy.pt' is neither"),
    (["zero", "--term", "fingers"], "--term 'fingers' is not an action term of TacLoco-Go2-WX250s-Tactile-v0"),
])
def test_bad_arguments_are_refused_before_the_env_is_built(argv, message: str, capsys):
    with pytest.raises((SystemExit, PolicyError)) as raised:
        action_saturation.main(argv)
    text = capsys.readouterr().err if raised.type is SystemExit else str(raised.value)
    assert message in text
