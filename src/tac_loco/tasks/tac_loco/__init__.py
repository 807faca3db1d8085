"""The TAC-LOCO task: tactile-informed loco-manipulation of a grasped object under a pulling force."""

import functools

from tac_loco.envs import register_task
from tac_loco.tasks.tac_loco.env_cfg import TASK_IDS, TacLocoTaskCfg, tac_loco_env_cfg, variant_cfg


def _factory(variant: str):
    return tac_loco_env_cfg(variant_cfg(variant))


for _variant, _task_id in TASK_IDS.items():
    register_task(_task_id, functools.partial(_factory, _variant))

__all__ = ["TASK_IDS", "TacLocoTaskCfg", "tac_loco_env_cfg", "variant_cfg"]
