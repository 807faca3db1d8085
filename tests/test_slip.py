"""Slip is the object's velocity relative to the gripper at the object, not relative to the finger bracket's COM.

The EE body's COM sits 86 mm behind the EE frame, so the old reading (v_obj - v_ee_com) turned every wrist rotation
above ~0.6 rad/s into slip. Checked on hand-set rigid motions (exact) and in the simulation (a real grasp).
"""

import math
from types import SimpleNamespace

import pytest
import torch
from tac_loco_fakes import make_tac_loco_env

from tac_loco.robots.entities import go2_wx250s_scene_cfg
from tac_loco.robots.go2_wx250s import ACTUATED_JOINTS
from tac_loco.sim import Simulation
from tac_loco.tasks.tac_loco.constants import TacLocoRewardCfg
from tac_loco.tasks.tac_loco.mdp import observations, rewards
from tac_loco.utils.math import quat_apply

SLIP_VELOCITY = TacLocoRewardCfg().slip_velocity
EE_COM = (-0.0865, 0.0, 0.005)
"""``fingers_link``'s COM in its frame (the MJCF)."""
PITCHED = (0.0, math.sin(0.3), 0.0, math.cos(0.3))
"""The gripper pitched by 0.6 rad."""


def rigid_grasp(env, omega: list[float], drag: list[float]) -> None:
    """The gripper moves rigidly (origin velocity 0.2 m/s along x, angular velocity ``omega``); the object 1 cm along
    the pad from the EE frame moves with it plus ``drag`` (m/s, EE frame)."""
    sim, data = env.sim, env.sim.data
    ee = sim.ee_body
    data.body_com[:, ee] = torch.tensor(EE_COM)
    quat = torch.tensor(PITCHED).expand(env.num_envs, 4)
    data.body_pose[:, ee] = torch.cat((torch.tensor([[0.4, 0.0, 0.3]]).expand(env.num_envs, 3), quat), dim=1)
    origin, w = torch.tensor([0.2, 0.0, 0.0]), torch.tensor(omega).expand(env.num_envs, 3)
    com = data.body_pose[:, ee, :3] + quat_apply(quat, torch.tensor(EE_COM).expand(env.num_envs, 3))
    data.body_vel[:, ee, :3] = origin + torch.linalg.cross(w, com - data.body_pose[:, ee, :3], dim=-1)
    data.body_vel[:, ee, 3:6] = w
    offset = quat_apply(quat, torch.tensor([0.01, 0.0, 0.0]).expand(env.num_envs, 3))
    data.object_pose[:, :3] = data.body_pose[:, ee, :3] + offset
    data.object_vel[:, :3] = (
        origin + torch.linalg.cross(w, offset, dim=-1) + quat_apply(quat, torch.tensor(drag).expand(env.num_envs, 3))
    )
    env.state_cache.clear()  # the state was written by hand: what the terms memoised of the old one is stale


def test_rigid_grasp_reads_no_slip_however_fast_the_wrist_turns():
    env = make_tac_loco_env(2)
    rigid_grasp(env, omega=[0.5, 4.0, -2.0], drag=[0.0, 0.0, 0.0])
    assert observations.object_velocity_ee(env).abs().max() < 1e-6
    assert rewards.object_slip(env, SLIP_VELOCITY).tolist() == [0.0, 0.0]
    old = env.sim.data.object_vel[:, :3] - env.sim.data.body_vel[:, env.sim.ee_body, :3]
    assert (old.norm(dim=1) > 5 * SLIP_VELOCITY).all()  # what the COM-based reading called slip


def test_object_dragged_along_the_pad_reads_the_drag_speed():
    env = make_tac_loco_env(2)
    rigid_grasp(env, omega=[0.5, 4.0, -2.0], drag=[0.08, 0.0, 0.03])
    expected = torch.tensor([0.08, 0.0, 0.03]).expand(2, 3)
    assert torch.allclose(observations.object_velocity_ee(env), expected, atol=1e-6)
    assert rewards.object_slip(env, SLIP_VELOCITY).tolist() == [1.0, 1.0]


@pytest.fixture(scope="module")
def sim() -> Simulation:
    return Simulation(go2_wx250s_scene_cfg(num_envs=1))


def step(env: SimpleNamespace) -> None:
    """One physics step of a bare simulation, emptying the terms' state cache as ``ManagerBasedRlEnv.step`` does."""
    env.sim.step()
    env.state_cache.clear()


def test_simulated_grasp_under_a_swinging_wrist_reads_no_slip(sim):
    env = SimpleNamespace(sim=sim, num_envs=1, state_cache={})
    assert sim.data.body_com[0, sim.object_body].abs().max() == 0.0  # the object's frame is its COM
    wrist = ACTUATED_JOINTS.index("wrist_angle")
    sim.reset_envs(torch.arange(1))
    rest = float(sim.data.joint_target[0, wrist])
    slip, old, spin = [], [], []
    for index in range(75):
        sim.data.joint_target[0, wrist] = rest + 0.3 * math.sin(2.0 * math.pi * 1.5 * index * sim.control_dt)
        step(env)
        if index >= 10:
            slip.append(observations.grasp_relative_velocity(env).norm().item())
            old.append((sim.data.object_vel[0, :3] - sim.data.body_vel[0, sim.ee_body, :3]).norm().item())
            spin.append(sim.data.body_vel[0, sim.ee_body, 3:6].norm().item())
    assert max(spin) > 2.0, max(spin)
    assert max(slip) < SLIP_VELOCITY, max(slip)
    assert max(old) > 4 * SLIP_VELOCITY, max(old)


def test_simulated_pull_out_of_the_grasp_reads_the_sliding_speed(sim):
    """Pulled out along the fingers past the friction limit, the observation is the derivative of the object's
    position in the gripper frame."""
    env = SimpleNamespace(sim=sim, num_envs=1, state_cache={})
    sim.reset_envs(torch.arange(1))
    for _ in range(10):
        sim.step()
    ee = sim.ee_body
    out_of_gripper = quat_apply(sim.data.body_pose[:, ee, 3:7], torch.tensor([[1.0, 0.0, 0.0]]))
    position, velocity = [], []
    for _ in range(8):
        sim.data.object_wrench[:, :3] = 100.0 * out_of_gripper
        step(env)
        position.append(observations.object_position_ee(env)[0, 0].item())
        velocity.append(observations.object_velocity_ee(env)[0, 0].item())
    sim.data.object_wrench[:] = 0.0
    finite_difference = (position[-1] - position[-2]) / sim.control_dt
    assert finite_difference > 2 * SLIP_VELOCITY, position
    assert velocity[-1] == pytest.approx(finite_difference, rel=0.25)
    assert rewards.object_slip(env, SLIP_VELOCITY).item() == 1.0
