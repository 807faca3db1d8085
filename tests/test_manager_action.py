"""Action terms: layout, scale, default offset, clipping, joint-limit clamp, targets written, reset."""

from __future__ import annotations

import numpy as np
import pytest
import torch
from fakes import FakeSimulation, make_fake_env, small_env_cfg

from tac_loco.envs import ManagerBasedRlEnv
from tac_loco.managers import ActionTermCfg
from tac_loco.robots.go2_wx250s import ARM_JOINTS, GRIPPER_JOINT, LEG_JOINTS


def test_layout_follows_config_order():
    env = make_fake_env(2)
    manager = env.action_manager
    assert manager.term_dims == {"legs": 12, "arm": 6, "gripper": 1}
    assert manager.term_slices == {"legs": slice(0, 12), "arm": slice(12, 18), "gripper": slice(18, 19)}
    assert env.num_actions == 19
    assert env.action_space.shape == (2, 19)


def test_targets_are_scaled_offset_and_written():
    env = make_fake_env(2)
    default = env.sim.default_joint_pos
    action = torch.linspace(-1.0, 1.0, 19).expand(2, 19)
    env.step(action)
    scale = torch.tensor([0.25] * 18 + [0.005])
    assert torch.allclose(env.sim.data.joint_target, default + scale * action)
    assert torch.allclose(env.action_manager.term("gripper").targets, default[18:] + 0.005 * action[:, 18:])


def test_targets_clamped_to_joint_limits_and_raw_clip():
    actions = {
        "legs": ActionTermCfg(joint_names=LEG_JOINTS, scale=1.0),
        "arm": ActionTermCfg(joint_names=ARM_JOINTS, scale=1.0, clip=(-0.5, 0.5)),
        "gripper": ActionTermCfg(joint_names=(GRIPPER_JOINT,), scale=1.0, use_default_offset=False),
    }
    env = ManagerBasedRlEnv(small_env_cfg(actions=actions), sim=FakeSimulation(2))
    sim = env.sim
    env.step(torch.full((2, 19), 10.0))
    targets = sim.data.joint_target
    assert torch.allclose(targets[:, :12], sim.joint_limits[:12, 1].expand(2, 12))
    assert torch.allclose(targets[:, 12:18], (sim.default_joint_pos[12:18] + 0.5).expand(2, 6))
    env.step(torch.full((2, 19), 0.3))
    assert torch.allclose(targets[:, 18], torch.full((2,), 0.3))


def test_non_contiguous_joint_selection():
    hips = LEG_JOINTS[0::3]
    others = tuple(j for j in LEG_JOINTS if j not in hips) + ARM_JOINTS + (GRIPPER_JOINT,)
    actions = {"hips": ActionTermCfg(joint_names=hips), "rest": ActionTermCfg(joint_names=others)}
    env = ManagerBasedRlEnv(small_env_cfg(actions=actions), sim=FakeSimulation(2))
    action = torch.zeros(2, 19)
    action[:, :4] = 0.1
    env.step(action)
    offsets = env.sim.data.joint_target - env.sim.default_joint_pos
    assert torch.allclose(offsets[:, 0::3][:, :4], torch.full((2, 4), 0.1))
    assert torch.allclose(offsets[:, 1:3], torch.zeros(2, 2))


def test_wrong_action_shape_is_rejected():
    env = make_fake_env(2)
    with pytest.raises(
        ValueError, match=r"action must have shape \(num_envs, num_actions\) = \(2, 19\), got \(2, 18\)"
    ):
        env.step(torch.zeros(2, 18))
    with pytest.raises(ValueError, match=r"= \(2, 19\), got \(19,\)"):
        env.step(env.single_action_space.sample())
    with pytest.raises(TypeError, match="action must be a torch.Tensor or a numpy array, got list"):
        env.step([[0.0] * 19] * 2)


def test_numpy_actions_are_converted_to_float32_on_the_device():
    env = make_fake_env(2)
    action = env.action_space.sample()
    assert action.dtype == np.float32 and action.shape == (2, 19)
    env.step(action)
    assert torch.equal(env.action_manager.action, torch.from_numpy(action))
    env.step(action.astype(np.float64))
    assert env.action_manager.action.dtype == torch.float32


def test_reset_clears_last_actions_of_reset_envs_only():
    env = make_fake_env(3)
    env.step(torch.ones(3, 19))
    env.step(torch.full((3, 19), 2.0))
    manager = env.action_manager
    manager.reset(torch.tensor([False, True, False]))
    assert manager.action[:, 0].tolist() == [2.0, 0.0, 2.0]
    assert manager.prev_action[:, 0].tolist() == [1.0, 0.0, 1.0]
