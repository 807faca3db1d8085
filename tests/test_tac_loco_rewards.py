"""TAC-LOCO reward terms against the paper's equations on hand-made states, and the reward table's assembly."""

from __future__ import annotations

import math

import pytest
import torch
from tac_loco_fakes import make_tac_loco_env, set_command

from tac_loco.envs import mdp
from tac_loco.managers import RewardTermCfg
from tac_loco.tasks.tac_loco.constants import TacLocoRewardCfg
from tac_loco.tasks.tac_loco.mdp import rewards
from tac_loco.tasks.tac_loco.mdp.foot_timers import FootTimers
from tac_loco.tasks.tac_loco.rewards_cfg import tac_loco_reward_groups

CFG = TacLocoRewardCfg()
PAPER_WEIGHTS = {
    "manip": {
        "retention": 5.0,
        "slip": -0.3,
        "force_moderation": -0.005,
        "ee_position_exp": 1.5,
        "ee_position_l1": 1.0,
        "action_rate": -0.002,
        "action_smoothness": -0.005,
    },
    "loco": {
        "lin_vel": 1.5,
        "yaw_rate": 1.5,
        "vertical_velocity": -2.5,
        "roll_pitch_rate": -0.2,
        "leg_torque": -2.0e-5,
        "leg_acceleration": -2.5e-7,
        "feet_air_time": 0.4,
        "feet_contact": 0.005,
        "hip_deviation": -0.4,
        "thigh_calf_deviation": -0.04,
        "action_rate": -0.01,
        "action_smoothness": -0.02,
        "base_height": -5.0,
        "base_orientation": -1.0,
        "feet_gait": 0.5,
    },
}
YAW_90 = [0.0, 0.0, math.sin(math.pi / 4), math.cos(math.pi / 4)]


@pytest.fixture
def env():
    return make_tac_loco_env(2)


def term(env, group: str, name: str) -> torch.Tensor:
    """One term of the assembled config on the current (hand-set) state, unweighted."""
    env.state_cache.clear()
    cfg = env.cfg.rewards[group].terms[name]
    func = cfg.func(cfg, env) if isinstance(cfg.func, type) else cfg.func
    return func(env, **cfg.params)


def test_groups_order_weights_and_ablation_flags():
    groups = tac_loco_reward_groups(CFG)
    assert list(groups) == ["loco", "manip"]
    assert {g: {t: c.weight for t, c in groups[g].terms.items()} for g in groups} == PAPER_WEIGHTS
    no_force = tac_loco_reward_groups(CFG, force_moderation=False)["manip"].terms
    no_slip = tac_loco_reward_groups(CFG, slip_and_retention=False)["manip"].terms
    assert set(PAPER_WEIGHTS["manip"]) - set(no_force) == {"force_moderation"}
    assert set(PAPER_WEIGHTS["manip"]) - set(no_slip) == {"retention", "slip"}
    fixed = tac_loco_reward_groups(CFG, manip_action_terms=("arm",))["manip"].terms
    assert fixed["action_rate"].params == {"action_terms": ("arm",)}


def test_retention_tanh_around_the_contact_distance(env):
    data = env.sim.data
    data.object_pose[:, :3] = torch.tensor([[0.0, 0.0, 0.0], [CFG.retention_distance, 0.0, 0.0]])
    data.body_pose[:, env.sim.ee_body, :3] = 0.0
    expected_held = 0.5 * (-math.tanh(-CFG.retention_sharpness * CFG.retention_distance) - 1.0)
    assert term(env, "manip", "retention").tolist() == pytest.approx([expected_held, -0.5], abs=1e-6)
    data.object_pose[:, 2] = 1.0
    assert term(env, "manip", "retention").tolist() == pytest.approx([-1.0, -1.0], abs=1e-6)


def test_slip_indicator_on_relative_speed(env):
    data = env.sim.data
    data.body_vel[:, env.sim.ee_body, :3] = torch.tensor([1.0, 0.0, 0.0])
    data.object_vel[:, :3] = torch.tensor([[1.0, 0.03, 0.03], [1.0, 0.04, 0.04]])  # 0.042 and 0.057 m/s
    assert term(env, "manip", "slip").tolist() == [0.0, 1.0]


def test_force_moderation_sums_pad_force_norms(env):
    env.sim.data.pad_contact_force[0] = torch.tensor([[3.0, 4.0, 0.0], [0.0, 0.0, -2.0]])
    assert term(env, "manip", "force_moderation").tolist() == pytest.approx([7.0, 0.0])


def test_ee_position_terms_in_the_body_frame(env):
    data = env.sim.data
    data.root_pose[:, :7] = torch.tensor([1.0, 2.0, 0.3, *YAW_90])
    data.body_pose[:, env.sim.ee_body, :3] = torch.tensor([1.0, 2.4, 0.5])  # body frame (0.4, 0, 0.2)
    env.state_cache.clear()  # the state was written by hand (the env empties it after each step)
    set_command(env, "ee_position", [0.4, 0.1, 0.1])
    l1 = 0.2
    assert term(env, "manip", "ee_position_l1").tolist() == pytest.approx([-l1, -l1], abs=1e-6)
    expected = math.exp(-2.0 * l1 / CFG.ee_position_sigma**2)
    assert term(env, "manip", "ee_position_exp").tolist() == pytest.approx([expected] * 2, rel=1e-5)


