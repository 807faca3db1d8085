"""The gripper's force and pad gap against its action, measured in the simulation (docs/physics.md, "Gripper").

Each env gets one pad stiffness; every action is held from a fresh reset (the established grasp) for ``seconds``,
with the gripper target the task would give it (default target + ``GRIPPER_ACTION_SCALE`` x action) and no pull.
"""

from __future__ import annotations

from dataclasses import dataclass

import torch

from tac_loco.robots.go2_wx250s import ACTUATED_JOINTS, GRIPPER_JOINT
from tac_loco.sim import ContactForceSensor, Simulation
from tac_loco.tasks.tac_loco.env_cfg import GRIPPER_ACTION_SCALE
from tac_loco.utils.math import frame_relative_position

GRIPPER = ACTUATED_JOINTS.index(GRIPPER_JOINT)


@dataclass
class GripperCurve:
    """Per (action, env): the settled grasp. Units: N and m."""

    actions: torch.Tensor
    """(A,) gripper actions, in [-1, 1]."""
    pad_force: torch.Tensor
    """(A, N) mean over the two pads of the contact-force magnitude (the paper's "average force")."""
    pad_gap: torch.Tensor
    """(A, N) gap between the pad faces (twice the left finger's coordinate)."""
    drift: torch.Tensor
    """(A, N) distance the object moved in the gripper frame since the reset."""


def measure_gripper_curve(
    sim: Simulation, stiffness: torch.Tensor, actions: torch.Tensor, seconds: float = 1.0
) -> GripperCurve:
    """Hold each gripper action from a reset for ``seconds`` with env ``e`` at pad stiffness ``stiffness[e]``."""
    if sim.tactile is None:
        raise ValueError("the pad stiffness lives in the tactile sensor; build the scene with a TactileArrayCfg")
    if stiffness.shape != (sim.num_envs,):
        raise ValueError(f"stiffness has shape {tuple(stiffness.shape)}; expected ({sim.num_envs},), one per env")
    env_ids = torch.arange(sim.num_envs, device=sim.device)
    sim.tactile.sensor.stiffness[:] = stiffness.to(sim.device)
    sim.tactile.apply_pad_stiffness(sim, torch.ones(sim.num_envs, dtype=torch.bool, device=sim.device))
    steps = round(seconds / sim.control_dt)
    contacts = sim.sensor("contact_forces")
    assert isinstance(contacts, ContactForceSensor)
    pads = contacts.group("pads")  # (N, 2, 3) a view, rewritten by every step
    force, gap, drift = [], [], []
    for action in actions.tolist():
        sim.reset_envs(env_ids)
        start = _object_in_gripper(sim).clone()
        sim.data.joint_target[:, GRIPPER] = sim.default_joint_pos[GRIPPER] + GRIPPER_ACTION_SCALE * action
        for _ in range(steps):
            sim.step()
        force.append(pads.norm(dim=-1).mean(dim=1))
        gap.append(2.0 * sim.data.joint_pos[:, GRIPPER])
        drift.append((_object_in_gripper(sim) - start).norm(dim=1))
    return GripperCurve(actions, torch.stack(force), torch.stack(gap), torch.stack(drift))


def _object_in_gripper(sim: Simulation) -> torch.Tensor:
    assert sim.data.object_pose is not None  # the scene has an object, as the tactile sensor needs one
    return frame_relative_position(sim.data.body_pose[:, sim.ee_body], sim.data.object_pose[:, :3])
