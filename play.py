"""Watch a task in rerun: the robot, the object and its pull, the tactile maps, grasp and tracking series.

    python play.py task=tac_loco env.num_envs=2 sim.device=cpu play.steps=100 play.policy=zero play.rrd=out.rrd

``play.policy`` is ``zero`` (default-pose targets), ``random`` (uniform actions in [-1, 1]) or a checkpoint path.
Without ``play.rrd`` a rerun viewer is spawned; with it the recording goes to that file (headless).
"""

from __future__ import annotations

import sys
from collections.abc import Callable
from pathlib import Path

import hydra
import torch
from omegaconf import DictConfig

from tac_loco.launch import make_task_env, resolve_device

POLICIES = ("zero", "random")
PLAY_NUM_ENVS = 2


def check_policy(name: str) -> None:
    """Fail before the (slow) env build when ``play.policy`` names nothing usable."""
    if name not in POLICIES and not Path(name).is_file():
        raise FileNotFoundError(
            f"play.policy={name!r} is neither a built-in policy {list(POLICIES)} nor an existing checkpoint file"
        )


def make_policy(name: str, env) -> Callable[[object], torch.Tensor]:
    """The action source for ``play.policy``: a built-in name or a checkpoint file."""
    shape = (env.num_envs, env.num_actions)
    if name == "zero":
        return lambda obs: torch.zeros(shape, device=env.device)
    if name == "random":
        return lambda obs: torch.rand(shape, device=env.device) * 2.0 - 1.0
    from tac_loco.rl.checkpoint import load_inference_policy

    return load_inference_policy(Path(name), env)


def play(cfg: DictConfig) -> Path | None:
    from tac_loco.viz.rerun_logger import RerunLogger, close_recording, open_recording

    check_policy(str(cfg.play.policy))
    open_recording(cfg.play.rrd, spawn=bool(cfg.play.spawn))
    device = resolve_device(cfg.sim.device)
    env = make_task_env(cfg.task.id, cfg.env.num_envs or PLAY_NUM_ENVS, device, seed=cfg.seed)
    policy = make_policy(str(cfg.play.policy), env)
    logger = RerunLogger(env, env_ids=list(range(min(int(cfg.play.logged_envs), env.num_envs))))
    usd = None
    if cfg.play.usd:
        from tac_loco.viz.usd_writer import UsdAnimationWriter

        usd = UsdAnimationWriter(env, cfg.play.usd, env_ids=logger.env_ids)
    obs = env.get_observations()
    dones = torch.ones(env.num_envs, dtype=torch.bool, device=env.device)
    steps = int(cfg.play.steps)
    with torch.inference_mode():
        for step in range(steps):
            logger.log_step(step, dones)
            if usd is not None:
                usd.add_frame(step)
            obs, _, dones, _ = env.step(policy(obs))
            if step % max(steps // 10, 1) == 0:
                print(f"play: step {step}/{steps}", file=sys.stderr, flush=True)
    if usd is not None:
        usd.save()
    close_recording()
    print(f"play: {steps} steps of {cfg.task.name} with policy {cfg.play.policy}" +
          (f", recording in {cfg.play.rrd}" if cfg.play.rrd else ""), flush=True)  # fmt: skip
    return Path(cfg.play.rrd) if cfg.play.rrd else None


@hydra.main(config_path="tasks", config_name="config", version_base=None)
def main(cfg: DictConfig) -> None:
    play(cfg)


if __name__ == "__main__":
    main()
