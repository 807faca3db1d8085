"""The tactile arrays inside the simulated grasp: both pads see the object, symmetrically, more when squeezed."""

import numpy as np
import pytest
import torch

from tac_loco.robots.entities import go2_wx250s_scene_cfg
from tac_loco.robots.go2_wx250s import ACTUATED_JOINTS, GRIPPER_JOINT
from tac_loco.sim import ObjectCfg, Simulation
from tac_loco.sim.object_cfg import DEFAULT_SIZES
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
    solref = sim.model.mujoco.solref.numpy()[sim.tactile._pad_shapes.numpy()]
    assert solref[0, :, 0] == pytest.approx([-3000.0 * 5.0 / 52.5] * 2, rel=1e-4)  # direct form: stiffness scaled
    assert solref[1, :, 0] == pytest.approx([-3000.0, -3000.0])  # the MJCF's nominal, at stiffness 52.5
    assert solref[..., 1] == pytest.approx(np.full((2, 2), -150.0))  # the damping is never randomised
    sim.apply_model_changes()
    slots = sim.sensor("contact_forces").slot_of_geom.numpy().tolist()  # slots 0 and 1: the pads
    pad_geoms = [slots.index(0), slots.index(1)]
    stepped = sim.solver.mjw_model.geom_solref.numpy()[:, pad_geoms]  # what MuJoCo steps with, per world
    assert stepped == pytest.approx(solref, rel=1e-5)


def test_update_period_must_divide_the_control_step():
    with pytest.raises(ValueError, match="must divide the control step"):
        Simulation(go2_wx250s_scene_cfg(num_envs=1, tactile_cfg=TactileSensorCfg(update_period=0.015)))


def test_scene_without_tactile_has_no_sensor():
    sim = Simulation(go2_wx250s_scene_cfg(num_envs=1, tactile=False))
    settle(sim, 2)
    assert sim.tactile is None and "tactile" not in sim.sensors
    with pytest.raises(RuntimeError, match="no tactile sensor"):
        sim.randomize_tactile(torch.tensor([0]))
