"""Managers of the RL env, one per concept, each over named term configs (the Isaac Lab / mjlab pattern)."""

from tac_loco.managers.action_manager import ActionManager, ActionTerm, ActionTermCfg, JointPositionAction
from tac_loco.managers.command_manager import CommandManager, CommandTerm, CommandTermCfg
from tac_loco.managers.curriculum_manager import CurriculumManager, CurriculumTermCfg
from tac_loco.managers.event_manager import EVENT_MODES, RESET_STATE_KEYS, EventManager, EventTermCfg
from tac_loco.managers.manager_base import ManagerBase
from tac_loco.managers.manager_term_cfg import ManagerTermCfg
from tac_loco.managers.observation_manager import (
    GaussianNoiseCfg,
    HistoryBuffer,
    ObservationGroupCfg,
    ObservationManager,
    ObservationTermCfg,
    UniformNoiseCfg,
)
from tac_loco.managers.reward_manager import RewardGroupCfg, RewardManager, RewardTermCfg
from tac_loco.managers.term_resolution import (
    Term,
    TermCfgError,
    TermError,
    TermSpec,
    joint_ids,
    joint_index,
    resolve_term,
)
from tac_loco.managers.termination_manager import TerminationManager, TerminationTermCfg

__all__ = [
    "EVENT_MODES",
    "RESET_STATE_KEYS",
    "ActionManager",
    "ActionTerm",
    "ActionTermCfg",
    "CommandManager",
    "CommandTerm",
    "CommandTermCfg",
    "CurriculumManager",
    "CurriculumTermCfg",
    "EventManager",
    "EventTermCfg",
    "GaussianNoiseCfg",
    "HistoryBuffer",
    "JointPositionAction",
    "ManagerBase",
    "ManagerTermCfg",
    "ObservationGroupCfg",
    "ObservationManager",
    "ObservationTermCfg",
    "RewardGroupCfg",
    "RewardManager",
    "RewardTermCfg",
    "Term",
    "TermCfgError",
    "TermError",
    "TermSpec",
    "TerminationManager",
    "TerminationTermCfg",
    "UniformNoiseCfg",
    "joint_ids",
    "joint_index",
    "resolve_term",
]
