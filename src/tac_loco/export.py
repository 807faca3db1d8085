"""Export a training checkpoint's policy for a robot: TorchScript, ONNX and the JSON I/O spec.

    python -m tac_loco.export logs/tac_loco/<run>/model_999.pt [--out DIR]

``train.py`` exports its last checkpoint itself; this is for any other one (an interval checkpoint, a run that was
stopped). The observation layout and action mapping come from a one-env CPU build of the checkpoint's task, with
the env settings it was trained with (its saved ``env`` tree).
"""

from __future__ import annotations

import argparse
import functools
from pathlib import Path

from tac_loco.inspect import stdout_to_stderr


def export_checkpoint(checkpoint: str | Path, out_dir: str | Path | None = None) -> dict[str, Path]:
    """Export ``checkpoint``'s policy to ``out_dir`` (default: ``exported/`` beside it); returns the written paths."""
    from tac_loco.env_tree import apply_env_tree, env_settings
    from tac_loco.launch import make_task_env
    from tac_loco.rl.checkpoint import checkpoint_task_id_of, load_checkpoint, runner_from_checkpoint, saved_tree
    from tac_loco.rl.export import export_env_policy

    checkpoint = Path(checkpoint)
    if not checkpoint.is_file():
        raise FileNotFoundError(f"checkpoint {str(checkpoint)!r} does not exist")
    loaded = load_checkpoint(checkpoint)
    trained_env = functools.partial(apply_env_tree, tree=env_settings(saved_tree(loaded, "env")))
    env = make_task_env(checkpoint_task_id_of(loaded, checkpoint), num_envs=1, device="cpu", cfg_transform=trained_env)
    del loaded  # its env state may be hundreds of MB
    runner = runner_from_checkpoint(checkpoint, env)
    return export_env_policy(runner, env, checkpoint.parent / "exported" if out_dir is None else out_dir)


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("checkpoint", type=Path, help="a model_<it>.pt written by train.py")
    parser.add_argument("--out", type=Path, default=None, help="output directory (default: exported/ beside it)")
    args = parser.parse_args(argv)
    with stdout_to_stderr():  # Warp's and the runner's prints; stdout keeps only the written paths
        paths = export_checkpoint(args.checkpoint, args.out)
    for kind, path in paths.items():
        print(f"{kind}: {path}")


if __name__ == "__main__":
    main()
