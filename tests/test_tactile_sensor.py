"""TactileSensor: normalisation branches, observation order, randomisation, reset, noise, dropout, update rate."""

from __future__ import annotations

import pytest
import torch
import warp as wp

from tac_loco.tactile import OBS_DIM, SHAPES, TactileSensor, TactileSensorCfg


def sensor_with(frames: dict[tuple[int, int], torch.Tensor], cfg: TactileSensorCfg | None = None, n: int = 2):
    sensor = TactileSensor(cfg or TactileSensorCfg(), n, "cpu")
    for (env, finger), frame in frames.items():
        sensor.forces[env, finger] = frame
    return sensor


def ramp(peak: float) -> torch.Tensor:
    return torch.linspace(0.0, peak, 384).reshape(12, 32)


def press_sphere(sensor: TactileSensor, depth: float) -> torch.Tensor:
    """Every env presses a 10 mm sphere ``depth`` into both (coincident) pads at rest."""
    n = sensor.num_envs
    pads = torch.tensor([0, 0, 0, 0, 0, 0, 1.0]).expand(n, 2, 7).contiguous()
    obj = torch.tensor([0.001, 0.001, 0.01 - depth, 0, 0, 0, 1.0]).expand(n, 7).contiguous()
    ids = torch.full((n,), SHAPES["sphere"], dtype=torch.int32)
    params = torch.tensor([0.01, 0, 0, 0]).expand(n, 4).contiguous()
    return sensor.update(pads, torch.zeros(n, 2, 6), obj, torch.zeros(n, 6), ids, params).clone()


def test_normalisation_follows_both_branches_per_frame():
    cfg = TactileSensorCfg(tau=1e-3, f_ref=4e-4)
    sensor = sensor_with({(0, 0): ramp(5e-3), (0, 1): ramp(2e-4), (1, 0): ramp(8e-4)}, cfg)
    obs = sensor.normalized().reshape(2, 2, 12, 32)
    torch.testing.assert_close(obs[0, 0], ramp(5e-3) / 5e-3)  # in contact: over the frame's own peak
    torch.testing.assert_close(obs[0, 1], ramp(2e-4) / 4e-4)  # below tau: over F_ref, peak 0.5
    torch.testing.assert_close(obs[1, 0], (ramp(8e-4) / 4e-4).clamp(max=1.0))  # below tau, clipped at 1
    assert obs[0, 0].max() == 1.0 and obs[0, 1].max() == pytest.approx(0.5)
    assert torch.count_nonzero(obs[1, 1]) == 0


def test_default_normalisation_is_continuous_at_tau():
    cfg = TactileSensorCfg()
    below = sensor_with({(0, 0): ramp(cfg.tau * (1 - 1e-6))}, cfg, n=1).normalized()
    above = sensor_with({(0, 0): ramp(cfg.tau * (1 + 1e-6))}, cfg, n=1).normalized()
    torch.testing.assert_close(below, above, atol=1e-5, rtol=0.0)


def test_observation_is_left_then_right_row_major():
    left, right = torch.zeros(12, 32), torch.zeros(12, 32)
    left[2, 5], right[11, 31] = 1.0, 1.0
    obs = sensor_with({(1, 0): left, (1, 1): right}).normalized()
    assert obs.shape == (2, OBS_DIM)
    assert torch.nonzero(obs[1]).flatten().tolist() == [2 * 32 + 5, 384 + 11 * 32 + 31]


def test_randomize_draws_from_the_ranges_for_the_given_envs_only():
    cfg = TactileSensorCfg()
    sensor = TactileSensor(cfg, 64, "cpu")
    ids = torch.arange(0, 64, 2)
    sensor.randomize(ids, torch.Generator().manual_seed(0))
    lo, hi = cfg.stiffness_range
    assert ((sensor.stiffness[ids] >= lo) & (sensor.stiffness[ids] <= hi)).all()
    assert sensor.stiffness[ids].std() > 0.2 * (hi - lo)
    lo, hi = cfg.offset_range
    assert ((sensor.offset[ids] >= lo) & (sensor.offset[ids] <= hi)).all()
    assert (sensor.stiffness[1::2] == cfg.reference_stiffness).all() and (sensor.offset[1::2] == cfg.offset).all()
    again = TactileSensor(cfg, 64, "cpu")
    again.randomize(ids, torch.Generator().manual_seed(0))
    assert torch.equal(again.stiffness, sensor.stiffness) and torch.equal(again.offset, sensor.offset)


