"""Every policy shipped under ``policies/<task>/`` loads on the CPU right after a clone and drives its task: the
deployment path (TorchScript with its history encoder) that ``play.py`` and ``evaluate.py`` take."""

from pathlib import Path

import pytest
import torch

from tac_loco.eval.rollout import TRACKING_KEYS, tracking_errors
from tac_loco.launch import make_task_env, task_file_ids
from tac_loco.policies import make_policy

REPO = Path(__file__).resolve().parents[1]
SHIPPED = sorted((REPO / "policies").glob("*/policy.pt"))
TASK_IDS = task_file_ids(REPO / "tasks" / "task")
"""``task=`` name -> registered id, from the Hydra config group."""
EE_TRACKING_TASKS = {"tac_loco", "tac_loco_no_force_reward", "tac_loco_no_slip_retention"}
"""Variants whose shipped policy learnt the EE motion (99.06 %, 98.85 % and 99.67 % success); the proprio-only policy
ends at 28 % success, most of its failures in the EE tracking (docs/results.md), so for it only the walking is
checked."""


def mean_tracking_errors(task: str, policy_name: str, steps: int = 60) -> tuple[dict[str, float], bool]:
    """Mean per-step tracking errors (``TRACKING_KEYS``: m/s, rad/s, m) over 2 envs and ``steps`` control steps
    from one seed, and whether every action was finite."""
    env = make_task_env(TASK_IDS[task], 2, "cpu", seed=0)
    policy = make_policy("play.policy", policy_name, env)
    obs, errors, finite = env.get_observations(), [], True
    with torch.inference_mode():
        for _ in range(steps):
            actions = policy(obs)
            finite &= bool(torch.isfinite(actions).all())
            obs, _, _, _ = env.step(actions)
            errors.append(tracking_errors(env).mean(dim=0))
    means = torch.stack(errors).mean(dim=0)
    return dict(zip(TRACKING_KEYS, means.tolist(), strict=True)), finite


def test_policies_are_shipped():
    names = [path.parent.name for path in SHIPPED]
    assert names == [
        "tac_loco", "tac_loco_no_force_reward", "tac_loco_no_slip_retention", "tac_loco_proprio"], SHIPPED


@pytest.mark.parametrize("path", SHIPPED, ids=[path.parent.name for path in SHIPPED])
def test_a_shipped_policy_tracks_its_commands_on_the_cpu(path: Path):
    task = path.parent.name
    assert (path.parent / "policy.json").is_file() and (path.parent / "policy.onnx").is_file()
    trained, finite = mean_tracking_errors(task, str(path))
    standing, _ = mean_tracking_errors(task, "zero")
    assert finite
    walk = trained["lin_vel_error_mps"], standing["lin_vel_error_mps"]
    # measured: 0.029 (tac_loco), 0.023 (no_force_reward), 0.046 (no_slip_retention), 0.018 (proprio) against 0.517 m/s
    assert walk[0] < 0.25 * walk[1], walk
    if task in EE_TRACKING_TASKS:
        reach = trained["ee_position_error_m"], standing["ee_position_error_m"]
        # measured: 0.009 m (tac_loco), 0.007 m (no_force_reward), 0.004 m (no_slip_retention) against 0.092 m
        assert reach[0] < 0.02 and reach[0] < 0.25 * reach[1], reach
