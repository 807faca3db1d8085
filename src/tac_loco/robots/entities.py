"""The robots as scene entities: ``ArticulationCfg`` and ``SceneCfg`` filled from the robot modules' numbers.

This is where robot names meet the generic core: the actuator groups (``legs``, ``arm``, ``gripper``), the friction
shape groups, the contact-force slots and the tactile sites. It imports config modules only, so a task config is
built and checked without loading Newton.
"""

from __future__ import annotations

from typing import Any

from tac_loco.robots import go2, go2_wx250s
from tac_loco.sim.entity import ActuatorGroupCfg, ArticulationCfg, MimicJointCfg
from tac_loco.sim.object_cfg import ObjectCfg
from tac_loco.sim.scene_cfg import SceneCfg
from tac_loco.sim.sensor_cfg import ContactForceSensorCfg, ContactSlotCfg, SensorCfg, TactileArrayCfg
from tac_loco.tactile.sensor_cfg import TactileSensorCfg

CONTACT_SENSOR = "contact_forces"
"""Name of the scene's contact-force sensor."""
TACTILE_SENSOR = "tactile"
"""Name of the scene's tactile-array sensor (in every TAC-LOCO variant; absent only in a scene built with
``tactile=False``)."""
GO2_WX250S_CONTACT_SLOTS = (*go2_wx250s.PAD_GEOMS, *go2_wx250s.FOOT_GEOMS, "trunk")
"""Slot order of the Go2 + WidowX 250s contact sensor: pads, feet (``FOOT_GEOMS`` order), then trunk and arm."""
GO2_CONTACT_SLOTS = (*go2.FOOT_GEOMS, "trunk")


def _group(joints: tuple[str, ...], gains: go2_wx250s.JointGroupCfg) -> ActuatorGroupCfg:
    return ActuatorGroupCfg(
        joint_names=joints,
        stiffness=gains.stiffness,
        damping=gains.damping,
        effort_limit=gains.effort_limit,
        velocity_limit=gains.velocity_limit,
        armature=gains.armature,
    )


def go2_wx250s_articulation(robot: go2_wx250s.RobotCfg | None = None) -> ArticulationCfg:
    """The Go2 + WidowX 250s + gripper: 19 actuated joints in three groups; the right finger mirrors the left with a
    drive of its own (``go2_wx250s.MIMIC_JOINT``)."""
    robot = robot or go2_wx250s.RobotCfg()
    return ArticulationCfg(
        mjcf_path=go2_wx250s.MJCF_PATH,
        root_body=go2_wx250s.TRUNK_BODY,
        actuators={
            "legs": _group(go2_wx250s.LEG_JOINTS, robot.legs),
            "arm": _group(go2_wx250s.ARM_JOINTS, robot.arm),
            "gripper": _group((go2_wx250s.GRIPPER_JOINT,), robot.gripper),
        },
        default_joint_pos=dict(robot.default_joint_pos),
        mimic_joints=(
            MimicJointCfg(joint=go2_wx250s.MIMIC_JOINT, leader=go2_wx250s.GRIPPER_JOINT, ratio=-1.0, driven=True),
        ),
        shape_groups={"ground": go2_wx250s.FOOT_GEOMS, "gripper": go2_wx250s.PAD_GEOMS},
        ee_body=go2_wx250s.EE_BODY,
        grasp_joint=go2_wx250s.GRIPPER_JOINT,
    )


def go2_articulation(robot: go2_wx250s.RobotCfg | None = None) -> ArticulationCfg:
    """The Go2 alone: its 12 leg joints with the legs' gains and default pose of ``go2_wx250s.RobotCfg``."""
    robot = robot or go2_wx250s.RobotCfg()
    return ArticulationCfg(
        mjcf_path=go2.MJCF_PATH,
        root_body=go2.TRUNK_BODY,
        actuators={"legs": _group(go2.LEG_JOINTS, robot.legs)},
        default_joint_pos={name: robot.default_joint_pos[name] for name in go2.LEG_JOINTS},
        shape_groups={"ground": go2.FOOT_GEOMS},
    )


def _foot_slots() -> dict[str, ContactSlotCfg]:
    return {name: ContactSlotCfg(shapes=(name,), against="ground") for name in go2.FOOT_GEOMS}


def go2_wx250s_scene_cfg(
    tactile: bool = True, tactile_cfg: TactileSensorCfg | None = None, **overrides: Any
) -> SceneCfg:
    """The TAC-LOCO scene: the robot holding an object (``ObjectCfg``'s default unless ``object=`` is given), the
    contact-force sensor (pads against the object; feet, trunk and arm against the ground) and, with ``tactile``,
    the two taxel arrays (``tactile_cfg`` or the default model). ``overrides`` are further ``SceneCfg`` fields."""
    sensors: dict[str, SensorCfg] = {
        CONTACT_SENSOR: ContactForceSensorCfg(
            slots={
                **{name: ContactSlotCfg(shapes=(name,), against="object") for name in go2_wx250s.PAD_GEOMS},
                **_foot_slots(),
                "trunk": ContactSlotCfg(exclude_bodies=go2_wx250s.FEET_BODIES + go2_wx250s.PAD_BODIES),
            },
            groups={"pads": go2_wx250s.PAD_GEOMS, "feet": go2_wx250s.FOOT_GEOMS},
        )
    }
    if tactile:
        sensors[TACTILE_SENSOR] = TactileArrayCfg(
            tactile=tactile_cfg or TactileSensorCfg(),
            sites=go2_wx250s.TACTILE_SITES,
            pad_shapes=go2_wx250s.PAD_GEOMS,
        )
    fields: dict[str, Any] = {"robot": go2_wx250s_articulation(), "object": ObjectCfg(), "sensors": sensors} | overrides
    return SceneCfg(**fields)


def go2_scene_cfg(**overrides: Any) -> SceneCfg:
    """The Go2 on flat ground with a contact-force sensor (feet, and trunk against the ground); no object."""
    sensors = {
        CONTACT_SENSOR: ContactForceSensorCfg(
            slots={**_foot_slots(), "trunk": ContactSlotCfg(exclude_bodies=go2.FEET_BODIES)},
            groups={"feet": go2.FOOT_GEOMS},
        )
    }
    fields: dict[str, Any] = {"robot": go2_articulation(), "sensors": sensors} | overrides
    return SceneCfg(**fields)
