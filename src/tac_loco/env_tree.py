"""The env configs as Hydra's ``env`` tree: ``python train.py task=tac_loco env.episode_length_s=15``.

Every Hydra task file (``tasks/task/<name>.yaml``) gets the plain data of its task's env config (the dataclasses
its Python factory builds) as the config ``env/<name>``, which the root config selects with ``- optional env:
${task}``, as ``tac_loco.agent_cfg`` does for the learner. So reward weights, term params, command and event ranges,
observation noise and scales, the episode length and the scene's physics, object and tactile numbers all have a
command-line key; Hydra's struct mode rejects unknown keys naming them; ``--cfg job`` prints the tree; each run's
``config.yaml`` and checkpoints keep it. The values come from the factories only: no YAML repeats them.

Our choices:

* Only plain data is in the tree: numbers, strings, booleans, null, lists, and dicts and dataclasses of them. A
  term's ``func`` (a function or class), file paths (the robot's MJCF: a saved tree must not pin one checkout's
  absolute path) and any other object stay in Python and have no key.
* The run sets a few fields of the env config, so they have no key here either: ``env.num_envs`` (the run's env
  count, null by default) sets ``scene.num_envs``, ``sim.device`` sets ``scene.device``, the run's ``seed`` seeds
  torch (the config's own ``seed`` stays null).
* The tree edits the task's config; it cannot add a term, a param or a dict entry the factory did not write, and a
  list of dataclasses keeps its length. Tuples come back as tuples, an int where a float was as a float.

``env_cfg_transform(cfg)`` checks a run config's tree against the task's config (an error names the key, the given
value and the expected type) and returns the ``make_task_env`` hook that applies it to the fresh config, before the
scene is built.
"""

from __future__ import annotations

import contextlib
import dataclasses
import functools
import types
import typing
from collections.abc import Callable, Mapping
from pathlib import Path
from typing import TYPE_CHECKING, Any

from hydra.core.config_store import ConfigStore
from omegaconf import DictConfig, OmegaConf

from tac_loco.managers.manager_term_cfg import ManagerTermCfg
from tac_loco.run_checks import RunConfigError

if TYPE_CHECKING:
    from tac_loco.envs import ManagerBasedRlEnvCfg

CfgTransform = Callable[["ManagerBasedRlEnvCfg"], None]
RUN_KEYS = ("num_envs",)
"""Keys of Hydra's ``env`` tree that are run settings (``tasks/config.yaml``), not fields of the env config."""
RUN_SET_FIELDS = {
    "seed": "the run's seed= seeds torch",
    "scene.num_envs": "env.num_envs sets it",
    "scene.device": "sim.device sets it",
}
"""Fields of the env config the run sets, left out of the tree, and what sets them (named in the errors)."""
PLURALS = {bool: "booleans", int: "integers", float: "floats", str: "strings", int | float: "numbers"}
"""How the errors name the items of an expected list."""
_OMIT = object()
"""What ``_plain`` returns for a value that is not plain data."""


def env_tree(cfg: Any) -> dict[str, Any]:
    """The plain data of an env config (a ``ManagerBasedRlEnvCfg``) as nested dicts and lists, the scene last (it
    is most of the tree; the terms come first in ``--cfg job``)."""
    tree = _plain(cfg, "")
    return {key: value for key, value in tree.items() if key != "scene"} | {"scene": tree["scene"]}


def register_env_group(task_dir: Path) -> None:
    """Store ``env/<name>`` for every task file of ``task_dir`` whose task id is registered."""
    from tac_loco.launch import task_env_cfg, task_file_ids, task_ids

    store = ConfigStore.instance()
    for name, task_id in task_file_ids(task_dir).items():
        if task_id in task_ids():
            store.store(group="env", name=name, node=env_tree(task_env_cfg(task_id)))


def env_settings(tree: Mapping[str, Any]) -> dict[str, Any]:
    """An ``env`` tree of a run config (composed, or saved in a checkpoint) without its run keys."""
    return {key: value for key, value in tree.items() if key not in RUN_KEYS}


def hydra_env_tree(cfg: DictConfig) -> dict[str, Any]:
    """The env settings of a composed run config (empty when its task file has no env tree)."""
    if cfg.get("env") is None:
        return {}
    return env_settings(typing.cast(dict[str, Any], OmegaConf.to_container(cfg.env, resolve=True)))


def env_cfg_transform(cfg: DictConfig) -> CfgTransform:
    """Check the run config's env tree against its task's env config now, before anything is built (raises
    ``RunConfigError`` naming the key), and return the ``make_task_env`` hook that applies it."""
    from tac_loco.launch import task_env_cfg

    tree = hydra_env_tree(cfg)
    apply_env_tree(task_env_cfg(cfg.task.id), tree)
    return functools.partial(apply_env_tree, tree=tree)


