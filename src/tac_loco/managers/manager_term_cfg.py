"""The base of every term config: what to call and with which keyword arguments."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any


@dataclass(kw_only=True)
class ManagerTermCfg:
    """One named term of a manager.

    ``func`` is either a function ``func(env, ..., **params)`` or a class built once as ``func(cfg, env)`` whose
    instance is then called like the function (and may define ``reset(env_mask)``). A ``"module:attribute"`` string
    is imported at construction, so configs can name terms from YAML or the command line. ``params`` are checked
    against the called signature at construction, so a misspelt key fails before the simulation is built.
    """

    func: Callable[..., Any] | type | str
    params: dict[str, Any] = field(default_factory=dict)
