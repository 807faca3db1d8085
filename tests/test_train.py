"""train.py on CPU: a short run writes checkpoints and an exported policy; resuming continues bit for bit."""

import json
import os
import re
import signal
import subprocess
import sys
from pathlib import Path

import pytest
import torch
from hydra import compose, initialize_config_dir
from ranks import spawn_ranks

import train

ROOT = Path(__file__).resolve().parents[1]


def config(*overrides: str):
    with initialize_config_dir(config_dir=str(ROOT / "tasks"), version_base=None):
        return compose(config_name="config", overrides=["sim.device=cpu", "env.num_envs=4", *overrides])


def actor_state(checkpoint: Path) -> dict[str, torch.Tensor]:
    return torch.load(checkpoint, weights_only=False)["actor_state_dict"]


def test_resume_for_one_iteration_matches_a_three_iteration_run(tmp_path):
    three = train.train(config("train.max_iterations=3", f"train.log_dir={tmp_path}", "train.run_name=three",
                               "train.export=false"))
    two = train.train(config("train.max_iterations=2", f"train.log_dir={tmp_path}", "train.run_name=two"))
    assert two.name == "model_1.pt" and three.name == "model_2.pt"
    resumed = train.train(config("train.max_iterations=1", f"train.resume={two}", "train.export=false"))
    assert resumed == two.parent / "model_2.pt"
    reference, continued = actor_state(three), actor_state(resumed)
    assert reference.keys() == continued.keys()
    for name in reference:
        assert torch.equal(reference[name], continued[name]), name
    assert any(not torch.equal(actor_state(two)[name], reference[name]) for name in reference)  # it did learn
    saved = torch.load(two, weights_only=False)["infos"]
    assert saved["config"]["task"]["name"] == "tac_loco" and saved["config"]["resolved"]["num_envs"] == 4
    spec = json.loads((two.parent / "exported" / "policy.json").read_text())
    assert spec["control_hz"] == 50 and len(spec["actions"]["joints"]) == 19


def test_missing_resume_checkpoint_is_reported(tmp_path):
    with pytest.raises(FileNotFoundError, match="train.resume="):
        train.train(config(f"train.resume={tmp_path / 'nope.pt'}"))


def test_unknown_override_is_rejected():
    result = subprocess.run([sys.executable, "train.py", "train.max_iteration=2"], check=False, capture_output=True,
                            text=True, cwd=ROOT)
    assert result.returncode != 0 and "max_iteration" in result.stderr


def test_unknown_task_id_names_the_registered_ones():
    from tac_loco.launch import make_task_env

    with pytest.raises(ValueError, match=r"task id 'TacLoco-Nope-v0' is not registered; allowed: \[.*Tactile-v0"):
        make_task_env("TacLoco-Nope-v0", num_envs=1, device="cpu")


def test_an_env_state_from_another_version_of_the_env_is_refused_naming_fresh_envs(tmp_path):
    last = train.train(config("train.max_iterations=1", f"train.log_dir={tmp_path}", "train.export=false"))
    checkpoint = torch.load(last, weights_only=False)
    objects = checkpoint["infos"]["env_state"]["objects"]
    objects.pop(next(path for path in objects if path.endswith(".target_error")))  # the grasp monitor's of 2026-12-21
    older = tmp_path / "older_model_0.pt"
    torch.save(checkpoint, older)
    with pytest.raises(ValueError, match=r"env state does not match this env.*train\.fresh_envs=true"):
        train.train(config("train.max_iterations=1", f"train.resume={older}", "train.export=false"))


def test_interval_checkpoints_need_fresh_envs_to_resume_and_continue_in_a_new_run(tmp_path):
    last = train.train(config("train.max_iterations=2", f"train.log_dir={tmp_path}", "train.save_interval=1",
                              "train.export=false"))
    interval, final = last.parent / "model_0.pt", last
    assert "env_state" not in torch.load(interval, weights_only=False)["infos"]
    assert "env_state" in torch.load(final, weights_only=False)["infos"]
    with pytest.raises(ValueError, match="train.fresh_envs=true"):
        train.train(config("train.max_iterations=1", f"train.resume={interval}", "train.export=false"))
    final_bytes = final.read_bytes()
    overrides = ("train.max_iterations=1", f"train.resume={interval}", "train.fresh_envs=true", "train.export=false")
    continued = train.train(config(*overrides))
    # iteration 1 again, from iteration 0's learner state, in a new run: the old run's model_1.pt stays as it was
    assert continued == last.parent.with_name(f"{last.parent.name}_resumed_0") / "model_1.pt"
    assert torch.load(continued, weights_only=False)["iter"] == 1 and final.read_bytes() == final_bytes
    assert f"resumed_from: {interval}" in (continued.parent / "config.yaml").read_text()


def test_a_resume_under_a_run_name_goes_on_in_that_run_and_leaves_the_checkpoints_folder_alone(tmp_path):
    last = train.train(config("train.max_iterations=1", f"train.log_dir={tmp_path}", "train.export=false"))
    before = sorted(path.name for path in last.parent.iterdir())
    overrides = (f"train.resume={last}", f"train.log_dir={tmp_path}", "train.run_name=continued", "train.export=false")
    continued = train.train(config("train.max_iterations=1", *overrides))
    assert continued == tmp_path / last.parent.parent.name / "continued" / "model_1.pt"
    assert sorted(path.name for path in last.parent.iterdir()) == before
    again = train.train(config("train.max_iterations=1", *overrides))  # the named run now holds a later checkpoint
    assert again == continued.parent.with_name("continued_resumed_0") / "model_1.pt"
    # the same folder spelt relative to the working directory: the run goes on in place, its config.yaml untouched
    config_before = (continued.parent / "config.yaml").read_text()
    relative = os.path.relpath(tmp_path)
    in_place = train.train(config("train.max_iterations=1", f"train.resume={continued}", f"train.log_dir={relative}",
                                  "train.run_name=continued", "train.export=false"))
    assert in_place.resolve() == continued.parent.resolve() / "model_2.pt"
    assert (continued.parent / "config.yaml").read_text() == config_before


