"""Export the deployable policy (history path, normalisation inside) as TorchScript, ONNX and a JSON I/O spec.

The exported model takes one flat float32 vector per control step, [actor groups | tactile groups | history
groups] in that order, and returns the raw actions; a 50 Hz controller turns them into joint targets as
``target = default_pose + scale * action`` in the joint order of the spec.

From any training checkpoint (``train.py`` exports the last one itself): ``python -m tac_loco.export``.
"""

from __future__ import annotations

import json
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import torch
from rsl_rl.runners import OnPolicyRunner

from tac_loco.rl.models import DeployPolicy, TacLocoActor
from tac_loco.robots.go2_wx250s import ACTUATED_JOINTS

CONTROL_HZ = 50


def _actor_of(runner_or_policy: OnPolicyRunner | TacLocoActor) -> TacLocoActor:
    if isinstance(runner_or_policy, OnPolicyRunner):
        return runner_or_policy.alg.get_policy()
    return runner_or_policy


def _normalization(module: torch.nn.Module) -> dict[str, Any] | None:
    if not hasattr(module, "_mean"):
        return None
    return {
        "type": "(x - mean) / (std + eps), inside the model",
        "eps": module.eps,
        "mean": module.mean.tolist(),
        "std": module.std.tolist(),
    }


def observation_spec(actor: TacLocoActor) -> list[dict[str, Any]]:
    """The flat input vector segment by segment: name, observation groups, offset, size, normalisation."""
    segments = [
        ("proprio_commands", actor.obs_groups, actor.obs_dim, actor.obs_normalizer),
        ("tactile", actor.tactile_groups, actor.tactile_dim, None),
        ("history", actor.history_groups, actor.history_dim, actor.history_normalizer),
    ]
    spec, offset = [], 0
    for name, groups, dim, normalizer in segments:
        if dim == 0:
            continue
        spec.append(
            {
                "name": name,
                "groups": groups,
                "offset": offset,
                "dim": dim,
                "normalization": _normalization(normalizer) if normalizer is not None else None,
            }
        )
        offset += dim
    return spec


def export_policy(
    runner_or_policy: OnPolicyRunner | TacLocoActor,
    out_dir: str | Path,
    action_scale: float | Sequence[float],
    default_joint_pos: Mapping[str, float] | Sequence[float],
    joint_names: Sequence[str] | None = None,
) -> dict[str, Path]:
    """Write ``policy.pt`` (TorchScript), ``policy.onnx`` and ``policy.json`` to ``out_dir``; return their paths.

    ``joint_names`` is the action order, by default the first ``num_actions`` of ``ACTUATED_JOINTS`` (legs, arm,
    then gripper: 18 actions leave the gripper out). ``action_scale`` is one value or one per joint,
    ``default_joint_pos`` a joint -> angle mapping or a sequence in action order.
    """
    actor = _actor_of(runner_or_policy)
    num_actions = sum(actor.head_outputs)
    joints = list(ACTUATED_JOINTS[:num_actions] if joint_names is None else joint_names)
    if len(joints) != num_actions:
        raise ValueError(f"{len(joints)} joint names for a policy with {num_actions} actions")
    default = (
        [default_joint_pos[j] for j in joints] if isinstance(default_joint_pos, Mapping) else list(default_joint_pos)
    )
    scale = [float(action_scale)] * num_actions if isinstance(action_scale, int | float) else list(action_scale)
    if len(default) != num_actions or len(scale) != num_actions:
        raise ValueError(f"Default pose and scale need {num_actions} values each")

    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    model = DeployPolicy(actor).to("cpu").eval()
    paths = {"torchscript": out / "policy.pt", "onnx": out / "policy.onnx", "spec": out / "policy.json"}
    torch.jit.script(model).save(str(paths["torchscript"]))
    torch.onnx.export(
        model,
        model.get_dummy_inputs(),
        str(paths["onnx"]),
        input_names=model.input_names,
        output_names=model.output_names,
        opset_version=18,
        dynamic_shapes=({0: torch.export.Dim("batch", min=1)},),
        dynamo=True,
        external_data=False,
        verbose=False,
    )
    spec = {
        "control_hz": CONTROL_HZ,
        "input": {
            "name": model.input_names[0],
            "dim": model.input_size,
            "dtype": "float32",
            "segments": observation_spec(actor),
        },
        "output": {"name": model.output_names[0], "dim": num_actions, "dtype": "float32"},
        "actions": {
            "target": "default_joint_pos + scale * action",
            "joints": joints,
            "scale": scale,
            "default_joint_pos": default,
            "heads": {"legs": actor.head_outputs[0], "arm_gripper": actor.head_outputs[1]},
        },
    }
    paths["spec"].write_text(json.dumps(spec, indent=2))
    return paths


def export_env_policy(runner_or_policy: OnPolicyRunner | TacLocoActor, env, out_dir: str | Path) -> dict[str, Path]:
    """``export_policy`` with the action mapping (joint order, scales, default pose) of ``env``'s action terms."""
    scale = [term.scale for term in env.cfg.actions.values() for _ in term.joint_names]
    joints = [joint for term in env.cfg.actions.values() for joint in term.joint_names]
    default = dict(zip(ACTUATED_JOINTS, env.sim.default_joint_pos.tolist(), strict=True))
    return export_policy(runner_or_policy, out_dir, action_scale=scale, default_joint_pos=default, joint_names=joints)

