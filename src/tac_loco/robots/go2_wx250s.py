"""The Go2 + WidowX 250s + tactile-gripper robot: the one place for joint order, default pose, gains and limits.

Every number here is sourced in ``robots/README.md``. The MJCF under ``robots/go2_wx250s/`` carries geometry and
inertia; this module carries what the controller and the RL task need (and overrides the MJCF's actuator data).
"""

from __future__ import annotations

from dataclasses import dataclass, field

from tac_loco import ASSETS_DIR

MJCF_PATH = ASSETS_DIR / "go2_wx250s" / "go2_wx250s.xml"

LEG_JOINTS: tuple[str, ...] = (
    "FL_hip_joint", "FL_thigh_joint", "FL_calf_joint",
    "FR_hip_joint", "FR_thigh_joint", "FR_calf_joint",
    "RL_hip_joint", "RL_thigh_joint", "RL_calf_joint",
    "RR_hip_joint", "RR_thigh_joint", "RR_calf_joint",
)
ARM_JOINTS: tuple[str, ...] = ("waist", "shoulder", "elbow", "forearm_roll", "wrist_angle", "wrist_rotate")
GRIPPER_JOINT = "left_finger"
"""The one gripper command: the left finger's inner-face distance from the gripper centreline (m)."""
MIMIC_JOINT = "right_finger"
"""Mirrors ``GRIPPER_JOINT`` (q_right = -q_left, an MJCF joint equality). It has its own drive with the gripper's
gains and the mirrored target, so each pad gets the full effort limit; it is not one of the 19 policy joints."""

ACTUATED_JOINTS: tuple[str, ...] = LEG_JOINTS + ARM_JOINTS + (GRIPPER_JOINT,)
"""The 19 actuated joints in the order used by every action, observation and export."""
NUM_ACTUATED = len(ACTUATED_JOINTS)

FEET_BODIES: tuple[str, ...] = ("FL_calf", "FR_calf", "RL_calf", "RR_calf")
FOOT_GEOMS: tuple[str, ...] = ("FL_foot", "FR_foot", "RL_foot", "RR_foot")
TRUNK_BODY = "base"
EE_BODY = "fingers_link"
"""The end effector: the frame midway between the two pad faces, where the object is held."""
PAD_BODIES: tuple[str, ...] = ("left_finger_link", "right_finger_link")
PAD_GEOMS: tuple[str, str] = ("left_pad", "right_pad")
TACTILE_SITES: tuple[str, str] = ("left_tactile", "right_tactile")
"""Sensor frames at the centre of each pad face: +z is the face normal toward the object, +x runs along the
finger (the 32-taxel axis), +y = z x x (the 12-taxel axis)."""

PAD_FACE_SIZE = (0.066, 0.025)
"""Tactile face extent along the finger (x) and across it (y) in the sensor frame (m)."""
PAD_THICKNESS = 0.010
"""Depth of the compliant fin behind the tactile face (m): the MJCF pad box, deeper than any penetration."""
TAXEL_GRID = (12, 32)
"""(rows, cols): rows run along the sensor's y axis, columns along its x axis; row-major flattening."""
TAXEL_PITCH = 0.002

NOMINAL_TRUNK_HEIGHT = 0.285
"""Trunk height with the default leg pose on flat ground: 2 * 0.213 * cos(0.9) + foot radius 0.022 (m)."""


@dataclass(frozen=True)
class JointGroupCfg:
    """PD gains and limits shared by a group of joints."""

    stiffness: tuple[float, ...]
    damping: tuple[float, ...]
    effort_limit: tuple[float, ...]
    velocity_limit: tuple[float, ...]
    armature: tuple[float, ...]


@dataclass(frozen=True)
class RobotCfg:
    """Actuation of the 19 joints. Tuples follow ``ACTUATED_JOINTS`` group by group."""

    default_joint_pos: dict[str, float] = field(
        default_factory=lambda: {
            **{f"{leg}_hip_joint": 0.0 for leg in ("FL", "FR", "RL", "RR")},
            **{f"{leg}_thigh_joint": 0.9 for leg in ("FL", "FR", "RL", "RR")},
            **{f"{leg}_calf_joint": -1.8 for leg in ("FL", "FR", "RL", "RR")},
            "waist": 0.0,
            "shoulder": 0.46,
            "elbow": 1.06,
            "forearm_roll": 0.0,
            "wrist_angle": -1.52,
            "wrist_rotate": 0.0,
            GRIPPER_JOINT: 0.0135,
        }
    )
    legs: JointGroupCfg = JointGroupCfg(
        stiffness=(60.0,) * 12,
        damping=(1.5,) * 12,
        effort_limit=(23.7, 23.7, 45.43) * 4,
        velocity_limit=(30.1, 30.1, 15.7) * 4,
        armature=(0.01,) * 12,
    )
    arm: JointGroupCfg = JointGroupCfg(
        stiffness=(20.0, 30.0, 25.0, 5.0, 6.0, 3.0),
        damping=(1.2, 1.8, 1.5, 0.25, 0.3, 0.15),
        effort_limit=(10.0, 20.0, 15.0, 2.0, 5.0, 1.0),
        velocity_limit=(3.14159,) * 6,
        armature=(0.02, 0.04, 0.03, 0.005, 0.005, 0.002),
    )
    gripper: JointGroupCfg = JointGroupCfg(
        stiffness=(16000.0,),
        damping=(400.0,),
        effort_limit=(40.0,),
        velocity_limit=(1.0,),
        armature=(0.1,),
    )
    """Per finger (both are driven): 40 N per pad at full close, at every randomised pad stiffness; the damping
    caps the closing speed near 0.1 m/s (40 N / 400 N s/m); armature 0.1 kg stands for the servo's reflected
    inertia and keeps the stiff drive stable at 5 ms (docs/physics.md, "Gripper")."""

    def per_joint(self, attribute: str) -> list[float]:
        """One value per actuated joint, in ``ACTUATED_JOINTS`` order."""
        return [*getattr(self.legs, attribute), *getattr(self.arm, attribute), *getattr(self.gripper, attribute)]

    def default_pose(self) -> list[float]:
        missing = set(ACTUATED_JOINTS) - set(self.default_joint_pos)
        unknown = set(self.default_joint_pos) - set(ACTUATED_JOINTS)
        if missing or unknown:
            raise ValueError(
                f"default_joint_pos must name exactly the actuated joints; missing {sorted(missing)}, "
                f"unknown {sorted(unknown)}; allowed: {list(ACTUATED_JOINTS)}"
            )
        return [self.default_joint_pos[name] for name in ACTUATED_JOINTS]
