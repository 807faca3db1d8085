"""Extra random pushes on the grasped object, beyond the spring-damper pull: the robustness test of the paper, which
applies perturbation forces "in directions independent of the nominal spring-damper force, with a maximum magnitude
of 5.6 N" (by hand, on hardware).

The paper gives only that maximum; the schedule is our choice. Per env and episode, a sequence of pushes of constant
force: direction uniform on the sphere (drawn independently of the pull), magnitude uniform in [0, ``max_force_n``],
each held for a duration from ``push_duration_s`` after a quiet gap from ``gap_s``. The whole schedule is drawn at
reset, so the substep kernel only reads device arrays inside the captured control step.

A push is a hand on the held object: it stops once the object-loss monitor (``GraspMonitor``) has latched the loss,
also our choice. Pushed on through the 2 s grace period before such an episode ends, the dropped 50 g cylinder flew
up to 30 m high, and with the gripper held open 64 CPU envs ended 16 episodes non-finite in 600 steps (0 once the
push stops; docs/reliability.md).

The pull's kernel overwrites the object wrench every substep; this kernel runs after it and adds the push, so the
event must come after the pull in the events dict (checked at construction).
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

import torch
import warp as wp

from tac_loco.managers import EventTermCfg
from tac_loco.tasks.tac_loco.mdp.external_force import ObjectPullForce
from tac_loco.tasks.tac_loco.mdp.terminations import GraspMonitor
from tac_loco.utils.masked import assign_where

if TYPE_CHECKING:
    from tac_loco.envs.manager_based_rl_env import ManagerBasedRlEnv
    from tac_loco.sim import Simulation


@wp.kernel
def push_object(
    push_start: wp.array2d[float],
    push_end: wp.array2d[float],
    push_force: wp.array2d[wp.vec3],
    object_lost: wp.array[wp.bool],
    elapsed: wp.array[float],
    physics_dt: float,
    force_out: wp.array[wp.vec3],
    wrench: wp.array[wp.spatial_vector],
):
    env = wp.tid()
    t = elapsed[env]
    force = wp.vec3(0.0)
    if not object_lost[env]:
        for push in range(push_start.shape[1]):
            if t >= push_start[env, push] and t < push_end[env, push]:
                force = push_force[env, push]
    elapsed[env] = t + physics_dt
    force_out[env] = force
    wrench[env] = wrench[env] + wp.spatial_vector(force, wp.vec3(0.0))


class ObjectDisturbance:
    """Reset event that draws each env's push schedule and adds the push to the object wrench every substep.

    Exposes ``force``, the (N, 3) push of the last substep (world frame, newtons), for metrics and traces.
    """

    def __init__(self, cfg: EventTermCfg, env: ManagerBasedRlEnv) -> None:
        _check_after_pull(cfg, env)
        monitor = _grasp_monitor(env)
        low_duration, low_gap = cfg.params["push_duration_s"][0], cfg.params["gap_s"][0]
        _check_range("push_duration_s", cfg.params["push_duration_s"])
        _check_range("gap_s", cfg.params["gap_s"])
        if not cfg.params["max_force_n"] > 0.0:
            raise ValueError(f"object disturbance: max_force_n={cfg.params['max_force_n']} must be > 0 N")
        self.max_pushes = math.ceil(env.max_episode_length_s / (low_duration + low_gap))
        """Enough pushes to fill the longest episode even when every duration and gap is at its minimum."""
        n, device = env.num_envs, env.device
        self._physics_dt = env.physics_dt
        self.push_start = torch.full((n, self.max_pushes), float("inf"), device=device)
        self.push_end = torch.full((n, self.max_pushes), float("inf"), device=device)
        self.push_force = torch.zeros(n, self.max_pushes, 3, device=device)
        self.elapsed = torch.zeros(n, device=device)
        self.force = torch.zeros(n, 3, device=device)
        self._wp = {
            "push_start": wp.from_torch(self.push_start, dtype=wp.float32),
            "push_end": wp.from_torch(self.push_end, dtype=wp.float32),
            "push_force": wp.from_torch(self.push_force, dtype=wp.vec3),
            "object_lost": wp.from_torch(monitor.lost, dtype=wp.bool),
            "elapsed": wp.from_torch(self.elapsed, dtype=wp.float32),
            "force": wp.from_torch(self.force, dtype=wp.vec3),
        }
        env.sim.add_substep_callback(self._apply, state=(self.elapsed, self.force))

    def _apply(self, sim: Simulation) -> None:
        w = self._wp
        wp.launch(
            push_object,
            dim=sim.num_envs,
            inputs=[
                w["push_start"], w["push_end"], w["push_force"], w["object_lost"], w["elapsed"], self._physics_dt
            ],
            outputs=[w["force"], sim.object_wrench_array],
            device=sim.device,
        )

    def __call__(
        self,
        env: ManagerBasedRlEnv,
        env_mask: torch.Tensor,
        max_force_n: float,
        push_duration_s: tuple[float, float],
        gap_s: tuple[float, float],
    ) -> None:
        """Draw a new push schedule for the envs of ``env_mask`` (N,) bool; draws are made for all envs and kept
        where the mask is set, so the reset reads nothing back to the host."""
        shape = (env.num_envs, self.max_pushes)
        durations = torch.empty(shape, device=env.device).uniform_(*push_duration_s)
        gaps = torch.empty(shape, device=env.device).uniform_(*gap_s)
        starts = torch.cumsum(gaps, dim=1) + torch.cumsum(durations, dim=1) - durations
        directions = torch.nn.functional.normalize(torch.randn(*shape, 3, device=env.device), dim=-1)
        magnitudes = torch.empty(*shape, 1, device=env.device).uniform_(0.0, max_force_n)
        assign_where(self.push_start, env_mask, starts)
        assign_where(self.push_end, env_mask, starts + durations)
        assign_where(self.push_force, env_mask, directions * magnitudes)
        self.elapsed.masked_fill_(env_mask, 0.0)
        self.force.masked_fill_(env_mask[:, None], 0.0)


def _check_range(name: str, value_range: tuple[float, float]) -> None:
    low, high = value_range
    if not 0.0 < low <= high:
        raise ValueError(f"object disturbance: {name}={tuple(value_range)} needs 0 < low <= high (seconds)")


def _grasp_monitor(env: ManagerBasedRlEnv) -> GraspMonitor:
    """The termination term that latches the object's loss, whose ``lost`` (N,) bool the kernel reads in place."""
    monitors = env.termination_manager.instances_of(GraspMonitor)
    if not monitors:
        raise ValueError(
            "object disturbance pushes only a held object and needs a GraspMonitor termination term to tell; "
            f"termination terms: {env.termination_manager.term_names}"
        )
    return monitors[0]


def _check_after_pull(cfg: EventTermCfg, env: ManagerBasedRlEnv) -> None:
    """The push adds to the wrench the pull wrote in the same substep, so the pull's event must be built first."""
    names = list(env.cfg.events)
    own = next(name for name, term in env.cfg.events.items() if term is cfg)
    pulls = [name for name, term in env.cfg.events.items() if _is_pull(term.func)]
    if not pulls or names.index(pulls[0]) > names.index(own):
        raise ValueError(
            f"event '{own}' (ObjectDisturbance) adds to the wrench of the object pull and must come after an "
            f"ObjectPullForce event in the events dict; events in order: {names}"
        )


def _is_pull(func: object) -> bool:
    """A term function given as the class or as its ``module:attribute`` string."""
    return func is ObjectPullForce or (isinstance(func, str) and func.rsplit(":", 1)[-1] == ObjectPullForce.__name__)
