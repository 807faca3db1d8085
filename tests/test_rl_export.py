"""Exported TorchScript and ONNX policies match the torch actor's deployment (history) path; the JSON spec."""

from __future__ import annotations

import json

import numpy as np
import pytest
import torch
from onnx.reference import ReferenceEvaluator
from test_rl_fake_env import FakeTwoGroupEnv

from tac_loco.rl import TacLocoActor, export_policy, tac_loco_train_cfg
from tac_loco.robots.go2_wx250s import ACTUATED_JOINTS


def _trained_looking_actor(tactile: bool, gripper: bool) -> tuple[TacLocoActor, FakeTwoGroupEnv]:
    """An actor with non-trivial normalisation statistics, so the export must carry them."""
    torch.manual_seed(3)
    cfg = tac_loco_train_cfg(tactile=tactile, gripper=gripper)
    env = FakeTwoGroupEnv(num_envs=7, num_actions=19 if gripper else 18, tactile=tactile)
    actor_cfg = {k: v for k, v in cfg["actor"].items() if k != "class_name"}
    actor = TacLocoActor(env.get_observations(), cfg["obs_groups"], "actor", env.num_actions, **actor_cfg)
    stats = env.get_observations().apply(lambda x: 3.0 * x + 1.5)
    actor.update_normalization(stats)
    actor.eval()
    return actor, env


@pytest.mark.parametrize(("tactile", "gripper"), [(True, True), (False, False)])
def test_exported_policies_match_torch(tmp_path, tactile: bool, gripper: bool) -> None:
    actor, env = _trained_looking_actor(tactile, gripper)
    default_pose = {joint: 0.1 * i for i, joint in enumerate(ACTUATED_JOINTS)}
    paths = export_policy(actor, tmp_path, action_scale=0.25, default_joint_pos=default_pose)
    obs = env.get_observations()
    groups = ["policy", *(["tactile"] if tactile else []), "history"]
    flat = torch.cat([obs[g] for g in groups], dim=-1)
    with torch.no_grad():
        expected = actor(obs)

    scripted = torch.jit.load(str(paths["torchscript"]))
    torch.testing.assert_close(scripted(flat), expected)
    (onnx_actions,) = ReferenceEvaluator(str(paths["onnx"])).run(None, {"obs": flat.numpy()})
    np.testing.assert_allclose(onnx_actions, expected.numpy(), rtol=1e-4, atol=1e-5)

    spec = json.loads(paths["spec"].read_text())
    assert spec["control_hz"] == 50 and spec["input"]["dim"] == flat.shape[1]
    assert [s["name"] for s in spec["input"]["segments"]] == ["proprio_commands", *groups[1:-1], "history"]
    for segment, group in zip(spec["input"]["segments"], groups, strict=True):
        assert segment["dim"] == obs[group].shape[1]
    first = spec["input"]["segments"][0]["normalization"]
    np.testing.assert_allclose(first["mean"], actor.obs_normalizer.mean.numpy(), rtol=1e-6)
    num_actions = 19 if gripper else 18
    assert spec["actions"]["joints"] == list(ACTUATED_JOINTS[:num_actions])
    assert spec["actions"]["scale"] == [0.25] * num_actions
    assert spec["actions"]["default_joint_pos"] == [default_pose[j] for j in ACTUATED_JOINTS[:num_actions]]


def test_export_rejects_a_mismatched_action_mapping(tmp_path) -> None:
    actor, _ = _trained_looking_actor(tactile=False, gripper=True)
    with pytest.raises(ValueError, match="Default pose"):
        export_policy(actor, tmp_path, action_scale=0.25, default_joint_pos=[0.0] * 18)
