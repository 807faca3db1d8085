"""The reusable term functions on hand-set fake-sim states."""

from __future__ import annotations

import math

import pytest
import torch
from fakes import make_fake_env

from tac_loco.envs import mdp
from tac_loco.robots.go2_wx250s import ARM_JOINTS, LEG_JOINTS


def test_base_frame_quantities_of_a_rolled_and_yawed_base():
    env = make_fake_env(2)
    data = env.sim.data
    half = math.pi / 4
    data.root_pose[0, 3:7] = torch.tensor([math.sin(half), 0.0, 0.0, math.cos(half)])  # roll +90 deg
    data.root_pose[1, 3:7] = torch.tensor([0.0, 0.0, math.sin(half), math.cos(half)])  # yaw +90 deg
    data.root_vel[:] = torch.tensor([1.0, 0.0, 0.0, 0.0, 0.0, 0.5])
    assert torch.allclose(mdp.projected_gravity(env), torch.tensor([[0.0, -1.0, 0.0], [0.0, 0.0, -1.0]]), atol=1e-6)
    assert torch.allclose(mdp.base_lin_vel(env)[1], torch.tensor([0.0, -1.0, 0.0]), atol=1e-6)
    assert torch.allclose(mdp.base_ang_vel(env)[0], torch.tensor([0.0, 0.5, 0.0]), atol=1e-6)
    assert mdp.flat_orientation_l2(env).tolist() == pytest.approx([1.0, 0.0], abs=1e-6)


def test_joint_selections_and_deviation():
    env = make_fake_env(2)
    env.sim.data.joint_pos[:, 12:18] += 0.1
    assert torch.allclose(mdp.joint_pos_rel(env, ARM_JOINTS), torch.full((2, 6), 0.1))
    assert mdp.joint_pos_rel(env).shape == (2, 19)
    assert mdp.joint_deviation_l1(env, ARM_JOINTS).tolist() == pytest.approx([0.6, 0.6])
    assert mdp.joint_deviation_l1(env, LEG_JOINTS).tolist() == [0.0, 0.0]
    hips = LEG_JOINTS[0::3]
    env.sim.data.joint_torque[:, 0::3][:, :4] = 2.0
    assert mdp.joint_torques_l2(env, hips).tolist() == [16.0, 16.0]


def test_foot_contact_and_height_shapes():
    env = make_fake_env(2)
    env.sim.data.foot_contact_force[0, 1, 2] = 5.0
    assert mdp.foot_contact(env).tolist() == [[0.0, 1.0, 0.0, 0.0], [0.0, 0.0, 0.0, 0.0]]
    assert mdp.base_height(env).shape == (2, 1)


def test_reset_joints_returns_state_within_limits():
    env = make_fake_env(64)
    ids = torch.arange(64)
    state = mdp.reset_joints_around_default(env, ids, position_range=(-5.0, 5.0), velocity_range=(-1.0, 1.0))
    assert set(state) == {"joint_pos", "joint_vel"} and state["joint_pos"].shape == (64, 19)
    lower, upper = env.sim.joint_limits.unbind(-1)
    assert (state["joint_pos"] >= lower).all() and (state["joint_pos"] <= upper).all()
    assert state["joint_vel"].abs().max() <= 1.0 and state["joint_vel"].std() > 0.1
