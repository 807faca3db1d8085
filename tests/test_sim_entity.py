"""Robot entity configs: names resolve to indices once, and a bad name or length fails naming the allowed values."""

import dataclasses

import newton
import pytest

from tac_loco.robots import go2_wx250s
from tac_loco.robots.entities import go2_articulation, go2_scene_cfg, go2_wx250s_articulation, go2_wx250s_scene_cfg
from tac_loco.sim import ActuatorGroupCfg, ObjectCfg, Simulation
from tac_loco.sim.scene import build_robot_builder


def test_go2_wx250s_entity_orders_joints_by_actuator_group():
    robot = go2_wx250s_articulation()
    assert robot.joint_names == go2_wx250s.ACTUATED_JOINTS and list(robot.actuators) == ["legs", "arm", "gripper"]
    assert robot.per_joint("stiffness") == go2_wx250s.RobotCfg().per_joint("stiffness")
    assert robot.default_pose() == go2_wx250s.RobotCfg().default_pose()


def test_go2_entity_takes_the_leg_numbers_of_the_combined_robot():
    legs, combined = go2_articulation(), go2_wx250s_articulation()
    assert legs.joint_names == go2_wx250s.LEG_JOINTS
    assert legs.actuators["legs"] == combined.actuators["legs"]
    assert legs.default_pose() == combined.default_pose()[: len(go2_wx250s.LEG_JOINTS)]


def test_bad_entity_configs_name_the_problem():
    with pytest.raises(ValueError, match=r"stiffness has 1 values for 2 joints"):
        ActuatorGroupCfg(joint_names=("a", "b"), stiffness=(1.0,), damping=(1.0,) * 2, effort_limit=(1.0,) * 2,
                         velocity_limit=(1.0,) * 2, armature=(0.0,) * 2)
    robot = go2_articulation()
    with pytest.raises(ValueError, match=r"joint group 'arm' is unknown; allowed: \['legs'\]"):
        robot.group_joints("arm")
    with pytest.raises(ValueError, match=r"unknown actuator attribute 'gain'"):
        robot.per_joint("gain")
    without_hip = {joint: q for joint, q in robot.default_joint_pos.items() if joint != "FL_hip_joint"}
    with pytest.raises(ValueError, match=r"missing \['FL_hip_joint'\]"):
        dataclasses.replace(robot, default_joint_pos=without_hip).default_pose()
    renamed = dataclasses.replace(robot.actuators["legs"], joint_names=("FL_knee", *go2_wx250s.LEG_JOINTS[1:]))
    typo = dataclasses.replace(robot, actuators={"legs": renamed})
    with pytest.raises(ValueError, match=r"actuated joints \['FL_knee'\] are not in .*go2.xml"):
        build_robot_builder(go2_scene_cfg(robot=typo))
    with pytest.raises(ValueError, match="a scene with an object needs robot.ee_body and robot.grasp_joint"):
        build_robot_builder(go2_scene_cfg(object=ObjectCfg()))


def test_only_a_driven_mimic_joint_gets_a_drive_and_joint_torque_keeps_the_actuated_columns():
    robot = go2_wx250s_articulation()
    assert [mimic.driven for mimic in robot.mimic_joints] == [True]
    undriven = dataclasses.replace(
        robot, mimic_joints=tuple(dataclasses.replace(mimic, driven=False) for mimic in robot.mimic_joints)
    )
    builder = build_robot_builder(go2_wx250s_scene_cfg(robot=undriven))
    assert sum(mode == int(newton.JointTargetMode.POSITION) for mode in builder.joint_target_mode) == 19
    sim = Simulation(go2_wx250s_scene_cfg(num_envs=1))
    assert sim.solver.mjw_data.actuator_force.shape[-1] == 20  # the right finger's drive comes after the 19
    assert sim.data.joint_torque.shape == (1, len(sim.joint_names))
