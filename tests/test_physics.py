"""Physical validity the task relies on: standing, holding, slipping under a pull, releasing, squeezing.

Each test would fail with a broken parameter: e.g. leg stiffness 10 lets the trunk sag below the band, pad friction
0.1 lets the object creep out under the light pull, no multi-point pad contact lets the cylinder pivot and creep.
"""

import itertools

import pytest
import torch

from tac_loco.robots.entities import go2_wx250s_scene_cfg
from tac_loco.robots.go2_wx250s import ACTUATED_JOINTS, GRIPPER_JOINT, NOMINAL_TRUNK_HEIGHT
from tac_loco.sim import Simulation
from tac_loco.utils.math import frame_relative_position, quat_apply, quat_apply_inverse

GRIPPER = ACTUATED_JOINTS.index(GRIPPER_JOINT)
STEPS_PER_SECOND = 50


def run(sim: Simulation, seconds: float) -> None:
    for _ in range(int(seconds * STEPS_PER_SECOND)):
        sim.step()


def object_in_gripper(sim: Simulation) -> torch.Tensor:
    """Object position in the end-effector frame (between the pads)."""
    return frame_relative_position(sim.data.body_pose[:, sim.ee_body], sim.data.object_pose[:, :3])


def pad_normal_force(sim: Simulation) -> torch.Tensor:
    """(N,) mean over the two pads of the squeeze force along the gripper's closing axis."""
    ee_quat = sim.data.body_pose[:, sim.ee_body, 3:7]
    local = quat_apply_inverse(ee_quat[:, None].expand(-1, 2, -1), sim.sensor("contact_forces").group("pads"))
    return 0.5 * (local[:, 0, 1] - local[:, 1, 1])


def pad_friction(sim: Simulation) -> float:
    model = sim.solver.mj_model
    return float(model.geom_friction[sim.sensor("contact_forces").slot_of_geom.numpy().tolist().index(0), 0])


@pytest.fixture(scope="module")
def sim() -> Simulation:
    return Simulation(go2_wx250s_scene_cfg(num_envs=4))


def test_robot_stands_with_default_targets(sim):
    sim.reset_envs(torch.arange(4))
    run(sim, 2.0)
    height = sim.data.root_pose[:, 2]
    assert torch.isfinite(sim.data.body_pose).all()
    assert ((height - NOMINAL_TRUNK_HEIGHT).abs() < 0.05).all(), height
    assert not sim.nonfinite_envs().any()


def test_closed_gripper_holds_the_object_for_two_seconds(sim):
    sim.reset_envs(torch.arange(4))
    start = object_in_gripper(sim).clone()
    run(sim, 2.0)
    drift = (object_in_gripper(sim) - start).norm(dim=1)
    assert (drift < 0.005).all(), drift
    assert (pad_normal_force(sim) > 0.5).all()


def test_pull_beyond_friction_limit_slips_and_below_holds_and_opening_releases(sim):
    sim.reset_envs(torch.arange(4))
    run(sim, 1.0)
    limit = 2.0 * pad_friction(sim) * pad_normal_force(sim)
    scale = torch.tensor([0.3, 2.0, 0.0, 0.0])  # light pull, hard pull, open gripper, untouched
    start = object_in_gripper(sim).clone()
    sim.data.joint_target[2, GRIPPER] = sim.joint_limits[GRIPPER, 1]
    for _ in range(STEPS_PER_SECOND):
        out_of_gripper = quat_apply(sim.data.body_pose[:, sim.ee_body, 3:7], torch.tensor([1.0, 0.0, 0.0]).expand(4, 3))
        sim.data.object_wrench[:, :3] = out_of_gripper * (scale * limit)[:, None]
        sim.step()
    sim.data.object_wrench[:] = 0.0
    moved = (object_in_gripper(sim) - start).norm(dim=1)
    assert moved[0] < 0.005, f"light pull moved the object {moved[0]:.4f} m"
    assert moved[1] > 0.05, f"hard pull moved the object only {moved[1]:.4f} m"
    assert moved[2] > 0.05, f"opening the gripper moved the object only {moved[2]:.4f} m"
    assert moved[3] < 0.005
    released = sim.sensor("contact_forces").group("pads").norm(dim=-1).sum(dim=1)
    assert released[1] < 1e-6 and released[2] < 1e-6


def test_pad_normal_force_grows_as_the_gripper_closes(sim):
    surface = sim.cfg.object.grasp_half_width()
    squeezes = [0.0005, 0.001, 0.002, 0.003, 0.004, 0.006]
    forces = []
    for squeeze in squeezes:
        sim.reset_envs(torch.arange(4))
        sim.data.joint_target[:, GRIPPER] = surface - squeeze
        run(sim, 0.5)
        forces.append(pad_normal_force(sim).mean().item())
    assert all(b > a for a, b in itertools.pairwise(forces)), forces
