"""Finding the Warp arrays inside (nested) dataclasses, such as MuJoCo Warp's ``Model`` and ``Data``."""

from __future__ import annotations

import dataclasses
from typing import Any

import warp as wp


def dataclass_arrays(obj: Any, path: str) -> list[tuple[str, wp.array]]:
    """(dotted path, array) of every non-empty Warp array field of ``obj`` and its nested dataclasses."""
    found = []
    for field in dataclasses.fields(obj):
        value = getattr(obj, field.name)
        if isinstance(value, wp.array) and value.size > 0:
            found.append((f"{path}.{field.name}", value))
        elif dataclasses.is_dataclass(value):
            found += dataclass_arrays(value, f"{path}.{field.name}")
    return found
