"""Checks of the Hydra run config that need no simulation, run by every entry point before anything is built.

Each error names the key as the user typed it (``env.num_envs``) and the allowed values, so a typo costs seconds,
not a 30-second env build. ``null`` keeps its documented meaning (a device-dependent default); 0 or a negative
count is an error, never "use the default".
"""

from __future__ import annotations

import math
import re
import sys
from collections.abc import Iterator
from contextlib import contextmanager
from typing import Any

from omegaconf import DictConfig

from tac_loco.utils.atomic import check_writable_output

POSITIVE_INTS: dict[str, bool] = {
    "env.num_envs": True,
    "train.max_iterations": True,
    "train.save_interval": False,
    "play.steps": False,
    "play.logged_envs": False,
    "eval.episodes": False,
}
"""Keys that must be an integer >= 1; True where ``null`` is allowed (it selects the device's default)."""
DEVICE_PATTERN = re.compile(r"^(auto|cpu|cuda(:\d+)?)$")
OUTPUT_FILES = {
    "train": (),
    "play": ("play.rrd", "play.usd"),
    "evaluate": ("eval.out", "eval.plot"),
}
"""Output files each entry point writes, checked for a writable folder before the run starts."""


class RunConfigError(ValueError):
    """A run-config value outside its allowed range; the message names the key."""


def _lookup(cfg: DictConfig, key: str) -> tuple[bool, Any]:
    node: Any = cfg
    for part in key.split("."):
        if node is None or part not in node:
            return False, None
        node = node[part]
    return True, node


def check_positive_int(key: str, value: Any, allow_null: bool) -> int | None:
    """``value`` as an int >= 1 (``None`` when allowed), else ``RunConfigError`` naming ``key``."""
    if value is None:
        if allow_null:
            return None
        raise RunConfigError(f"{key}=null is not allowed; give an integer >= 1")
    if isinstance(value, bool) or not isinstance(value, int):
        raise RunConfigError(f"{key}={value!r} must be an integer >= 1{' or null' if allow_null else ''}")
    if value < 1:
        default = " (null selects the default)" if allow_null else ""
        raise RunConfigError(f"{key}={value} must be >= 1{default}")
    return value


def check_run_cfg(cfg: DictConfig, entry: str) -> None:
    """Validate the keys ``entry`` (``train``, ``play`` or ``evaluate``) reads; raises ``RunConfigError``."""
    if entry not in OUTPUT_FILES:
        raise ValueError(f"unknown entry point {entry!r}; allowed: {sorted(OUTPUT_FILES)}")
    for key, allow_null in POSITIVE_INTS.items():
        present, value = _lookup(cfg, key)
        if present:
            check_positive_int(key, value, allow_null)
    present, seed = _lookup(cfg, "seed")
    if present and (isinstance(seed, bool) or not isinstance(seed, int) or seed < 0):
        raise RunConfigError(f"seed={seed!r} must be an integer >= 0")
    present, device = _lookup(cfg, "sim.device")
    if present and not (isinstance(device, str) and DEVICE_PATTERN.match(device)):
        raise RunConfigError(f"sim.device={device!r} must be one of auto, cpu, cuda, cuda:N")
    present, minutes = _lookup(cfg, "train.max_minutes")
    if present and minutes is not None:
        if isinstance(minutes, bool) or not isinstance(minutes, int | float) or not math.isfinite(minutes):
            raise RunConfigError(f"train.max_minutes={minutes!r} must be a positive number of minutes or null")
        if minutes <= 0:
            raise RunConfigError(f"train.max_minutes={minutes} must be > 0 (null: no time budget)")
    _, graph_managers = _lookup(cfg, "env.graph_managers")
    _, whole_rollout = _lookup(cfg, "train.cuda_graph")
    if graph_managers is True and whole_rollout is True:
        raise RunConfigError(
            "env.graph_managers=true and train.cuda_graph=true exclude each other: the captured rollout already "
            "replays the managers; set one of them false"
        )
    for key in OUTPUT_FILES[entry]:
        present, path = _lookup(cfg, key)
        if present:
            try:
                check_writable_output(key, path)
            except ValueError as error:
                raise RunConfigError(str(error)) from error


@contextmanager
def input_errors_exit() -> Iterator[None]:
    """Around an entry point's work: a config or input mistake (``RunConfigError``, a missing file) prints its one-line
    message, which names the key, and exits with status 2; a traceback would only bury the line."""
    try:
        yield
    except (RunConfigError, FileNotFoundError) as error:
        print(f"error: {error}", file=sys.stderr, flush=True)
        raise SystemExit(2) from None

