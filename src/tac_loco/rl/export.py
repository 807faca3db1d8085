"""Export the deployable policy (normalisation inside) as TorchScript, ONNX and a JSON I/O spec.

Every file is written atomically (a temporary file beside it, then renamed), so a crash mid-export leaves the
previous export whole. The exported model takes one flat float32 vector per control step and returns the raw
actions; a 50 Hz controller turns them into joint targets as ``target = default_pose + scale * action`` in the
joint order of the spec. Two actors export: the TAC-LOCO actor (its history path, on [actor groups | tactile
groups | history groups]) and rsl_rl's ``MLPModel`` (plain PPO tasks such as the Go2 flat one, on its groups).

From any training checkpoint (``train.py`` exports the last one itself): ``python -m tac_loco.export``.
"""

from __future__ import annotations

import inspect
import json
import math
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any, TypeAlias

import torch
from rsl_rl.models import MLPModel
from rsl_rl.modules import EmpiricalNormalization
from rsl_rl.runners import OnPolicyRunner

from tac_loco.rl.models import DeployPolicy, TacLocoActor
from tac_loco.robots.go2_wx250s import ACTUATED_JOINTS, TAXEL_GRID, TAXEL_PITCH
from tac_loco.utils.atomic import atomic_path, atomic_write_text

CONTROL_HZ = 50
TERM_PROCESSING = (
    "each term: func(env, **params), clamped to clip, times scale; a term with history_length H > 0 fills "
    "shape [H, ...] with its last H values, oldest first (the first value after a reset fills all H), flattened "
    "term by term"
)


ExportableActor: TypeAlias = TacLocoActor | MLPModel
INPUT_NAME, OUTPUT_NAME = "obs", "actions"
"""The exported models' tensor names (rsl_rl's exporters use the same)."""


def _actor_of(runner_or_policy: OnPolicyRunner | ExportableActor) -> ExportableActor:
    actor = runner_or_policy.alg.get_policy() if isinstance(runner_or_policy, OnPolicyRunner) else runner_or_policy
    if not isinstance(actor, TacLocoActor | MLPModel):
        raise TypeError(f"cannot export a {type(actor).__name__}: the exporter knows TacLocoActor and MLPModel")
    return actor


def _deploy_modules(actor: ExportableActor) -> tuple[torch.nn.Module, torch.nn.Module]:
    """CPU copies of ``actor`` for TorchScript and for ONNX, both on the flat input vector, in eval mode."""
    if isinstance(actor, TacLocoActor):
        model = DeployPolicy(actor).to("cpu").eval()
        return model, model
    return actor.as_jit().to("cpu").eval(), actor.as_onnx(verbose=False).to("cpu").eval()


def _segments(actor: ExportableActor) -> list[tuple[str, list[str], int, torch.nn.Module | None]]:
    """The flat input's segments: name, observation groups, size, normaliser."""
    if isinstance(actor, MLPModel):
        return [("policy", list(actor.obs_groups), actor.obs_dim, actor.obs_normalizer)]
    return [
        ("proprio_commands", actor.obs_groups, actor.obs_dim, actor.obs_normalizer),
        ("tactile", actor.tactile_groups, actor.tactile_dim, None),
        ("history", actor.history_groups, actor.history_dim, actor.history_normalizer),
    ]


def _normalization(module: torch.nn.Module) -> dict[str, Any] | None:
    if not isinstance(module, EmpiricalNormalization):  # an nn.Identity: normalization off
        return None
    return {
        "type": "(x - mean) / (std + eps), inside the model",
        "eps": module.eps,
        "mean": module.mean.tolist(),
        "std": module.std.tolist(),
    }


def _jsonable(value: Any) -> Any:
    if isinstance(value, Mapping):
        return {str(k): _jsonable(v) for k, v in value.items()}
    if isinstance(value, list | tuple):
        return [_jsonable(v) for v in value]
    if value is None or isinstance(value, bool | int | float | str):
        return value
    return repr(value)


