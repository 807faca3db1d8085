"""Scenarios of an evaluation: an object not seen in training, extra pushes on the object (generalisation), and a
fixed offset on the gripper action (a probe of how much grip the policy needs).

The first two are edits of the task's fresh env config (``make_env``'s ``cfg_transform``), so one task id serves
every scenario and the policy sees exactly the observation layout it was trained on; the offset wraps the policy.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Callable
from typing import TYPE_CHECKING, Any

import torch

from tac_loco.managers import EventTermCfg
from tac_loco.run_checks import RunConfigError
from tac_loco.tasks.tac_loco.env_cfg import GRIPPER_ACTION_TERM

if TYPE_CHECKING:
    from tac_loco.envs import ManagerBasedRlEnv, ManagerBasedRlEnvCfg
    from tac_loco.policies import Policy

CfgTransform = Callable[["ManagerBasedRlEnvCfg"], None]
EVAL_OBJECTS = {"cylinder": "cylinder", "sphere": "sphere", "strawberry": "mesh", "box": "box", "capsule": "capsule"}
"""``eval.object`` names and the ``ObjectCfg`` shape each builds (the strawberry is the procedural mesh); training
uses the 30 mm cylinder, the paper's unseen objects are the sphere and the artificial strawberry."""
DISTURBANCE_EVENT = "object_disturbance"
PUSH_DURATION_S = (0.2, 1.0)
"""How long each extra push lasts (our choice: the paper's pushes are by hand, of unstated duration)."""
PUSH_GAP_S = (0.5, 1.5)
"""Quiet time before each push (our choice), so an 8 s trajectory sees about five pushes."""
MAX_GRIPPER_OFFSET = 2.0
"""The gripper action is clipped to [-1, 1] after the offset, so for a policy whose own gripper action lies in
that range an offset beyond 2 changes nothing more; one whose raw action lies beyond the clip (the reward
ablations', ``tac_loco.eval.action_saturation``) stays at the full close in most steps even at an offset of 2."""


@dataclasses.dataclass(frozen=True)
class Scenario:
    """``object``: a key of ``EVAL_OBJECTS`` or None (the task's own); ``disturbance_n``: the largest extra push
    (N), or None for none; ``gripper_offset``: added to the policy's gripper action before the env clips it (+ opens:
    0.006 m of finger target per unit, docs/physics.md, "Gripper"), or None."""

    object: str | None = None
    disturbance_n: float | None = None
    gripper_offset: float | None = None

    @classmethod
    def from_eval_cfg(cls, eval_cfg: Any) -> Scenario:
        """Read and check ``eval.object`` and ``eval.disturbance_n``; errors name the key."""
        name = eval_cfg.get("object")
        if name is not None and name not in EVAL_OBJECTS:
            raise RunConfigError(f"eval.object={name!r} is not a known object; allowed: null, {sorted(EVAL_OBJECTS)}")
        force = eval_cfg.get("disturbance_n")
        if force is not None:
            if isinstance(force, bool) or not isinstance(force, int | float) or not math.isfinite(force) or force <= 0:
                raise RunConfigError(f"eval.disturbance_n={force!r} must be a force > 0 N (null: no extra pushes)")
            force = float(force)
        offset = eval_cfg.get("gripper_offset")
        if offset is not None:
            if isinstance(offset, bool) or not isinstance(offset, int | float) or not abs(offset) <= MAX_GRIPPER_OFFSET:
                raise RunConfigError(
                    f"eval.gripper_offset={offset!r} must be a number in [-{MAX_GRIPPER_OFFSET:g}, "
                    f"{MAX_GRIPPER_OFFSET:g}] (null: the policy's own gripper action)"
                )
            offset = float(offset)
        return cls(object=name, disturbance_n=force, gripper_offset=offset)

    def wrap_policy(self, policy: Policy, env: ManagerBasedRlEnv) -> Policy:
        """The policy with ``gripper_offset`` added to its gripper action (itself when there is no offset)."""
        if self.gripper_offset is None:
            return policy
        slices = env.action_manager.term_slices
        if GRIPPER_ACTION_TERM not in slices:
            raise RunConfigError(
                f"eval.gripper_offset needs a '{GRIPPER_ACTION_TERM}' action term; this task's: {sorted(slices)}"
            )
        offset = torch.zeros(env.num_actions, device=env.device)
        offset[slices[GRIPPER_ACTION_TERM]] = self.gripper_offset
        return lambda obs: policy(obs) + offset

    def transform(self) -> CfgTransform:
        """The config edit that sets this scenario up."""

        def apply(cfg: ManagerBasedRlEnvCfg) -> None:
            if self.object is not None:
                from tac_loco.sim.object_cfg import DEFAULT_SIZES

                shape = EVAL_OBJECTS[self.object]
                cfg.scene.object = dataclasses.replace(cfg.scene.object, shape=shape, size=DEFAULT_SIZES[shape])
            if self.disturbance_n is not None:
                from tac_loco.tasks.tac_loco.mdp.disturbance import ObjectDisturbance

                cfg.events[DISTURBANCE_EVENT] = EventTermCfg(
                    func=ObjectDisturbance,
                    mode="reset",
                    params={
                        "max_force_n": self.disturbance_n,
                        "push_duration_s": PUSH_DURATION_S,
                        "gap_s": PUSH_GAP_S,
                    },
                )

        return apply


def chain(*transforms: CfgTransform | None) -> CfgTransform:
    """One transform applying the given ones in order (None entries skipped)."""
    present = [transform for transform in transforms if transform is not None]

    def apply(cfg: ManagerBasedRlEnvCfg) -> None:
        for transform in present:
            transform(cfg)

    return apply
