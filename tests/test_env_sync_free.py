"""The env step without host syncs: mask-driven resets match the index path, an all-False mask changes nothing, a
masked step of the tactile task reads nothing back from the device, the extras contract, non-finite actions."""

from __future__ import annotations

import contextlib

import numpy as np
import pytest
import torch
import warp as wp
from fakes import FakeSimulation, constant, small_env_cfg, stop_env_at, zero_actions

from tac_loco.envs import ManagerBasedRlEnv, snapshot
from tac_loco.envs.manager_based_rl_env_cfg import ManagerBasedRlEnvCfg
from tac_loco.managers import CurriculumTermCfg, RewardGroupCfg, RewardTermCfg, TerminationTermCfg
from tac_loco.robots.go2_wx250s import FOOT_GEOMS
from tac_loco.tasks.tac_loco import TacLocoTaskCfg, tac_loco_env_cfg
from tac_loco.utils.masked import as_env_mask


def tactile_env(num_envs: int, seed: int) -> ManagerBasedRlEnv:
    cfg: ManagerBasedRlEnvCfg = tac_loco_env_cfg(TacLocoTaskCfg(num_envs=num_envs))
    cfg.seed = seed
    return ManagerBasedRlEnv(cfg)


@pytest.fixture(scope="module")
def env4() -> ManagerBasedRlEnv:
    env = tactile_env(4, seed=3)
    env.host_checks = False
    generator = torch.Generator().manual_seed(0)
    for _ in range(3):  # move every env away from its reset state
        env.step(torch.rand(4, env.num_actions, generator=generator) - 0.5)
    return env


@pytest.fixture(scope="module")
def env2() -> ManagerBasedRlEnv:
    env = tactile_env(2, seed=5)
    env.host_checks = False
    return env


def per_env_state(env: ManagerBasedRlEnv) -> dict[str, torch.Tensor]:
    """Copies of what a reset changes, each with the env as its first axis."""
    sim, n = env.sim, env.num_envs
    solver = sim.solver
    pull = env.event_manager.get_term("object_pull")
    trajectory = env.command_manager.get_term("ee_position")
    monitor = env.termination_manager.get_term("object_lost")
    foot_shapes = sim.env_shapes(FOOT_GEOMS, torch.arange(n))
    joint_q, joint_qd = sim.generalized_state
    state = {
        "joint_q": joint_q,
        "joint_qd": joint_qd,
        "body_q": sim.data.body_pose,
        "body_qd": sim.data.body_vel,
        "joint_target": sim.data.joint_target,
        "wrench": sim.data.object_wrench,
        "contacts": sim.sensor("contact_forces").data,
        "torque": sim.data.joint_torque,
        "foot_mu": sim._shape_mu[foot_shapes],
        "ke": sim._target_ke.view(n, -1),
        "kd": sim._target_kd.view(n, -1),
        "pad_solref": sim.tactile._solref[sim.tactile._pad_shapes.flatten()],
        "geom_friction": wp.to_torch(solver.mjw_model.geom_friction),
        "geom_solref": wp.to_torch(solver.mjw_model.geom_solref),
        "gainprm": wp.to_torch(solver.mjw_model.actuator_gainprm),
        "biasprm": wp.to_torch(solver.mjw_model.actuator_biasprm),
        "warmstart": wp.to_torch(solver.mjw_data.qacc_warmstart),
        "taxel_stiffness": sim.tactile.sensor.stiffness,
        "taxel_offset": sim.tactile.sensor.offset,
        "taxels": sim.sensor("tactile").data,
        "pull_k": pull.stiffness,
        "pull_anchor_flag": pull._needs_anchor,
        "ee_target": trajectory.target,
        "ee_start": trajectory.start,
        "ee_elapsed": trajectory.elapsed,
        "velocity_command": env.command_manager.get_command("base_velocity"),
        "lost": monitor.lost,
        "last_episode": monitor._last_episode,
        "episode_length": env.episode_length_buf,
        "episode_sums": env.reward_manager.episode_sums,
        "action": env.action_manager.action,
    }
    state["pad_solref"] = state["pad_solref"].view(n, -1)
    return {name: value.clone() for name, value in state.items()}


