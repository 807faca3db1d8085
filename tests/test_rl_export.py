"""Exported TorchScript and ONNX policies match the torch actor's deployment (history) path; the JSON spec."""

from __future__ import annotations

import importlib
import json

import gymnasium
import numpy as np
import pytest
import torch
from onnx.reference import ReferenceEvaluator
from test_rl_fake_env import FakeTwoGroupEnv

from tac_loco.envs.registry import make_env
from tac_loco.rl import TacLocoActor, export_policy, tac_loco_train_cfg
from tac_loco.rl.checkpoint import load_inference_policy
from tac_loco.rl.export import export_env_policy
from tac_loco.robots.go2_wx250s import ACTUATED_JOINTS
from tac_loco.tasks.tac_loco import TASK_IDS


def _trained_looking_actor(tactile: bool, gripper: bool) -> tuple[TacLocoActor, FakeTwoGroupEnv]:
    """An actor with non-trivial normalisation statistics, so the export must carry them."""
    torch.manual_seed(3)
    cfg = tac_loco_train_cfg(tactile=tactile, gripper=gripper)
    env = FakeTwoGroupEnv(num_envs=7, num_actions=19 if gripper else 18, tactile=tactile)
    actor_cfg = {k: v for k, v in cfg["actor"].items() if k != "class_name"}
    actor = TacLocoActor(env.get_observations(), cfg["obs_groups"], "actor", env.num_actions, **actor_cfg)
    stats = env.get_observations().apply(lambda x: 3.0 * x + 1.5)
    actor.update_normalization(stats)
    actor.eval()
    return actor, env


@pytest.mark.parametrize(("tactile", "gripper"), [(True, True), (False, False)])
def test_exported_policies_match_torch(tmp_path, tactile: bool, gripper: bool) -> None:
    actor, env = _trained_looking_actor(tactile, gripper)
    default_pose = {joint: 0.1 * i for i, joint in enumerate(ACTUATED_JOINTS)}
    paths = export_policy(actor, tmp_path, action_scale=0.25, default_joint_pos=default_pose)
    obs = env.get_observations()
    groups = ["policy", *(["tactile"] if tactile else []), "history"]
    flat = torch.cat([obs[g] for g in groups], dim=-1)
    with torch.no_grad():
        expected = actor(obs)

    scripted = torch.jit.load(str(paths["torchscript"]))
    torch.testing.assert_close(scripted(flat), expected)
    (onnx_actions,) = ReferenceEvaluator(str(paths["onnx"])).run(None, {"obs": flat.numpy()})
    np.testing.assert_allclose(onnx_actions, expected.numpy(), rtol=1e-4, atol=1e-5)

    spec = json.loads(paths["spec"].read_text())
    assert spec["control_hz"] == 50 and spec["input"]["dim"] == flat.shape[1]
    assert [s["name"] for s in spec["input"]["segments"]] == ["proprio_commands", *groups[1:-1], "history"]
    for segment, group in zip(spec["input"]["segments"], groups, strict=True):
        assert segment["dim"] == obs[group].shape[1]
    first = spec["input"]["segments"][0]["normalization"]
    np.testing.assert_allclose(first["mean"], actor.obs_normalizer.mean.numpy(), rtol=1e-6)
    num_actions = 19 if gripper else 18
    assert spec["actions"]["joints"] == list(ACTUATED_JOINTS[:num_actions])
    assert spec["actions"]["scale"] == [0.25] * num_actions
    assert spec["actions"]["default_joint_pos"] == [default_pose[j] for j in ACTUATED_JOINTS[:num_actions]]


def test_export_rejects_a_mismatched_action_mapping(tmp_path) -> None:
    actor, _ = _trained_looking_actor(tactile=False, gripper=True)
    with pytest.raises(ValueError, match="Default pose"):
        export_policy(actor, tmp_path, action_scale=0.25, default_joint_pos=[0.0] * 18)


