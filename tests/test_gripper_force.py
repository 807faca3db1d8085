"""The gripper has a real tactile gripper's force range at every randomised pad stiffness (docs/physics.md, "Gripper").

What fails it: the old mimic finger with one 40 N drive (at most 20 N per pad, by construction). Measured: the old
pad solimp (0.9, 0.97, 4 mm) gives 7.3 N at full close at stiffness 5, the pads sunk 9.5 mm into the cylinder; a
time-constant pad mapping (0.0138 s at the mean, as 1 / sqrt(stiffness)) lets the cylinder slide 19 mm at stiffness
5, a 45 ms contact being too slow to catch it.
"""

import pytest
import torch

from tac_loco.robots.entities import go2_wx250s_scene_cfg
from tac_loco.sim import Simulation
from tac_loco.tasks.tac_loco.gripper_curve import measure_gripper_curve

STIFFNESS = torch.tensor([5.0, 52.5, 100.0])
"""The randomisation range's ends and its mean (the MJCF's nominal pad)."""
MEAN = 1
ACTIONS = torch.tensor([-1.0, -0.5, 0.0, 0.25])
"""Full close, a firm squeeze, the reset grasp (the fixed gripper's target) and a light one."""
FULL_CLOSE, LIGHT = 0, 3


@pytest.fixture(scope="module")
def curve():
    sim = Simulation(go2_wx250s_scene_cfg(num_envs=len(STIFFNESS)))
    return measure_gripper_curve(sim, STIFFNESS, ACTIONS, seconds=1.0)


def test_full_close_squeezes_at_least_35_newtons_per_pad_at_every_stiffness(curve):
    assert (curve.pad_force[FULL_CLOSE] >= 35.0).all(), curve.pad_force[FULL_CLOSE]


def test_object_is_held_from_light_to_full_squeeze_at_every_stiffness(curve):
    assert (curve.drift < 0.01).all(), curve.drift
    assert (curve.pad_force > 0.3).all(), curve.pad_force
    assert (curve.pad_gap > 0.010).all(), curve.pad_gap  # the fingers did not close through the 30 mm cylinder


def test_pad_gap_spans_21_to_25_mm_at_the_mean_stiffness(curve):
    assert curve.pad_gap[FULL_CLOSE, MEAN] <= 0.021, curve.pad_gap[:, MEAN]
    assert curve.pad_gap[LIGHT, MEAN] >= 0.025, curve.pad_gap[:, MEAN]


def test_force_grows_and_gap_shrinks_as_the_gripper_closes(curve):
    assert (curve.pad_force[:-1] >= curve.pad_force[1:] - 0.1).all(), curve.pad_force
    assert (curve.pad_gap[:-1] <= curve.pad_gap[1:] + 1e-4).all(), curve.pad_gap
