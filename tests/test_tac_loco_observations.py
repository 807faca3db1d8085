"""TAC-LOCO observation groups: the paper's dims, and each privileged term's frame and sign on hand-made states."""

from __future__ import annotations

import math

import pytest
import torch
import warp as wp
from tac_loco_fakes import BODY_MASS, make_tac_loco_env, set_command

from tac_loco.tasks.tac_loco.mdp import observations

PRIVILEGED_DIMS = {
    "body_mass": 1,
    "ee_mass": 1,
    "base_lin_vel": 3,
    "joint_torque": 19,
    "feet_contact": 4,
    "ee_position": 3,
    "ee_orientation": 4,
    "ee_lin_vel": 3,
    "ee_ang_vel": 3,
    "object_position": 3,
    "object_velocity": 3,
    "grasp_forces": 6,
}
PROPRIO_DIMS = {"base_ang_vel": 3, "joint_pos": 19, "joint_vel": 19, "projected_gravity": 3, "last_action": 19}
YAW_90 = [0.0, 0.0, math.sin(math.pi / 4), math.cos(math.pi / 4)]


def close(value: torch.Tensor, expected: list, atol: float = 1e-6) -> None:
    """``value`` equals ``expected`` in every env (a row is broadcast over the envs)."""
    torch.testing.assert_close(value, torch.tensor(expected).expand_as(value), atol=atol, rtol=1e-5)


@pytest.fixture
def env():
    return make_tac_loco_env(2)


def test_group_dims_follow_the_paper_table(env):
    shapes = env.observation_manager.term_shapes
    assert env.observation_manager.group_dims == {
        "policy": (68,),
        "tactile": (768,),
        "history": (630,),
        "privileged": (116,),
    }
    assert shapes["privileged"] == {name: (dim,) for name, dim in {**PRIVILEGED_DIMS, **PROPRIO_DIMS}.items()}
    assert sum(PRIVILEGED_DIMS.values()) + sum(PROPRIO_DIMS.values()) == 116
    assert shapes["policy"] == {
        **{name: (dim,) for name, dim in PROPRIO_DIMS.items()},
        "velocity_command": (2,),
        "ee_position_command": (3,),
    }
    assert shapes["history"] == {name: (10, dim) for name, dim in PROPRIO_DIMS.items()}


def test_without_tactile_and_with_another_history_length():
    env = make_tac_loco_env(2, tactile=False, history_length=3)
    assert list(env.observation_manager.group_dims) == ["policy", "history", "privileged"]
    assert env.observation_manager.group_dims["history"] == (189,)


def test_policy_ends_with_the_commands_and_tactile_passes_the_maps(env):
    set_command(env, "base_velocity", [0.5, -0.2])
    set_command(env, "ee_position", [0.3, 0.1, 0.05])
    obs = env.observation_manager.compute()
    close(obs["policy"][:, -5:], [0.5, -0.2, 0.3, 0.1, 0.05])
    assert torch.equal(obs["tactile"], env.sim.tactile_forces)


def test_history_stacks_the_proprioception_of_the_last_steps(env):
    env.reset()
    for _ in range(3):
        obs, *_ = env.step(torch.full((2, 19), 0.5))
    last_action = obs["history"][:, -190:].view(2, 10, 19)  # the last term's block, oldest frame first
    assert torch.equal(last_action[:, -3:], torch.full((2, 3, 19), 0.5))
    assert torch.equal(last_action[:, :-3], torch.zeros(2, 7, 19))


def test_ee_pose_and_velocity_in_the_body_frame(env):
    data = env.sim.data
    ee = env.sim.ee_body
    data.root_pose[:] = torch.tensor([1.0, 2.0, 0.3, *YAW_90])
    data.body_pose[:, ee] = torch.tensor([1.0, 2.4, 0.5, *YAW_90])
    data.body_vel[:, ee] = torch.tensor([0.0, 1.0, 0.0, 0.0, 0.0, 2.0])
    env.state_cache.clear()  # the state was written by hand (the env empties it after each step)
    close(observations.ee_position_b(env), [0.4, 0.0, 0.2])
    close(observations.ee_orientation_b(env), [0.0, 0.0, 0.0, 1.0])
    close(observations.ee_lin_vel_b(env), [1.0, 0.0, 0.0])
    close(observations.ee_ang_vel_b(env), [0.0, 0.0, 2.0])
    data.root_pose[:, 3:7] = torch.tensor([0.0, 0.0, 0.0, 1.0])
    data.body_pose[:, ee, 3:7] = -torch.tensor(YAW_90)  # the same rotation, other hemisphere
    env.state_cache.clear()
    close(observations.ee_orientation_b(env), YAW_90)


def test_object_relative_state_in_the_ee_frame(env):
    data = env.sim.data
    ee = env.sim.ee_body
    data.body_pose[:, ee] = torch.tensor([1.0, 0.0, 0.5, *YAW_90])
    data.object_pose[:, :3] = torch.tensor([1.0, 0.02, 0.5])
    data.body_vel[:, ee, :3] = torch.tensor([0.3, 0.0, 0.0])
    data.object_vel[:, :3] = torch.tensor([0.3, -0.1, 0.0])
    env.state_cache.clear()
    close(observations.object_position_ee(env), [0.02, 0.0, 0.0])
    close(observations.object_velocity_ee(env), [-0.1, 0.0, 0.0])


def test_grasp_forces_are_normal_then_shear_of_the_force_on_the_object(env):
    sim = env.sim
    roll_180 = torch.tensor([1.0, 0.0, 0.0, 0.0])  # the right pad's frame faces -z of the world
    sim.site_poses[:, 1, 3:7] = roll_180
    sim.data.pad_contact_force[:, 0] = torch.tensor([0.5, 0.2, -10.0])  # squeezed by the object, pushed along +x
    sim.data.pad_contact_force[:, 1] = torch.tensor([0.0, 0.3, 8.0])
    forces = observations.grasp_forces(env)
    assert forces[0].tolist() == pytest.approx([10.0, -0.5, -0.2, 8.0, 0.0, 0.3], abs=1e-6)


def test_body_and_ee_mass_follow_the_randomised_model(env):
    obs = env.observation_manager.compute()["privileged"]
    close(obs[:, :2], BODY_MASS[:2])
    masses = wp.to_torch(env.sim.model.body_mass).view(2, -1)
    masses[1, 1] += 0.3  # what a mass-offset event writes
    obs = env.observation_manager.compute()["privileged"]
    close(obs[:, :2], [BODY_MASS[:2], [BODY_MASS[0], BODY_MASS[1] + 0.3]])


def test_feet_contact_flags(env):
    env.sim.data.foot_contact_force[:] = 0.0
    env.sim.data.foot_contact_force[0, 2, 2] = 30.0
    env.sim.data.foot_contact_force[1, 0, 0] = 0.5  # below the 1 N threshold
    feet = env.observation_manager.compute()["privileged"][:, 24:28]
    assert feet.tolist() == [[0.0, 0.0, 1.0, 0.0], [0.0, 0.0, 0.0, 0.0]]
