"""Task ids: ``register_task`` puts a config factory under a gymnasium id so ``gymnasium.make`` builds the env."""

from __future__ import annotations

import dataclasses
from collections.abc import Callable
from typing import Any

import gymnasium

from tac_loco.envs.manager_based_rl_env import ManagerBasedRlEnv
from tac_loco.envs.manager_based_rl_env_cfg import ManagerBasedRlEnvCfg


def register_task(task_id: str, env_cfg_factory: Callable[[], ManagerBasedRlEnvCfg]) -> None:
    """Register ``task_id``; ``gymnasium.make(task_id, num_envs=..., device=..., sim=...)`` then builds the env.

    gymnasium's checker and order-enforcing wrappers are off: they assume gymnasium's step signature, while this
    env follows rsl_rl's and is used unwrapped.
    """
    gymnasium.register(
        id=task_id,
        entry_point=make_env,
        kwargs={"env_cfg_factory": env_cfg_factory},
        disable_env_checker=True,
        order_enforce=False,
    )


def make_env(
    env_cfg_factory: Callable[[], ManagerBasedRlEnvCfg],
    num_envs: int | None = None,
    device: str | None = None,
    sim: Any = None,
    cfg_transform: Callable[[ManagerBasedRlEnvCfg], None] | None = None,
) -> ManagerBasedRlEnv:
    """Build the env of a fresh config, with ``num_envs`` and ``device`` overriding the scene's.

    ``sim`` drives an existing simulation (tests, or several envs on one scene); its size and device then rule.
    ``cfg_transform`` edits the fresh config in place before the env is built (evaluation scenarios: another object,
    extra disturbances), so a variant of a task needs no registered id of its own.
    """
    cfg = env_cfg_factory()
    if cfg_transform is not None:
        cfg_transform(cfg)
    if sim is None:
        overrides = {key: value for key, value in (("num_envs", num_envs), ("device", device)) if value is not None}
        cfg.scene = dataclasses.replace(cfg.scene, **overrides)
    elif num_envs not in (None, sim.num_envs) or device not in (None, sim.device):
        raise ValueError(
            f"num_envs={num_envs}, device={device} disagree with the given sim ({sim.num_envs} envs on {sim.device})"
        )
    return ManagerBasedRlEnv(cfg, sim=sim)
