"""CUDA-only checks (skipped on CPU machines): graph capture on the GPU and agreement with the CPU simulation."""

import pytest
import torch
import warp as wp

from tac_loco.robots.entities import go2_wx250s_scene_cfg
from tac_loco.sim import Simulation

pytestmark = pytest.mark.skipif(not wp.is_cuda_available(), reason="needs a CUDA device")


def rollout(device: str, use_graph: bool) -> Simulation:
    cfg = go2_wx250s_scene_cfg(num_envs=4, device=device)
    cfg.physics.use_graph = use_graph
    sim = Simulation(cfg)
    sim.data.joint_target[:, 12] = 0.3
    sim.data.object_wrench[:, 0] = 1.0
    for _ in range(25):
        sim.step()
    return sim


def test_cuda_graph_matches_eager_cuda_and_cpu():
    graph = rollout("cuda:0", True)
    eager = rollout("cuda:0", False)
    cpu = rollout("cpu", True)
    assert graph._graph is not None
    assert torch.allclose(graph.data.body_pose, eager.data.body_pose, atol=1e-4)
    assert torch.allclose(graph.data.body_pose.cpu(), cpu.data.body_pose, atol=2e-3)
    assert torch.allclose(graph.tactile.sensor.forces.cpu(), cpu.tactile.sensor.forces, atol=2e-4)
    assert not graph.nonfinite_envs().any()


def test_cuda_reset_and_randomisation_stay_on_device():
    sim = rollout("cuda:0", True)
    ids = torch.tensor([1, 3], device="cuda:0")
    sim.randomize_tactile(ids)
    sim.set_friction(ids, "ground", torch.tensor([0.5, 1.2], device="cuda:0"))
    sim.reset_envs(ids)
    for _ in range(5):
        sim.step()
    assert not sim.nonfinite_envs().any()
    assert (sim.data.object_pose[:, 2] > 0.2).all()
