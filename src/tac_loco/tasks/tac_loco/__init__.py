"""The TAC-LOCO task: tactile-informed loco-manipulation of a grasped object under a pulling force."""

import functools
from typing import Any

from tac_loco.envs import ManagerBasedRlEnvCfg, register_task
from tac_loco.tasks.tac_loco.env_cfg import (
    GRIPPER_ACTION_TERM,
    TASK_IDS,
    TacLocoTaskCfg,
    tac_loco_env_cfg,
    variant_cfg,
)


def _factory(variant: str):
    return tac_loco_env_cfg(variant_cfg(variant))


def tac_loco_rl_cfg(env_cfg: ManagerBasedRlEnvCfg, **run: Any) -> dict[str, Any]:
    """The paper's two-stream PPO config, shaped by the env config: a tactile branch when it observes the tactile
    group, a gripper output when it has a gripper action term; ``run`` holds the runner settings."""
    from tac_loco.rl import tac_loco_train_cfg  # lazily: registering ids must not import the learner

    tactile, gripper = "tactile" in env_cfg.observations, GRIPPER_ACTION_TERM in env_cfg.actions
    return tac_loco_train_cfg(tactile=tactile, gripper=gripper, **run)


for _variant, _task_id in TASK_IDS.items():
    register_task(_task_id, functools.partial(_factory, _variant), tac_loco_rl_cfg)

__all__ = ["TASK_IDS", "TacLocoTaskCfg", "tac_loco_env_cfg", "tac_loco_rl_cfg", "variant_cfg"]
