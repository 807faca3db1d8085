"""The simulation wrapper: zero-copy views, graph replay, subset resets and per-env blow-up detection."""

import pytest
import torch
import warp as wp

from tac_loco.robots import go2_wx250s
from tac_loco.robots.entities import GO2_WX250S_CONTACT_SLOTS, go2_wx250s_scene_cfg
from tac_loco.robots.go2_wx250s import ACTUATED_JOINTS, GRIPPER_JOINT, NUM_ACTUATED
from tac_loco.sim import PhysicsCfg, Simulation

GRIPPER = ACTUATED_JOINTS.index(GRIPPER_JOINT)


@pytest.fixture(scope="module")
def sim() -> Simulation:
    return Simulation(go2_wx250s_scene_cfg(num_envs=3))


def test_views_have_documented_shapes(sim):
    d = sim.data
    assert d.joint_pos.shape == d.joint_vel.shape == d.joint_torque.shape == d.joint_target.shape == (3, NUM_ACTUATED)
    assert d.root_pose.shape == (3, 7) and d.root_vel.shape == (3, 6)
    assert d.body_pose.shape == (3, len(sim.body_names), 7) and sim.body_names[-1] == "object"
    contacts = sim.sensor("contact_forces")
    assert contacts.slot_names == GO2_WX250S_CONTACT_SLOTS
    assert contacts.data.shape == (3, len(GO2_WX250S_CONTACT_SLOTS), 3)
    assert contacts.group("pads").shape == (3, 2, 3) and contacts.group("feet").shape == (3, 4, 3)
    assert sim.joint_limits.shape == (NUM_ACTUATED, 2)


def test_joint_target_view_aliases_the_control_array(sim):
    sim.data.joint_target[1, 0] = 0.123
    flat = sim.control.joint_target_q.numpy().reshape(3, -1)
    assert flat[1, int(sim.actuated_coords[0])] == pytest.approx(0.123)
    sim.reset_envs(torch.tensor([1]))
    assert sim.data.joint_target[1, 0].item() == pytest.approx(sim.default_joint_pos[0].item())


def test_graph_replay_matches_eager_launches():
    cfgs = [go2_wx250s_scene_cfg(num_envs=2, physics=PhysicsCfg(use_graph=flag)) for flag in (True, False)]
    sims = [Simulation(cfg) for cfg in cfgs]
    for s in sims:
        s.data.joint_target[:, 0] = 0.2
        for _ in range(10):
            s.step()
    assert torch.allclose(sims[0].data.body_pose, sims[1].data.body_pose, atol=1e-5)


def test_reset_subset_restores_only_those_envs(sim):
    for _ in range(5):
        sim.step()
    sim.data.joint_target[:, 12] = 0.5  # swing the waist in every env
    for _ in range(10):
        sim.step()
    moved = sim.data.joint_pos[:, 12].clone()
    sim.reset_envs(torch.tensor([0, 2]))
    assert torch.allclose(sim.data.joint_pos[[0, 2], 12], torch.zeros(2), atol=1e-6)
    assert sim.data.joint_pos[1, 12] == pytest.approx(moved[1].item())
    origins = sim.env_origins[[0, 2], :2]
    assert torch.allclose(sim.data.root_pose[[0, 2], :2], origins, atol=1e-4)
    # The object is re-grasped at the end effector of the reset pose.
    gap = sim.data.object_pose[[0, 2], :3] - sim.data.body_pose[[0, 2], sim.ee_body, :3]
    assert gap.norm(dim=1).max() < 1e-4


def test_reset_with_explicit_state_and_bad_shape(sim):
    pose = sim.default_joint_pos.repeat(1, 1)
    pose[0, 13] = 0.3
    sim.reset_envs(torch.tensor([1]), joint_pos=pose)
    assert sim.data.joint_pos[1, 13].item() == pytest.approx(0.3)
    with pytest.raises(ValueError, match=r"joint_pos has shape \(1, 18\); expected \(1, 19\)"):
        sim.reset_envs(torch.tensor([1]), joint_pos=pose[:, :18])


def test_nan_in_one_env_is_reported_by_index_and_cleared_by_reset(sim):
    sim.reset_envs(torch.arange(3))
    sim._joint_qd[2, 0] = float("nan")
    sim.step()
    bad = sim.nonfinite_envs()
    assert bad.tolist() == [False, False, True]
    assert torch.isfinite(sim.data.body_pose[:2]).all()
    sim.reset_envs(torch.nonzero(bad).flatten())
    sim.step()
    assert not sim.nonfinite_envs().any()


def test_feet_carry_the_robot_weight(sim):
    sim.reset_envs(torch.arange(3))
    for _ in range(50):
        sim.step()
    weight = float(sim.model.body_mass.numpy()[: len(sim.body_names)].sum()) * 9.81
    contacts = sim.sensor("contact_forces")
    vertical = contacts.group("feet")[..., 2].sum(dim=1)
    assert torch.allclose(vertical, torch.full((3,), weight), rtol=0.1)
    assert (contacts.data[:, contacts.slot("trunk")].abs() < 1e-6).all()
    wp.synchronize()


