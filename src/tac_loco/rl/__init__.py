"""The learning half of TAC-LOCO on rsl-rl-lib 5.5.1: two-branch actor and critic, two-stream PPO with advantage
mixing and Regularized Online Adaptation, the train config, and deployment export."""

from tac_loco.rl.config import tac_loco_train_cfg
from tac_loco.rl.export import export_policy
from tac_loco.rl.models import DeployPolicy, TacLocoActor, TwoHeadCritic
from tac_loco.rl.ppo import TwoStreamPPO, mixed_surrogate
from tac_loco.rl.storage import GroupRolloutStorage

__all__ = [
    "DeployPolicy",
    "GroupRolloutStorage",
    "TacLocoActor",
    "TwoHeadCritic",
    "TwoStreamPPO",
    "export_policy",
    "mixed_surrogate",
    "tac_loco_train_cfg",
]
