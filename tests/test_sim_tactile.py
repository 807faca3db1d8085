"""The tactile arrays inside the simulated grasp: both pads see the object, symmetrically, more when squeezed."""

import pytest
import torch

from tac_loco.robots.entities import go2_wx250s_scene_cfg
from tac_loco.robots.go2_wx250s import ACTUATED_JOINTS, GRIPPER_JOINT
from tac_loco.sim import ObjectCfg, Simulation
from tac_loco.sim.objects import DEFAULT_SIZES
from tac_loco.tactile import TactileSensorCfg

GRIPPER = ACTUATED_JOINTS.index(GRIPPER_JOINT)


def settle(sim: Simulation, steps: int = 25) -> None:
    for _ in range(steps):
        sim.step()


@pytest.mark.parametrize("shape", ["cylinder", "sphere", "mesh"])
def test_grasp_maps_are_nonzero_symmetric_and_grow_with_squeeze(shape):
    sim = Simulation(go2_wx250s_scene_cfg(num_envs=2, object=ObjectCfg(shape=shape, size=DEFAULT_SIZES[shape])))
    settle(sim)
    forces = sim.sensor("tactile").data
    per_pad = forces.sum(dim=(2, 3))
    assert (per_pad > 0).all(), per_pad
    assert ((per_pad[:, 0] - per_pad[:, 1]).abs() / per_pad.mean(dim=1) < 0.25).all(), per_pad
    sim.data.joint_target[:, GRIPPER] -= 0.002
    settle(sim)
    assert (forces.sum(dim=(1, 2, 3)) > 1.2 * per_pad.sum(dim=1)).all()
    obs = sim.sensor("tactile").normalized()
    assert obs.shape == (2, 768) and obs.max() == pytest.approx(1.0)


def test_tactile_reset_and_randomisation_reach_the_pad_contacts():
    sim = Simulation(go2_wx250s_scene_cfg(num_envs=2))
    settle(sim, 5)
    sim.reset_envs(torch.tensor([1]))
    assert sim.sensor("tactile").data[1].abs().sum() == 0.0
    sim.tactile.sensor.cfg.stiffness_range = (5.0, 5.0)
    sim.randomize_tactile(torch.tensor([0]))
    timeconst = sim.model.mujoco.solref.numpy()[sim.tactile._pad_shapes.numpy()][..., 0]
    assert timeconst[0] == pytest.approx([0.02 * (52.5 / 5.0) ** 0.5] * 2, rel=1e-4)
    assert timeconst[1] == pytest.approx([0.02, 0.02])


def test_update_period_must_divide_the_control_step():
    with pytest.raises(ValueError, match="must divide the control step"):
        Simulation(go2_wx250s_scene_cfg(num_envs=1, tactile_cfg=TactileSensorCfg(update_period=0.015)))


def test_scene_without_tactile_has_no_sensor():
    sim = Simulation(go2_wx250s_scene_cfg(num_envs=1, tactile=False))
    settle(sim, 2)
    assert sim.tactile is None and "tactile" not in sim.sensors
    with pytest.raises(RuntimeError, match="no tactile sensor"):
        sim.randomize_tactile(torch.tensor([0]))