def test_randomisation_setters_write_per_env_model_values(sim):
    ids = torch.tensor([0, 2])
    sim.set_friction(ids, "gripper", torch.tensor([0.4, 1.1]))
    sim.set_body_mass_offset(ids, "base", torch.tensor([1.5, -0.5]))
    sim.set_pd_gain_scale(ids, "arm", torch.tensor([0.8, 1.2]))
    sim.apply_model_changes()
    left_pad = sim.sensor("contact_forces").slot_of_geom.numpy().tolist().index(0)
    mu = sim.solver.mjw_model.geom_friction.numpy()[:, left_pad, 0]
    assert mu == pytest.approx([0.4, 0.8, 1.1])
    masses = sim.model.body_mass.numpy().reshape(3, -1)[:, sim.trunk_body]
    assert masses == pytest.approx([6.921 + 1.5, 6.921, 6.921 - 0.5], abs=1e-4)
    ke = sim.model.joint_target_ke.numpy().reshape(3, -1)[:, int(sim.actuated_dofs[13])]
    assert ke == pytest.approx([30.0 * 0.8, 30.0, 30.0 * 1.2])
    gains = sim.solver.mjw_model.actuator_gainprm.numpy()[:, :, 0]  # what MuJoCo steps with, per world
    assert sorted(set(gains.round(3).ravel().tolist()) & {24.0, 30.0, 36.0}) == [24.0, 30.0, 36.0]
    assert gains[0].round(3).tolist().count(24.0) == 1 and gains[2].round(3).tolist().count(36.0) == 1
    for _ in range(5):
        sim.step()
    assert not sim.nonfinite_envs().any()
    with pytest.raises(ValueError, match=r"friction group 'wall' is unknown; allowed: \['gripper', 'ground'\]"):
        sim.set_friction(ids, "wall", torch.ones(2))
    with pytest.raises(ValueError, match=r"joint group 'tail' is unknown"):
        sim.set_pd_gain_scale(ids, "tail", torch.ones(2))
    with pytest.raises(ValueError, match=r"body 'wing' is unknown"):
        sim.set_body_mass_offset(ids, "wing", torch.ones(2))


def test_reset_randomisation_tells_the_solver_once_and_skips_mujoco_constants(sim, monkeypatch):
    """Gains and friction are per-reset events: one notification for all of them, and no set_const (which costs
    thousands of kernel launches and made a 4096-env reset step take 130 ms on an H100)."""
    notified, const_passes = [], []
    notify = sim.solver.notify_model_changed
    monkeypatch.setattr(sim.solver, "notify_model_changed", lambda flags: notified.append(flags) or notify(flags))
    set_const_0 = sim.solver._set_const_0
    monkeypatch.setattr(sim.solver, "_set_const_0", lambda *a, **k: const_passes.append(1) or set_const_0(*a, **k))
    ids = torch.tensor([1])
    sim.set_pd_gain_scale(ids, "legs", torch.tensor([1.1]))
    sim.set_friction(ids, "ground", torch.tensor([0.9]))
    assert notified == []  # deferred until the reset (or the next step) applies them
    sim.reset_envs(ids)
    assert len(notified) == 1 and const_passes == []
    sim.set_body_mass_offset(ids, "base", torch.tensor([0.0]))
    sim.step()
    assert len(notified) == 2 and const_passes == [1]  # a mass change does need MuJoCo's constants


def test_masked_setters_and_reset_read_nothing_back_and_reach_mujoco(sim, monkeypatch):
    """On CUDA the reset randomisation runs on every step, so the setters, the one model notification per step and
    the masked reset must not wait for the GPU: every Warp read-back raises here."""
    mask = torch.tensor([False, True, False])
    gains_before = sim.solver.mjw_model.actuator_gainprm.numpy()[:, :, 0].copy()
    with monkeypatch.context() as patch:
        for owner, name in ((wp.array, "numpy"), (wp, "synchronize"), (wp, "synchronize_device")):
            patch.setattr(owner, name, lambda *a, _name=name, **k: pytest.fail(f"{_name} read the device back"))
        sim.set_friction(mask, "ground", torch.full((3,), 0.7))
        sim.set_pd_gain_scale(mask, "legs", torch.full((3,), 1.1))
        sim.randomize_tactile(mask)
        sim.reset_masked(mask)
        sim.reset_masked(torch.zeros(3, dtype=torch.bool))
    gains = sim.solver.mjw_model.actuator_gainprm.numpy()[:, :12, 0]
    assert gains[1] == pytest.approx(1.1 * sim._nominal["ke"].view(3, -1)[1, sim.actuated_dofs[:12]].numpy())
    assert (gains[[0, 2]] == gains_before[[0, 2], :12]).all()
    feet = sim.env_shapes(go2_wx250s.FOOT_GEOMS, torch.arange(3))
    assert sim._shape_mu[feet][1].tolist() == pytest.approx([0.7] * 4)
    with pytest.raises(ValueError, match=r"env_mask must be a \(3,\) bool tensor, got torch.int64 \(3,\)"):
        sim.reset_masked(torch.zeros(3, dtype=torch.long))
    with pytest.raises(ValueError, match=r"joint_vel has shape \(1, 19\); expected \(3, 19\)"):
        sim.reset_masked(mask, joint_vel=torch.zeros(1, NUM_ACTUATED))
