"""The learner configs as Hydra's ``agent`` tree: ``python train.py task=tac_loco agent.algorithm.beta_steps=3000``.

Each task registers a learner-config factory beside its env config (``register_task``); here every Hydra task file
(``tasks/task/<name>.yaml``) gets the factory's output for its env config as the config ``agent/<name>``, which the
root config selects with ``- optional agent: ${task}``. So every learner setting has a command-line key, Hydra's
struct mode rejects unknown ones naming them, ``--cfg job`` prints the tree, and each run's ``config.yaml`` keeps it.
The run settings (iterations, save interval, logger, ...) stay under ``train.``: they are left out of ``agent``.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

from hydra.core.config_store import ConfigStore
from omegaconf import DictConfig, OmegaConf

from tac_loco.env_tree import check_like_default
from tac_loco.run_checks import RunConfigError

RUN_KEYS = ("seed", "max_iterations", "save_interval", "experiment_name", "run_name", "logger", "print_model", "tf32",
            "cuda_graph", "cuda_graph_update")
"""Keys of a learner config that ``train.py`` sets from ``train.*`` and ``seed``, not from ``agent``."""


def agent_defaults(task_id: str) -> dict[str, Any]:
    """The learner config registered with ``task_id``, built from its env config, without the run keys."""
    from tac_loco.envs.registry import rl_cfg
    from tac_loco.launch import task_env_cfg

    env_cfg = task_env_cfg(task_id)  # imports tac_loco.tasks, which registers the learner configs
    learner = rl_cfg(task_id)(env_cfg)
    return {key: value for key, value in learner.items() if key not in RUN_KEYS}


def register_agent_group(task_dir: Path) -> None:
    """Store ``agent/<name>`` for every task file of ``task_dir`` whose task has a learner config."""
    import tac_loco.tasks  # noqa: F401  (registers the task ids and their learner configs)
    from tac_loco.envs.registry import rl_cfg_task_ids
    from tac_loco.launch import task_file_ids

    store = ConfigStore.instance()
    for name, task_id in task_file_ids(task_dir).items():
        if task_id in rl_cfg_task_ids():
            store.store(group="agent", name=name, node=agent_defaults(task_id))


def check_agent_types(agent: DictConfig | dict, defaults: dict[str, Any], prefix: str = "agent") -> None:
    """Fail naming the key when an override changed a value's type (an int where a float was is fine) or added a key
    the task's learner does not have (``+agent...``, a ``schedule`` preset made for another task)."""
    unknown = sorted(set(agent) - set(defaults))
    if unknown:
        raise RunConfigError(
            f"{prefix}.{unknown[0]} is not a setting of this task's learner; allowed under {prefix}: {sorted(defaults)}"
        )
    for key, default in defaults.items():
        value = agent[key]
        name = f"{prefix}.{key}"
        if isinstance(default, dict):
            check_agent_types(value, default, name)
        else:
            check_like_default(value, default, name)


def learner_cfg(cfg: DictConfig, **run: Any) -> dict[str, Any]:
    """The learner config of a composed run config: its ``agent`` tree, type-checked, plus the run keys."""
    if "agent" not in cfg or cfg.agent is None:
        raise RunConfigError(f"task={cfg.task.name} ({cfg.task.id}) registers no learner config, so it cannot train")
    agent: dict[str, Any] = OmegaConf.to_container(cfg.agent, resolve=True)  # type: ignore[assignment]  # DictConfig -> dict
    check_agent_types(agent, agent_defaults(cfg.task.id))
    return {**agent, **run}
