"""``KEY=VALUE`` command-line options (the benchmarks' ``--physics``, ``--solver-option``, ``--mjw-option``)."""

from __future__ import annotations

import json
from typing import Any


def parse_assignment(item: str) -> tuple[str, Any]:
    """``KEY=VALUE`` with VALUE read as JSON (numbers, true/false, lists) or else kept as a string."""
    if "=" not in item:
        raise ValueError(f"{item!r} is not KEY=VALUE")
    key, text = item.split("=", 1)
    try:
        return key, json.loads(text)
    except json.JSONDecodeError:
        return key, text


def assign_fields(target: Any, assignments: list[str], option: str) -> dict[str, Any]:
    """Set each ``KEY=VALUE`` of ``assignments`` on ``target`` (a config dataclass) and return them as a dict; a
    key that is not one of its fields is refused naming ``option`` and the allowed keys, before anything is set."""
    pairs = dict(map(parse_assignment, assignments))
    fields = sorted(vars(target))
    for key in pairs:
        if key not in fields:
            raise ValueError(f"{option} {key!r} is not a field of {type(target).__name__}; allowed: {fields}")
    for key, value in pairs.items():
        setattr(target, key, value)
    return pairs