def test_masked_reset_gives_the_index_paths_outcomes_and_leaves_other_envs_bit_identical(env4):
    before = snapshot.capture(env4)
    state_before = per_env_state(env4)
    env4._reset_idx(torch.tensor([1, 3]))
    by_index = per_env_state(env4)
    snapshot.restore(env4, before)
    env4._reset(torch.tensor([False, True, False, True]))
    by_mask = per_env_state(env4)
    snapshot.restore(env4, before)
    env4._reset(torch.ones(4, dtype=torch.bool))  # draws are made for every env, so reset rows see the same draws
    all_reset = per_env_state(env4)
    snapshot.restore(env4, before)
    for name in state_before:
        assert torch.equal(by_mask[name], by_index[name]), name
        assert torch.equal(by_mask[name][[0, 2]], state_before[name][[0, 2]]), name
        assert torch.equal(by_mask[name][[1, 3]], all_reset[name][[1, 3]]), name
    assert not torch.equal(by_mask["joint_q"][[1, 3]], state_before["joint_q"][[1, 3]])
    assert not torch.equal(by_mask["foot_mu"][[1, 3]], state_before["foot_mu"][[1, 3]])


def test_an_all_false_mask_changes_no_state(env4):
    before = snapshot.capture(env4)
    env4._reset(torch.zeros(4, dtype=torch.bool))
    after = snapshot.capture(env4)
    snapshot.restore(env4, before)
    host_bounds = "env.command_manager._earliest_due"  # a host-side lower bound of the timers, not env state
    objects, arrays = before["objects"], before["warp"]
    changed = [path for path, value in objects.items() if not _same(value, after["objects"][path])]
    changed = [path for path in changed if not path.startswith(host_bounds)]
    changed += [
        path for path, value in arrays.items() if not np.array_equal(value, after["warp"][path], equal_nan=True)
    ]
    assert changed == []


def _same(a: object, b: object) -> bool:
    return torch.equal(a, b) if isinstance(a, torch.Tensor) else a == b


class HostRead(AssertionError):
    """A device value was read back to the host."""


@contextlib.contextmanager
def no_host_reads(monkeypatch: pytest.MonkeyPatch):
    """Make every way of reading a tensor back to the host raise: on CUDA each would stall the GPU queue."""

    def refuse(name: str):
        def raiser(*args, **kwargs):
            raise HostRead(f"{name} reads the device back to the host")

        return raiser

    with monkeypatch.context() as patch:
        for name in ("item", "__bool__", "__int__", "__float__", "__index__", "nonzero", "tolist", "cpu", "numpy"):
            patch.setattr(torch.Tensor, name, refuse(f"Tensor.{name}"))
        patch.setattr(torch, "nonzero", refuse("torch.nonzero"))
        patch.setattr(wp.array, "numpy", refuse("wp.array.numpy"))
        patch.setattr(wp, "synchronize", refuse("wp.synchronize"))
        patch.setattr(wp, "synchronize_device", refuse("wp.synchronize_device"))
        for name in ("__getitem__", "__setitem__"):
            original = getattr(torch.Tensor, name)

            def no_bool_index(self, index, *rest, _original=original, _name=name):
                parts = index if isinstance(index, tuple) else (index,)
                if any(isinstance(part, torch.Tensor) and part.dtype == torch.bool for part in parts):
                    raise HostRead(f"Tensor.{_name} with a boolean index (its result size depends on the data)")
                return _original(self, index, *rest)

            patch.setattr(torch.Tensor, name, no_bool_index)
        yield


def test_a_masked_tactile_step_reads_nothing_back_to_the_host(env2, monkeypatch):
    actions = torch.rand(5, 2, env2.num_actions, generator=torch.Generator().manual_seed(1)) - 0.5
    env2.episode_length_buf[0] = env2.max_episode_length - 1  # env 0 times out in the first step
    with no_host_reads(monkeypatch):
        _, _, dones, _ = env2.step(actions[0])
        for action in actions[1:]:
            env2.step(action)
    assert dones.tolist() == [True, False]
    assert env2.episode_length_buf.tolist() == [4, 5]
    env2.host_checks = True  # the guard does catch a host check: the CPU shortcut reads the dones
    try:
        with no_host_reads(monkeypatch), pytest.raises(HostRead, match="__bool__"):
            env2.step(actions[0])
    finally:
        env2.host_checks = False