def run_env_changes(cfg: DictConfig) -> dict[str, Any]:
    """``env_tree_changes`` of a composed run config's env tree against its task's: what a result was measured
    under beyond the task's own settings."""
    from tac_loco.launch import task_env_cfg

    return env_tree_changes(env_settings(env_tree(task_env_cfg(cfg.task.id))), hydra_env_tree(cfg))


def apply_env_tree(cfg: ManagerBasedRlEnvCfg, tree: Mapping[str, Any]) -> None:
    """Set the values of ``tree`` (all of ``env_tree(cfg)`` or part of it) on ``cfg`` in place; nested dataclasses
    that change are replaced (``dataclasses.replace``: frozen ones too, their checks run again)."""
    changed = _fields_changed(cfg, tree, "")
    for name, value in changed.items():
        setattr(cfg, name, value)


def physics_settings(cfg: Any) -> dict[str, Any]:
    """The plain data of an env config's ``scene.physics`` (solver, contact and step settings), as exports keep it."""
    return dict(_plain(cfg.scene.physics, "scene.physics"))


def physics_differences(trained: Mapping[str, Any], cfg: Any) -> list[str]:
    """``env_tree_differences`` between the physics settings a policy learnt in and an env config's."""
    return env_tree_differences({"scene": {"physics": trained}}, {"scene": {"physics": physics_settings(cfg)}})


def env_tree_differences(trained: Mapping[str, Any], current: Mapping[str, Any]) -> list[str]:
    """The keys whose values differ between two env trees, each as ``env.<key>: trained <value>, here <value>``."""
    differing = _differing(trained, current, "")
    return [f"{_key(path)}: trained {_shown(old)}, here {_shown(new)}" for path, old, new in differing]


def env_tree_changes(default: Mapping[str, Any], current: Mapping[str, Any]) -> dict[str, Any]:
    """``{"env.<key>": value}`` for each leaf of ``current`` that differs from ``default`` (e.g. a task's env tree
    against a run's), so that a result records the settings it was measured under beyond its task's."""
    return {_key(path): new for path, _, new in _differing(default, current, "") if new is not _OMIT}


def _differing(old_tree: Mapping[str, Any], new_tree: Mapping[str, Any], path: str) -> list[tuple[str, Any, Any]]:
    """(dotted path, old value, new value) of every leaf that differs; ``_OMIT`` for a side that lacks it."""
    differences = []
    for key in [*old_tree, *(key for key in new_tree if key not in old_tree)]:
        item_path = f"{path}.{key}" if path else str(key)
        old, new = old_tree.get(key, _OMIT), new_tree.get(key, _OMIT)
        if isinstance(old, Mapping) and isinstance(new, Mapping):
            differences += _differing(old, new, item_path)
        elif old != new:
            differences.append((item_path, old, new))
    return differences


def _shown(value: Any) -> str:
    if value is _OMIT:
        return "absent"
    return "a mapping" if isinstance(value, Mapping) else repr(value)


def _plain(value: Any, path: str) -> Any:
    if dataclasses.is_dataclass(value) and not isinstance(value, type):
        return _plain_mapping(_data_fields(value), path)
    if isinstance(value, Mapping):
        return _plain_mapping(value, path)
    if isinstance(value, list | tuple):
        items = [_plain(item, f"{path}.{index}") for index, item in enumerate(value)]
        return _OMIT if any(item is _OMIT for item in items) else items
    if value is None or isinstance(value, bool | int | float | str):
        return value
    return _OMIT


def _data_fields(cfg: Any) -> dict[str, Any]:
    """A dataclass's fields, without a term's ``func`` (Python's even when written as a "module:name" string)."""
    return {
        field.name: getattr(cfg, field.name)
        for field in dataclasses.fields(cfg)
        if not (field.name == "func" and isinstance(cfg, ManagerTermCfg))
    }


def _plain_mapping(values: Mapping[str, Any], path: str) -> dict[str, Any]:
    plain = {}
    for key, item in values.items():
        item_path = f"{path}.{key}" if path else str(key)
        if item_path not in RUN_SET_FIELDS and (converted := _plain(item, item_path)) is not _OMIT:
            plain[key] = converted
    return plain


_FIELD_HINTS: dict[type, dict[str, Any]] = {}
"""``typing.get_type_hints`` of each dataclass type met, resolved once."""


def _field_hints(cls: type) -> dict[str, Any]:
    if cls not in _FIELD_HINTS:
        _FIELD_HINTS[cls] = typing.get_type_hints(cls)
    return _FIELD_HINTS[cls]


def _key(path: str) -> str:
    return f"env.{path}" if path else "env"


