"""Train a TAC-LOCO policy with two-stream PPO (rsl-rl-lib 5.5.1), configured by Hydra overrides.

    python train.py task=tac_loco                                   # the paper's setup on a GPU (4096 envs)
    python train.py task=tac_loco env.num_envs=4 train.max_iterations=2 sim.device=cpu
    python train.py task=tac_loco train.resume=logs/tac_loco/<run>/model_1.pt train.max_iterations=1
    python train.py task=tac_loco train.max_minutes=9                 # stop and checkpoint after 9 minutes

Several GPUs: ``torchrun --nproc_per_node=K train.py ...`` (one simulation per GPU, rsl_rl's multi-GPU PPO); with
``sim.device=cpu`` the same ranks run on the CPU over gloo.
"""

from __future__ import annotations

import time
from pathlib import Path

import hydra
import torch
from omegaconf import DictConfig, OmegaConf

from tac_loco.launch import make_task_env, rank_device, torchrun_ranks

GPU_DEFAULTS = {"num_envs": 4096, "max_iterations": 10000}
CPU_DEFAULTS = {"num_envs": 4, "max_iterations": 10}


def train(cfg: DictConfig) -> Path:
    """Run the configured training; returns the last checkpoint's path."""
    from tac_loco.envs.registry import rl_cfg
    from tac_loco.rl.export import export_env_policy
    from tac_loco.rl.runner import TacLocoRunner

    ranks = torchrun_ranks()
    rank, device = ranks.rank, rank_device(cfg.sim.device, ranks)
    defaults = GPU_DEFAULTS if device.startswith("cuda") else CPU_DEFAULTS
    num_envs = cfg.env.num_envs or defaults["num_envs"]
    iterations = cfg.train.max_iterations or defaults["max_iterations"]
    resume = Path(cfg.train.resume) if cfg.train.resume else None
    if resume is not None and not resume.is_file():
        raise FileNotFoundError(f"train.resume={str(resume)!r} does not exist")

    env = make_task_env(cfg.task.id, num_envs, device, seed=cfg.seed + rank)
    variant = cfg.task.name
    train_cfg = rl_cfg(cfg.task.id)(env, max_iterations=iterations, save_interval=cfg.train.save_interval,
                                    experiment_name=variant, run_name=cfg.train.run_name, logger=cfg.train.logger)
    train_cfg["seed"] = cfg.seed
    run_name = cfg.train.run_name or time.strftime("%Y%m%d-%H%M%S")
    run_dir = resume.parent if resume else Path(cfg.train.log_dir) / variant / run_name
    run_config = OmegaConf.to_container(cfg, resolve=True) | {"resolved": {"device": device, "num_envs": num_envs}}
    runner = TacLocoRunner(env, train_cfg, log_dir=str(run_dir), device=device, run_config=run_config)
    if resume is not None:
        runner.resume(str(resume), fresh_envs=cfg.train.fresh_envs)
    elif rank == 0:  # other ranks write nothing (rsl_rl's logger is off there), so their clocks need not agree
        run_dir.mkdir(parents=True, exist_ok=True)
        (run_dir / "config.yaml").write_text(OmegaConf.to_yaml(cfg, resolve=True))
    print(f"train: {variant} ({cfg.task.id}), {num_envs} envs on {device}, {iterations} iterations from "
          f"{runner.current_learning_iteration}, logs in {run_dir}", flush=True)  # fmt: skip
    max_seconds = None if cfg.train.max_minutes is None else 60.0 * cfg.train.max_minutes
    fresh_start = resume is None or cfg.train.fresh_envs
    runner.learn(num_learning_iterations=iterations, init_at_random_ep_len=fresh_start, max_seconds=max_seconds)
    checkpoint = run_dir / f"model_{runner.current_learning_iteration}.pt"
    if cfg.train.export and rank == 0:
        export_env_policy(runner, env, run_dir / "exported")
    return checkpoint


@hydra.main(config_path="tasks", config_name="config", version_base=None)
def main(cfg: DictConfig) -> None:
    torch.backends.cudnn.deterministic = True
    train(cfg)


if __name__ == "__main__":
    main()
