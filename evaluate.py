"""Evaluate a policy the way the paper does: many randomised episodes, then success rate, the fraction of rollouts
still holding the object against trajectory progress, mean grasp force and gripper width.

    python evaluate.py task=tac_loco eval.policy=logs/tac_loco/<run>/model_9999.pt eval.episodes=8000
    python evaluate.py task=tac_loco_proprio eval.policy=... eval.out=results/proprio.json

Each env contributes its first episode only (later ones would over-represent short, failed episodes). Prints one
JSON object; ``eval.out`` also writes it to a file and ``eval.plot`` the retention curve as a PNG.
"""

from __future__ import annotations

import json
import sys
from pathlib import Path

import hydra
import torch
from omegaconf import DictConfig

from play import check_policy, make_policy
from tac_loco.launch import make_task_env, resolve_device

PROGRESS_BINS = 20


def retention_curve(progress_at_failure: torch.Tensor, success: torch.Tensor) -> dict[str, list[float]]:
    """Fraction of episodes still grasping at each progress level (the paper's retention figure)."""
    levels = torch.linspace(0.0, 1.0, PROGRESS_BINS + 1)
    lost_at = torch.where(success.bool(), torch.full_like(progress_at_failure, float("inf")), progress_at_failure)
    holding = [(lost_at >= level).float().mean().item() if level > 0 else 1.0 for level in levels]
    return {"progress": levels.tolist(), "fraction_holding": holding}


def evaluate(cfg: DictConfig) -> dict:
    check_policy(str(cfg.eval.policy))
    device = resolve_device(cfg.sim.device)
    episodes = int(cfg.eval.episodes)
    env = make_task_env(cfg.task.id, cfg.env.num_envs or min(episodes, 4096), device, seed=cfg.seed)
    if env.num_envs > episodes:
        raise ValueError(f"env.num_envs={env.num_envs} exceeds eval.episodes={episodes}: every env runs one episode")
    if "object_lost" not in env.termination_manager.term_names:
        raise ValueError(f"task {cfg.task.id!r} has no object_lost termination (its GraspMonitor) to evaluate")
    monitor = env.termination_manager.get_term("object_lost")
    policy = make_policy(str(cfg.eval.policy), env)
    results: dict[str, list[torch.Tensor]] = {key: [] for key in monitor.last_episode}
    recorded = 0
    obs = env.get_observations()
    with torch.inference_mode():
        while recorded < episodes:
            pending = torch.ones(env.num_envs, dtype=torch.bool, device=env.device)
            env._reset_idx(torch.arange(env.num_envs, device=env.device))
            obs = env.get_observations()
            while pending.any():
                obs, _, dones, _ = env.step(policy(obs))
                finished = dones & pending
                if finished.any():
                    for key, value in monitor.last_episode.items():
                        results[key].append(value[finished].cpu())
                    pending &= ~dones
            recorded += env.num_envs
            print(f"evaluate: {recorded}/{episodes} episodes", file=sys.stderr, flush=True)
    per_episode = {key: torch.cat(values)[:episodes] for key, values in results.items()}
    summary = {
        "task": cfg.task.id,
        "policy": str(cfg.eval.policy),
        "episodes": int(per_episode["success"].numel()),
        "success_rate": per_episode["success"].mean().item(),
        "mean_grasp_force_n": per_episode["mean_grasp_force"].mean().item(),
        "mean_gripper_width_mm": 1000.0 * per_episode["mean_gripper_width"].mean().item(),
        "retention": retention_curve(per_episode["progress_at_failure"], per_episode["success"]),
    }
    if cfg.eval.out:
        Path(cfg.eval.out).write_text(json.dumps(summary, indent=2))
    if cfg.eval.plot:
        _plot(summary, Path(cfg.eval.plot))
    print(json.dumps(summary), flush=True)
    return summary


def _plot(summary: dict, path: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    figure, axis = plt.subplots(figsize=(5, 3.2))
    axis.plot(summary["retention"]["progress"], summary["retention"]["fraction_holding"], drawstyle="steps-post")
    axis.set(xlabel="trajectory progress", ylabel="fraction of rollouts grasping", ylim=(0, 1.02),
             title=f"{summary['task']} ({summary['episodes']} episodes)")  # fmt: skip
    figure.tight_layout()
    figure.savefig(path, dpi=120)


@hydra.main(config_path="tasks", config_name="config", version_base=None)
def main(cfg: DictConfig) -> None:
    evaluate(cfg)


if __name__ == "__main__":
    main()