def test_ctrl_c_stops_with_a_checkpoint_that_resumes_in_place(tmp_path):
    """SIGINT mid-run: the iteration in progress finishes, the final checkpoint (env state included) is written, the
    resume command is printed and the exit status is 130; that command's checkpoint continues the run in place."""
    overrides = ["sim.device=cpu", "env.num_envs=2", "train.max_iterations=1000", f"train.log_dir={tmp_path}"]
    command = [sys.executable, "train.py", *overrides, "train.run_name=stopped"]
    process = subprocess.Popen(command, cwd=ROOT, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    output = []
    for line in process.stdout:
        output.append(line)
        if "Learning iteration 0/1000" in line:
            break
    process.send_signal(signal.SIGINT)
    output.append(process.communicate(timeout=300)[0])
    printed = "".join(output)
    assert process.returncode == 130, printed
    checkpoint = Path(re.search(r"resume: +python train.py .*train\.resume=(\S+)", printed)[1])
    assert "SIGINT received" in printed and f"last checkpoint: {checkpoint} (env state included" in printed
    assert "env_state" in torch.load(checkpoint, weights_only=False)["infos"]
    iteration = int(checkpoint.stem.removeprefix("model_"))
    resume = (f"train.resume={checkpoint}", "train.max_iterations=1", "train.export=false")
    resumed = train.train(config("env.num_envs=2", *resume))
    assert resumed == checkpoint.parent / f"model_{iteration + 1}.pt"


def test_a_checkpoint_of_another_task_is_refused_naming_both(tmp_path):
    checkpoint = tmp_path / "model_0.pt"
    infos = {"config": {"task": {"id": "TacLoco-Other-v0"}}}
    torch.save({"actor_state_dict": {}, "iter": 0, "infos": infos}, checkpoint)
    for fresh_envs in ("false", "true"):
        with pytest.raises(ValueError, match="trained on task 'TacLoco-Other-v0', this run is task 'TacLoco-Go2"):
            train.train(config(f"train.resume={checkpoint}", f"train.fresh_envs={fresh_envs}"))


def test_time_budget_stops_after_one_iteration_with_a_final_checkpoint(tmp_path, capsys):
    budget = ("train.max_iterations=50", "train.max_minutes=0.0001", f"train.log_dir={tmp_path}", "train.export=false")
    stopped = train.train(config(*budget))
    assert stopped.name == "model_0.pt" and stopped.is_file()
    out = capsys.readouterr().out
    assert "stopped on the time budget (train.max_minutes=0.0001) after iteration 0" in out
    assert f"train.resume={stopped} train.max_iterations=49" in out and "Actor Model" not in out
    assert "env_state" in torch.load(stopped, weights_only=False)["infos"]


def test_any_checkpoint_exports_a_policy_that_acts_like_it(tmp_path):
    from tac_loco.export import export_checkpoint, main
    from tac_loco.launch import make_task_env
    from tac_loco.rl.checkpoint import load_inference_policy

    checkpoint = train.train(config("train.max_iterations=1", f"train.log_dir={tmp_path}", "train.export=false"))
    paths = export_checkpoint(checkpoint, tmp_path / "deploy")
    assert sorted(p.name for p in paths.values()) == ["policy.json", "policy.onnx", "policy.pt"]
    env = make_task_env("TacLoco-Go2-WX250s-Tactile-v0", num_envs=2, device="cpu", seed=1)
    obs = env.get_observations()
    with torch.inference_mode():
        exported = load_inference_policy(paths["torchscript"], env)(obs)
        trained = load_inference_policy(checkpoint, env)(obs)
    assert torch.allclose(exported, trained, atol=1e-5)
    assert json.loads(paths["spec"].read_text())["actions"]["joints"][-1] == "left_finger"
    with pytest.raises(FileNotFoundError, match="nope.pt"):
        main([str(tmp_path / "nope.pt")])


def _train_rank(rank: int, log_dir: Path) -> str:
    return str(train.train(config("env.num_envs=2", "train.max_iterations=1", f"train.log_dir={log_dir}")))


def test_two_ranks_on_the_cpu_write_one_run_from_rank_zero(tmp_path):
    """torchrun's path through train.py: rank 0 alone writes the run directory, its checkpoint and the export."""
    log_dir = tmp_path / "logs"
    checkpoints = [Path(path) for path in spawn_ranks(_train_rank, 2, tmp_path, log_dir)]
    run_dirs = list((log_dir / "tac_loco").iterdir())
    assert run_dirs == [checkpoints[0].parent] and checkpoints[0].name == "model_0.pt"
    saved = torch.load(checkpoints[0], weights_only=False)
    assert "env_state" not in saved["infos"]  # each rank has its own envs
    assert (run_dirs[0] / "config.yaml").is_file() and (run_dirs[0] / "exported" / "policy.json").is_file()


@pytest.mark.parametrize("script", ["train.py", "play.py", "evaluate.py"])
def test_a_bad_value_is_one_line_naming_the_key_and_exit_status_2(script):
    result = subprocess.run([sys.executable, script, "env.num_envs=0", "sim.device=cpu"], check=False,
                            capture_output=True, text=True, cwd=ROOT, timeout=120)
    assert result.returncode == 2, result.stderr
    assert "error: env.num_envs=0 must be >= 1" in result.stderr and "Traceback" not in result.stderr