@pytest.mark.parametrize("bad", [float("nan"), float("inf")])
def test_nonfinite_actions_reset_the_env_and_keep_rewards_and_observations_finite(env2, bad):
    env2.step(torch.zeros(2, env2.num_actions))
    actions = torch.zeros(2, env2.num_actions)
    actions[1, 3] = bad
    obs, reward, dones, extras = env2.step(actions)
    assert dones.tolist() == [False, True] and not extras["time_outs"].any()
    assert torch.isfinite(reward).all() and reward[1] == 0.0
    assert all(torch.isfinite(value).all() for value in obs.values())
    assert env2.termination_manager.term_dones[:, -1].tolist() == [False, True]  # the nonfinite_action column
    assert extras["log"]["Episode_Termination/nonfinite_action"].item() == 1.0
    assert extras["log_counts"]["Episode_Termination/nonfinite_action"].item() == 1
    assert env2.episode_length_buf[1] == 0 and not env2.sim.nonfinite_envs().any()
    assert torch.isfinite(env2.reward_manager.episode_sums).all()


def test_numpy_actions_step_the_tactile_task(env2):
    _, reward, _, _ = env2.step(env2.action_space.sample())
    assert env2.action_manager.action.dtype == torch.float32 and torch.isfinite(reward).all()


@pytest.mark.parametrize("host_checks", [True, False], ids=["host_checked", "masked"])
def test_extras_have_every_key_at_every_step_with_means_over_the_reset_envs(host_checks):
    rewards = {"loco": RewardGroupCfg(terms={"c": RewardTermCfg(func=constant, weight=2.0)})}
    terminations = {
        "time_out": TerminationTermCfg(func=lambda env: env.episode_length_buf >= 5, time_out=True),
        "stop": TerminationTermCfg(func=stop_env_at, params={"env_id": 1, "step": 2}),
    }
    curriculum = {"level": CurriculumTermCfg(func=lambda env, env_mask: torch.tensor(7.0))}
    cfg = small_env_cfg(rewards=rewards, terminations=terminations, curriculum=curriculum, episode_length_s=10.0)
    env = ManagerBasedRlEnv(cfg, sim=FakeSimulation(3))
    env.host_checks = host_checks
    keys = None
    dt = env.step_dt
    for step in range(1, 6):
        _, _, dones, extras = env.step(zero_actions(env))
        log, counts = extras["log"], extras["log_counts"]
        keys = keys or set(log)
        assert set(log) == keys and all(value.ndim == 0 for value in log.values())
        assert set(counts) == {key for key in keys if not key.startswith("Curriculum/")}
        assert log["Curriculum/level"].item() == 7.0
        expected_count = {2: 1, 5: 2}.get(step, 0)
        assert all(count.item() == expected_count for count in counts.values()), step
        if step == 2:  # env 1 stops after two steps
            assert log["Episode_Reward/loco/c"].item() == pytest.approx(2 * 2.0 * dt)
            assert log["Episode_Termination/stop"].item() == 1.0 and log["Episode_Termination/time_out"] == 0.0
        elif step == 5:  # envs 0 and 2 time out after five steps
            assert dones.tolist() == [True, False, True]
            assert log["Episode_Reward/loco/c"].item() == pytest.approx(5 * 2.0 * dt)
            assert log["Episode_Termination/time_out"].item() == 1.0 and log["Episode_Termination/stop"] == 0.0
        else:
            assert all(log[key].item() == 0.0 for key in counts), step
    assert {"Episode_Termination/nonfinite", "Episode_Termination/nonfinite_action"} <= keys


def test_reset_masks_accept_index_tensors_and_check_shapes():
    assert as_env_mask(torch.tensor([2, 0]), 4, "cpu").tolist() == [True, False, True, False]
    assert as_env_mask(None, 2, "cpu").tolist() == [True, True]
    with pytest.raises(ValueError, match=r"an env mask must have shape \(4,\), got \(3,\)"):
        as_env_mask(torch.zeros(3, dtype=torch.bool), 4, "cpu")
