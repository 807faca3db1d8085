"""Policies trained on a GPU and kept in git (``runs/<task>/<run>/exported/``) still load and work on the CPU: the
deployment path (TorchScript export, the shared policy loader, the env) against what the training measured."""

from pathlib import Path

import gymnasium
import torch

import tac_loco.tasks  # noqa: F401  (registers the task ids)
from tac_loco.envs.mdp.observations import base_lin_vel
from tac_loco.policies import make_policy

REPO = Path(__file__).resolve().parents[1]
GO2_POLICY = REPO / "runs" / "go2_flat" / "gpu_1221" / "exported" / "policy.pt"
"""The Go2-only velocity task after 2 minutes of training on an H100 (docs/results.md)."""


def mean_velocity_error(policy_name: str, steps: int = 150, settle: int = 50) -> float:
    """Mean |v_xy - command_xy| (m/s) over 4 envs after ``settle`` steps, on the CPU, from one seed."""
    torch.manual_seed(0)
    env = gymnasium.make("TacLoco-Go2-Flat-v0", num_envs=4, device="cpu").unwrapped
    policy = make_policy("policy", policy_name, env)
    obs, errors = env.get_observations(), []
    with torch.inference_mode():
        for step in range(steps):
            obs, _, _, _ = env.step(policy(obs))
            if step >= settle:
                command = env.command_manager.get_command("base_velocity")
                errors.append((base_lin_vel(env)[:, :2] - command[:, :2]).abs().mean())
    return float(torch.stack(errors).mean())


def test_the_gpu_trained_go2_policy_tracks_velocity_commands_on_the_cpu():
    trained, standing = mean_velocity_error(str(GO2_POLICY)), mean_velocity_error("zero")
    assert trained < 0.1 and trained < 0.25 * standing, (trained, standing)  # measured: 0.036 against 0.463
