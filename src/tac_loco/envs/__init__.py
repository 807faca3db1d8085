"""The manager-based RL env, its config and the task registry."""

from tac_loco.envs.manager_based_rl_env import ManagerBasedRlEnv
from tac_loco.envs.manager_based_rl_env_cfg import ManagerBasedRlEnvCfg
from tac_loco.envs.registry import make_env, register_task, rl_cfg

__all__ = ["ManagerBasedRlEnv", "ManagerBasedRlEnvCfg", "make_env", "register_task", "rl_cfg"]
