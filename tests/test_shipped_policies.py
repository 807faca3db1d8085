"""Every policy shipped under ``policies/<task>/`` loads on the CPU right after a clone and drives its task: the
deployment path (TorchScript with its history encoder) that ``play.py`` and ``evaluate.py`` take."""

from pathlib import Path

import pytest
import torch

from tac_loco.launch import make_task_env, task_file_ids
from tac_loco.policies import make_policy
from tac_loco.tasks.tac_loco.mdp.observations import ee_position_b

REPO = Path(__file__).resolve().parents[1]
SHIPPED = sorted((REPO / "policies").glob("*/policy.pt"))
TASK_IDS = task_file_ids(REPO / "tasks" / "task")
"""``task=`` name -> registered id, from the Hydra config group."""


def ee_tracking_error(task: str, policy_name: str, steps: int = 60) -> tuple[float, bool]:
    """Mean body-frame EE error (m) to the commanded reference over 2 envs and ``steps`` control steps from one seed,
    and whether every action was finite."""
    env = make_task_env(TASK_IDS[task], 2, "cpu", seed=0)
    policy = make_policy("play.policy", policy_name, env)
    obs, errors, finite = env.get_observations(), [], True
    with torch.inference_mode():
        for _ in range(steps):
            actions = policy(obs)
            finite &= bool(torch.isfinite(actions).all())
            obs, _, _, _ = env.step(actions)
            reference = env.command_manager.get_command("ee_position")
            errors.append((ee_position_b(env) - reference).norm(dim=1).mean())
    return float(torch.stack(errors).mean()), finite


def test_policies_are_shipped():
    assert [path.parent.name for path in SHIPPED] == ["tac_loco"], SHIPPED


@pytest.mark.parametrize("path", SHIPPED, ids=[path.parent.name for path in SHIPPED])
def test_a_shipped_policy_tracks_its_ee_reference_on_the_cpu(path: Path):
    task = path.parent.name
    assert (path.parent / "policy.json").is_file() and (path.parent / "policy.onnx").is_file()
    trained, finite = ee_tracking_error(task, str(path))
    standing, _ = ee_tracking_error(task, "zero")
    assert finite
    assert trained < 0.02 and trained < 0.25 * standing, (trained, standing)  # measured: 0.008 m against 0.092 m
