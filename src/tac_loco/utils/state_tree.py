"""The run-time state an env (and a learner) holds, found by walking its objects: for snapshots and CUDA graphs."""

from __future__ import annotations

from collections.abc import Collection, Mapping
from typing import Any

import torch
from tensordict import TensorDict

StateEntry = tuple[str, Any, Any, Any]
"""(path, owner, key, value): ``value`` is ``owner[key]`` (a dict, TensorDict, list or tuple) or ``owner.key``."""


def walk_state(roots: Mapping[str, Any], skipped: Collection[str], scalars: bool) -> list[StateEntry]:
    """Every tensor reachable from ``roots`` (path prefix -> object), and with ``scalars`` every bool / int / float
    attribute or dict value, sorted by path (``env.obs_buf.policy``).

    The walk follows dicts, TensorDicts, lists and tuples, and the attributes (except ``skipped``) of tac-loco objects
    that are not configs (``*Cfg``); objects of other packages (torch modules, rsl_rl's helpers) are not entered.
    Each object is visited once."""
    found: list[StateEntry] = []
    seen: set[int] = set()

    def visit(obj: Any, path: str) -> None:
        if id(obj) in seen:
            return
        seen.add(id(obj))
        if isinstance(obj, dict | TensorDict):
            items = list(obj.items())
        elif isinstance(obj, list | tuple):
            items = list(enumerate(obj))
        elif _is_stateful(obj):
            items = [(key, value) for key, value in vars(obj).items() if key not in skipped]
        else:
            return
        for key, value in items:
            child = f"{path}.{key}"
            scalar = scalars and isinstance(value, bool | int | float) and not isinstance(obj, list | tuple)
            if isinstance(value, torch.Tensor) or scalar:
                found.append((child, obj, key, value))
            else:
                visit(value, child)

    for name, root in roots.items():
        visit(root, name)
    return sorted(found, key=lambda entry: entry[0])


def _is_stateful(obj: Any) -> bool:
    """tac-loco objects that may hold run-time state; configs (``*Cfg``) are data, not state, and neither is a class
    that says so with ``holds_state = False`` (a captured CUDA graph: its outputs belong to the graph)."""
    kind = type(obj)
    return (kind.__module__.startswith("tac_loco") and hasattr(obj, "__dict__") and not kind.__name__.endswith("Cfg")
            and getattr(kind, "holds_state", True))
