"""Task ids; importing this package registers them with gymnasium, each with its learner config."""

from tac_loco.envs import register_task
from tac_loco.tasks.go2_flat import GO2_FLAT_TASK_ID, go2_flat_env_cfg, go2_flat_rl_cfg
from tac_loco.tasks.stand import STAND_TASK_ID, stand_env_cfg
from tac_loco.tasks.tac_loco import TASK_IDS, tac_loco_rl_cfg

register_task(STAND_TASK_ID, stand_env_cfg, tac_loco_rl_cfg)
register_task(GO2_FLAT_TASK_ID, go2_flat_env_cfg, go2_flat_rl_cfg)

__all__ = ["GO2_FLAT_TASK_ID", "STAND_TASK_ID", "TASK_IDS"]
