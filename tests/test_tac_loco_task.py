"""The TAC-LOCO task end to end on CPU: variants build and step, dims match the paper, a pull beyond the grasp's
friction makes the object slip out and the metrics record it."""

import gymnasium
import pytest
import torch

import tac_loco.tasks  # noqa: F401  (registers the ids)
from tac_loco.envs import ManagerBasedRlEnv
from tac_loco.tasks.tac_loco import TASK_IDS, TacLocoTaskCfg, tac_loco_env_cfg
from tac_loco.tasks.tac_loco.mdp.observations import ee_position_b
from tac_loco.utils.math import quat_apply


@pytest.mark.parametrize("variant", sorted(TASK_IDS))
def test_variant_builds_and_steps_100_times(variant):
    env = gymnasium.make(TASK_IDS[variant], num_envs=2, device="cpu").unwrapped
    obs = env.get_observations()
    for _ in range(100):
        obs, reward, _dones, extras = env.step(torch.rand(2, env.num_actions) * 2.0 - 1.0)
        assert torch.isfinite(reward).all()
    assert all(torch.isfinite(value).all() for value in obs.values())
    assert extras["reward_groups"].shape == (2, 2)
    assert env.num_actions == (18 if variant == "fixed_gripper" else 19)
    assert ("tactile" in obs) == (variant not in ("proprio", "fixed_gripper"))


def test_observation_and_action_dims_match_the_paper():
    env = gymnasium.make(TASK_IDS["tactile"], num_envs=2, device="cpu").unwrapped
    obs = env.get_observations()
    assert obs["policy"].shape == (2, 63 + 5)
    assert obs["tactile"].shape == (2, 768)
    assert obs["privileged"].shape == (2, 116)
    assert env.num_actions == 19


def pull(env: ManagerBasedRlEnv):
    return env.event_manager.get_term("object_pull")


def test_zero_actions_hold_the_object_until_the_pull_beats_friction():
    torch.manual_seed(0)
    task = TacLocoTaskCfg(
        num_envs=4, trajectory_duration=(3.0, 3.0), pull_threshold=(100.0, 100.0),
        gripper_static_friction=(0.8, 0.8), gripper_dynamic_friction=(0.8, 0.8),
    )
    env = ManagerBasedRlEnv(tac_loco_env_cfg(task))
    env.get_observations()
    force = pull(env)
    force.stiffness[:] = 0.0
    for _ in range(25):  # let the robot settle on its legs with no pull
        env.step(torch.zeros(4, env.num_actions))
    force.stiffness[:] = torch.tensor([0.0, 18.0, 18.0, 18.0])
    # Move the anchors out of the gripper's opening: 5 cm (0.9 N, held) or 2 m (36 N, beyond the friction of the
    # reset grasp, 2 x 0.8 x at most 17 N per pad at the stiffest randomised pad; docs/physics.md, "Gripper").
    ee_quat = env.sim.data.body_pose[:, env.sim.ee_body, 3:7]
    out_of_gripper = quat_apply(ee_quat, torch.tensor([1.0, 0.0, 0.0]).expand(4, 3))
    force.anchor[:] = env.sim.data.object_pose[:, :3] + out_of_gripper * torch.tensor([0.0, 0.05, 2.0, 2.0])[:, None]
    monitor = env.termination_manager.get_term("object_lost")
    ended, lost_at = {}, torch.full((4,), -1)
    for step in range(130):
        _, _, dones, extras = env.step(torch.zeros(4, env.num_actions))
        lost_at = torch.where((lost_at < 0) & monitor.lost, step, lost_at)
        for env_id in dones.nonzero().flatten().tolist():
            ended.setdefault(env_id, {k: float(v) for k, v in extras["log"].items() if v.numel() == 1})
        if {0, 1} <= set(ended):
            break
    assert lost_at[:2].tolist() == [-1, -1] and 0 <= int(lost_at[2:].max()) < 25, lost_at  # out within 0.5 s
    lost_early, held = [ended[i] for i in (2, 3)], [ended[i] for i in (0, 1)]
    for log in lost_early:  # ended before the trajectory: by the loss after its 2 s grace period, or earlier by the
        # explosion check, which a third of the objects the 36 N spring flings about trip at any solver cap (10 of
        # 32 envs at 7 iterations, 11 of 32 at 10: the object's spin past the 1000 rad/s bound with a finite state,
        # measured by benchmarks/flung_object.py; up to 933 rad/s in envs that did not trip it)
        assert log["Episode_Termination/object_lost"] + log["Episode_Termination/nonfinite"] > 0.0
        assert log["Metrics/object_lost/held"] < 1.0 and log["Metrics/object_lost/success"] < 1.0
    for log in held:
        assert log["Episode_Termination/trajectory_complete"] > 0.0
        assert log["Metrics/object_lost/held"] == pytest.approx(1.0)
        assert 0.5 < log["Metrics/object_lost/mean_grasp_force"] < 20.0
        assert 0.015 < log["Metrics/object_lost/mean_gripper_width"] < 0.030


