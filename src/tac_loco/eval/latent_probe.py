"""What the history encoder's latent misses of the privileged one: per privileged observation term, how much of it a
linear read-out recovers from each latent.

    python -m tac_loco.eval.latent_probe CHECKPOINT [--steps 400] [--num-envs 32] [--device cpu] [--seed 0] \\
        [--physics FIELD=VALUE ...] [--markdown FILE]

Rolls out a training checkpoint (``model_<it>.pt``) of a Regularized-Online-Adaptation actor in its own task, acting
through the history encoder as the deployed policy does, and records at every step both latents (the privileged
encoder's, the teacher, and the history encoder's, the student) and the privileged observation group. A ridge
read-out per term is fitted on half of the envs and scored on the other half (held-out R^2), once from each latent:
a term the teacher's latent carries (high R^2) and the student's does not is information the student fails to
infer from its 0.2 s of proprioception. Prints one JSON line: the mean latent distance and, per term, both R^2.
"""

from __future__ import annotations

import argparse
import json
import math
from pathlib import Path
from typing import TYPE_CHECKING, Any

import torch

from tac_loco.inspect import stdout_to_stderr
from tac_loco.launch import make_task_env, physics_transform
from tac_loco.rl.checkpoint import checkpoint_task_id_of, load_checkpoint, runner_from_checkpoint

if TYPE_CHECKING:
    from tac_loco.envs import ManagerBasedRlEnv

GROUP = "privileged"
"""The observation group the teacher's encoder reads: simulator-only state and the clean proprioception."""
RIDGE = 1e-3
"""Ridge weight of the read-out, relative to the number of fitting rows, on standardised latents."""


def held_out_r2(features: torch.Tensor, targets: torch.Tensor, fit_rows: torch.Tensor) -> torch.Tensor:
    """(T,) R^2 of a ridge least-squares read-out ``targets ~ features`` fitted on ``fit_rows`` and scored on the rest.

    ``features`` (N, F), ``targets`` (N, T), ``fit_rows`` (N,) bool. The features are standardised with the fitting
    rows' statistics and get a bias column; R^2 = 1 - SSE / SST per target column on the held-out rows, SST about
    their own mean, so 0 is no better than a constant and it can be negative. NaN where a held-out column is
    constant (nothing to explain).
    """
    fit, score = features[fit_rows].double(), features[~fit_rows].double()
    mean, std = fit.mean(dim=0), fit.std(dim=0).clamp_min(1e-8)
    design = torch.nn.functional.pad((fit - mean) / std, (0, 1), value=1.0)
    held_out = torch.nn.functional.pad((score - mean) / std, (0, 1), value=1.0)
    gram = design.T @ design + RIDGE * design.shape[0] * torch.eye(design.shape[1], dtype=design.dtype)
    weights = torch.linalg.solve(gram, design.T @ targets[fit_rows].double())
    truth = targets[~fit_rows].double()
    sse = (truth - held_out @ weights).pow(2).sum(dim=0)
    sst = (truth - truth.mean(dim=0)).pow(2).sum(dim=0)
    return torch.where(sst > 0, 1.0 - sse / sst.clamp_min(1e-30), torch.nan).float()


def term_r2(features: torch.Tensor, targets: torch.Tensor, fit_rows: torch.Tensor) -> float:
    """One R^2 for a multi-column term: 1 - total SSE / total SST over its non-constant held-out columns."""
    truth = targets[~fit_rows].double()
    sst = (truth - truth.mean(dim=0)).pow(2).sum(dim=0)
    r2 = held_out_r2(features, targets, fit_rows).double()
    varying = sst > 0
    if not bool(varying.any()):
        return math.nan
    return float((r2[varying] * sst[varying]).sum() / sst[varying].sum())


def group_term_columns(env: ManagerBasedRlEnv, group: str) -> dict[str, slice]:
    """The columns of each term of a concatenated observation group, in concatenation order."""
    columns, start = {}, 0
    for name, shape in env.observation_manager.term_shapes[group].items():
        width = math.prod(shape)
        columns[name] = slice(start, start + width)
        start += width
    return columns