def test_action_rate_and_smoothness_per_group(env):
    manager = env.action_manager
    manager.prev_action.zero_()
    manager.action.zero_()
    manager.action[:, 0] = 3.0  # a leg
    manager.action[:, 12] = 1.0  # the waist
    manager.action[:, 18] = 2.0  # the gripper
    assert term(env, "manip", "action_rate").tolist() == [5.0, 5.0]
    assert term(env, "manip", "action_smoothness").tolist() == pytest.approx([math.sqrt(5.0)] * 2)
    assert term(env, "loco", "action_rate").tolist() == [9.0, 9.0]
    assert term(env, "loco", "action_smoothness").tolist() == [3.0, 3.0]


def test_velocity_tracking_and_base_rates_in_the_body_frame(env):
    data = env.sim.data
    data.root_pose[:, 3:7] = torch.tensor(YAW_90)
    data.root_vel[:] = torch.tensor([0.0, 0.6, 0.2, 0.3, 0.0, 0.5])  # body: v = (0.6, 0, 0.2), w = (0, -0.3, 0.5)
    set_command(env, "base_velocity", [0.4, 0.1])
    lin = math.exp(-(0.2**2) / CFG.lin_vel_sigma**2)
    yaw = math.exp(-(0.4**2) / CFG.yaw_rate_sigma**2)
    assert term(env, "loco", "lin_vel").tolist() == pytest.approx([lin] * 2, rel=1e-5)
    assert term(env, "loco", "yaw_rate").tolist() == pytest.approx([yaw] * 2, rel=1e-5)
    assert term(env, "loco", "vertical_velocity").tolist() == pytest.approx([0.04] * 2, rel=1e-5)
    assert term(env, "loco", "roll_pitch_rate").tolist() == pytest.approx([0.09] * 2, rel=1e-5)


def test_leg_torque_deviation_height_and_orientation_select_the_table_joints(env):
    data = env.sim.data
    data.joint_torque[:] = 2.0  # 12 legs count, 7 arm joints do not
    data.joint_pos[:] = env.sim.default_joint_pos + 0.1
    data.root_pose[:, 2] = CFG.base_height_target - 0.1
    data.root_pose[:, 3:7] = torch.tensor([math.sin(0.1), 0.0, 0.0, math.cos(0.1)])  # roll 0.2 rad
    assert term(env, "loco", "leg_torque").tolist() == pytest.approx([48.0] * 2)
    assert term(env, "loco", "hip_deviation").tolist() == pytest.approx([0.4] * 2)
    assert term(env, "loco", "thigh_calf_deviation").tolist() == pytest.approx([0.8] * 2)
    assert term(env, "loco", "base_height").tolist() == pytest.approx([0.01] * 2)
    assert term(env, "loco", "base_orientation").tolist() == pytest.approx([math.sin(0.2) ** 2] * 2, rel=1e-5)


def test_joint_acceleration_by_finite_difference_and_reset(env):
    data = env.sim.data
    cfg = env.cfg.rewards["loco"].terms["leg_acceleration"]
    acceleration = mdp.JointAccelerationL2(cfg, env)
    data.joint_vel[:] = 0.0
    acceleration.reset(torch.ones(2, dtype=torch.bool))
    data.joint_vel[:, 0] = 0.1
    data.joint_vel[:, 12] = 5.0  # the arm is not a leg joint
    assert acceleration(env, **cfg.params).tolist() == pytest.approx([(0.1 / env.step_dt) ** 2] * 2)
    assert acceleration(env, **cfg.params).tolist() == [0.0, 0.0]
    data.joint_vel[1, 1] = 1.0
    acceleration.reset(torch.tensor([False, True]))
    assert acceleration(env, **cfg.params).tolist() == [0.0, 0.0]


def test_feet_contact_clips_the_weakest_foot(env):
    env.sim.data.foot_contact_force[:] = 0.0
    env.sim.data.foot_contact_force[0, :, 2] = torch.tensor([50.0, 40.0, 30.0, 5.0])
    env.sim.data.foot_contact_force[1, :, 2] = 100.0
    assert term(env, "loco", "feet_contact").tolist() == [5.0, CFG.foot_contact_force_cap]


def _timed_terms(env):
    terms = env.cfg.rewards["loco"].terms
    air, gait = terms["feet_air_time"], terms["feet_gait"]
    return (lambda: air.func(air, env)(env, **air.params)), (lambda: gait.func(gait, env)(env, **gait.params))


