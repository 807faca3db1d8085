"""Turning term configs into callables, shared by every manager.

Resolution is split in two so configuration mistakes surface before the (slow) simulation is built:
``resolve_term`` checks a config on its own (the function exists, ``params`` fit its signature) and ``TermSpec.build``
later binds it to the env (class terms are instantiated there).
"""

from __future__ import annotations

import importlib
import inspect
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any, Generic, TypeVar

import torch

from tac_loco.managers.manager_term_cfg import ManagerTermCfg
from tac_loco.utils.names import name_ids

if TYPE_CHECKING:
    from tac_loco.envs.manager_based_rl_env import ManagerBasedRlEnv


CfgT = TypeVar("CfgT", bound=ManagerTermCfg)
"""A term's config class, so managers read the fields of their own term configs (e.g. a reward's ``weight``)."""


class TermCfgError(ValueError):
    """A term config that cannot work; raised at construction and naming the group, term and key."""


class TermError(RuntimeError):
    """A term raised while running; the message names the term so a failing step points at its config."""


@dataclass
class Term(Generic[CfgT]):
    """A term bound to an env: ``term(*args)`` calls it with its ``params`` and names it in any error."""

    label: str
    name: str
    cfg: CfgT
    call: Callable[..., Any]
    instance: object | None

    @property
    def func(self) -> Callable[..., Any] | type:
        """What the config names, resolved (a ``"module:attribute"`` string imported): the function or the class."""
        return self.call if self.instance is None else type(self.instance)

    def __call__(self, *args: Any) -> Any:
        return self._guarded("", self.call, *args, **self.cfg.params)

    def reset(self, env_mask: torch.Tensor) -> Any:
        """Forward an env reset (``env_mask`` (N,) bool, the envs starting a new episode) to a class term that keeps
        per-env state; function terms have none. The hook must not read the mask back to the host."""
        reset = getattr(self.instance, "reset", None)
        return None if reset is None else self._guarded(" reset()", reset, env_mask)

    def invoke(self, method: str, *args: Any) -> Any:
        """Call another method of a class term (e.g. a command's ``update``) under the same error naming."""
        return self._guarded(f" {method}()", getattr(self.instance, method), *args)

    def _guarded(self, where: str, func: Callable[..., Any], *args: Any, **kwargs: Any) -> Any:
        try:
            return func(*args, **kwargs)
        except TermError:
            raise
        except Exception as error:
            raise TermError(f"{self.label}{where} raised {type(error).__name__}: {error}") from error


@dataclass(frozen=True)
class TermSpec(Generic[CfgT]):
    """A term config that passed the static checks, not yet bound to an env."""

    label: str
    name: str
    cfg: CfgT
    func: Callable[..., Any] | type
    method: str

    def build(self, env: ManagerBasedRlEnv) -> Term[CfgT]:
        if not isinstance(self.func, type):
            return Term(self.label, self.name, self.cfg, self.func, None)
        try:
            instance = self.func(self.cfg, env)
        except TermError:
            raise
        except Exception as error:
            raise TermError(
                f"{self.label}: building {self.func.__qualname__} raised {type(error).__name__}: {error}"
            ) from error
        return Term(self.label, self.name, self.cfg, getattr(instance, self.method), instance)


def resolve_term(
    label: str,
    name: str,
    cfg: CfgT,
    positional: Sequence[str],
    method: str = "__call__",
    base: type | None = None,
) -> TermSpec[CfgT]:
    """Check one term config: ``func`` resolves, takes ``positional`` first, and accepts exactly its ``params``.

    Args:
        label: How errors name the term, e.g. ``"reward term 'loco/upright'"``.
        name: The term's key in its group.
        cfg: The term config.
        positional: Names of the arguments the manager passes before the params (for messages and counting).
        method: For class terms, the method the manager calls each time.
        base: A class the term must subclass (action and command terms), or None for any function or class.
    """
    func = _import(label, cfg.func) if isinstance(cfg.func, str) else cfg.func
    is_class = isinstance(func, type)
    if base is not None and not (isinstance(func, type) and issubclass(func, base)):
        raise TermCfgError(f"{label}: func must be a subclass of {base.__qualname__}, got {func!r}")
    if not callable(func):
        raise TermCfgError(f"{label}: func {func!r} is not callable; give a function, a class or 'module:attribute'")
    if isinstance(func, type) and not any(method in vars(klass) for klass in func.__mro__[:-1]):
        raise TermCfgError(f"{label}: class {func.__qualname__} defines no {method}()")
    target = getattr(func, method) if is_class else func
    _check_signature(label, target, cfg.params, positional, skip=len(positional) + int(is_class))
    return TermSpec(label, name, cfg, func, method)


def joint_ids(label: str, names: Sequence[str], allowed: Sequence[str]) -> list[int]:
    """Indices of ``names`` in the simulation's actuated-joint order ``allowed``; a typo names the allowed joints."""
    try:
        return name_ids(names, allowed)
    except ValueError as error:
        raise TermCfgError(f"{label}: {error}") from error


def joint_index(env: ManagerBasedRlEnv, joint_names: Sequence[str] | None = None) -> slice | torch.Tensor:
    """Columns of the env's (num_envs, num_joints) joint arrays for ``joint_names`` (None: every actuated joint),
    resolved once per name tuple by the simulation: a slice when contiguous, else an index tensor on the device."""
    return env.sim.joint_index(None if joint_names is None else tuple(joint_names))


def _import(label: str, path: str) -> Any:
    module_name, _, attribute = path.partition(":")
    if not module_name or not attribute:
        raise TermCfgError(f"{label}: func string '{path}' must look like 'package.module:attribute'")
    try:
        target: Any = importlib.import_module(module_name)
        for part in attribute.split("."):
            target = getattr(target, part)
    except (ImportError, AttributeError) as error:
        raise TermCfgError(f"{label}: cannot resolve func '{path}': {error}") from error
    return target


def _check_signature(
    label: str, target: Callable[..., Any], params: dict[str, Any], positional: Sequence[str], skip: int
) -> None:
    qualname = getattr(target, "__qualname__", repr(target))
    rest = _after_positional(list(inspect.signature(target).parameters.values()), skip)
    if rest is None:
        raise TermCfgError(f"{label}: {qualname} must take ({', '.join(positional)}) as its first arguments")
    named = {p.name: p for p in rest if p.kind in (p.POSITIONAL_OR_KEYWORD, p.KEYWORD_ONLY)}
    if not any(p.kind is p.VAR_KEYWORD for p in rest):
        unknown = [key for key in params if key not in named]
        if unknown:
            raise TermCfgError(f"{label}: unknown params key(s) {unknown} for {qualname}; allowed: {list(named)}")
    missing = [key for key, p in named.items() if p.default is p.empty and key not in params]
    if missing:
        raise TermCfgError(f"{label}: params is missing {missing} required by {qualname}; allowed: {list(named)}")


def _after_positional(parameters: list[inspect.Parameter], count: int) -> list[inspect.Parameter] | None:
    """The parameters left for ``params`` once ``count`` positional arguments are bound; None if they cannot be."""
    for index, parameter in enumerate(parameters):
        if index == count:
            return parameters[index:]
        if parameter.kind is parameter.VAR_POSITIONAL:
            return parameters[index + 1 :]
        if parameter.kind not in (parameter.POSITIONAL_ONLY, parameter.POSITIONAL_OR_KEYWORD):
            return None
    return [] if len(parameters) == count else None