def test_stiffness_scales_kn_and_offset_adds_penetration():
    cfg = TactileSensorCfg(kd=0.0)
    sensor = TactileSensor(cfg, 3, "cpu")
    sensor.stiffness[1] = 2.0 * cfg.reference_stiffness
    sensor.offset[2] = 0.5e-3
    peaks = press_sphere(sensor, 1e-3).amax(dim=(1, 2, 3))
    torch.testing.assert_close(peaks, torch.tensor([1e-3, 2e-3, 1.5e-3]), rtol=1e-5, atol=0.0)


def test_update_writes_the_preallocated_buffer_and_reset_clears_envs():
    sensor = TactileSensor(TactileSensorCfg(), 2, "cpu")
    buffer = sensor.forces.data_ptr()
    forces = press_sphere(sensor, 1e-3)
    assert sensor.forces.data_ptr() == buffer and forces.amax() > 0.9e-3
    sensor.reset(torch.tensor([1]))
    assert sensor.forces[0].amax() > 0.9e-3 and torch.count_nonzero(sensor.forces[1]) == 0
    sensor.reset()
    assert torch.count_nonzero(sensor.forces) == 0


def test_noise_and_dropout_are_off_by_default_and_act_when_enabled():
    frames = {(0, 0): ramp(5e-3), (0, 1): ramp(5e-3)}
    clean = sensor_with(frames).normalized()
    assert torch.equal(clean, sensor_with(frames).normalized())
    dropped = sensor_with(frames, TactileSensorCfg(dropout_prob=0.5)).normalized(torch.Generator().manual_seed(0))
    kept = dropped[0] > 0
    assert 0.4 < kept.float().mean() < 0.6 and torch.equal(dropped[0][kept], clean[0][kept])
    noisy = sensor_with(frames, TactileSensorCfg(noise_std=0.05)).normalized(torch.Generator().manual_seed(0))
    err = (noisy - clean)[0, 50:-50]  # away from the clip at 0 and 1
    assert 0.04 < err.std() < 0.06 and noisy.min() >= 0.0 and noisy.max() <= 1.0


def test_decimation_and_cfg_validation():
    sensor = TactileSensor(TactileSensorCfg(), 1, "cpu")
    assert sensor.decimation(0.005) == 2 and sensor.decimation(0.01) == 1
    with pytest.raises(ValueError, match="update_period 0.01 s must be a whole multiple of physics_dt 0.003 s"):
        sensor.decimation(0.003)
    with pytest.raises(ValueError, match="stiffness_range"):
        TactileSensorCfg(stiffness_range=(100.0, 5.0))
    with pytest.raises(ValueError, match="dropout_prob"):
        TactileSensorCfg(dropout_prob=1.5)


def test_captured_update_replays_with_new_input_values():
    """A graph of one update (CPU capture here, CUDA in training) reads the inputs' current values on each replay."""
    sensor = TactileSensor(TactileSensorCfg(kd=0.0), 1, "cpu")
    inputs = [
        torch.tensor([0, 0, 0, 0, 0, 0, 1.0]).expand(1, 2, 7).contiguous(),
        torch.zeros(1, 2, 6),
        torch.tensor([[0.001, 0.001, 0.009, 0, 0, 0, 1.0]]),
        torch.zeros(1, 6),
        torch.full((1,), SHAPES["sphere"], dtype=torch.int32),
        torch.tensor([[0.01, 0, 0, 0]]),
    ]
    sensor.update(*inputs)
    with wp.ScopedCapture(device="cpu") as capture:
        sensor.update(*inputs)
    inputs[2][0, 2] = 0.0095  # lift the sphere: 0.5 mm deep
    sensor.offset[0] = 0.25e-3
    wp.capture_launch(capture.graph)
    assert sensor.forces.max().item() == pytest.approx(0.75e-3, rel=1e-4)
