"""Shared by train.py, play.py and the benchmarks: device and rank resolution, building a registered task."""

from __future__ import annotations

import contextlib
import ctypes
import os
import sys
from collections.abc import Callable
from pathlib import Path
from typing import TYPE_CHECKING, Any, NamedTuple

import gymnasium
import torch
import warp as wp
from omegaconf import OmegaConf

if TYPE_CHECKING:
    from tac_loco.envs import ManagerBasedRlEnvCfg


def resolve_device(device: str) -> str:
    """``auto`` picks ``cuda:0`` when both torch and Warp see a GPU, else ``cpu``; other names pass through."""
    if device == "auto":
        return "cuda:0" if torch.cuda.is_available() and wp.is_cuda_available() else "cpu"
    return device


class Ranks(NamedTuple):
    """This process's place in a ``torchrun`` job (rank 0 of 1 outside one)."""

    rank: int
    local_rank: int
    world_size: int


def torchrun_ranks() -> Ranks:
    """Read from the variables ``torchrun`` sets; a rank outside the world is an error, not a silent default."""
    ranks = Ranks(*(int(os.environ.get(name, default)) for name, default in
                    (("RANK", "0"), ("LOCAL_RANK", "0"), ("WORLD_SIZE", "1"))))
    if not (0 <= ranks.rank < ranks.world_size and 0 <= ranks.local_rank < ranks.world_size):
        raise ValueError(
            f"RANK={ranks.rank} and LOCAL_RANK={ranks.local_rank} must lie in [0, WORLD_SIZE={ranks.world_size})"
        )
    return ranks


def rank_device(device: str, ranks: Ranks) -> str:
    """The resolved device, moved to ``cuda:<local rank>`` when several ranks share a host's GPUs."""
    device = resolve_device(device)
    if device.startswith("cuda") and ranks.world_size > 1:
        return f"cuda:{ranks.local_rank}"
    return device


def task_ids() -> list[str]:
    """Every gymnasium id registered through ``register_task`` (importing ``tac_loco.tasks`` registers ours)."""
    import tac_loco.tasks  # noqa: F401
    from tac_loco.envs.registry import make_env

    return sorted(task_id for task_id, spec in gymnasium.registry.items() if spec.entry_point is make_env)


def _check_task_id(task_id: str) -> None:
    known = task_ids()
    if task_id not in known:
        raise ValueError(f"task id {task_id!r} is not registered; allowed: {known}")


def task_env_cfg(task_id: str) -> ManagerBasedRlEnvCfg:
    """A fresh env config of a registered task id, from its factory (no simulation is built)."""
    _check_task_id(task_id)
    return gymnasium.spec(task_id).kwargs["env_cfg_factory"]()


def task_file_ids(task_dir: Path) -> dict[str, str]:
    """Hydra's task files in ``task_dir``: each file's name (``task=<name>``) and the gymnasium id it selects."""
    return {path.stem: OmegaConf.select(OmegaConf.load(path), "id") for path in sorted(Path(task_dir).glob("*.yaml"))}


WARM_CACHE_MODULES = 50
"""Compiled Warp modules for one device above which the kernel cache counts as warm: building and stepping the
tactile task loads 60 (Newton, MuJoCo Warp, ours; counted on the CPU); a cold cache means minutes of compilation
before the first step."""


def _cuda_driver_loadable() -> bool:
    for name in ("libcuda.so", "libcuda.so.1", "nvcuda.dll"):
        try:
            ctypes.CDLL(name)
        except OSError:
            continue
        return True
    return False


@contextlib.contextmanager
def _stderr_silenced():
    """Silence file descriptor 2 (native code prints there, past Python's ``sys.stderr``)."""
    sys.stderr.flush()
    saved = os.dup(2)
    with open(os.devnull, "w") as null:
        os.dup2(null.fileno(), 2)
    try:
        yield
    finally:
        os.dup2(saved, 2)
        os.close(saved)


def init_warp() -> None:
    """Initialise Warp quietly: on a machine without an NVIDIA driver Warp's native start-up warns that GPU
    execution is unavailable, which is noise for a CPU run; Warp's banner and per-module load lines go too.
    Idempotent: Warp initialises once."""
    wp.config.log_level = max(wp.config.log_level, wp.LOG_WARNING)
    if _cuda_driver_loadable():
        wp.init()
        return
    with _stderr_silenced():
        wp.init()


def kernel_cache_notice(device: str) -> str | None:
    """A line for the user when Warp's kernel cache holds few compiled modules for ``device``'s kind (a first run
    on this machine compiles them: minutes), else None."""
    init_warp()
    suffixes = (".o",) if device == "cpu" else (".cubin", ".ptx")
    cache = Path(wp.config.kernel_cache_dir)
    compiled = sum(1 for path in cache.glob("*/*") if path.suffix in suffixes) if cache.is_dir() else 0
    if compiled >= WARM_CACHE_MODULES:
        return None
    duration = "1.5-3 minutes on a 2-core CPU" if device == "cpu" else "about 3 minutes on a fresh GPU machine"
    return (
        f"compiling Warp kernels for {device} on first use ({compiled} modules cached in {cache}): usually "
        f"{duration}; later runs load them from the cache"
    )


def physics_transform(
    assignments: list[str], option: str = "--physics"
) -> tuple[Callable[[ManagerBasedRlEnvCfg], None], dict[str, Any]]:
    """A ``cfg_transform`` for ``make_task_env`` that sets each ``FIELD=VALUE`` of ``assignments`` on the scene's
    ``PhysicsCfg``, and those fields as a dict. A key that is no field is refused here (``ValueError`` naming
    ``option`` and the allowed keys), before any scene is built."""
    from tac_loco.sim import PhysicsCfg
    from tac_loco.utils.assignments import assign_fields

    fields = assign_fields(PhysicsCfg(), assignments, option)

    def transform(cfg: ManagerBasedRlEnvCfg) -> None:
        for key, value in fields.items():
            setattr(cfg.scene.physics, key, value)

    return transform, fields


def make_task_env(
    task_id: str,
    num_envs: int,
    device: str,
    seed: int | None = None,
    cfg_transform: Callable[[ManagerBasedRlEnvCfg], None] | None = None,
):
    """Build the ``ManagerBasedRlEnv`` of a registered task id; ``cfg_transform`` edits its config first. Says so
    first when kernels must be compiled."""
    notice = kernel_cache_notice(device)
    if notice is not None:
        print(notice, file=sys.stderr, flush=True)
    _check_task_id(task_id)
    if seed is not None:
        torch.manual_seed(seed)
    return gymnasium.make(task_id, num_envs=num_envs, device=device, cfg_transform=cfg_transform).unwrapped