def _step_contacts(env, contact: list[bool]) -> None:
    """One control step with the given feet (FL, FR, RL, RR) in contact: a new simulation state, as the env's
    step starts it by emptying its state cache."""
    env.state_cache.clear()
    env.sim.data.foot_contact_force[:] = 0.0
    env.sim.data.foot_contact_force[:, :, 2] = 40.0 * torch.tensor(contact, dtype=torch.float32)


def test_feet_air_time_scores_the_swing_at_touchdown():
    env = make_tac_loco_env(1)
    terms = env.cfg.rewards["loco"].terms["feet_air_time"]
    air_time = rewards.FeetAirTime(terms, env)
    def score():
        return air_time(env, **terms.params).item()
    air_time.reset(torch.ones(1, dtype=torch.bool))
    for swing_steps, expected_air in ((14, 0.3), (9, 0.2)):
        _step_contacts(env, [True] * 4)
        assert score() == 1.0
        for _ in range(swing_steps):
            _step_contacts(env, [False, True, True, True])
            assert score() == 1.0  # no touchdown: nothing to judge
        _step_contacts(env, [True] * 4)
        assert score() == pytest.approx(max(1.0 - CFG.air_time_scale * (expected_air - CFG.air_time_target) ** 2, 0))
        assert air_time.timers.last_air_time[0, 0].item() == pytest.approx(expected_air)
    for step in range(14):  # FL swings 0.3 s, FR 0.12 s; they land together and their errors are averaged
        _step_contacts(env, [False, step < 9, True, True])
        assert score() == 1.0
    _step_contacts(env, [True] * 4)
    both = (0.3 - CFG.air_time_target) ** 2 + (0.12 - CFG.air_time_target) ** 2
    assert score() == pytest.approx(1.0 - CFG.air_time_scale * both / 2, abs=1e-5)
    _step_contacts(env, [True] * 4)
    assert score() == 1.0


def test_foot_timers_are_shared_and_advance_once_per_step():
    env = make_tac_loco_env(1)
    air, gait = _timed_terms(env)
    timers = FootTimers.of(env, CFG.foot_contact_threshold)
    timers.reset(torch.ones(1, dtype=torch.bool))
    _step_contacts(env, [True, False, False, True])
    air(), gait(), air()
    assert timers.contact_time[0].tolist() == pytest.approx([0.02, 0.0, 0.0, 0.02])
    assert timers.air_time[0].tolist() == pytest.approx([0.0, 0.02, 0.02, 0.0])
    env.reward_manager.reset(torch.ones(1, dtype=torch.bool))
    assert timers.contact_time.sum() == 0.0 and timers.air_time.sum() == 0.0


def _gait_over(pattern: list[list[bool]], cycles: int = 3) -> torch.Tensor:
    """(cycles, len(pattern)) gait reward at every step of a repeated contact pattern."""
    env = make_tac_loco_env(1)
    gait_cfg = env.cfg.rewards["loco"].terms["feet_gait"]
    gait = rewards.FeetGait(gait_cfg, env)
    gait.reset(torch.ones(1, dtype=torch.bool))
    values = []
    for _ in range(cycles):
        for contact in pattern:
            _step_contacts(env, contact)
            values.append(gait(env, **gait_cfg.params).item())
    return torch.tensor(values).view(cycles, len(pattern))


def test_gait_rewards_a_trot_and_not_a_pace_or_a_pronk():
    half = 12  # 0.24 s swing, 0.24 s stance: longer than c_m, so a settled phase hits the cap
    trot = [[True, False, False, True]] * half + [[False, True, True, False]] * half  # FL+RR, then FR+RL
    late_rl = trot[:half] + [[False, True, False, False]] * 2 + trot[half + 2 :]  # RL lifts 40 ms after FR
    pace = [[True, False, True, False]] * half + [[False, True, False, True]] * half  # left, then right
    pronk = [[True] * 4] * half + [[False] * 4] * half
    assert torch.allclose(_gait_over(trot), torch.ones(3, 2 * half))
    assert _gait_over(late_rl)[1:].mean() > 0.8
    phase_ends = [half - 1, 2 * half - 1]
    for gait in (pace, pronk):
        values = _gait_over(gait)[1:]
        assert values.mean() < 0.3 and values[:, phase_ends].max() < 0.01


def test_every_term_runs_through_the_reward_manager(env):
    for _ in range(3):
        _, reward, _, extras = env.step(torch.zeros(2, 19))
    assert torch.isfinite(reward).all() and extras["reward_groups"].shape == (2, 2)
    assert len(env.reward_manager.term_names) == sum(len(group) for group in PAPER_WEIGHTS.values())


def test_class_terms_take_their_params_from_the_config(env):
    cfg = RewardTermCfg(func=rewards.FeetGait, weight=1.0, params={"threshold": 5.0, "sigma": 1.0, "max_error": 1})
    assert rewards.FeetGait(cfg, env).timers is FootTimers.of(env, 5.0)
    assert FootTimers.of(env, 5.0) is not FootTimers.of(env, CFG.foot_contact_threshold)
