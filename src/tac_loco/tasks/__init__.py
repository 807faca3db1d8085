"""Task ids; importing this package registers them with gymnasium."""

from tac_loco.envs import register_task
from tac_loco.tasks.stand import STAND_TASK_ID, stand_env_cfg
from tac_loco.tasks.tac_loco import TASK_IDS

register_task(STAND_TASK_ID, stand_env_cfg)

__all__ = ["STAND_TASK_ID", "TASK_IDS"]