def _term_value(env, term: dict) -> torch.Tensor:
    """One term as a robot-side controller would compute it from the spec: func(env, **params), clip, scale."""
    module, qualname = term["func"].split(":")
    params = {key: tuple(value) if isinstance(value, list) else value for key, value in term["params"].items()}
    value = getattr(importlib.import_module(module), qualname)(env, **params)
    if term["clip"] is not None:
        value = value.clamp(*term["clip"])
    return value * term["scale"]


def test_env_spec_rebuilds_the_policy_input_term_by_term(tmp_path) -> None:
    """Following policy.json term by term (histories included) reproduces the actor's input over 15 steps."""
    cfg = gymnasium.spec(TASK_IDS["tactile"]).kwargs["env_cfg_factory"]()
    for group in cfg.observations.values():
        group.enable_corruption = False  # training-time noise, not part of the deployed input
    cfg.observations["policy"].terms["last_action"].func = "tac_loco.envs.mdp.observations:last_action"  # by name
    env = make_env(lambda: cfg, num_envs=2, device="cpu")
    train_cfg = tac_loco_train_cfg()
    actor_cfg = {k: v for k, v in train_cfg["actor"].items() if k != "class_name"}
    actor = TacLocoActor(env.get_observations(), train_cfg["obs_groups"], "actor", env.num_actions, **actor_cfg)
    actor.eval()
    paths = export_env_policy(actor, env, tmp_path)
    spec = json.loads(paths["spec"].read_text())
    assert spec["input"]["tactile"]["grid"] == [12, 32] and spec["input"]["tactile"]["update_hz"] == 100.0
    segments = spec["input"]["segments"]
    terms = [term for segment in segments for term in segment["terms"]]
    assert next(t["name"] for t in terms if t["group"] == "history") == "base_ang_vel"
    assert {t["history_length"] for t in terms if t["group"] == "history"} == {10}
    last_action = next(t for t in terms if t["name"] == "last_action")
    assert last_action["func"] == "tac_loco.envs.mdp.observations:last_action"
    joint_pos = next(t for t in terms if t["name"] == "joint_pos")
    assert joint_pos["params"]["joint_names"] == list(ACTUATED_JOINTS)  # the default joint order is spelled out
    scripted = torch.jit.load(str(paths["torchscript"]))

    obs, _ = env.reset()
    history: dict[tuple[str, str], list[torch.Tensor]] = {}
    for step in range(15):
        if step > 0:
            obs, _, dones, _ = env.step(torch.zeros(env.num_envs, env.num_actions))
            assert not dones.any()
        pieces, offset = [], 0
        for term in terms:
            value = _term_value(env, term)
            if term["history_length"] > 0:
                frames = history.setdefault((term["group"], term["name"]), [value] * term["history_length"])
                frames.append(value)
                del frames[0]
                value = torch.stack(frames, dim=1)
            assert term["offset"] == offset and list(value.shape[1:]) == term["shape"], term["name"]
            pieces.append(value.reshape(env.num_envs, -1))
            offset += pieces[-1].shape[1]
        rebuilt = torch.cat(pieces, dim=1)
        trained_on = torch.cat([obs[g] for segment in segments for g in segment["groups"]], dim=1)
        torch.testing.assert_close(rebuilt, trained_on, rtol=0.0, atol=0.0)
    assert (obs["tactile"] > 0).any()  # the grasp is felt, so the taxel part of the input was compared too
    with torch.no_grad():
        torch.testing.assert_close(scripted(rebuilt), actor(obs))


