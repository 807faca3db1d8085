"""Test doubles for the TAC-LOCO observation and reward terms: the shared fake simulation plus what those terms read
(EE and trunk indices, per-env body masses, tactile frames and maps) and settable commands."""

from __future__ import annotations

from types import SimpleNamespace

import torch
import warp as wp
from fakes import BODY_NAMES, FakeSimulation, small_env_cfg

from tac_loco.envs import ManagerBasedRlEnv
from tac_loco.managers import CommandTerm, CommandTermCfg
from tac_loco.tasks.tac_loco.constants import TacLocoRewardCfg
from tac_loco.tasks.tac_loco.observations_cfg import tac_loco_observation_groups
from tac_loco.tasks.tac_loco.rewards_cfg import tac_loco_reward_groups

BODY_MASS = [6.9, 0.04, 0.24, 0.24, 0.24, 0.24]
"""Per body of ``BODY_NAMES``; a test changes them through the zero-copy view as the mass randomisation does."""


class FakeTacLocoSimulation(FakeSimulation):
    """Tactile frames default to the identity at the origin; tests overwrite ``site_poses`` and ``tactile_forces``."""

    def __init__(self, num_envs: int = 4) -> None:
        super().__init__(num_envs)
        self.trunk_body = BODY_NAMES.index("base")
        self.ee_body = BODY_NAMES.index("fingers_link")
        self.model = SimpleNamespace(
            body_mass=wp.array(BODY_MASS * num_envs, dtype=float, device="cpu"),
            body_com=wp.zeros(num_envs * len(BODY_MASS), dtype=wp.vec3, device="cpu"),
        )
        self.data.body_com = wp.to_torch(self.model.body_com).view(num_envs, -1, 3)  # a view, as the simulation's
        self.site_poses = torch.zeros(num_envs, 2, 7)
        self.site_poses[..., 6] = 1.0
        self.tactile_forces = torch.rand(num_envs, 768)
        self.sensors["tactile"] = SimpleNamespace(normalized=lambda: self.tactile_forces)
        self.data.body_pose[..., 6] = 1.0
        self.data.object_pose[:, 6] = 1.0

    def site_pose(self, sites: tuple[str, ...]) -> torch.Tensor:
        return self.site_poses


class HeldCommand(CommandTerm):
    """A command that keeps whatever a test writes into ``command``."""

    def __init__(self, cfg: CommandTermCfg, env: ManagerBasedRlEnv) -> None:
        super().__init__(cfg, env)
        self.command = torch.zeros(env.num_envs, cfg.params["dim"])

    def resample(self, env_mask: torch.Tensor, dim: int) -> None:
        pass


def make_tac_loco_env(num_envs: int = 4, tactile: bool = True, history_length: int = 10) -> ManagerBasedRlEnv:
    """The real TAC-LOCO observation and reward groups on the fake simulation."""
    held = {"resampling_time_range": (100.0, 100.0), "func": HeldCommand}
    cfg = small_env_cfg(
        commands={
            "base_velocity": CommandTermCfg(**held, params={"dim": 2}),
            "ee_position": CommandTermCfg(**held, params={"dim": 3}),
        },
        observations=tac_loco_observation_groups(tactile, history_length),
        rewards=tac_loco_reward_groups(TacLocoRewardCfg()),
    )
    return ManagerBasedRlEnv(cfg, sim=FakeTacLocoSimulation(num_envs))


def set_command(env: ManagerBasedRlEnv, name: str, value: list[float]) -> None:
    env.command_manager.get_term(name).command[:] = torch.tensor(value)