def _apply(current: Any, given: Any, hint: Any, path: str) -> Any:
    """``current`` with ``given`` set on it: ``current`` itself when nothing changes."""
    if given is None:
        if current is None or _allows_none(hint):
            return None
        raise _type_error(path, given, hint, current)
    if dataclasses.is_dataclass(current) and not isinstance(current, type):
        changed = _fields_changed(current, _mapping(given, path, current), path)
        return _replace(current, changed, path) if changed else current
    if isinstance(current, Mapping):
        return _apply_dict(current, _mapping(given, path, current), _dict_value_hint(hint), path)
    if isinstance(current, list | tuple) and any(_is_structured(item) for item in current):
        return _apply_structured_list(current, given, hint, path)
    expected = hint if _is_concrete(hint) else _kind_of(current)
    value = _coerce(given, expected, path, current)
    return current if type(value) is type(current) and value == current else value


def _fields_changed(current: Any, given: Mapping[str, Any], path: str) -> dict[str, Any]:
    """The fields of the dataclass ``current`` that ``given`` changes, with their new values."""
    hints = _field_hints(type(current))
    allowed = _plain(current, path)
    changed = {}
    for name, value in given.items():
        item_path = f"{path}.{name}" if path else str(name)
        if name not in allowed:
            is_field = name in {field.name for field in dataclasses.fields(current)}
            raise _unknown_key(item_path, allowed, is_field=is_field)
        new = _apply(getattr(current, name), value, hints.get(name, Any), item_path)
        if new is not getattr(current, name):
            changed[name] = new
    return changed


def _apply_dict(current: Mapping[str, Any], given: Mapping[str, Any], hint: Any, path: str) -> Mapping[str, Any]:
    allowed = _plain_mapping(current, path)
    changed = {}
    for key, value in given.items():
        item_path = f"{path}.{key}"
        if key not in allowed:
            raise _unknown_key(item_path, allowed, is_field=key in current)
        new = _apply(current[key], value, hint, item_path)
        if new is not current[key]:
            changed[key] = new
    return {**current, **changed} if changed else current


def _apply_structured_list(current: list | tuple, given: Any, hint: Any, path: str) -> list | tuple:
    """A list holding dataclasses or dicts: edited item by item, its length fixed."""
    if not isinstance(given, list | tuple) or len(given) != len(current):
        raise RunConfigError(
            f"{_key(path)}={given!r} must be a list of length {len(current)} like the default "
            f"{_plain(current, path)}: a list of configs keeps its length"
        )
    item_hint = _sequence_item_hints(hint, len(current))
    items = [
        _apply(item, new, item_hint[index], f"{path}.{index}")
        for index, (item, new) in enumerate(zip(current, given, strict=True))
    ]
    if all(new is old for new, old in zip(items, current, strict=True)):
        return current
    return type(current)(items)


def _replace(current: Any, changed: dict[str, Any], path: str) -> Any:
    try:
        return dataclasses.replace(current, **changed)
    except (TypeError, ValueError) as error:
        keys = ", ".join(_key(f"{path}.{name}") for name in changed)
        raise RunConfigError(f"{keys}: {type(current).__name__} refused the new value: {error}") from error


def _mapping(given: Any, path: str, current: Any) -> Mapping[str, Any]:
    if not isinstance(given, Mapping):
        raise RunConfigError(
            f"{_key(path)}={given!r} has type {type(given).__name__}; expected a mapping of keys "
            f"{sorted(_plain(current, path))}"
        )
    return given


def _unknown_key(path: str, allowed: Mapping[str, Any], is_field: bool) -> RunConfigError:
    if path in RUN_SET_FIELDS:
        return RunConfigError(f"{_key(path)} is not in the env tree: {RUN_SET_FIELDS[path]}")
    if is_field:
        return RunConfigError(f"{_key(path)} is not plain data (a function, class or path): it has no key to set")
    parent = _key(path.rpartition(".")[0])
    return RunConfigError(
        f"{_key(path)} is not a setting of this task's env config; allowed under {parent}: {sorted(allowed)}"
    )


def _is_structured(value: Any) -> bool:
    return isinstance(value, Mapping) or (dataclasses.is_dataclass(value) and not isinstance(value, type))


def _is_concrete(hint: Any) -> bool:
    return hint is not Any and hint is not None


def _allows_none(hint: Any) -> bool:
    return hint is Any or hint is type(None) or type(None) in typing.get_args(hint)


def _dict_value_hint(hint: Any) -> Any:
    args = typing.get_args(_without_none(hint))
    return args[1] if len(args) == 2 else Any


def _without_none(hint: Any) -> Any:
    members = [member for member in typing.get_args(hint) if member is not type(None)]
    return members[0] if _is_union(hint) and len(members) == 1 else hint


def _is_union(hint: Any) -> bool:
    return typing.get_origin(hint) in (typing.Union, types.UnionType)