def test_an_exported_policy_says_when_its_env_runs_other_physics_than_it_learnt_in(tmp_path, capsys) -> None:
    """policy.json keeps the exporting env's physics; loading the export where the solver cap differs names the key
    with both values, and loading it where nothing differs says nothing."""
    cfg = gymnasium.spec(TASK_IDS["tactile"]).kwargs["env_cfg_factory"]()
    cfg.scene.physics.iterations = 10
    env = make_env(lambda: cfg, num_envs=1, device="cpu")
    train_cfg = tac_loco_train_cfg()
    actor_cfg = {k: v for k, v in train_cfg["actor"].items() if k != "class_name"}
    actor = TacLocoActor(env.get_observations(), train_cfg["obs_groups"], "actor", env.num_actions, **actor_cfg)
    paths = export_env_policy(actor, env, tmp_path)
    assert json.loads(paths["spec"].read_text())["physics"]["iterations"] == 10
    capsys.readouterr()

    load_inference_policy(paths["torchscript"], env)
    assert capsys.readouterr().err == ""
    env.cfg.scene.physics.iterations = 7  # the config another run builds its env from
    load_inference_policy(paths["torchscript"], env)
    assert "was trained with other env settings: env.scene.physics.iterations: trained 10, here 7" in (
        capsys.readouterr().err)


def _saved_fresh_runner(tmp_path, num_envs: int):
    """A tactile-task env, an untrained runner on it and that runner's checkpoint ``tmp_path / "model_0.pt"``."""
    from tac_loco.envs.registry import rl_cfg
    from tac_loco.rl.runner import TacLocoRunner

    task_id = TASK_IDS["tactile"]
    env = make_env(gymnasium.spec(task_id).kwargs["env_cfg_factory"], num_envs=num_envs, device="cpu")
    runner = TacLocoRunner(env, rl_cfg(task_id)(env.cfg), log_dir=None, device="cpu",
                           run_config={"task": {"id": task_id}})
    checkpoint = tmp_path / "model_0.pt"
    runner.save(str(checkpoint))
    return env, runner, checkpoint


def test_loading_a_policy_leaves_the_episodes_of_a_seed_as_they_were(tmp_path) -> None:
    """evaluate.py loads its policy after the env is built and seeded: building a checkpoint's networks must not
    draw from the generator the env's resets sample from, or a checkpoint and its export would meet other episodes."""
    from tac_loco.policies import make_policy

    env, runner, checkpoint = _saved_fresh_runner(tmp_path, num_envs=1)
    exported = export_env_policy(runner, env, tmp_path / "exported")["torchscript"]
    torch.manual_seed(3)
    for name in (checkpoint, exported):
        before = torch.get_rng_state()
        make_policy("eval.policy", str(name), env)
        assert torch.equal(torch.get_rng_state(), before), name.name
    obs = env.get_observations()
    with torch.no_grad():
        torch.testing.assert_close(make_policy("eval.policy", str(checkpoint), env)(obs),
                                   make_policy("eval.policy", str(exported), env)(obs))


def test_a_training_checkpoint_acts_through_either_latent_and_an_export_through_the_history_only(tmp_path) -> None:
    """``eval.latent=privileged`` evaluates the encoder that ROA's PPO phase acts with: the checkpoint's actor with
    its privileged latent; an export, which holds the history path only, refuses it naming what it allows."""
    env, runner, checkpoint = _saved_fresh_runner(tmp_path, num_envs=2)
    obs = env.get_observations()
    with torch.no_grad():
        history = load_inference_policy(checkpoint, env)(obs)
        privileged = load_inference_policy(checkpoint, env, "privileged")(obs)
        actor = runner.alg.get_policy()
        actor.use_privileged_latent = True
        expected = actor(obs)
    torch.testing.assert_close(privileged, expected)
    assert not torch.allclose(history, privileged)
    paths = export_env_policy(runner, env, tmp_path / "exported")
    with pytest.raises(ValueError, match="an exported policy holds the history encoder only; allowed for an export"):
        load_inference_policy(paths["torchscript"], env, "privileged")
    with pytest.raises(ValueError, match=r"latent='teacher' is not one of \['history', 'privileged'\]"):
        load_inference_policy(checkpoint, env, "teacher")
