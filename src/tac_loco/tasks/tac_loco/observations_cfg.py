"""The paper's observation table as observation groups: ``policy``, ``tactile``, ``history`` and ``privileged``.

| group | dims | contents |
|---|---|---|
| policy | 68 | proprioception 63 + commands 5 (velocity 2, current EE reference 3), noisy |
| tactile | 768 | the two normalised 12 x 32 pad maps (only with a tactile sensor) |
| history | 63 x H | the proprioception of the last H steps, noisy, for the history encoder |
| privileged | 116 | simulator-only state 53 + the clean proprioception 63, for the privileged encoder and critic |
"""

from __future__ import annotations

from tac_loco.envs import mdp
from tac_loco.managers import ObservationGroupCfg, ObservationTermCfg, UniformNoiseCfg
from tac_loco.robots.go2_wx250s import ACTUATED_JOINTS, EE_BODY, TRUNK_BODY
from tac_loco.tasks.tac_loco.constants import TacLocoRewardCfg
from tac_loco.tasks.tac_loco.mdp import observations

HISTORY_LENGTH = 10
"""Steps of proprioception the history encoder sees: 10 x 20 ms = 0.2 s, about one trot swing, long enough to infer
the foot phase, the base motion and the pull of the external force; 630 inputs for its [512, 256, 128] MLP."""


def _proprio_terms() -> dict[str, ObservationTermCfg]:
    """The 63 proprioceptive dims in the paper's order, with the demo stand task's noise and scales (the noise only
    applies in groups with corruption enabled); the joint order is spelled out for the exported policy spec."""
    joints = {"joint_names": ACTUATED_JOINTS}
    return {
        "base_ang_vel": ObservationTermCfg(func=mdp.base_ang_vel, noise=UniformNoiseCfg(low=-0.2, high=0.2)),
        "joint_pos": ObservationTermCfg(
            func=mdp.joint_pos_rel, params=joints, noise=UniformNoiseCfg(low=-0.01, high=0.01)
        ),
        "joint_vel": ObservationTermCfg(
            func=mdp.joint_vel, params=joints, noise=UniformNoiseCfg(low=-1.5, high=1.5), scale=0.05
        ),
        "projected_gravity": ObservationTermCfg(
            func=mdp.projected_gravity, noise=UniformNoiseCfg(low=-0.05, high=0.05)
        ),
        "last_action": ObservationTermCfg(func=mdp.last_action),
    }


def _privileged_terms(contact_threshold: float) -> dict[str, ObservationTermCfg]:
    """The 53 simulator-only dims in the paper's order; torques and grasp forces scaled to order one."""
    return {
        "body_mass": ObservationTermCfg(func=observations.BodyMass, params={"body": TRUNK_BODY}),
        "ee_mass": ObservationTermCfg(func=observations.BodyMass, params={"body": EE_BODY}),
        "base_lin_vel": ObservationTermCfg(func=mdp.base_lin_vel),
        "joint_torque": ObservationTermCfg(func=mdp.joint_torque, params={"joint_names": ACTUATED_JOINTS}, scale=0.05),
        "feet_contact": ObservationTermCfg(func=mdp.foot_contact, params={"threshold": contact_threshold}),
        "ee_position": ObservationTermCfg(func=observations.ee_position_b),
        "ee_orientation": ObservationTermCfg(func=observations.ee_orientation_b),
        "ee_lin_vel": ObservationTermCfg(func=observations.ee_lin_vel_b),
        "ee_ang_vel": ObservationTermCfg(func=observations.ee_ang_vel_b),
        "object_position": ObservationTermCfg(func=observations.object_position_ee),
        "object_velocity": ObservationTermCfg(func=observations.object_velocity_ee),
        "grasp_forces": ObservationTermCfg(func=observations.grasp_forces, scale=0.1),
    }


def tac_loco_observation_groups(
    tactile: bool,
    history_length: int = HISTORY_LENGTH,
    contact_threshold: float = TacLocoRewardCfg().foot_contact_threshold,
) -> dict[str, ObservationGroupCfg]:
    """The observation groups; ``tactile=False`` (Proprio, FixedGripper variants) leaves out the tactile group.

    The history group is flattened term by term (all H frames of one term, oldest first, then the next term).
    """
    groups = {
        "policy": ObservationGroupCfg(
            terms={
                **_proprio_terms(),
                "velocity_command": ObservationTermCfg(
                    func=mdp.generated_command, params={"command_name": "base_velocity"}
                ),
                "ee_position_command": ObservationTermCfg(
                    func=mdp.generated_command, params={"command_name": "ee_position"}
                ),
            },
            enable_corruption=True,
        ),
    }
    if tactile:
        groups["tactile"] = ObservationGroupCfg(terms={"maps": ObservationTermCfg(func=observations.tactile_maps)})
    groups["history"] = ObservationGroupCfg(
        terms=_proprio_terms(), history_length=history_length, enable_corruption=True
    )
    groups["privileged"] = ObservationGroupCfg(terms={**_privileged_terms(contact_threshold), **_proprio_terms()})
    return groups
