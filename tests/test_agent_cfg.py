"""Hydra's agent tree: every learner setting has a command-line key that reaches the algorithm; mistakes are named."""

from pathlib import Path

import pytest
import torch
from hydra import compose, initialize_config_dir
from hydra.errors import ConfigCompositionException

import train  # noqa: F401  (registers the agent group)
from tac_loco.agent_cfg import RUN_KEYS, learner_cfg
from tac_loco.launch import make_task_env
from tac_loco.rl.runner import TacLocoRunner
from tac_loco.run_checks import RunConfigError

ROOT = Path(__file__).resolve().parents[1]


def config(*overrides: str):
    with initialize_config_dir(config_dir=str(ROOT / "tasks"), version_base=None):
        return compose(config_name="config", overrides=["sim.device=cpu", *overrides])


def test_agent_overrides_reach_the_algorithm():
    cfg = config("agent.algorithm.beta_steps=123", "agent.algorithm.learning_rate=5e-4", "agent.actor.latent_dim=48")
    learner = learner_cfg(cfg, max_iterations=1, logger="tensorboard")
    env = make_task_env(cfg.task.id, 2, "cpu", seed=0)
    runner = TacLocoRunner(env, learner, log_dir=None, device="cpu", run_config={})
    assert runner.alg.beta_steps == 123
    assert runner.alg.learning_rate == pytest.approx(5e-4)
    actor = getattr(runner.alg, "_raw_actor", runner.alg.actor)
    assert [m for m in actor.history_encoder.modules() if isinstance(m, torch.nn.Linear)][-1].out_features == 48


def test_every_task_with_a_learner_has_an_agent_tree_without_run_keys():
    for task_file in sorted((ROOT / "tasks" / "task").glob("*.yaml")):
        agent = config(f"task={task_file.stem}").agent
        assert agent is not None and "algorithm" in agent, task_file.stem
        assert not set(RUN_KEYS) & set(agent), task_file.stem


def test_unknown_agent_key_is_named():
    with pytest.raises(ConfigCompositionException, match="agent.algorithm.nope"):
        config("agent.algorithm.nope=1")


def test_wrong_type_is_named_before_the_env_is_built():
    with pytest.raises(RunConfigError, match=r"agent\.algorithm\.learning_rate='abc' has type str; expected float"):
        learner_cfg(config("agent.algorithm.learning_rate=abc"))


def test_the_short_schedule_scales_every_iteration_count_and_the_command_line_still_wins():
    paper, short = config(), config("schedule=short")
    assert paper.train.max_iterations is None and paper.agent.algorithm.beta_steps == 9000
    assert short.train.max_iterations == 2000 and short.agent.algorithm.beta_steps == 1800
    assert list(short.agent.algorithm.roa_coef_schedule) == [0.0, 0.1, 600, 1400]
    assert {k: v for k, v in short.agent.items() if k != "algorithm"} == {
        k: v for k, v in paper.agent.items() if k != "algorithm"
    }
    assert config("schedule=short", "train.max_iterations=7").train.max_iterations == 7
    learner = learner_cfg(short, max_iterations=short.train.max_iterations)
    assert learner["algorithm"]["beta_steps"] == 1800 and learner["max_iterations"] == 2000


def test_a_schedule_made_for_another_learner_is_refused_naming_the_key():
    with pytest.raises(RunConfigError, match=r"agent.algorithm.beta_steps is not a setting of this task's learner"):
        learner_cfg(config("task=go2_flat", "schedule=short"))


def test_a_list_setting_checks_its_items_like_the_env_tree():
    with pytest.raises(
        RunConfigError, match=r"agent\.algorithm\.roa_coef_schedule=\[0\.0, 'x', 600, 1400\] has type list; expected"
    ):
        learner_cfg(config("agent.algorithm.roa_coef_schedule=[0.0,x,600,1400]"))
    learner = learner_cfg(config("agent.algorithm.learning_rate=1"))
    assert learner["algorithm"]["learning_rate"] == 1
