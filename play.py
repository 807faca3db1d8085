"""Watch a task in rerun: the robot, the object and its pull, the tactile maps, grasp and tracking series.

    python play.py task=tac_loco env.num_envs=2 sim.device=cpu play.steps=100 play.policy=zero play.rrd=out.rrd

``play.policy`` is ``zero`` (default-pose targets), ``random`` (uniform actions in [-1, 1]) or a checkpoint path.
Without ``play.rrd`` a rerun viewer is spawned; where none can be (no display, no ``rerun`` executable), the
recording goes to ``<task name>_play.rrd`` in the working folder instead, and play says so. A recording file is
replaced only once the rollout completed, so a failed run leaves an existing file as it was.
"""

from __future__ import annotations

import sys
from pathlib import Path

import hydra
import torch
from omegaconf import DictConfig

from tac_loco.env_tree import env_cfg_transform, register_env_group
from tac_loco.launch import make_task_env, resolve_device
from tac_loco.policies import check_policy, make_policy
from tac_loco.run_checks import RunConfigError, check_run_cfg, input_errors_exit

PLAY_NUM_ENVS = 2
FALLBACK_RRD = "{task}_play.rrd"
"""Where the recording goes when ``play.rrd`` is null and no viewer can be spawned (in the working folder)."""


def recording_target(cfg: DictConfig) -> Path | None:
    """The file play records into, or None for a spawned viewer."""
    from tac_loco.viz.rerun_logger import viewer_unavailable

    if cfg.play.rrd:
        return Path(cfg.play.rrd)
    if not cfg.play.spawn:
        raise RunConfigError("play.spawn=false with play.rrd=null would record nothing; set play.rrd=<file>.rrd")
    reason = viewer_unavailable()
    if reason is None:
        return None
    fallback = Path(FALLBACK_RRD.format(task=cfg.task.name)).resolve()
    print(
        f"play: cannot spawn the rerun viewer: {reason}; recording to {fallback} instead "
        f"(open it with `rerun {fallback}` where there is a display)",
        file=sys.stderr,
        flush=True,
    )
    return fallback


def play(cfg: DictConfig) -> Path | None:
    """Roll out ``play.steps`` steps into the recording; returns the .rrd file written (None for a viewer)."""
    from tac_loco.viz.rerun_logger import RerunLogger, recording

    check_run_cfg(cfg, "play")
    policy_name = check_policy("play.policy", cfg.play.policy)
    env_transform = env_cfg_transform(cfg)
    rrd = recording_target(cfg)
    device = resolve_device(cfg.sim.device)
    env = make_task_env(
        cfg.task.id, cfg.env.num_envs or PLAY_NUM_ENVS, device, seed=cfg.seed, cfg_transform=env_transform
    )
    policy = make_policy("play.policy", policy_name, env)
    steps = int(cfg.play.steps)
    with recording(rrd) as rrd_path:
        logger = RerunLogger(env, env_ids=list(range(min(int(cfg.play.logged_envs), env.num_envs))))
        usd = None
        if cfg.play.usd:
            from tac_loco.viz.usd_writer import UsdAnimationWriter

            usd = UsdAnimationWriter(env, cfg.play.usd, env_ids=logger.env_ids)
        obs = env.get_observations()
        dones = torch.ones(env.num_envs, dtype=torch.bool, device=env.device)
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
    where = f", recording in {rrd_path}" if rrd_path is not None else ", shown in the rerun viewer"
    print(f"play: {steps} steps of {cfg.task.name} with policy {policy_name}{where}", flush=True)
    return rrd_path


register_env_group(Path(__file__).resolve().parent / "tasks" / "task")


@hydra.main(config_path="tasks", config_name="config", version_base=None)
def main(cfg: DictConfig) -> None:
    with input_errors_exit():
        play(cfg)


if __name__ == "__main__":
    main()
