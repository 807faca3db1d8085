"""The robot description: joint order, MJCF validity in MuJoCo and Newton, the arm's reach over the EE command
box, and clear errors for bad inputs."""

import dataclasses

import mujoco
import numpy as np
import pytest

from tac_loco.robots import go2_wx250s
from tac_loco.robots.entities import go2_wx250s_articulation, go2_wx250s_scene_cfg
from tac_loco.sim import ObjectCfg
from tac_loco.sim.scene import build_model, build_robot_builder
from tac_loco.tasks.tac_loco import TacLocoTaskCfg


def test_actuated_joint_order_is_legs_arm_gripper():
    assert go2_wx250s.NUM_ACTUATED == 19
    assert go2_wx250s.ACTUATED_JOINTS[:3] == ("FL_hip_joint", "FL_thigh_joint", "FL_calf_joint")
    assert go2_wx250s.ACTUATED_JOINTS[12:18] == go2_wx250s.ARM_JOINTS
    assert go2_wx250s.ACTUATED_JOINTS[18] == go2_wx250s.GRIPPER_JOINT
    cfg = go2_wx250s.RobotCfg()
    for attribute in ("stiffness", "damping", "effort_limit", "velocity_limit", "armature"):
        assert len(cfg.per_joint(attribute)) == 19, attribute
    assert len(cfg.default_pose()) == 19


def test_mjcf_loads_in_plain_mujoco_with_mimic_finger():
    model = mujoco.MjModel.from_xml_path(str(go2_wx250s.MJCF_PATH))
    joints = {model.joint(i).name for i in range(model.njnt)}
    assert set(go2_wx250s.ACTUATED_JOINTS) | {go2_wx250s.MIMIC_JOINT} <= joints
    assert model.nq == 7 + 20 and model.neq == 1
    assert 17.0 < model.body_mass.sum() < 17.8  # Go2 15.2 kg + WidowX 250s and fin fingers
    data = mujoco.MjData(model)
    mujoco.mj_forward(model, data)
    for site in go2_wx250s.TACTILE_SITES:
        assert data.site(site).xpos is not None


def arm_reach_error(model, data, target, start, iterations=150):
    """Distance (m) left after damped-least-squares IK on the six arm joints (within their limits) from ``start``
    to a target in the trunk frame, with the trunk at the origin and the legs at their reference pose."""
    arm = [model.joint(name) for name in go2_wx250s.ARM_JOINTS]
    qpos, dofs = [joint.qposadr[0] for joint in arm], [joint.dofadr[0] for joint in arm]
    low, high = np.array([joint.range for joint in arm]).T
    ee, jacobian, q = model.body(go2_wx250s.EE_BODY).id, np.zeros((3, model.nv)), start.copy()
    for _ in range(iterations):
        data.qpos[:] = model.qpos0
        data.qpos[qpos] = q
        mujoco.mj_kinematics(model, data)
        mujoco.mj_comPos(model, data)
        error = target - data.xpos[ee]
        if np.linalg.norm(error) < 1e-4:
            break
        mujoco.mj_jacBody(model, data, jacobian, None, ee)
        arm_jacobian = jacobian[:, dofs]
        step = arm_jacobian.T @ np.linalg.solve(arm_jacobian @ arm_jacobian.T + 1e-4 * np.eye(3), error)
        q = np.clip(q + np.clip(step, -0.2, 0.2), low, high)
    return float(np.linalg.norm(error))


def test_the_arm_alone_reaches_every_target_of_the_ee_command_box():
    """The paper's EE command box (x, y, z in the trunk frame) lies inside the WidowX's reach from its mount with
    the trunk still, so reaching a target (success asks for 5 cm) needs no help from the legs. Kinematics only:
    collisions with the trunk and legs are not checked."""
    model = mujoco.MjModel.from_xml_path(str(go2_wx250s.MJCF_PATH))
    model.qpos0[:7] = [0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0]  # the trunk frame is the world frame
    data, task, rng = mujoco.MjData(model), TacLocoTaskCfg(), np.random.default_rng(0)
    box = np.array([task.ee_x, task.ee_y, task.ee_z])
    corners = np.array(np.meshgrid(*box)).reshape(3, -1).T
    targets = np.concatenate([corners, rng.uniform(box[:, 0], box[:, 1], size=(100, 3))])
    starts = [np.zeros(6), *rng.uniform(-1.5, 1.5, size=(3, 6))]
    for target in targets:
        assert any(arm_reach_error(model, data, target, start) < 0.005 for start in starts), target


def test_mjcf_loads_in_newton_with_19_policy_joints_and_a_driven_mimic_finger():
    builder = build_robot_builder(go2_wx250s_scene_cfg())
    actuated = [m for m in builder.joint_target_mode if m == 1]
    assert len(actuated) == 20  # the 19 policy joints and the mirrored right finger, driven with the gripper's gains
    joint = {label.rsplit("/", 1)[-1]: j for j, label in enumerate(builder.joint_label)}
    left, right = (builder.joint_qd_start[joint[name]] for name in (go2_wx250s.GRIPPER_JOINT, go2_wx250s.MIMIC_JOINT))
    for gains in (builder.joint_target_ke, builder.joint_target_kd, builder.joint_effort_limit):
        assert gains[right] == gains[left]
    assert builder.body_count == 24  # 23 robot bodies + the object


def test_unknown_object_shape_names_allowed_values():
    with pytest.raises(ValueError, match=r"object.shape='banana'.*allowed: \['cylinder', 'sphere', 'box'"):
        build_model(go2_wx250s_scene_cfg(object=ObjectCfg(shape="banana")))


def test_wrong_object_size_is_rejected():
    with pytest.raises(ValueError, match="expected 1 positive value"):
        ObjectCfg(shape="sphere", size=(0.01, 0.02)).validate()


def test_unknown_device_names_available_devices():
    with pytest.raises(ValueError, match=r"device='cuda:7' is not available; allowed: \['cpu'"):
        build_model(go2_wx250s_scene_cfg(device="cuda:7"))


def test_missing_asset_is_reported_with_path(tmp_path):
    with pytest.raises(FileNotFoundError, match="robot MJCF not found"):
        robot = dataclasses.replace(go2_wx250s_articulation(), mjcf_path=tmp_path / "nope.xml")
        build_model(go2_wx250s_scene_cfg(robot=robot))


def test_default_pose_must_name_every_joint():
    cfg = go2_wx250s.RobotCfg(default_joint_pos={"waist": 0.0})
    with pytest.raises(ValueError, match="missing"):
        cfg.default_pose()
