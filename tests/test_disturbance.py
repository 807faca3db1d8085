"""The extra pushes on the object: added to the pull's wrench inside the captured step, bounded, and only after
the pull's event."""

import pytest
import torch

from tac_loco.launch import make_task_env
from tac_loco.managers import EventTermCfg, TermError
from tac_loco.tasks.tac_loco.mdp.disturbance import ObjectDisturbance
from tac_loco.tasks.tac_loco.mdp.external_force import ObjectPullForce

TASK = "TacLoco-Go2-WX250s-Tactile-v0"
MAX_FORCE_N = 5.6


def add_pushes(cfg, first: bool = False) -> None:
    """Back-to-back pushes (10 ms gaps, 40 ms each), so every few control steps carry one."""
    push = EventTermCfg(
        func=ObjectDisturbance,
        mode="reset",
        params={"max_force_n": MAX_FORCE_N, "push_duration_s": (0.04, 0.04), "gap_s": (0.01, 0.01)},
    )
    cfg.events = {"pushes": push, **cfg.events} if first else {**cfg.events, "pushes": push}


def test_pushes_add_to_the_pull_within_the_bound():
    env = make_task_env(TASK, 2, "cpu", seed=0, cfg_transform=add_pushes)
    pull, pushes = env.event_manager.get_term("object_pull"), env.event_manager.get_term("pushes")
    assert isinstance(pull, ObjectPullForce) and isinstance(pushes, ObjectDisturbance)
    magnitudes = []
    for _ in range(10):
        env.step(torch.zeros(env.num_envs, env.num_actions))
        torch.testing.assert_close(env.sim.data.object_wrench[:, :3], pull.force + pushes.force)
        magnitudes.append(pushes.force.norm(dim=1))
    magnitudes = torch.stack(magnitudes)
    assert bool((magnitudes <= MAX_FORCE_N + 1e-5).all()) and bool((magnitudes > 0).any())
    assert bool((magnitudes == 0).any()), "the gaps between pushes carry no force"


def test_pushes_before_the_pull_are_rejected():
    with pytest.raises(TermError, match="must come after an ObjectPullForce event"):
        make_task_env(TASK, 1, "cpu", seed=0, cfg_transform=lambda cfg: add_pushes(cfg, first=True))


def test_a_dropped_object_is_pushed_no_more():
    """From the step after the grasp monitor latches the loss, the push stops (pushed on through the 2 s grace period,
    the dropped cylinder flew up to 30 m high), while a held object is pushed."""
    env = make_task_env(TASK, 2, "cpu", seed=0, cfg_transform=add_pushes)
    pushes, monitor = env.event_manager.get_term("pushes"), env.termination_manager.get_term("object_lost")
    open_gripper = torch.zeros(env.num_envs, env.num_actions)
    open_gripper[:, env.action_manager.term_slices["gripper"]] = 1.0
    pushed_while_held = False
    for _ in range(60):
        lost_before = monitor.lost.clone()  # the latch the step's substeps read; it may latch during the step
        env.step(open_gripper)
        assert bool((pushes.force[lost_before] == 0).all()), "a lost object is still pushed"
        pushed_while_held |= bool((pushes.force[~monitor.lost].norm(dim=1) > 0).any())
    assert bool(monitor.lost.all()), "the open gripper should have dropped both objects"
    assert pushed_while_held, "the pushes act until the loss"
