"""Task ids: ``register_task`` puts an env config factory (and the task's learner config factory) under a gymnasium
id, so ``gymnasium.make`` builds the env and ``rl_cfg`` gives the trainer's config (mjlab's ``rl_cfg_entry_point``)."""

from __future__ import annotations

import dataclasses
from collections.abc import Callable
from typing import Any

import gymnasium

from tac_loco.envs.manager_based_rl_env import ManagerBasedRlEnv
from tac_loco.envs.manager_based_rl_env_cfg import ManagerBasedRlEnvCfg

RlCfgFactory = Callable[..., dict[str, Any]]
"""``factory(env_cfg, *, max_iterations, save_interval, experiment_name, run_name, logger, print_model, tf32,
cuda_graph, cuda_graph_update) -> dict``: an rsl_rl ``OnPolicyRunner`` train config for the task's env config (it may
read its observation groups and action terms, so no simulation is needed: Hydra's ``agent`` tree is built from it);
every keyword has a default."""
_RL_CFG_FACTORIES: dict[str, RlCfgFactory] = {}


def register_task(
    task_id: str, env_cfg_factory: Callable[[], ManagerBasedRlEnvCfg], rl_cfg_factory: RlCfgFactory | None = None
) -> None:
    """Register ``task_id``; ``gymnasium.make(task_id, num_envs=..., device=..., sim=...)`` then builds the env and
    ``rl_cfg(task_id)`` returns ``rl_cfg_factory``.

    gymnasium's checker and order-enforcing wrappers are off: they assume gymnasium's step signature, while this
    env follows rsl_rl's and is used unwrapped.
    """
    gymnasium.register(
        id=task_id,
        entry_point=make_env,  # type: ignore[arg-type]  # gymnasium's EnvCreator takes only **kwargs; these give them
        kwargs={"env_cfg_factory": env_cfg_factory},
        disable_env_checker=True,
        order_enforce=False,
    )
    if rl_cfg_factory is not None:
        _RL_CFG_FACTORIES[task_id] = rl_cfg_factory


def rl_cfg_task_ids() -> list[str]:
    """The task ids registered with a learner config."""
    return sorted(_RL_CFG_FACTORIES)


def rl_cfg(task_id: str) -> RlCfgFactory:
    """The learner config factory registered with ``task_id``."""
    if task_id not in _RL_CFG_FACTORIES:
        raise ValueError(f"task id {task_id!r} has no registered learner config; allowed: {sorted(_RL_CFG_FACTORIES)}")
    return _RL_CFG_FACTORIES[task_id]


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
