"""What the history encoder's latent misses of the privileged one: per privileged observation term, how much of it a
linear read-out recovers from each latent.

    python -m tac_loco.eval.latent_probe CHECKPOINT [--steps 400] [--num-envs 32] [--device cpu] [--seed 0] \\
        [--physics FIELD=VALUE ...] [--windows H [H ...]] [--markdown FILE]

Rolls out a training checkpoint (``model_<it>.pt``) of a Regularized-Online-Adaptation actor in its own task, acting
through the history encoder as the deployed policy does, and records at every step both latents (the privileged
encoder's, the teacher, and the history encoder's, the student) and the privileged observation group. A ridge
read-out per term is fitted on half of the envs and scored on the other half (held-out R^2), once from each latent:
a term the teacher's latent carries (high R^2) and the student's does not is information the student fails to
infer from its 0.2 s of proprioception. ``--windows`` adds read-outs from the raw proprioception the policy observes
over the last H steps of the same episode (no encoder): whether the information is in a window of that length at all,
so whether a longer history could give it to the student. Every read-out is scored on the same rows, those whose
longest window lies inside one episode. Prints one JSON line: the mean latent distance and, per term, each R^2.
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
from tac_loco.rl.checkpoint import checkpoint_task_id_of, inference_actor, load_checkpoint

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
    sse = (targets[~fit_rows].double() - held_out @ weights).pow(2).sum(dim=0)
    sst = held_out_sst(targets, fit_rows)
    return torch.where(sst > 0, 1.0 - sse / sst.clamp_min(1e-30), torch.nan).float()


def held_out_sst(targets: torch.Tensor, fit_rows: torch.Tensor) -> torch.Tensor:
    """(T,) each target column's sum of squares about its mean on the held-out rows: R^2's denominator."""
    truth = targets[~fit_rows].double()
    return (truth - truth.mean(dim=0)).pow(2).sum(dim=0)


def term_r2(column_r2: torch.Tensor, column_sst: torch.Tensor, columns: slice) -> float:
    """One R^2 for a term from its columns' R^2 and held-out sums of squares: 1 - total SSE / total SST over its
    non-constant columns; NaN when all are constant."""
    r2, sst = column_r2[columns].double(), column_sst[columns]
    varying = sst > 0
    if not bool(varying.any()):
        return math.nan
    return float((r2[varying] * sst[varying]).sum() / sst[varying].sum())


def proprio_columns(env: ManagerBasedRlEnv) -> torch.Tensor:
    """The policy group's columns of the terms the history group stacks (the noisy proprioception, 63 dims)."""
    policy = env.observation_manager.term_slices["policy"]
    names = env.observation_manager.term_shapes["history"]
    return torch.cat([torch.arange(policy[name].start, policy[name].stop) for name in names])


def collect(env: ManagerBasedRlEnv, actor: Any, steps: int) -> dict[str, torch.Tensor]:
    """Over ``steps`` steps from a reset, acting deterministically through the history latent, per step and env:
    both latents (``teacher``, ``student``: (steps, num_envs, latent_dim)), the privileged group (steps, num_envs, D),
    the policy's proprioception (steps, num_envs, 63) and each env's steps since its reset (steps, num_envs)."""
    actor.use_privileged_latent = False
    columns = proprio_columns(env).to(env.device)
    record: dict[str, list[torch.Tensor]] = {"teacher": [], "student": [], GROUP: [], "proprio": [], "age": []}
    obs, _ = env.reset()
    with torch.no_grad():
        for _ in range(steps):
            record["teacher"].append(actor.privileged_latent(obs).clone())
            record["student"].append(actor.history_latent(obs).clone())
            record[GROUP].append(obs[GROUP].clone())
            record["proprio"].append(obs["policy"][:, columns].clone())
            record["age"].append(env.episode_length_buf.clone())
            obs, _, _, _ = env.step(actor(obs))
    return {key: torch.stack(values).cpu() for key, values in record.items()}


def windows_at(proprio: torch.Tensor, rows: tuple[torch.Tensor, torch.Tensor], length: int) -> torch.Tensor:
    """(N, length * D) the proprioception (steps, num_envs, D) of the ``length`` steps ending at each row (step
    index, env index), oldest first; every row must have ``length - 1`` steps of its episode before it."""
    step, env = rows
    return torch.cat([proprio[step - back, env] for back in range(length - 1, -1, -1)], dim=-1)