def collect(env: ManagerBasedRlEnv, actor: Any, steps: int) -> dict[str, torch.Tensor]:
    """Both latents, (steps, num_envs, latent_dim) each, and the privileged group (steps, num_envs, D), over ``steps``
    steps from a reset, acting deterministically through the history latent."""
    actor.use_privileged_latent = False
    teacher, student, privileged = [], [], []
    obs, _ = env.reset()
    with torch.no_grad():
        for _ in range(steps):
            teacher.append(actor.privileged_latent(obs).clone())
            student.append(actor.history_latent(obs).clone())
            privileged.append(obs[GROUP].clone())
            obs, _, _, _ = env.step(actor(obs))
    return {"teacher": torch.stack(teacher), "student": torch.stack(student), GROUP: torch.stack(privileged)}


def probe(env: ManagerBasedRlEnv, actor: Any, steps: int) -> dict[str, Any]:
    """The latent distance and, per privileged term, the held-out R^2 of its read-out from each latent (the fitting
    rows are the first half of the envs, at every step)."""
    if env.num_envs < 2:
        raise ValueError(
            f"the probe fits on half of the envs and scores on the other: num_envs must be >= 2, got {env.num_envs}"
        )
    record = collect(env, actor, steps)
    flat = {key: value.reshape(-1, value.shape[-1]).cpu() for key, value in record.items()}
    fit_rows = (torch.arange(env.num_envs) < env.num_envs // 2).repeat(steps)
    distance = (record["teacher"] - record["student"]).norm(dim=-1)
    terms = {
        name: {
            "dims": columns.stop - columns.start,
            "r2_teacher": term_r2(flat["teacher"], flat[GROUP][:, columns], fit_rows),
            "r2_student": term_r2(flat["student"], flat[GROUP][:, columns], fit_rows),
        }
        for name, columns in group_term_columns(env, GROUP).items()
    }
    return {
        "latent_distance": distance.mean().item(),
        "teacher_latent_norm": record["teacher"].norm(dim=-1).mean().item(),
        "terms": terms,
    }


def markdown(result: dict[str, Any]) -> str:
    """The per-term table of a probe result, the largest teacher-student gap first."""
    rows = sorted(result["terms"].items(), key=lambda item: -(item[1]["r2_teacher"] - item[1]["r2_student"]))
    lines = ["| privileged term | dims | R^2 from the teacher's latent | R^2 from the student's latent |",
             "| --- | --- | --- | --- |"]
    lines += [f"| {name} | {row['dims']} | {row['r2_teacher']:.3f} | {row['r2_student']:.3f} |" for name, row in rows]
    return "\n".join(lines) + "\n"


def main(argv: list[str] | None = None) -> dict[str, Any]:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("checkpoint", metavar="CHECKPOINT", help="a training checkpoint, model_<it>.pt")
    parser.add_argument("--steps", type=int, default=400)
    parser.add_argument("--num-envs", type=int, default=32)
    parser.add_argument("--device", default="cpu")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--physics", action="append", default=[], metavar="FIELD=VALUE",
                        help="a PhysicsCfg field of the task's scene, e.g. iterations=10 (repeatable)")
    parser.add_argument("--markdown", type=Path, help="also write the per-term table here")
    args = parser.parse_args(argv)
    if args.steps < 1:
        parser.error(f"--steps must be >= 1, got {args.steps}")
    if args.num_envs < 2:
        parser.error(f"--num-envs must be >= 2 (half the envs fit the read-out, half score it), got {args.num_envs}")
    try:
        task_id = checkpoint_task_id_of(load_checkpoint(args.checkpoint, "CHECKPOINT"), args.checkpoint)
        set_physics, physics = physics_transform(args.physics)
    except (FileNotFoundError, ValueError) as error:
        parser.error(str(error))
    with stdout_to_stderr():  # Warp and the runner print to stdout; the JSON line stands alone there
        env = make_task_env(task_id, args.num_envs, args.device, seed=args.seed, cfg_transform=set_physics)
        with torch.random.fork_rng(devices=[torch.device(args.device)] if args.device.startswith("cuda") else []):
            actor = runner_from_checkpoint(Path(args.checkpoint), env).get_inference_policy(device=env.device)
        if not hasattr(actor, "history_latent"):
            parser.error(f"{args.checkpoint!r} holds a {type(actor).__name__}, which has no history and privileged "
                         "encoders to compare")
        result = {"checkpoint": args.checkpoint, "task": task_id, "steps": args.steps, "num_envs": args.num_envs,
                  "seed": args.seed, "physics": physics} | probe(env, actor, args.steps)
    print(json.dumps(result), flush=True)
    if args.markdown is not None:
        args.markdown.write_text(markdown(result))
    return result


if __name__ == "__main__":
    main()