def _sequence_item_hints(hint: Any, length: int) -> list[Any]:
    """The hint of each item of a tuple or list of ``length`` items (``Any`` where unknown)."""
    hint = _without_none(hint)
    args = typing.get_args(hint)
    if typing.get_origin(hint) not in (tuple, list) or not args:
        return [Any] * length
    if typing.get_origin(hint) is list or (len(args) == 2 and args[1] is Ellipsis):
        return [args[0]] * length
    return list(args) if len(args) == length else [Any] * length


def _kind_of(default: Any) -> Any:
    """The hint of a value without an annotation (a term's params): a number is an int or float (an int default
    takes either: params are plain numbers), a list's items are checked like the default's."""
    if isinstance(default, bool):
        return bool
    if isinstance(default, int):
        return int | float
    if isinstance(default, float | str):
        return type(default)
    if isinstance(default, list | tuple):
        kinds = {_kind_of(item) for item in default}
        if kinds == {int | float, float}:  # a list of ints and floats, like [0.0, 0.1, 3000, 7000], holds numbers
            kinds = {int | float}
        item = kinds.pop() if len(kinds) == 1 else Any
        return types.GenericAlias(tuple, (item, ...)) if isinstance(default, tuple) else types.GenericAlias(list, item)
    return Any


def check_like_default(value: Any, default: Any, key: str) -> Any:
    """``value`` as a setting whose default is ``default`` takes it (a float from an int, a tuple from a list), else
    ``RunConfigError`` naming ``key``, the full dotted name. The check of settings without a type hint: term params
    here, the learner's ``agent`` tree (``tac_loco.agent_cfg``)."""
    return _coerced(value, _kind_of(default), key, default)


def _coerce(value: Any, hint: Any, path: str, default: Any) -> Any:
    """``value`` as ``hint`` describes it (tuples from lists, floats from ints), else ``RunConfigError``."""
    return _coerced(value, hint, _key(path), _plain(default, path))


def _coerced(value: Any, hint: Any, key: str, default: Any) -> Any:
    try:
        return _as(value, hint)
    except _Mismatch:
        raise _named_type_error(key, value, hint, default) from None


class _Mismatch(Exception):
    """A value that does not fit a type hint (turned into a ``RunConfigError`` naming the key)."""


def _as(value: Any, hint: Any) -> Any:
    if hint is Any:
        return value
    if _is_union(hint):
        for member in typing.get_args(hint):
            with contextlib.suppress(_Mismatch):
                return _as(value, member)
        raise _Mismatch
    if hint is type(None):
        if value is None:
            return None
        raise _Mismatch
    origin = typing.get_origin(hint)
    if origin in (tuple, list):
        if not isinstance(value, list | tuple):
            raise _Mismatch
        args = typing.get_args(hint)
        if origin is tuple and args and args[-1] is not Ellipsis and len(args) != len(value):
            raise _Mismatch
        items = [
            _as(item, item_hint) for item, item_hint in zip(value, _sequence_item_hints(hint, len(value)), strict=True)
        ]
        return origin(items)
    if hint is bool:
        if isinstance(value, bool):
            return value
        raise _Mismatch
    if hint is int or hint is float:
        if isinstance(value, bool) or not isinstance(value, int | float) or (hint is int and isinstance(value, float)):
            raise _Mismatch
        return hint(value)
    if hint is str and isinstance(value, str):
        return value
    raise _Mismatch


def _type_error(path: str, value: Any, hint: Any, default: Any) -> RunConfigError:
    return _named_type_error(_key(path), value, hint, _plain(default, path))


def _named_type_error(key: str, value: Any, hint: Any, default: Any) -> RunConfigError:
    like = f" like the default {default!r}" if default is not None else " (the default is null)"
    return RunConfigError(f"{key}={value!r} has type {type(value).__name__}; expected {_describe(hint)}{like}")


def _describe(hint: Any) -> str:
    """A type hint in words, as the errors name the expected type: ``float``, ``a list of 2 floats or null``."""
    if _is_union(hint):
        members = [member for member in typing.get_args(hint) if member is not type(None)]
        described = "number" if set(members) == {int, float} else " or ".join(_describe(m) for m in members)
        return f"{described} or null" if len(members) < len(typing.get_args(hint)) else described
    origin = typing.get_origin(hint)
    if origin in (tuple, list):
        args = typing.get_args(hint)
        items = [arg for arg in args if arg is not Ellipsis]
        noun = PLURALS.get(items[0], "items") if len(set(items)) == 1 else "items"
        fixed = origin is tuple and items and Ellipsis not in args
        return f"a list of {len(items)} {noun}" if fixed else f"a list of {noun}"
    return getattr(hint, "__name__", str(hint))