def _params_with_defaults(func: Any, params: Mapping[str, Any]) -> dict[str, Any]:
    """A function term's params with the defaults it runs with (e.g. the joint order of joint terms) filled in."""
    if inspect.isclass(func):
        return dict(params)
    defaults = {
        name: parameter.default
        for name, parameter in inspect.signature(func).parameters.items()
        if parameter.default is not inspect.Parameter.empty
    }
    return {**defaults, **params}


def env_observation_terms(env) -> dict[str, list[dict[str, Any]]]:
    """Per observation group of ``env``, its terms in the order they are concatenated, with what a controller on
    the robot must reproduce: the function and its params (defaults included), clip then scale, and the history
    (offsets are within the group). Noise is left out: it is a training-time corruption."""
    manager = env.observation_manager
    groups = {}
    slices = manager.term_slices
    for group_name, group_terms in manager.terms.items():
        group_cfg, terms = manager.cfg[group_name], []
        for term in group_terms:
            term_cfg, shape = term.cfg, manager.term_shapes[group_name][term.name]
            history = group_cfg.history_length if group_cfg.history_length is not None else term_cfg.history_length
            terms.append(
                {
                    "name": term.name,
                    "func": f"{term.func.__module__}:{term.func.__qualname__}",
                    "params": _jsonable(_params_with_defaults(term.func, term_cfg.params)),
                    "offset": slices[group_name][term.name].start,
                    "shape": list(shape),
                    "clip": list(term_cfg.clip) if term_cfg.clip is not None else None,
                    "scale": term_cfg.scale,
                    "history_length": history,
                }
            )
        groups[group_name] = terms
    return groups


def observation_spec(
    actor: ExportableActor, group_terms: Mapping[str, list[dict[str, Any]]] | None = None
) -> list[dict[str, Any]]:
    """The flat input vector segment by segment: name, observation groups, offset, size, normalisation; with
    ``group_terms`` (``env_observation_terms``) also every term, its offset made absolute."""
    spec, offset = [], 0
    for name, groups, dim, normalizer in _segments(actor):
        if dim == 0:
            continue
        segment: dict[str, Any] = {
            "name": name,
            "groups": groups,
            "offset": offset,
            "dim": dim,
            "normalization": _normalization(normalizer) if normalizer is not None else None,
        }
        if group_terms is not None:
            segment["terms"], group_offset = [], offset
            for group in groups:
                terms = group_terms[group]
                segment["terms"] += [{**t, "group": group, "offset": group_offset + t["offset"]} for t in terms]
                group_offset += sum(math.prod(t["shape"]) for t in terms)
            if group_offset - offset != dim:
                raise ValueError(
                    f"segment {name!r}: the env's terms of {groups} give {group_offset - offset} dims, "
                    f"the policy takes {dim}"
                )
        spec.append(segment)
        offset += dim
    return spec


