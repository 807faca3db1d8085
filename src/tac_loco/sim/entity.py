"""Scene entities as data: an articulated robot described by names, resolved to model indices once at build time.

The generic layers (``sim``, ``managers``, ``envs``) know a robot only through an ``ArticulationCfg``: which joints
are actuated and in which order (the concatenation of its actuator groups, the order of every action, observation
and export), their gains and default pose, the root body, coupled (mimic) joints and named shape groups. A robot
module (``tac_loco.robots.*``) fills one from its numbers.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

GAIN_FIELDS = ("stiffness", "damping", "effort_limit", "velocity_limit", "armature")


@dataclass(frozen=True)
class ActuatorGroupCfg:
    """PD-position-actuated joints that share a randomisation group (e.g. ``legs``); tuples follow ``joint_names``.

    Units: stiffness N m/rad (N/m for prismatic joints), damping N m s/rad, effort N m (N), velocity rad/s (m/s),
    armature kg m^2 (kg)."""

    joint_names: tuple[str, ...]
    stiffness: tuple[float, ...]
    damping: tuple[float, ...]
    effort_limit: tuple[float, ...]
    velocity_limit: tuple[float, ...]
    armature: tuple[float, ...]

    def __post_init__(self) -> None:
        for name in GAIN_FIELDS:
            if len(getattr(self, name)) != len(self.joint_names):
                raise ValueError(
                    f"actuator group {list(self.joint_names)}: {name} has {len(getattr(self, name))} values for "
                    f"{len(self.joint_names)} joints"
                )


@dataclass(frozen=True)
class MimicJointCfg:
    """A joint held at ``ratio * leader`` by an MJCF equality; its target follows the leader's too. It is not one of
    the actuated joints (no action, observation or export column of its own)."""

    joint: str
    leader: str
    ratio: float = -1.0
    driven: bool = False
    """Give it its own PD drive with the leader's gains and limits, so it pushes with the full effort limit itself
    (e.g. both fingers of a parallel gripper) and the equality only keeps the pair symmetric; False: the equality
    alone moves it. A driven mimic's MuJoCo actuator comes after the actuated joints' ones."""


@dataclass
class ArticulationCfg:
    """A floating-base robot loaded from an MJCF file."""

    mjcf_path: Path
    root_body: str
    """The floating base: ``root_pose`` / ``root_vel`` and the base frame of observations."""
    actuators: dict[str, ActuatorGroupCfg]
    """Group name -> joints; the actuated-joint order is the groups' concatenation in dict order."""
    default_joint_pos: dict[str, float]
    """One value per actuated joint (rad or m): the reset pose and the PD offset of a zero action."""
    mimic_joints: tuple[MimicJointCfg, ...] = ()
    shape_groups: dict[str, tuple[str, ...]] = field(default_factory=dict)
    """Named sets of collision shapes (MJCF geom names) that per-env friction randomisation addresses."""
    ee_body: str | None = None
    """The body an object is held at (the frame midway between the pads); needed when the scene has an object."""
    grasp_joint: str | None = None
    """The actuated joint whose position is the half gap between the pads (m); needed with an object."""

    @property
    def joint_names(self) -> tuple[str, ...]:
        """The actuated joints, in the order of every (N, num_joints) array."""
        return tuple(name for group in self.actuators.values() for name in group.joint_names)

    def per_joint(self, attribute: str) -> list[float]:
        """One value of ``attribute`` (a field of ``ActuatorGroupCfg``) per actuated joint."""
        if attribute not in GAIN_FIELDS:
            raise ValueError(f"unknown actuator attribute {attribute!r}; allowed: {list(GAIN_FIELDS)}")
        return [value for group in self.actuators.values() for value in getattr(group, attribute)]

    def default_pose(self) -> list[float]:
        """``default_joint_pos`` in actuated-joint order; it must name exactly the actuated joints."""
        joints = self.joint_names
        missing = set(joints) - set(self.default_joint_pos)
        unknown = set(self.default_joint_pos) - set(joints)
        if missing or unknown:
            raise ValueError(
                f"default_joint_pos must name exactly the actuated joints; missing {sorted(missing)}, "
                f"unknown {sorted(unknown)}; allowed: {list(joints)}"
            )
        return [self.default_joint_pos[name] for name in joints]

    def group_joints(self, group: str) -> tuple[str, ...]:
        """The joints of one actuator group, naming the groups on a typo."""
        if group not in self.actuators:
            raise ValueError(f"joint group {group!r} is unknown; allowed: {sorted(self.actuators)}")
        return self.actuators[group].joint_names

    def shape_group(self, group: str) -> tuple[str, ...]:
        if group not in self.shape_groups:
            raise ValueError(f"shape group {group!r} is unknown; allowed: {sorted(self.shape_groups)}")
        return self.shape_groups[group]
