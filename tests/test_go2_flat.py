"""The Go2-only flat velocity task, built from configs on the generic core: it builds, steps and trains on the CPU."""

import json
import shutil
import subprocess
import sys
from pathlib import Path

import gymnasium
import pytest
import torch
from hydra import compose, initialize_config_dir
from onnx.reference import ReferenceEvaluator
from test_env_sync_free import no_host_reads

import tac_loco.tasks  # noqa: F401  (registers the task ids)
import train
from tac_loco.envs import rl_cfg
from tac_loco.rl.checkpoint import load_inference_policy
from tac_loco.rl.export import export_env_policy
from tac_loco.rl.runner import TacLocoRunner
from tac_loco.robots.go2 import LEG_JOINTS
from tac_loco.tasks import GO2_FLAT_TASK_ID

ROOT = Path(__file__).resolve().parents[1]


@pytest.fixture(scope="module")
def env():
    return gymnasium.make(GO2_FLAT_TASK_ID, num_envs=2, device="cpu").unwrapped


def test_go2_flat_builds_a_12_joint_robot_without_object_or_tactile(env):
    sim = env.sim
    assert sim.joint_names == LEG_JOINTS and env.num_actions == 12
    assert sim.object_body is None and sim.ee_body is None and sim.tactile is None
    assert sim.data.object_pose is None and "object" not in sim.body_names
    assert env.single_observation_space["policy"].shape == (48,)
    assert env.reward_manager.group_names == ["loco"]


def test_go2_flat_steps_and_stands_on_zero_actions(env):
    env.reset()
    for _ in range(25):
        obs, reward, dones, extras = env.step(torch.zeros(2, env.num_actions))
    assert torch.isfinite(obs["policy"]).all() and torch.isfinite(reward).all()
    assert not dones.any()
    assert (env.sim.data.root_pose[:, 2] > 0.2).all()  # standing on its feet
    assert extras["reward_groups"].shape == (2, 1)
    feet = env.sim.sensor("contact_forces").group("feet")
    assert (feet[..., 2] > 1.0).all()
    env.sim.set_pd_gain_scale(torch.tensor([True, False]), "legs", torch.ones(2))
    with pytest.raises(ValueError, match=r"joint group 'arm' is unknown; allowed: \['legs'\]"):
        env.sim.set_pd_gain_scale(torch.tensor([True, False]), "arm", torch.ones(2))


def test_a_masked_go2_step_reads_nothing_back_to_the_host(env, monkeypatch):
    env.host_checks = False
    env.episode_length_buf[1] = env.max_episode_length - 1  # env 1 times out in the first step
    try:
        with no_host_reads(monkeypatch):
            _, _, dones, _ = env.step(torch.zeros(2, env.num_actions))
            env.step(torch.zeros(2, env.num_actions))
    finally:
        env.host_checks = True
    assert dones.tolist() == [False, True] and env.episode_length_buf[1] == 1


def test_go2_flat_learner_is_plain_ppo(env):
    cfg = rl_cfg(GO2_FLAT_TASK_ID)(env.cfg, max_iterations=1, experiment_name="go2_flat")
    assert cfg["algorithm"]["class_name"] == "PPO" and cfg["actor"]["class_name"] == "MLPModel"
    with pytest.raises(ValueError, match="has no registered learner config"):
        rl_cfg("TacLoco-Nope-v0")


def test_one_training_iteration_on_the_cpu(tmp_path):
    with initialize_config_dir(config_dir=str(ROOT / "tasks"), version_base=None):
        cfg = compose(
            config_name="config",
            overrides=["task=go2_flat", "sim.device=cpu", "env.num_envs=2", "train.max_iterations=1",
                       f"train.log_dir={tmp_path}", "train.run_name=run"],
        )
    checkpoint = train.train(cfg)
    assert checkpoint == tmp_path / "go2_flat" / "run" / "model_0.pt" and checkpoint.is_file()
    saved = torch.load(checkpoint, weights_only=False)
    assert saved["infos"]["config"]["task"]["id"] == GO2_FLAT_TASK_ID
    exported = checkpoint.parent / "exported"
    assert sorted(path.name for path in exported.iterdir()) == ["policy.json", "policy.onnx", "policy.pt"]


def test_the_exported_mlp_policy_acts_like_the_checkpoint(env, tmp_path):
    cfg = rl_cfg(GO2_FLAT_TASK_ID)(env.cfg, max_iterations=1, experiment_name="go2_flat")
    runner = TacLocoRunner(env, cfg, log_dir=None, device="cpu", run_config={})
    paths = export_env_policy(runner, env, tmp_path)
    spec = json.loads(paths["spec"].read_text())
    assert [segment["groups"] for segment in spec["input"]["segments"]] == [["policy"]]
    assert spec["input"]["dim"] == 48 and spec["output"]["dim"] == 12 and "heads" not in spec["actions"]
    assert spec["actions"]["joints"] == list(LEG_JOINTS) and spec["input"]["segments"][0]["normalization"] is None
    obs = env.get_observations()
    expected = runner.get_inference_policy(device="cpu")(obs)
    assert torch.allclose(load_inference_policy(paths["torchscript"], env)(obs), expected, atol=1e-5)
    (onnx_actions,) = ReferenceEvaluator(str(paths["onnx"])).run(None, {"obs": obs["policy"].numpy()})
    assert torch.allclose(torch.from_numpy(onnx_actions), expected, atol=1e-4)


def test_the_mjcf_files_ship_in_a_non_editable_install(tmp_path):
    source = tmp_path / "source"  # a copy, so the build leaves no build/ or egg-info in the checkout
    source.mkdir()
    for name in ("pyproject.toml", "README.md", "LICENSE"):
        shutil.copy(ROOT / name, source / name)
    for name in ("src", "robots"):
        shutil.copytree(ROOT / name, source / name, symlinks=True, ignore=shutil.ignore_patterns("__pycache__"))
    target = tmp_path / "site"
    pip = [sys.executable, "-m", "pip", "install", str(source), "--target", str(target), "--no-deps"]
    subprocess.run([*pip, "--no-build-isolation", "-q"], check=True, cwd=tmp_path)
    probe = (
        "import mujoco; from tac_loco.robots import go2, go2_wx250s\n"
        "for path in (go2.MJCF_PATH, go2_wx250s.MJCF_PATH):\n"
        "    assert not path.is_symlink(); print(path, mujoco.MjModel.from_xml_path(str(path)).nq)"
    )
    out = subprocess.run([sys.executable, "-c", probe], check=True, capture_output=True, text=True, cwd=tmp_path,
                         env={"PYTHONPATH": str(target), "PATH": "/usr/bin:/bin"}).stdout.split()
    assert out == [str(target / "tac_loco/assets/go2/go2.xml"), "19",
                   str(target / "tac_loco/assets/go2_wx250s/go2_wx250s.xml"), "27"]