def export_policy(
    runner_or_policy: OnPolicyRunner | ExportableActor,
    out_dir: str | Path,
    action_scale: float | Sequence[float],
    default_joint_pos: Mapping[str, float] | Sequence[float],
    joint_names: Sequence[str] | None = None,
    group_terms: Mapping[str, list[dict[str, Any]]] | None = None,
    tactile: Mapping[str, Any] | None = None,
    physics: Mapping[str, Any] | None = None,
) -> dict[str, Path]:
    """Write ``policy.pt`` (TorchScript), ``policy.onnx`` and ``policy.json`` to ``out_dir``; return their paths.

    ``joint_names`` is the action order, by default the first ``num_actions`` of ``ACTUATED_JOINTS`` (legs, arm,
    then gripper: 18 actions leave the gripper out). ``action_scale`` is one value or one per joint,
    ``default_joint_pos`` a joint -> angle mapping or a sequence in action order. ``group_terms``
    (``env_observation_terms``) adds the per-term layout of the input to the spec, ``tactile`` (``tactile_spec``)
    the taxel ordering and normalisation, ``physics`` (``env_tree.physics_settings``) the simulator settings the
    policy learnt in, which ``play.py`` and ``evaluate.py`` compare with their env's.
    """
    actor = _actor_of(runner_or_policy)
    scripted_model, onnx_model = _deploy_modules(actor)
    input_size = sum(dim for _, _, dim, _ in _segments(actor))
    with torch.no_grad():
        num_actions = scripted_model(torch.zeros(1, input_size)).shape[-1]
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
    paths = {"torchscript": out / "policy.pt", "onnx": out / "policy.onnx", "spec": out / "policy.json"}
    with atomic_path(paths["torchscript"]) as temporary:
        torch.jit.script(scripted_model).save(str(temporary))
    with atomic_path(paths["onnx"]) as temporary:
        _export_onnx(onnx_model, input_size, temporary)
    actions: dict[str, Any] = {
        "target": "default_joint_pos + scale * action",
        "joints": joints,
        "scale": scale,
        "default_joint_pos": default,
    }
    if isinstance(actor, TacLocoActor):
        actions["heads"] = {"legs": actor.head_outputs[0], "arm_gripper": actor.head_outputs[1]}
    spec = {
        "control_hz": CONTROL_HZ,
        "input": {
            "name": INPUT_NAME,
            "dim": input_size,
            "dtype": "float32",
            "segments": observation_spec(actor, group_terms),
            "term_processing": TERM_PROCESSING,
            "tactile": tactile,
        },
        "output": {"name": OUTPUT_NAME, "dim": num_actions, "dtype": "float32"},
        "actions": actions,
    }
    if physics is not None:
        spec["physics"] = dict(physics)
    atomic_write_text(paths["spec"], json.dumps(spec, indent=2))
    return paths


def _export_onnx(model: torch.nn.Module, input_size: int, path: Path) -> None:
    """ONNX opset 18 with a dynamic batch, weights inside the one file."""
    torch.onnx.export(
        model,
        (torch.zeros(1, input_size),),
        str(path),
        input_names=[INPUT_NAME],
        output_names=[OUTPUT_NAME],
        opset_version=18,
        dynamic_shapes=({0: torch.export.Dim("batch", min=1)},),
        dynamo=True,
        external_data=False,
        verbose=False,
    )


def tactile_spec(env) -> dict[str, Any] | None:
    """How the robot's two taxel arrays become the tactile input (None when the policy observes no tactile group,
    e.g. the proprio variants, whose scene still simulates the sensor); docs/tactile.md has the axes of each pad."""
    if env.sim.tactile is None or "tactile" not in env.cfg.observations:
        return None
    cfg = env.sim.tactile.sensor.cfg
    return {
        "fingers": ["left", "right"],
        "grid": list(TAXEL_GRID),
        "pitch_m": TAXEL_PITCH,
        "order": "left pad then right pad, each (12, 32) row-major: row i along the sensor's +y, column j along +x",
        "update_hz": round(1.0 / cfg.update_period, 6),
        "normalization": {
            "rule": "per pad frame F (N): F / f_ref if max(F) < tau, else F / max(F); clipped to [0, 1]",
            "f_ref": cfg.f_ref,
            "tau": cfg.tau,
        },
    }


def export_env_policy(
    runner_or_policy: OnPolicyRunner | ExportableActor, env, out_dir: str | Path
) -> dict[str, Path]:
    """``export_policy`` with the action mapping (joint order, scales, default pose) of ``env``'s action terms, the
    per-term layout of its observations, its tactile sensor's ordering and normalisation and its physics settings
    (the training env's, from ``train.py`` and from ``tac_loco.export``, which builds the checkpoint's env)."""
    from tac_loco.env_tree import physics_settings

    scale = [term.scale for term in env.cfg.actions.values() for _ in term.joint_names]
    joints = [joint for term in env.cfg.actions.values() for joint in term.joint_names]
    default = dict(zip(env.sim.joint_names, env.sim.default_joint_pos.tolist(), strict=True))
    return export_policy(
        runner_or_policy,
        out_dir,
        action_scale=scale,
        default_joint_pos=default,
        joint_names=joints,
        group_terms=env_observation_terms(env),
        tactile=tactile_spec(env),
        physics=physics_settings(env.cfg),
    )

