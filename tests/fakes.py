"""Test doubles: a torch-only stand-in for ``tac_loco.sim.Simulation`` with its interface, and small
task configs on it, for fast manager and env tests.

Joints relax toward their targets; the base sinks when the mean leg target is far below the default pose, so tests
can cause a base-height failure. ``poison(env_ids)`` makes envs non-finite. Resets record their env mask, setters
what they were given (an (N,) mask and N values).
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass

import torch

from tac_loco.envs import ManagerBasedRlEnv, ManagerBasedRlEnvCfg, mdp
from tac_loco.managers import (
    ActionTermCfg,
    ObservationGroupCfg,
    ObservationTermCfg,
    RewardGroupCfg,
    RewardTermCfg,
    TerminationTermCfg,
)
from tac_loco.robots.go2_wx250s import (
    ACTUATED_JOINTS,
    ARM_JOINTS,
    GRIPPER_JOINT,
    LEG_JOINTS,
    NOMINAL_TRUNK_HEIGHT,
    RobotCfg,
)
from tac_loco.utils.masked import as_env_mask, per_env_rows
from tac_loco.utils.names import columns_of

BODY_NAMES = ["base", "fingers_link", "FL_calf", "FR_calf", "RL_calf", "RR_calf"]


@dataclass
class FakeData:
    joint_pos: torch.Tensor
    joint_vel: torch.Tensor
    joint_torque: torch.Tensor
    joint_target: torch.Tensor
    root_pose: torch.Tensor
    root_vel: torch.Tensor
    body_pose: torch.Tensor
    body_vel: torch.Tensor
    body_com: torch.Tensor
    object_pose: torch.Tensor
    object_vel: torch.Tensor
    pad_contact_force: torch.Tensor
    foot_contact_force: torch.Tensor


class FakeContactSensor:
    """The contact sensor's interface over the fake's pad and foot force tensors, which tests write directly."""

    def __init__(self, data: FakeData) -> None:
        self._groups = {"pads": data.pad_contact_force, "feet": data.foot_contact_force}

    def group(self, name: str) -> torch.Tensor:
        return self._groups[name]


class FakeSimulation:
    physics_dt = 0.005
    decimation = 4
    control_dt = 0.02

    def __init__(self, num_envs: int = 4, device: str = "cpu") -> None:
        self.num_envs = num_envs
        self.device = device
        self.joint_names = ACTUATED_JOINTS
        self.body_names = list(BODY_NAMES)
        self.default_joint_pos = torch.tensor(RobotCfg().default_pose(), device=device)
        self.joint_limits = torch.stack((self.default_joint_pos - 1.0, self.default_joint_pos + 1.0), dim=1)
        n, j, b = num_envs, len(ACTUATED_JOINTS), len(BODY_NAMES)
        zeros = lambda *shape: torch.zeros(num_envs, *shape, device=device)  # noqa: E731
        self.data = FakeData(
            joint_pos=zeros(j), joint_vel=zeros(j), joint_torque=zeros(j), joint_target=zeros(j),
            root_pose=zeros(7), root_vel=zeros(6), body_pose=zeros(b, 7), body_vel=zeros(b, 6),
            body_com=zeros(b, 3), object_pose=zeros(7), object_vel=zeros(6), pad_contact_force=zeros(2, 3),
            foot_contact_force=zeros(4, 3),
        )
        self.sensors = {"contact_forces": FakeContactSensor(self.data)}
        self.step_count = 0
        self.reset_calls: list[torch.Tensor] = []
        self.setter_calls: list[tuple[str, torch.Tensor, str, torch.Tensor]] = []
        self.reset_masked(torch.ones(n, dtype=torch.bool, device=device))
        self.reset_calls.clear()

    def joint_index(self, joint_names: tuple[str, ...] | None = None) -> slice | torch.Tensor:
        return slice(None) if joint_names is None else columns_of(joint_names, self.joint_names, self.device)

    def sensor(self, name: str) -> FakeContactSensor:
        return self.sensors[name]

    def step(self) -> None:
        data = self.data
        error = data.joint_target - data.joint_pos
        data.joint_torque.copy_(40.0 * error)
        data.joint_vel.copy_(error / self.control_dt * 0.5)
        data.joint_pos.add_(0.5 * error)
        leg_sag = (self.default_joint_pos[:12] - data.joint_target[:, :12]).mean(dim=1).clamp(min=0.0)
        data.root_pose[:, 2] = NOMINAL_TRUNK_HEIGHT - 0.5 * leg_sag
        data.foot_contact_force[..., 2] = 40.0
        self.step_count += 1

    def reset_envs(self, env_ids: torch.Tensor, **state: torch.Tensor | None) -> None:
        rows = {name: per_env_rows(value, env_ids, self.num_envs) for name, value in state.items() if value is not None}
        self.reset_masked(as_env_mask(env_ids, self.num_envs, self.device), **rows)

    def reset_masked(
        self,
        env_mask: torch.Tensor,
        joint_pos: torch.Tensor | None = None,
        joint_vel: torch.Tensor | None = None,
        root_pose: torch.Tensor | None = None,
        root_vel: torch.Tensor | None = None,
    ) -> None:
        data, rows = self.data, env_mask[:, None]
        self.reset_calls.append(env_mask.clone())
        default_root = torch.tensor([0.0, 0.0, NOMINAL_TRUNK_HEIGHT, 0.0, 0.0, 0.0, 1.0], device=self.device)
        new = {
            "joint_pos": self.default_joint_pos.expand_as(data.joint_pos) if joint_pos is None else joint_pos,
            "joint_vel": torch.zeros_like(data.joint_vel) if joint_vel is None else joint_vel,
            "root_pose": default_root.expand_as(data.root_pose) if root_pose is None else root_pose,
            "root_vel": torch.zeros_like(data.root_vel) if root_vel is None else root_vel,
        }
        for name, value in new.items():
            torch.where(rows, value, getattr(data, name), out=getattr(data, name))
        torch.where(rows, data.joint_pos, data.joint_target, out=data.joint_target)
        data.joint_torque.masked_fill_(rows, 0.0)

    def nonfinite_envs(self) -> torch.Tensor:
        data = self.data
        return ~(torch.isfinite(data.joint_pos).all(dim=1) & torch.isfinite(data.root_pose).all(dim=1))

    def poison(self, env_ids: torch.Tensor) -> None:
        self.data.joint_pos[env_ids] = float("nan")
        self.data.root_pose[env_ids] = float("nan")

    def set_friction(self, env_mask: torch.Tensor, group: str, mu: torch.Tensor) -> None:
        self.setter_calls.append(("friction", env_mask.clone(), group, mu.clone()))

    def set_body_mass_offset(self, env_mask: torch.Tensor, body: str, delta_kg: torch.Tensor) -> None:
        self.setter_calls.append(("mass", env_mask.clone(), body, delta_kg.clone()))

    def set_pd_gain_scale(self, env_mask: torch.Tensor, joint_group: str, scale: torch.Tensor) -> None:
        self.setter_calls.append(("gains", env_mask.clone(), joint_group, scale.clone()))


def small_env_cfg(**overrides: object) -> ManagerBasedRlEnvCfg:
    """A complete task on the fake sim: three action terms, one observation group, two reward groups, 5-step
    episodes. Tests replace the parts they exercise."""
    cfg = ManagerBasedRlEnvCfg(
        scene=None,
        episode_length_s=0.1,
        actions={
            "legs": ActionTermCfg(joint_names=LEG_JOINTS, scale=0.25),
            "arm": ActionTermCfg(joint_names=ARM_JOINTS, scale=0.25),
            "gripper": ActionTermCfg(joint_names=(GRIPPER_JOINT,), scale=0.005),
        },
        observations={
            "policy": ObservationGroupCfg(
                terms={
                    "joint_pos": ObservationTermCfg(func=mdp.joint_pos_rel),
                    "last_action": ObservationTermCfg(func=mdp.last_action),
                }
            )
        },
        rewards={
            "loco": RewardGroupCfg(terms={"alive": RewardTermCfg(func=mdp.is_alive, weight=1.0)}),
            "manip": RewardGroupCfg(
                terms={
                    "arm_pose": RewardTermCfg(
                        func=mdp.joint_deviation_l1, weight=-1.0, params={"joint_names": ARM_JOINTS}
                    )
                }
            ),
        },
        terminations={
            "time_out": TerminationTermCfg(func=mdp.time_out, time_out=True),
            "base_too_low": TerminationTermCfg(func=mdp.base_height_below, params={"min_height": 0.12}),
        },
    )
    return dataclasses.replace(cfg, **overrides)


def make_fake_env(num_envs: int = 4, **overrides: object) -> ManagerBasedRlEnv:
    return ManagerBasedRlEnv(small_env_cfg(**overrides), sim=FakeSimulation(num_envs))


def constant(env: ManagerBasedRlEnv, value: float = 1.0) -> torch.Tensor:
    return torch.full((env.num_envs,), value, device=env.device)


def episode_step(env: ManagerBasedRlEnv) -> torch.Tensor:
    """(num_envs, 1): steps since the env's last reset, a term whose history is easy to predict."""
    return env.episode_length_buf.float().unsqueeze(1)


def stop_env_at(env: ManagerBasedRlEnv, env_id: int, step: int) -> torch.Tensor:
    """A failure of one env at one global step: a partial reset on demand."""
    done = torch.zeros(env.num_envs, dtype=torch.bool, device=env.device)
    done[env_id] = env.common_step_counter == step
    return done


def zero_actions(env: ManagerBasedRlEnv) -> torch.Tensor:
    return torch.zeros(env.num_envs, env.num_actions, device=env.device)