def test_success_needs_the_ee_at_its_target_as_well_as_the_object_held():
    """The paper's success is completing the target EE motion without losing the grasp: zero actions (the arm's
    default pose) with the object held succeed only where the target is where that pose puts the EE."""
    torch.manual_seed(0)
    task = TacLocoTaskCfg(num_envs=2, trajectory_duration=(1.0, 1.0), pull_stiffness=(0.0, 0.0))
    env = ManagerBasedRlEnv(tac_loco_env_cfg(task))
    env.get_observations()
    for _ in range(30):  # the arm moves from its randomised reset configuration to the default pose
        _, _, dones, extras = env.step(torch.zeros(2, env.num_actions))
    trajectory = env.command_manager.get_term("ee_position")
    trajectory.target[:] = ee_position_b(env) + torch.tensor([[0.0, 0.0, 0.0], [0.3, 0.0, 0.0]])
    while not bool(dones.any()) and int(env.episode_length_buf[0]) < 60:
        _, _, dones, extras = env.step(torch.zeros(2, env.num_actions))
    assert dones.tolist() == [True, True] and extras["log"]["Episode_Termination/trajectory_complete"] == 1.0
    last = env.termination_manager.get_term("object_lost").last_episode
    assert last["held"].tolist() == [1.0, 1.0] and last["success"].tolist() == [1.0, 0.0]
    assert last["final_ee_error"][0] < task.success_reach_tolerance < 0.25 < last["final_ee_error"][1]
    assert float(extras["log"]["Metrics/object_lost/success"]) == pytest.approx(0.5)


def test_commands_are_sampled_inside_the_paper_ranges():
    torch.manual_seed(1)
    env = ManagerBasedRlEnv(tac_loco_env_cfg(TacLocoTaskCfg(num_envs=4)))
    commands = env.command_manager
    velocity, trajectory = commands.get_command("base_velocity"), commands.get_term("ee_position")
    for _ in range(5):
        env._reset_idx(torch.arange(4))
        assert ((velocity[:, 0] >= 0.1) & (velocity[:, 0] <= 0.8)).all()
        assert ((velocity[:, 1] >= -0.5) & (velocity[:, 1] <= 0.5)).all()
        low, high = torch.tensor([0.28, -0.35, -0.07]), torch.tensor([0.51, 0.35, 0.20])
        assert ((low <= trajectory.target) & (trajectory.target <= high)).all()
        assert ((trajectory.duration >= 4.0) & (trajectory.duration <= 8.0)).all()
        assert torch.allclose(trajectory.command, trajectory.start)  # the reference starts at the reset EE


def test_minimum_jerk_reference_reaches_the_target_smoothly():
    from tac_loco.tasks.tac_loco.mdp.commands import minimum_jerk

    tau = torch.linspace(0.0, 1.0, 101)
    s = minimum_jerk(tau)
    assert s[0] == 0.0 and s[-1] == pytest.approx(1.0) and s[50] == pytest.approx(0.5)
    assert (s[1:] >= s[:-1]).all()
    velocity = torch.diff(s) / 0.01
    assert velocity[0] < 0.01 and velocity[-1] < 0.01 and velocity.max() == pytest.approx(1.875, abs=0.01)
    assert minimum_jerk(torch.tensor([1.7]))[0] == 1.0
