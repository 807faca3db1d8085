"""The unknown pull on the object: a spring-damper toward its initial position that snaps off above a threshold.

The paper's force law, per env and physics substep, with p_e = p0 - p and p_hat = p_e / |p_e|:

    F = 0                                       once |F| exceeded F_thr at an earlier substep of the episode,
    F = k p_e + c (p_dot . p_hat) p_hat         otherwise.

It runs as a Warp kernel before every physics substep inside the captured control step. The anchor p0 is latched
from the object's position at the first substep after a reset, i.e. where the reset placed the grasped object.
Note that the printed damping term has the sign of the velocity along p_hat: it weakens the pull while the object
moves away from p0 and strengthens it on the way back (|c p_dot| <= 0.5 N s/m x speed, small beside the spring on the
held object), so it feeds energy into a dropped object's motion (docs/task.md measures it); we implement it as
printed.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import torch
import warp as wp

from tac_loco.managers import EventTermCfg
from tac_loco.utils.masked import assign_where

if TYPE_CHECKING:
    from tac_loco.envs.manager_based_rl_env import ManagerBasedRlEnv
    from tac_loco.sim import Simulation


@wp.func
def spring_damper_force(p_e: wp.vec3, velocity: wp.vec3, stiffness: float, damping: float) -> wp.vec3:
    """k p_e + c (v . p_hat) p_hat; zero direction (and damping) when the object sits on its anchor."""
    length = wp.length(p_e)
    force = stiffness * p_e
    if length > 1.0e-9:
        direction = p_e / length
        force = force + damping * wp.dot(velocity, direction) * direction
    return force


@wp.kernel
def pull_object(
    body_q: wp.array[wp.transform],
    body_qd: wp.array[wp.spatial_vector],
    object_body: int,
    bodies_per_env: int,
    stiffness: wp.array[float],
    damping: wp.array[float],
    threshold: wp.array[float],
    anchor: wp.array[wp.vec3],
    needs_anchor: wp.array[wp.int32],
    released: wp.array[wp.int32],
    force_out: wp.array[wp.vec3],
    wrench: wp.array[wp.spatial_vector],
):
    env = wp.tid()
    body = env * bodies_per_env + object_body
    position = wp.transform_get_translation(body_q[body])
    if needs_anchor[env] == 1:
        anchor[env] = position
        needs_anchor[env] = 0
    force = wp.vec3(0.0)
    if released[env] == 0:
        force = spring_damper_force(anchor[env] - position, wp.spatial_top(body_qd[body]), stiffness[env], damping[env])
        if wp.length(force) > threshold[env]:
            released[env] = 1
    force_out[env] = force
    wrench[env] = wp.spatial_vector(force, wp.vec3(0.0))


class ObjectPullForce:
    """Reset event that samples (k, c, F_thr) per env and drives the force kernel every substep.

    Exposes ``force`` (N, 3, world frame, last substep), ``released`` (N,) bool and the sampled parameters, read by
    observations, metrics and the viewer.
    """

    def __init__(self, cfg: EventTermCfg, env: ManagerBasedRlEnv) -> None:
        n, device = env.num_envs, env.device
        self.stiffness = torch.zeros(n, device=device)
        self.damping = torch.zeros(n, device=device)
        self.threshold = torch.full((n,), float("inf"), device=device)
        self.anchor = torch.zeros(n, 3, device=device)
        self._needs_anchor = torch.ones(n, dtype=torch.int32, device=device)
        self._released = torch.zeros(n, dtype=torch.int32, device=device)
        self.force = torch.zeros(n, 3, device=device)
        self._wp = {
            name: wp.from_torch(tensor, dtype=dtype)
            for name, tensor, dtype in (
                ("stiffness", self.stiffness, wp.float32), ("damping", self.damping, wp.float32),
                ("threshold", self.threshold, wp.float32), ("anchor", self.anchor, wp.vec3),
                ("needs_anchor", self._needs_anchor, wp.int32), ("released", self._released, wp.int32),
                ("force", self.force, wp.vec3),
            )
        }
        env.sim.add_substep_callback(
            self._apply, state=(self.anchor, self._needs_anchor, self._released, self.force)
        )

    @property
    def released(self) -> torch.Tensor:
        return self._released.bool()

    def _apply(self, sim: Simulation) -> None:
        w = self._wp
        wp.launch(
            pull_object,
            dim=sim.num_envs,
            inputs=[
                sim.state.body_q, sim.state.body_qd, sim.object_body, sim.bodies_per_env, w["stiffness"],
                w["damping"], w["threshold"], w["anchor"], w["needs_anchor"], w["released"],
            ],
            outputs=[w["force"], sim.object_wrench_array],
            device=sim.device,
        )

    def __call__(
        self,
        env: ManagerBasedRlEnv,
        env_mask: torch.Tensor,
        stiffness_range: tuple[float, float],
        damping_range: tuple[float, float],
        threshold_range: tuple[float, float],
    ) -> None:
        """Draw (k, c, F_thr) for the envs of ``env_mask`` and re-arm their anchor and latch, in place: the force
        kernel of the captured graph reads these buffers."""
        ranges = {"stiffness": stiffness_range, "damping": damping_range, "threshold": threshold_range}
        for name, value_range in ranges.items():
            buffer = getattr(self, name)
            assign_where(buffer, env_mask, torch.empty_like(buffer).uniform_(*value_range))
        self._needs_anchor.masked_fill_(env_mask, 1)
        self._released.masked_fill_(env_mask, 0)
        self.force.masked_fill_(env_mask[:, None], 0.0)