def probe(env: ManagerBasedRlEnv, actor: Any, steps: int, windows: tuple[int, ...] = ()) -> dict[str, Any]:
    """The latent distance and, per privileged term, the held-out R^2 of its read-out from each latent and from each
    raw proprioception window (the fitting rows are the first half of the envs; the scored rows the rest; only
    rows whose longest window lies inside their episode)."""
    if env.num_envs < 2:
        raise ValueError(
            f"the probe fits on half of the envs and scores on the other: num_envs must be >= 2, got {env.num_envs}"
        )
    record = collect(env, actor, steps)
    longest = max(windows, default=1)
    step, env_index = torch.nonzero(record["age"] >= longest - 1, as_tuple=True)
    rows = (step, env_index)
    if step.numel() == 0:
        raise ValueError(
            f"no step lies {longest - 1} steps into its episode: pass more --steps than the longest window"
        )
    fit_rows = env_index < env.num_envs // 2
    features = {"teacher": record["teacher"][rows], "student": record["student"][rows]}
    features |= {f"window_{length}": windows_at(record["proprio"], rows, length) for length in windows}
    privileged = record[GROUP][rows]
    sst = held_out_sst(privileged, fit_rows)
    column_r2 = {source: held_out_r2(values, privileged, fit_rows) for source, values in features.items()}
    terms = {
        name: {"dims": columns.stop - columns.start}
        | {f"r2_{source}": term_r2(r2, sst, columns) for source, r2 in column_r2.items()}
        for name, columns in env.observation_manager.term_slices[GROUP].items()
    }
    return {
        "latent_distance": (record["teacher"] - record["student"]).norm(dim=-1).mean().item(),
        "teacher_latent_norm": record["teacher"].norm(dim=-1).mean().item(),
        "scored_rows": int((~fit_rows).sum()),
        "terms": terms,
    }


def markdown(result: dict[str, Any]) -> str:
    """The per-term table of a probe result, the largest teacher-student gap first."""
    rows = sorted(result["terms"].items(), key=lambda item: -(item[1]["r2_teacher"] - item[1]["r2_student"]))
    sources = [key.removeprefix("r2_") for key in next(iter(result["terms"].values())) if key.startswith("r2_")]
    titles = {"teacher": "the teacher's latent", "student": "the student's latent"}
    header = [f"R^2 from {titles.get(source, source.replace('window_', 'the last ') + ' steps')}" for source in sources]
    lines = ["| privileged term | dims | " + " | ".join(header) + " |", "| --- " * (2 + len(sources)) + "|"]
    lines += [
        f"| {name} | {row['dims']} | " + " | ".join(f"{row[f'r2_{source}']:.3f}" for source in sources) + " |"
        for name, row in rows
    ]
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
    parser.add_argument("--windows", type=int, nargs="+", default=[], metavar="H",
                        help="also read each term from the raw proprioception of the last H steps (e.g. 10 50)")
    parser.add_argument("--markdown", type=Path, help="also write the per-term table here")
    args = parser.parse_args(argv)
    if args.steps < 1:
        parser.error(f"--steps must be >= 1, got {args.steps}")
    if any(length < 1 or length > args.steps for length in args.windows):
        parser.error(f"--windows must each lie in 1..--steps ({args.steps}), got {args.windows}")
    if args.num_envs < 2:
        parser.error(f"--num-envs must be >= 2 (half the envs fit the read-out, half score it), got {args.num_envs}")
    try:
        task_id = checkpoint_task_id_of(load_checkpoint(args.checkpoint, "CHECKPOINT"), args.checkpoint)
        set_physics, physics = physics_transform(args.physics)
    except (FileNotFoundError, ValueError) as error:
        parser.error(str(error))
    with stdout_to_stderr():  # Warp and the runner print to stdout; the JSON line stands alone there
        env = make_task_env(task_id, args.num_envs, args.device, seed=args.seed, cfg_transform=set_physics)
        actor = inference_actor(Path(args.checkpoint), env)
        if not hasattr(actor, "history_latent"):
            parser.error(f"{args.checkpoint!r} holds a {type(actor).__name__}, which has no history and privileged "
                         "encoders to compare")
        result = {"checkpoint": args.checkpoint, "task": task_id, "steps": args.steps, "num_envs": args.num_envs,
                  "seed": args.seed, "physics": physics} | probe(env, actor, args.steps, tuple(args.windows))
    print(json.dumps(result), flush=True)
    if args.markdown is not None:
        args.markdown.write_text(markdown(result))
    return result


if __name__ == "__main__":
    main()
