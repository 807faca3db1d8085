"""The benchmark scripts run on CPU with tiny sizes and print one JSON object with their documented keys."""

import contextlib
import gzip
import importlib.util
import json
import os
import random
import shutil
import subprocess
import sys
import tarfile
import time
from pathlib import Path

import gymnasium
import pytest
import torch
from ranks import spawn_ranks

from tac_loco.tasks import STAND_TASK_ID

BENCHMARKS = Path(__file__).resolve().parents[1] / "benchmarks"


def load(name: str):
    spec = importlib.util.spec_from_file_location(f"benchmark_{name}", BENCHMARKS / f"{name}.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


@pytest.mark.parametrize(
    ("name", "argv", "keys"),
    [
        ("physics", ["--num-envs", "2", "--steps", "5", "--device", "cpu"],
         {"env_steps_per_s", "physics_steps_per_s", "build_s", "first_step_s", "device", "num_envs"}),
        ("env", ["--num-envs", "2", "--steps", "3", "--warmup", "1", "--device", "cpu"],
         {"env_steps_per_s", "physics_env_steps_per_s", "manager_ms_per_step", "host_syncs", "torch_ops_per_step"}),
        ("env", ["--num-envs", "2", "--steps", "2", "--warmup", "2", "--device", "cpu", "--compile-managers"],
         {"compile_s", "compiled_env_steps_per_s", "compiled_physics_share"}),
        ("train", ["--num-envs", "2", "--iterations", "1", "--warmup", "0", "--device", "cpu"],
         {"env_steps_per_s", "iteration_s", "build_s", "device", "num_envs", "gpu_memory_gb", "gpu_used_gb"}),
        ("train", ["--num-envs", "1", "--iterations", "1", "--warmup", "0", "--device", "cpu", "--physics",
                   "iterations=3"],
         {"env_steps_per_s", "physics", "iterations_cap"}),
    ],
)
def test_benchmark_prints_one_json_line(name, argv, keys, capsys):
    result = load(name).main(argv)
    printed = [line for line in capsys.readouterr().out.splitlines() if line.startswith("{")]
    assert len(printed) == 1 and json.loads(printed[0]) == result
    assert keys <= set(result) and result["env_steps_per_s"] > 0
    if "--physics" in argv:  # the option reaches the scene the benchmark built
        assert result["physics"] == {"iterations": 3} and result["iterations_cap"] == 3


def test_solver_iterations_counts_every_world_within_the_cap_the_physics_option_sets(capsys):
    result = load("solver_iterations").main(["--num-envs", "2", "--steps", "3", "--warmup", "1", "--device", "cpu",
                                             "--physics", "iterations=2"])
    printed = [line for line in capsys.readouterr().out.splitlines() if line.startswith("{")]
    assert len(printed) == 1 and json.loads(printed[0]) == result
    assert result["physics"] == {"iterations": 2} and result["iterations_cap"] == 2
    assert 1 <= result["niter_max"] <= 2 and result["loop_iterations_mean"] <= 2
    histogram = result["niter_histogram"]
    assert len(histogram) == 3 and sum(histogram) == pytest.approx(1.0, abs=1e-3)
    assert result["at_cap_fraction"] == pytest.approx(histogram[2], abs=1e-4)


@pytest.mark.parametrize("name", ["solver_iterations", "env", "train"])
def test_a_benchmark_refuses_a_physics_option_that_is_no_field_naming_the_allowed(name, capsys):
    with pytest.raises(SystemExit):
        load(name).main(["--num-envs", "1", "--device", "cpu", "--physics", "iteration=5"])
    assert "--physics 'iteration' is not a field of PhysicsCfg; allowed: ['cone'," in capsys.readouterr().err


@pytest.mark.parametrize(
    ("argv", "message"),
    [
        (["--device", "cpu", "--env"], "--device must be a CUDA device"),
        (["--device", "cuda:0", "--compile-managers"], "--compile-managers profiles the env step: pass --env too"),
        (["--device", "cuda:0", "--cuda-graph"], "--cuda-graph profiles the env step: pass --env too"),
        (["--device", "cuda:0", "--rollout", "--env"], "pass it without --env and --cuda-graph"),
        (["--device", "cuda:0", "--env-physics"], "--env-physics profiles the env's physics step: pass --env"),
        (["--device", "cuda:0", "--env", "--env-physics", "--cuda-graph"], "without --cuda-graph"),
        (["--device", "cuda:0", "--conditional-probe", "5", "--env"], "--conditional-probe N profiles a loop"),
        (["--device", "cuda:0", "--conditional-probe", "-1"], "of N >= 1 kernels alone"),
        (["--device", "cuda:0", "--graph-managers"], "--graph-managers profiles the env step with its managers'"),
        (["--device", "cuda:0", "--env", "--graph-managers", "--cuda-graph"], "without --cuda-graph and --env-physics"),
    ],
)
def test_physics_profile_refuses_a_bad_combination_before_building_anything(argv, message, capsys):
    with pytest.raises(SystemExit) as raised:
        load("physics_profile").main(argv)
    assert message in str(raised.value) + capsys.readouterr().err


def test_physics_profile_conditional_probe_runs_its_loop_body_the_asked_times_per_replay():
    import warp as wp

    profile = load("physics_profile")
    loop = profile.conditional_loop_graph("cpu", 5)
    for _ in range(3):
        loop()
    wp.synchronize_device("cpu")
    assert loop.launches.numpy().tolist() == [15]
    assert profile.loop_body_runs(loop) == 15
    assert profile.loop_body_runs(lambda: None) == 0


def test_physics_profile_timeline_charges_each_idle_stretch_to_what_runs_after_it():
    ms = 1000.0  # activity times are in us; two steps, the copy overlapping the first kernel
    activities = [
        ("k_a", 0.0, 4 * ms), ("Memcpy DtoD (Device -> Device)", 2 * ms, 5 * ms), ("Memset (Device)", 8 * ms, 9 * ms),
        ("k_a", 10 * ms, 14 * ms), ("k_b", 20 * ms, 21 * ms),
    ]
    summary = load("physics_profile").timeline(activities, steps=2, top=5, warp_names=frozenset({"k_a", "k_b"}))
    assert summary["busy_ms_per_step"] == (4 + 1 + 1 + 4 + 1) / 2
    assert summary["idle_ms_per_step"] == (3 + 1 + 6) / 2
    assert summary["idle_before_warp_ms_per_step"] == (1 + 6) / 2
    assert summary["idle_before_other_ms_per_step"] == 3 / 2
    assert summary["idle_before"] == [
        {"activity": "k_b", "idle_us_per_step": 3000.0, "waits_per_step": 0.5},
        {"activity": "Memset (Device)", "idle_us_per_step": 1500.0, "waits_per_step": 0.5},
        {"activity": "k_a", "idle_us_per_step": 500.0, "waits_per_step": 0.5},
    ]
    assert (summary["copies_per_step"], summary["memsets_per_step"]) == (0.5, 0.5)
    assert load("physics_profile").timeline([], steps=1, top=5, warp_names=frozenset())["idle_ms_per_step"] == 0.0


def test_env_benchmark_counts_the_kernel_launching_ops_of_the_masked_step():
    env_benchmark = load("env")
    x = torch.ones(4, 3)
    with env_benchmark._KernelOpCounter() as counter:
        y = x.view(3, 4).t() + 1.0  # two views, one kernel
        torch.empty_like(y)  # an allocation only
    assert counter.count == 1
    env = gymnasium.make(STAND_TASK_ID, num_envs=2, device="cpu").unwrapped
    actions = torch.zeros(2, env.num_actions)
    env.step(actions)
    with env_benchmark._KernelOpCounter() as idle:  # the CPU's shortcut: no env done, no reset work
        env.step(actions)
    masked = env_benchmark._torch_ops_per_step(env, actions).count
    assert masked > idle.count > 0 and env.host_checks  # the CUDA path counted, the env's setting restored
    census = env_benchmark._torch_ops_per_step(env, actions, attribute=True)
    assert census.count == masked == sum(census.by_function.values())
    assert all(where.startswith("tac_loco/") for where in census.by_function), census.by_function


def test_env_benchmark_op_census_lists_the_top_functions(capsys):
    argv = ["--num-envs", "2", "--steps", "1", "--warmup", "1", "--device", "cpu", "--op-census", "3"]
    result = load("env").main(argv)
    top = result["torch_ops_by_function"]
    assert len(top) == 3 and sorted(top.values(), reverse=True) == list(top.values())
    assert sum(top.values()) <= result["torch_ops_per_step"]


def test_env_benchmark_paced_steps_tell_the_hosts_time_from_the_devices(monkeypatch):
    env_benchmark = load("env")
    device_work_s = 0.02  # a drain that waits for 20 ms of queued work
    monkeypatch.setattr(env_benchmark, "_synchronize", lambda device: time.sleep(device_work_s))
    calls = []
    host_ms, synced_ms = env_benchmark._paced_ms(lambda: calls.append(time.sleep(0.005)), 3, "cuda:0")
    assert len(calls) == 3
    assert 5.0 <= host_ms < 5.0 + 1e3 * device_work_s
    assert synced_ms - host_ms >= 1e3 * device_work_s


def test_env_benchmark_reports_the_eager_steps_host_and_synced_times():
    result = load("env").main(["--num-envs", "2", "--steps", "2", "--warmup", "1", "--device", "cpu"])
    assert 0.0 < result["host_ms_per_step"] <= result["synced_ms_per_step"]
    assert result["physics_in_env_ms_per_step"] > 0.0 and 0.0 < result["physics_in_env_share"] < 1.0


def test_env_benchmark_times_the_physics_inside_the_env_steps_and_restores_the_step():
    env_benchmark = load("env")

    class Simulation:
        def step(self) -> None:
            time.sleep(0.004)

    class Env:
        sim = Simulation()

    env = Env()
    physics_ms, step_ms = env_benchmark._physics_inside(
        env, lambda: (env.sim.step(), time.sleep(0.006)), 3, "cpu"
    )
    assert 4.0 <= physics_ms < step_ms and step_ms >= 10.0
    assert env.sim.step.__func__ is Simulation.step


def _train_benchmark_rank(rank: int) -> dict:
    argv = ["--num-envs", "2", "--iterations", "1", "--warmup", "0", "--device", "cpu", "--breakdown"]
    return load("train").main(argv)


def test_train_benchmark_counts_every_ranks_steps_and_breaks_a_rollout_down(tmp_path) -> None:
    results = spawn_ranks(_train_benchmark_rank, 2, tmp_path)
    assert [result["world_size"] for result in results] == [2, 2]
    first = results[0]
    steps_of_all_ranks = 2 * first["num_envs"] * 24 * first["iterations"]
    # Both figures are rounded (env-steps/s to 0.1, seconds to 1e-4): allow exactly their rounding errors.
    rate, seconds = first["env_steps_per_s"], first["iteration_s"] * first["iterations"]
    rounding = 0.05 * seconds + rate * 0.5e-4 * first["iterations"]
    assert abs(rate * seconds - steps_of_all_ranks) <= rounding + 1e-6 * steps_of_all_ranks
    phases = first["breakdown_ms_per_step"]
    assert list(phases) == ["policy", "physics", "env_other", "storage", "logger", "other"]
    assert phases["policy"] > 0 and phases["physics"] > 0 and phases["env_other"] > 0 and phases["storage"] > 0
    assert min(phases.values()) >= 0  # disjoint spans inside the timed rollout; "other" is what they leave
    assert sum(phases.values()) == pytest.approx(first["breakdown_rollout_ms_per_step"], abs=0.01)
    assert 0.0 <= first["breakdown_done_fraction"] <= 1.0


def test_train_benchmark_timed_calls_nest_and_restore_the_methods() -> None:
    class Owner:
        def outer(self) -> int:
            return self.inner() + 1

        def inner(self) -> int:
            time.sleep(0.01)
            return 1

    owner, other = Owner(), Owner()
    own_inner = other.inner
    other.inner = own_inner  # an instance attribute the block shadows and must give back
    with load("train").timed_calls({"outer": (owner, "outer"), "inner": (owner, "inner"),
                                    "other": (other, "inner")}, "cpu") as seconds:
        assert owner.outer() == 2 and other.inner() == 1
    assert seconds["outer"] >= seconds["inner"] >= 0.01 and seconds["other"] >= 0.01
    assert "outer" not in vars(owner) and "inner" not in vars(owner) and vars(other)["inner"] == own_inner
    with pytest.raises(ValueError, match="one phase only"), load("train").timed_calls(
        {"a": (owner, "inner"), "b": (owner, "inner")}, "cpu"
    ):
        pass


def test_soak_stops_on_its_time_budget_with_the_counts_so_far(capsys):
    argv = ["--num-envs", "2", "--env-steps", "400", "--device", "cpu", "--max-minutes", "0.0001"]
    result = load("soak").main(argv)
    assert result["env_steps"] == 200 and result["env_steps_asked"] == 400  # checked every 100 control steps
    assert result["crashes"] == 0 and result["rewards_and_observations_finite"]
    assert json.loads(capsys.readouterr().out.strip().splitlines()[-1]) == result


def test_suite_report_tables_each_step_under_its_kind(tmp_path, capsys):
    env = {"device_name": "GPU X", "num_envs": 4096, "env_steps_per_s": 5, "manager_overhead": 0.2, "host_syncs": []}
    profile = {"benchmark": "env_profile", "cuda_graph": False, "compile_managers": False, "step_ms": 14.1,
               "kernel_ms_per_step": 13.9, "warp_kernel_ms_per_step": 11.2, "torch_kernel_ms_per_step": 2.7,
               "kernels_per_step": 700.0, "top": [{"kernel": "a", "share": 0.6}, {"kernel": "b", "share": 0.105}]}
    rows = [
        {"step": "env_4096", "rc": 0, "wall_s": 3, "result": env},
        {"step": "train_4096", "rc": 0, "wall_s": 3, "result": {"benchmark": "train", "learn_s": 0.5}},
        {"step": "profile_4096", "rc": 124, "wall_s": 90, "result": None},
        {"step": "profile_env_eager", "rc": 0, "wall_s": 40, "result": profile},
        {"step": "solver_physics_iterations_5", "rc": 0, "wall_s": 30,
         "result": {"benchmark": "solver_iterations", "num_envs": 4096, "physics": {"iterations": 5},
                    "iterations_cap": 5, "loop_iterations_mean": 5.0, "held_fraction": 1.0}},
    ]
    results = tmp_path / "results.jsonl"
    results.write_text("".join(json.dumps(row) + "\n" for row in rows))
    load("suite_report").main([str(results)])
    out = capsys.readouterr().out
    assert out.startswith("GPU: GPU X\n")
    assert "| env_4096 | 0 | 4096 | - | 5 | - | - | 0.2 | [] | - |" in out
    assert "| train_4096 | 0 | - | - | - | - | - | - | - | - | 0.5 | - | - | - |" in out
    assert "scaling_efficiency" not in out  # one rank only: no scaling table
    assert "- profile_4096 (rc 124, 90 s): null" in out
    assert '| profile_env_eager | 0 | "env_profile" | false | false | 14.1 | 13.9 | 11.2 | 2.7 | 700.0 | - | - |' in out
    assert '| solver_physics_iterations_5 | 0 | 4096 | {"iterations": 5} | 5 | - | - | 5.0 | - | - | 1.0 | - |' in out
    assert "- profile_env_eager, top kernels by share of kernel time: a 60.0 %, b 10.5 %" in out


def test_suite_report_scales_each_multi_rank_line_against_the_one_rank_line_of_its_setup():
    setup = {"benchmark": "train", "task": "T", "num_envs": 4096, "cuda_graph": True, "device_name": "GPU X"}
    results = [
        {**setup, "world_size": 1, "env_steps_per_s": 100.0},
        {**setup, "world_size": 2, "env_steps_per_s": 190.0},
        {**setup, "world_size": 8, "env_steps_per_s": 640.0},
        {**setup, "world_size": 2, "env_steps_per_s": 150.0, "num_envs": 2048},  # no one-rank line at 2048 envs
    ]
    assert load("suite_report").scaling_efficiencies(results) == [1.0, 0.95, 0.8, None]


def test_suite_report_prints_the_scaling_table_when_a_line_has_several_ranks(tmp_path, capsys):
    setup = {"benchmark": "train", "num_envs": 4096, "device_name": "GPU X", "gpu_memory_gb": 1.8}
    rows = [{"step": f"scaling_train_{k}", "rc": 0, "wall_s": 60,
             "result": {**setup, "world_size": k, "env_steps_per_s": rate}} for k, rate in ((1, 200.0), (2, 360.0))]
    results = tmp_path / "results.jsonl"
    results.write_text("".join(json.dumps(row) + "\n" for row in rows))
    load("suite_report").main([str(results)])
    out = capsys.readouterr().out
    assert "| scaling_train_1 | 0 | 1 | 4096 | 200.0 | 1.0 | 1.8 |" in out
    assert "| scaling_train_2 | 0 | 2 | 4096 | 360.0 | 0.9 | 1.8 |" in out


def test_gpu_suite_scaling_plan_runs_torchrun_for_each_rank_count_the_machine_has(tmp_path):
    shim = tmp_path / "bin"
    shim.mkdir()
    (shim / "nvidia-smi").write_text('#!/bin/sh\n[ "$1" = -L ] && printf "GPU 0: X\\nGPU 1: X\\n"\nexit 0\n')
    (shim / "nvidia-smi").chmod(0o755)
    session = _run_with_python_shim(tmp_path, 'echo \'{"args": "\'"$*"\'"}\'', PLAN="scaling",
                                    SCALING_RANKS="1 2 4", SCALING_ENVS="512")
    rows = {row["step"]: row["result"]["args"] for row in map(json.loads, (session / "results.jsonl").open())}
    command = "benchmarks/train.py --num-envs 512 --iterations 6 --warmup 2 --device cuda --cuda-graph"
    assert rows == {f"scaling_train_{k}": f"-m torch.distributed.run --standalone --nproc_per_node={k} {command}"
                    for k in (1, 2)}
    assert "scaling: 4 ranks need 4 GPUs, this machine has 2; skipped" in (session / "progress.txt").read_text()


@pytest.mark.parametrize(("setting", "value"), [("SCALING_RANKS", "1 two"), ("SCALING_RANKS", "0"),
                                                ("SCALING_ENVS", "4k")])
def test_gpu_suite_refuses_a_bad_scaling_setting_before_starting_anything(tmp_path, setting: str, value: str):
    result = _refused_start(tmp_path, PLAN="scaling", **{setting: value})
    assert f"{setting}: bad" in result.stderr


@pytest.mark.parametrize("events_bytes", [6, 16 * 1024 * 1024])
def test_gpu_suite_collects_results_runs_and_big_checkpoints_in_parts(tmp_path, events_bytes: int):
    import numpy as np

    session, out = tmp_path / "session", tmp_path / "out"
    run_dir = session / "logs" / "tac_loco" / "r0"
    (run_dir / "exported").mkdir(parents=True)
    (run_dir / "events.out.tfevents.1").write_bytes(b"e" * events_bytes)  # a long run's tar is over 15 MiB
    (session / "results.jsonl").write_text('{"step": "env_4096"}\n')
    (session / "log.txt").write_text("log\n")
    (session / "train_tac_loco.stdout").write_text("train: done\n")
    weights = {"w": torch.zeros(4_500_000)}  # 18 MB: more than one file may carry back
    for iteration in (9, 10):
        infos = {"learning_rate": 1e-3, "env_state": {"q": np.zeros(10)}}
        torch.save({"actor_state_dict": weights, "iter": iteration, "infos": infos}, run_dir / f"model_{iteration}.pt")
    env = {**os.environ, "S": str(session), "OUT": str(out), "RUN": "r0"}
    result = subprocess.run(["bash", str(BENCHMARKS / "gpu_suite.sh"), "wait", "0"], check=False, env=env,
                            cwd=BENCHMARKS.parent, capture_output=True, text=True)
    assert result.returncode == 0, result.stderr
    names = sorted(path.name for path in out.iterdir())
    tar_names = ["tac_loco.tar"] if events_bytes < 1024 else ["tac_loco.tar.part.aa", "tac_loco.tar.part.ab"]
    assert names == ["log.txt", "results.jsonl", *tar_names, "tac_loco_model_10.pt.part.aa",
                     "tac_loco_model_10.pt.part.ab"]
    joined = tmp_path / "joined.pt"
    joined.write_bytes(b"".join((out / name).read_bytes() for name in names if name.startswith("tac_loco_model")))
    slim = torch.load(joined, weights_only=False)
    assert slim["iter"] == 10 and "env_state" not in slim["infos"]
    assert torch.equal(slim["actor_state_dict"]["w"], weights["w"])
    whole = tmp_path / "whole.tar"
    whole.write_bytes(b"".join((out / name).read_bytes() for name in tar_names))
    tar = subprocess.run(["tar", "-tf", str(whole)], check=True, capture_output=True, text=True)
    listed = tar.stdout
    assert "./train_stdout.log" in listed and "./events.out.tfevents.1" in listed and "model_" not in listed


@pytest.mark.parametrize(("given", "collected"), [(None, "tac_loco.tar"), ("other", None)])
def test_gpu_suite_wait_collects_the_runs_of_the_run_its_plan_started_with(tmp_path, given: str | None,
                                                                         collected: str | None):
    session, out = tmp_path / "session", tmp_path / "out"
    (session / "logs" / "tac_loco" / "r0").mkdir(parents=True)
    (session / "logs" / "tac_loco" / "r0" / "events.out.tfevents.1").write_text("events")
    (session / "run").write_text("r0\n")  # what start wrote
    env = {key: value for key, value in os.environ.items() if key != "RUN"}
    env.update({"S": str(session), "OUT": str(out), **({"RUN": given} if given else {})})
    result = subprocess.run(["bash", str(BENCHMARKS / "gpu_suite.sh"), "wait", "0"], check=False, env=env,
                            cwd=BENCHMARKS.parent, capture_output=True, text=True)
    assert result.returncode == 0, result.stderr
    assert [path.name for path in out.iterdir() if path.suffix == ".tar"] == ([collected] if collected else [])


def _suite_session(tmp_path, tasks: tuple[str, ...]):
    """A session with results, a log, a 16 MiB kernel cache (two parts) and one run per task, the last newest."""
    session = tmp_path / "session"
    (session / "logs").mkdir(parents=True)
    (session / "results.jsonl").write_text('{"step": "env_4096"}\n')
    (session / "log.txt").write_text("log\n")
    (session / "kernel_cache.tgz").write_bytes(random.Random(0).randbytes(16 * 1024 * 1024))
    for age, task in zip(range(len(tasks), 0, -1), tasks, strict=True):
        run_dir = session / "logs" / task / "r0"
        run_dir.mkdir(parents=True)
        torch.save({"actor_state_dict": {}, "iter": 3, "infos": {}}, run_dir / "model_3.pt")
        os.utime(run_dir / "model_3.pt", (time.time() - 60 * age,) * 2)
    return session


def _collect(tmp_path, session) -> list[str]:
    out = tmp_path / "out"
    env = {**os.environ, "S": str(session), "OUT": str(out), "RUN": "r0"}
    result = subprocess.run(["bash", str(BENCHMARKS / "gpu_suite.sh"), "wait", "0"], check=False, env=env,
                            cwd=BENCHMARKS.parent, capture_output=True, text=True)
    assert result.returncode == 0, result.stderr
    return sorted(path.name for path in out.iterdir())


def test_gpu_suite_brings_back_what_fits_newest_run_first_and_the_kernel_cache_last(tmp_path):
    tasks = ("tac_loco", "go2_flat", "tac_loco_proprio", "tac_loco_no_force_reward")  # oldest to newest
    session = _suite_session(tmp_path, tasks)
    names = _collect(tmp_path, session)
    runs = [f"{task}{end}" for task in tasks[1:] for end in (".tar", "_model_3.pt")]
    kept = sorted(["log.txt", "results.jsonl", *runs])
    assert names == kept  # eight files: the oldest run and the kernel cache wait for a later call
    progress = (session / "progress.txt").read_text()
    assert "tac_loco.tar" in progress and "kernel_cache.tgz.part.aa kernel_cache.tgz.part.ab" in progress
    assert not (session / "kernel_cache.sent").exists()  # the next collect offers the cache again


def test_gpu_suite_sends_the_kernel_cache_to_one_call_only(tmp_path):
    session = _suite_session(tmp_path, ("tac_loco",))
    assert "kernel_cache.tgz.part.ab" in _collect(tmp_path, session)
    assert "kernel_cache.tgz.part.aa" not in _collect(tmp_path, session)  # a later call: sent already


def test_precompile_packs_only_the_cuda_artifacts_in_parts(tmp_path, monkeypatch):
    precompile = load("precompile_cuda")
    module_dir = tmp_path / "cache" / "1.19.0" / "wp_mod_abc1234"
    module_dir.mkdir(parents=True)
    for name in ("wp_mod_abc1234.sm90.cubin", "wp_mod_abc1234.meta", "wp_mod_abc1234.cu", "wp_mod_abc1234.cpu1.o"):
        (module_dir / name).write_bytes(b"x" * 100)
    (tmp_path / "cache" / "1.19.0" / "lto").mkdir()
    lto_bytes = random.Random(0).randbytes(3000)  # incompressible: three parts
    (tmp_path / "cache" / "1.19.0" / "lto" / "f00.lto").write_bytes(lto_bytes)
    monkeypatch.setattr(precompile, "PART_BYTES", 1000)
    parts = precompile.pack(tmp_path / "cache", tmp_path / "out" / "kernel_cache.tgz")
    assert [part.name for part in parts][:2] == ["kernel_cache.tgz.part.aa", "kernel_cache.tgz.part.ab"]
    assert all(part.stat().st_size <= 1000 for part in parts)
    joined = tmp_path / "joined.tgz"
    joined.write_bytes(b"".join(part.read_bytes() for part in parts))
    with tarfile.open(joined) as archive:
        names = sorted(archive.getnames())
    module = "1.19.0/wp_mod_abc1234/wp_mod_abc1234"
    assert names == ["1.19.0/lto/f00.lto", f"{module}.meta", f"{module}.sm90.cubin"]


def test_precompile_puts_another_source_tree_first_and_names_a_tree_without_the_package(tmp_path, monkeypatch):
    precompile = load("precompile_cuda")
    (tmp_path / "before" / "tac_loco").mkdir(parents=True)
    monkeypatch.setenv("PYTHONPATH", "/elsewhere")
    env = precompile.compile_env(tmp_path / "cache", tmp_path / "before")
    assert env["PYTHONPATH"].split(os.pathsep) == [str(tmp_path / "before"), "/elsewhere"]
    assert env["WARP_CACHE_PATH"] == str(tmp_path / "cache")
    assert precompile.compile_env(tmp_path / "cache", None)["PYTHONPATH"] == "/elsewhere"
    with pytest.raises(SystemExit, match="--src .*empty holds no tac_loco package"):
        precompile.compile_env(tmp_path / "cache", tmp_path / "empty")


@pytest.mark.parametrize("tar_in_parts", [False, True])
def test_gpu_suite_unpacks_a_call_into_the_run_directory(tmp_path, tar_in_parts: bool):
    files_at, repo = tmp_path / "files", tmp_path / "repo"
    files_at.mkdir()
    staged = tmp_path / "staged"
    (staged / "exported").mkdir(parents=True)
    (staged / "train_stdout.log").write_text("train: done\n")
    (staged / "exported" / "policy.pt").write_text("policy")
    subprocess.run(["tar", "-cf", str(files_at / "tac_loco.tar"), "-C", str(staged), "."], check=True)
    if tar_in_parts:  # as collect splits a tar over 15 MiB
        whole = (files_at / "tac_loco.tar").read_bytes()
        (files_at / "tac_loco.tar").unlink()
        (files_at / "tac_loco.tar.part.aa").write_bytes(whole[:3000])
        (files_at / "tac_loco.tar.part.ab").write_bytes(whole[3000:])
    checkpoint = tmp_path / "model_10.pt"
    torch.save({"iter": 10, "w": torch.arange(100_000)}, checkpoint)
    data = checkpoint.read_bytes()
    (files_at / "tac_loco_model_10.pt.part.aa").write_bytes(data[:1000])
    (files_at / "tac_loco_model_10.pt.part.ab").write_bytes(data[1000:])
    (files_at / "results.jsonl").write_text('{"step": "train_tac_loco"}\n')
    (staged / "eval_tac_loco_base").mkdir()
    (staged / "eval_tac_loco_base" / "summary.json").write_text('{"episodes": 8000}')
    subprocess.run(["tar", "-cf", str(files_at / "eval.tar"), "-C", str(staged), "eval_tac_loco_base"], check=True)
    (repo / "runs" / "tac_loco" / "r0").mkdir(parents=True)
    (repo / "runs" / "tac_loco" / "r0" / "model_5.pt").write_text("older")
    subprocess.run(["bash", str(BENCHMARKS / "gpu_suite.sh"), "unpack", str(files_at)], check=True, cwd=repo,
                   env={**os.environ, "RUN": "r0", "S": str(tmp_path / "s"), "OUT": str(tmp_path / "o")})
    run_dir = repo / "runs" / "tac_loco" / "r0"
    assert sorted(path.name for path in run_dir.glob("model_*.pt")) == ["model_10.pt"]
    assert torch.equal(torch.load(run_dir / "model_10.pt")["w"], torch.arange(100_000))
    assert (run_dir / "exported" / "policy.pt").read_text() == "policy"
    assert [gzip.decompress(path.read_bytes()).decode() for path in run_dir.glob("train_stdout_*.log.gz")] == [
        "train: done\n"
    ]
    assert len(list((repo / "benchmarks" / "results").glob("r0_*.jsonl"))) == 1
    summary = repo / "results" / "r0" / "eval_tac_loco_base" / "summary.json.gz"
    assert gzip.decompress(summary.read_bytes()) == b'{"episodes": 8000}'


def test_gpu_suite_unpack_keeps_only_the_latest_collect_of_a_step(tmp_path):
    repo, staged = tmp_path / "repo", tmp_path / "staged"
    run_dir, results = repo / "runs" / "tac_loco" / "r0", repo / "benchmarks" / "results"
    run_dir.mkdir(parents=True)
    results.mkdir(parents=True)
    (run_dir / "train_stdout_20261201_000000.log.gz").write_bytes(gzip.compress(b"another segment\n"))
    (results / "r0_20261201_000000.log").write_text("== another plan\n")

    def collect(index: int, console: str, plan_log: str) -> subprocess.CompletedProcess:
        files_at = tmp_path / f"files{index}"
        staged.mkdir(exist_ok=True)
        (staged / "train_stdout.log").write_text(console)
        files_at.mkdir()
        subprocess.run(["tar", "-cf", str(files_at / "tac_loco.tar"), "-C", str(staged), "."], check=True)
        (files_at / "log.txt").write_text(plan_log)
        (files_at / "results.jsonl").write_text(plan_log.replace("==", '{"step": 1}'))
        time.sleep(1.05)  # the stamp is the second of the unpack
        return subprocess.run(["bash", str(BENCHMARKS / "gpu_suite.sh"), "unpack", str(files_at)], check=True,
                              cwd=repo, capture_output=True, text=True,
                              env={**os.environ, "RUN": "r0", "S": str(tmp_path / "s"), "OUT": str(tmp_path / "o")})

    collect(1, "iteration 1\n", "== train\n")
    second = collect(2, "iteration 1\niteration 2\n", "== train\n== eval\n")
    logs = sorted(run_dir.glob("train_stdout_*.log.gz"))
    assert [gzip.decompress(path.read_bytes()).decode() for path in logs] == [
        "another segment\n", "iteration 1\niteration 2\n"
    ]
    assert sorted(path.read_text() for path in results.glob("r0_*.log")) == ["== another plan\n",
                                                                             "== train\n== eval\n"]
    assert len(list(results.glob("r0_*.jsonl"))) == 1
    assert "an earlier collect of train_stdout_" in second.stdout


def test_gpu_suite_unpack_keeps_the_run_checkpoint_when_a_part_did_not_come_back(tmp_path):
    files_at, repo = tmp_path / "files", tmp_path / "repo"
    files_at.mkdir()
    checkpoint = tmp_path / "model_10.pt"
    torch.save({"iter": 10, "w": torch.arange(100_000)}, checkpoint)
    (files_at / "tac_loco_model_10.pt.part.aa").write_bytes(checkpoint.read_bytes()[:1000])  # part ab is missing
    subprocess.run(["tar", "-cf", str(files_at / "tac_loco.tar"), "-T", "/dev/null"], check=True)
    run_dir = repo / "runs" / "tac_loco" / "r0"
    run_dir.mkdir(parents=True)
    (run_dir / "model_5.pt").write_text("older")
    result = subprocess.run(["bash", str(BENCHMARKS / "gpu_suite.sh"), "unpack", str(files_at)], check=True,
                            cwd=repo, capture_output=True, text=True,
                            env={**os.environ, "RUN": "r0", "S": str(tmp_path / "s"), "OUT": str(tmp_path / "o")})
    assert sorted(path.name for path in run_dir.glob("model_*.pt")) == ["model_5.pt"]
    assert "tac_loco_model_10.pt is incomplete" in result.stderr


def _refused_start(tmp_path: Path, **settings: str) -> subprocess.CompletedProcess:
    """``gpu_suite.sh start 0`` with ``settings`` in its environment; asserts it exited 2 before making its tree."""
    session = tmp_path / "session"
    env = {**os.environ, "S": str(session), "OUT": str(tmp_path / "out"), **settings}
    result = subprocess.run(["bash", str(BENCHMARKS / "gpu_suite.sh"), "start", "0"], check=False, env=env,
                            cwd=BENCHMARKS.parent, capture_output=True, text=True)
    assert result.returncode == 2 and not (session / "repo").exists()
    return result


@pytest.mark.parametrize(("plan", "bad"), [("bogus", "'bogus'"), ("bench repro evals", "'evals'")])
def test_gpu_suite_refuses_an_unknown_plan_before_starting_anything(tmp_path, plan, bad):
    result = _refused_start(tmp_path, PLAN=plan)
    assert f"unknown plan {bad}" in result.stderr
    allowed = ("plan bench graph graphtests profile update compile managers repro eval latent soak share sweep solver "
               "scaling")
    assert f"allowed: {allowed}" in result.stderr


@pytest.mark.parametrize("setting", ["CUDA_GRAPH", "UPDATE_GRAPH"])
def test_gpu_suite_refuses_an_unknown_graph_setting_before_starting_anything(tmp_path, setting: str):
    result = _refused_start(tmp_path, PLAN="graph repro", **{setting: "yes"})
    assert f"{setting}=yes: allowed auto, true, false" in result.stderr


@pytest.mark.parametrize(("setting", "value", "allowed"), [
    ("PROFILES", "graph fizz", "eager compiled graph managers physics env_physics rollout conditional"),
    ("UPDATE_BENCH", "tf32 8192", "base tf32 16384 tf32_16384 cap10"),
    ("EVAL_BASE", "0 yes", "0 1"),
])
def test_gpu_suite_refuses_an_unknown_plan_option_before_starting_anything(tmp_path, setting: str, value: str,
                                                                            allowed: str):
    result = _refused_start(tmp_path, PLAN="profile update", **{setting: value})
    assert f"{setting}: unknown word '{value.split()[1]}'; allowed: {allowed}" in result.stderr


@pytest.mark.parametrize("option", ["tolerance=1e-4", "physics:iterations", "gpu:x=1"])
def test_gpu_suite_refuses_a_bad_sweep_option_before_starting_anything(tmp_path, option: str):
    result = _refused_start(tmp_path, PLAN="sweep", SWEEP=f"default {option}")
    assert f"SWEEP: bad option '{option}'; allowed: default, physics:" in result.stderr


@pytest.mark.parametrize(("settings", "message"), [
    ({"LATENT_POLICY": "no_such_model.pt"}, "LATENT_POLICY='no_such_model.pt': no such checkpoint in the tree"),
    ({"LATENT_POLICY": ""}, "LATENT_POLICY='': no such checkpoint in the tree"),
    ({"LATENT_POLICY": "README.md", "LATENTS": "history teacher"},
     "LATENTS: unknown word 'teacher'; allowed: history privileged"),
    ({"LATENT_POLICY": "README.md", "LATENT_TASK": "tac_loco tac_loco_proprio"},
     "LATENT_TASK='tac_loco tac_loco_proprio': PLAN=latent evaluates one checkpoint, so one task"),
    ({"LATENT_POLICY": "README.md", "LATENT_SCENARIO": "pushes"},
     "LATENT_SCENARIO: unknown word 'pushes'; allowed: base sphere strawberry push"),
    ({"LATENT_POLICY": "README.md", "LATENT_SCENARIO": "sphere push"},
     "LATENT_SCENARIO='sphere push': one scenario a plan; allowed: base, sphere, strawberry, push"),
])
def test_gpu_suite_refuses_a_bad_latent_plan_before_starting_anything(tmp_path, settings: dict, message: str):
    result = _refused_start(tmp_path, PLAN="latent", **settings)
    assert message in result.stderr


def test_gpu_suite_latent_plan_evaluates_one_checkpoint_through_each_encoder(tmp_path):
    session = _run_with_python_shim(tmp_path, 'echo \'{"args": "\'"$*"\'"}\'', PLAN="latent", TASKS="tac_loco_proprio",
                                    LATENT_POLICY="model_7.pt", EPISODES="16", EVAL_PHYSICS="iterations=10")
    rows = {row["step"]: row["result"]["args"] for row in map(json.loads, (session / "results.jsonl").open())}
    assert list(rows) == ["eval_tac_loco_latent_history", "eval_tac_loco_latent_privileged"]
    for latent in ("history", "privileged"):
        out = session / "eval" / f"eval_tac_loco_latent_{latent}"
        assert rows[f"eval_tac_loco_latent_{latent}"] == (
            f"evaluate.py task=tac_loco eval.policy=model_7.pt eval.episodes=16 eval.out={out}/summary.json "
            f"eval.plots_dir={out} eval.latent={latent} env.scene.physics.iterations=10")
        assert out.is_dir()


def test_gpu_suite_latent_plan_evaluates_the_pair_in_the_scenario_named(tmp_path):
    session = _run_with_python_shim(tmp_path, 'echo \'{"args": "\'"$*"\'"}\'', PLAN="latent",
                                    LATENT_POLICY="model_7.pt", EPISODES="16", LATENT_SCENARIO="push")
    rows = {row["step"]: row["result"]["args"] for row in map(json.loads, (session / "results.jsonl").open())}
    assert list(rows) == ["eval_tac_loco_latent_history_push", "eval_tac_loco_latent_privileged_push"]
    out = session / "eval" / "eval_tac_loco_latent_privileged_push"
    assert rows["eval_tac_loco_latent_privileged_push"] == (
        f"evaluate.py task=tac_loco eval.policy=model_7.pt eval.episodes=16 eval.out={out}/summary.json "
        f"eval.plots_dir={out} eval.latent=privileged eval.disturbance_n=5.6")


def test_gpu_suite_refuses_a_bad_profile_env_count_before_starting_anything(tmp_path):
    result = _refused_start(tmp_path, PLAN="profile", PROFILE_ENVS="16k")
    assert "PROFILE_ENVS=16k: allowed a positive env count" in result.stderr


@pytest.mark.parametrize(
    ("update_graph", "update_test_passed", "flag"),
    [("true", False, "true"), ("false", True, "false"), ("auto", True, "true"), ("auto", False, "false")],
)
def test_gpu_suite_repro_trains_with_the_graphed_update_as_update_graph_says(
    tmp_path, update_graph: str, update_test_passed: bool, flag: str
):
    repo, session, bin_dir = tmp_path / "repo", tmp_path / "session", tmp_path / "bin"
    (repo / "tasks" / "schedule").mkdir(parents=True)
    shutil.copy(BENCHMARKS.parent / "tasks" / "schedule" / "short.yaml", repo / "tasks" / "schedule")
    session.mkdir()
    if update_test_passed:
        (session / "update.ok").touch()
    bin_dir.mkdir()
    fake = bin_dir / "python"  # python -c runs (the schedule's length); anything else only records its arguments
    fake.write_text(f'#!/bin/bash\n[ "$1" = -c ] && exec {sys.executable} "$@"\necho "$@" >> {tmp_path / "calls"}\n')
    fake.chmod(0o755)
    env = {**os.environ, "PATH": f"{bin_dir}{os.pathsep}{os.environ['PATH']}", "S": str(session),
           "OUT": str(tmp_path / "out"), "PLAN": "repro", "TASKS": "no_task", "RUN": "r0", "CUDA_GRAPH": "true",
           "UPDATE_GRAPH": update_graph}
    subprocess.run(["bash", str(BENCHMARKS / "gpu_suite.sh"), "run"], check=True, env=env, cwd=repo,
                   capture_output=True, text=True, timeout=120)
    call = (tmp_path / "calls").read_text()
    assert call.startswith("train.py task=no_task") and "train.max_iterations=2000" in call
    assert f"train.cuda_graph=true train.cuda_graph_update={flag}" in call


def test_gpu_suite_repro_continues_a_finished_run_past_the_schedule_to_repro_total(tmp_path):
    repo, session, bin_dir = tmp_path / "repo", tmp_path / "session", tmp_path / "bin"
    (repo / "runs" / "no_task" / "r0").mkdir(parents=True)
    (repo / "runs" / "no_task" / "r0" / "model_1999.pt").write_bytes(b"")
    bin_dir.mkdir()
    (bin_dir / "python").write_text(f'#!/bin/bash\necho "$@" >> {tmp_path / "calls"}\n')
    (bin_dir / "python").chmod(0o755)
    env = {**os.environ, "PATH": f"{bin_dir}{os.pathsep}{os.environ['PATH']}", "S": str(session),
           "OUT": str(tmp_path / "out"), "PLAN": "repro", "TASKS": "no_task", "RUN": "r0", "CUDA_GRAPH": "false",
           "REPRO_TOTAL": "2600"}
    subprocess.run(["bash", str(BENCHMARKS / "gpu_suite.sh"), "run"], check=True, env=env, cwd=repo,
                   capture_output=True, text=True, timeout=120)
    call = (tmp_path / "calls").read_text()
    assert "train.max_iterations=600" in call
    assert f"train.resume={session}/logs/no_task/r0/model_1999.pt train.fresh_envs=true" in call


def test_gpu_suite_repro_appends_the_overrides_it_is_given(tmp_path):
    calls = tmp_path / "calls"
    _run_with_python_shim(tmp_path, f'echo "$@" >> {calls}', PLAN="repro", TASKS="no_task", RUN="r0",
                          CUDA_GRAPH="false", REPRO_TOTAL="2000",
                          REPRO_OVERRIDES="agent.algorithm.action_bound_coef=0.01 seed=3")
    call = calls.read_text().strip()
    assert call.endswith("train.cuda_graph_update=false agent.algorithm.action_bound_coef=0.01 seed=3"), call


@pytest.mark.parametrize(("parallel", "overlap"), [("1", True), ("0", False)])
def test_gpu_suite_repro_trains_the_tasks_at_once_only_with_repro_parallel(tmp_path, parallel: str, overlap: bool):
    calls = tmp_path / "calls"  # each fake training writes its start, sleeps, then writes its end
    _run_with_python_shim(tmp_path, f'echo "start $2" >> {calls}\nsleep 2\necho "end $2" >> {calls}', PLAN="repro",
                          TASKS="task_a task_b", RUN="r0", CUDA_GRAPH="true", UPDATE_GRAPH="true",
                          REPRO_TOTAL="2000", REPRO_PARALLEL=parallel)
    events = calls.read_text().split("\n")[:4]
    in_turn = ["start task=task_a", "end task=task_a", "start task=task_b", "end task=task_b"]
    if overlap:  # both start before either ends
        assert sorted(events[:2]) == ["start task=task_a", "start task=task_b"], events
    else:
        assert events == in_turn


@pytest.mark.parametrize(("ranks", "envs", "launcher", "update"), [
    ("1", "", "train.py task=no_task", "train.cuda_graph_update=true"),  # UPDATE_GRAPH's; train.py's envs
    ("2", "2048", "-m torch.distributed.run --standalone --nproc_per_node=2 train.py task=no_task",
     "train.cuda_graph_update=false env.num_envs=2048"),
])
def test_gpu_suite_repro_trains_on_the_ranks_and_envs_it_is_given(tmp_path, ranks, envs, launcher, update):
    repo, session, bin_dir = tmp_path / "repo", tmp_path / "session", tmp_path / "bin"
    repo.mkdir()
    bin_dir.mkdir()
    (bin_dir / "python").write_text(f'#!/bin/bash\necho "$@" >> {tmp_path / "calls"}\n')
    (bin_dir / "python").chmod(0o755)
    env = {**os.environ, "PATH": f"{bin_dir}{os.pathsep}{os.environ['PATH']}", "S": str(session),
           "OUT": str(tmp_path / "out"), "PLAN": "repro", "TASKS": "no_task", "RUN": "r0", "CUDA_GRAPH": "true",
           "UPDATE_GRAPH": "true", "REPRO_TOTAL": "2000", "REPRO_RANKS": ranks, "REPRO_ENVS": envs}
    subprocess.run(["bash", str(BENCHMARKS / "gpu_suite.sh"), "run"], check=True, env=env, cwd=repo,
                   capture_output=True, text=True, timeout=120)
    call = (tmp_path / "calls").read_text()
    assert call.startswith(launcher + " schedule=short") and f"train.cuda_graph=true {update}" in call
    assert ("env.num_envs" in call) is bool(envs)


@pytest.mark.parametrize(("setting", "value"), [("REPRO_RANKS", "two"), ("REPRO_RANKS", "0"), ("REPRO_ENVS", "-1")])
def test_gpu_suite_refuses_a_bad_repro_rank_or_env_count(tmp_path, setting: str, value: str):
    result = _refused_start(tmp_path, PLAN="repro", **{setting: value})
    assert f"{setting}: bad" in result.stderr


@pytest.mark.parametrize("total", ["2k", "0", "-5"])
def test_gpu_suite_refuses_a_repro_total_that_is_no_iteration_count(tmp_path, total: str):
    result = _refused_start(tmp_path, PLAN="repro", REPRO_TOTAL=total)
    assert f"REPRO_TOTAL={total}: allowed empty (schedule=short's 2000) or a positive iteration count" in result.stderr


def test_gpu_suite_runs_the_listed_plans_in_the_background_and_marks_the_end(tmp_path):
    session = tmp_path / "session"
    env = {**os.environ, "S": str(session), "OUT": str(tmp_path / "out"), "PLAN": "eval eval", "TASKS": "no_task",
           "RUN": "r0", "WARP_CACHE_PATH": str(tmp_path / "warp")}
    result = subprocess.run(["bash", str(BENCHMARKS / "gpu_suite.sh"), "start", "60"], check=False, env=env,
                            cwd=BENCHMARKS.parent, capture_output=True, text=True, timeout=120)
    assert result.returncode == 0, result.stderr
    assert "plan done" in result.stdout and (session / "plan.done").exists()
    progress = (session / "progress.txt").read_text()
    assert progress.count("no_task/r0: no exported policy to evaluate (looked in") == 2  # each plan ran


def test_gpu_suite_does_not_restart_a_run_whose_checkpoint_left_the_tree(tmp_path):
    repo, session = tmp_path / "repo", tmp_path / "session"
    (repo / "tasks" / "schedule").mkdir(parents=True)
    shutil.copy(BENCHMARKS.parent / "tasks" / "schedule" / "short.yaml", repo / "tasks" / "schedule")
    (repo / "runs" / "no_task" / "r0").mkdir(parents=True)
    (repo / "runs" / "no_task" / "r0" / "events.out.tfevents.1.host").write_bytes(b"")
    env = {**os.environ, "S": str(session), "OUT": str(tmp_path / "out"), "PLAN": "repro", "TASKS": "no_task",
           "RUN": "r0", "CUDA_GRAPH": "false"}
    subprocess.run(["bash", str(BENCHMARKS / "gpu_suite.sh"), "run"], check=True, env=env, cwd=repo,
                   capture_output=True, text=True, timeout=120)
    assert "runs/no_task/r0 has event files but no checkpoint; not training it again" in (
        session / "progress.txt"
    ).read_text()
    assert not (session / "results.jsonl").exists() or "train_no_task" not in (session / "results.jsonl").read_text()


def _evaluate_a_plan_export(tmp_path, final_checkpoint: bool, extra_env: dict[str, str] | None = None) -> Path:
    """Run PLAN=eval over a fake export that a repro of the same plan left in $S/logs (with its final checkpoint
    of the short schedule, or without: a run in progress); returns the session folder."""
    session = tmp_path / "session"
    exported = session / "logs" / "no_task" / "r0" / "exported"
    exported.mkdir(parents=True)
    (exported / "policy.pt").write_bytes(b"")
    if final_checkpoint:
        (exported.parent / "model_1999.pt").write_bytes(b"")
    env = {**os.environ, "S": str(session), "OUT": str(tmp_path / "out"), "PLAN": "eval", "TASKS": "no_task",
           "RUN": "r0", "SCENARIOS": "", "EVAL_MIN": "0.5", "WARP_CACHE_PATH": str(tmp_path / "warp"),
           **(extra_env or {})}
    subprocess.run(["bash", str(BENCHMARKS / "gpu_suite.sh"), "run"], check=True, env=env, cwd=BENCHMARKS.parent,
                   capture_output=True, text=True, timeout=120)
    return session


def test_gpu_suite_evaluates_the_policy_a_repro_of_the_same_plan_exported(tmp_path):
    session = _evaluate_a_plan_export(tmp_path, final_checkpoint=True)
    exported = session / "logs" / "no_task" / "r0" / "exported"
    assert f"no_task/r0: evaluating {exported / 'policy.pt'}" in (session / "progress.txt").read_text()
    assert '"step": "eval_no_task_base"' in (session / "results.jsonl").read_text()


def test_gpu_suite_skips_the_base_evaluation_when_asked(tmp_path):
    session = _evaluate_a_plan_export(tmp_path, final_checkpoint=True,
                                      extra_env={"EVAL_BASE": "0", "GENERALISE": "no_task", "SCENARIOS": "push"})
    steps = (session / "results.jsonl").read_text()
    assert '"step": "eval_no_task_push"' in steps and "eval_no_task_base" not in steps


@pytest.mark.parametrize("eval_unfinished", [False, True])
def test_gpu_suite_evaluates_a_run_in_progress_only_when_asked(tmp_path, eval_unfinished: bool):
    extra = {"EVAL_UNFINISHED": "1"} if eval_unfinished else {}
    session = _evaluate_a_plan_export(tmp_path, final_checkpoint=False, extra_env=extra)
    progress = (session / "progress.txt").read_text()
    skipped = "no_task/r0: trained in this plan but not to iteration 1999; not evaluated (EVAL_UNFINISHED=1 does)"
    assert (skipped in progress) is not eval_unfinished
    assert ("no_task/r0: evaluating" in progress) is eval_unfinished


def test_gpu_suite_evaluates_under_the_physics_fields_eval_physics_names(tmp_path):
    # REPRO_TOTAL: the schedule's length without the python that the shim replaces
    session = _run_with_python_shim(tmp_path, 'echo \'{"args": "\'"$*"\'"}\'', PLAN="eval", TASKS="tac_loco",
                                    RUN="r0", SCENARIOS="", GENERALISE="none", EPISODES="100",
                                    REPRO_TOTAL="2000", EVAL_PHYSICS="iterations=10 ls_iterations=8")
    rows = {row["step"]: row["result"]["args"] for row in map(json.loads, (session / "results.jsonl").open())}
    assert rows["eval_tac_loco_base"].endswith(
        "eval.plots_dir=" + str(session / "eval" / "eval_tac_loco_base")
        + " env.scene.physics.iterations=10 env.scene.physics.ls_iterations=8"), rows


@pytest.mark.parametrize("assignment", ["iterations", "=10", "iterations="])
def test_gpu_suite_refuses_an_eval_physics_word_that_is_no_assignment_before_starting_anything(tmp_path, assignment):
    result = _refused_start(tmp_path, PLAN="eval", EVAL_PHYSICS=f"iterations=10 {assignment}")
    assert f"EVAL_PHYSICS: bad assignment '{assignment}'; allowed: FIELD=VALUE of PhysicsCfg" in result.stderr


def test_gpu_suite_restores_the_kernel_cache_from_the_parts_folder_kc_parts_names(tmp_path):
    parts = tmp_path / "kc"
    parts.mkdir()
    with tarfile.open(parts / "kernel_cache.tgz.part.aa", "w:gz") as archive:  # one part: the whole archive
        module = tmp_path / "module.cubin"
        module.write_bytes(b"sm_90")
        archive.add(module, arcname="./module.cubin")
    session, cache = tmp_path / "session", tmp_path / "warp"
    env = {**os.environ, "S": str(session), "OUT": str(tmp_path / "out"), "PLAN": "eval", "TASKS": "no_task",
           "RUN": "r0", "WARP_CACHE_PATH": str(cache), "KC_PARTS": str(parts)}
    result = subprocess.run(["bash", str(BENCHMARKS / "gpu_suite.sh"), "start", "60"], check=False, env=env,
                            cwd=BENCHMARKS.parent, capture_output=True, text=True, timeout=120)
    assert result.returncode == 0, result.stderr
    assert "kernel cache restored" in result.stdout and (cache / "module.cubin").read_bytes() == b"sm_90"


def _git(repo: Path, *args: str) -> str:
    return subprocess.run(["git", "-C", str(repo), *args], check=True, capture_output=True, text=True).stdout


def test_device_tree_leaves_out_the_bulky_folders_but_the_kept_run_and_widens_back(tmp_path):
    repo = tmp_path / "repo"
    files = ["src/code.py", "runs/a/r0/model_5.pt", "runs/b/r0/model_9.pt", "policies/a/policy.pt",
             "results/r0/summary.json", "docs/images/curve.png", "docs/guide.md"]
    for name in files:
        (repo / name).parent.mkdir(parents=True, exist_ok=True)
        (repo / name).write_bytes(b"x" * 1000)
    _git(repo.parent, "init", "-q", str(repo))
    _git(repo, "add", ".")
    _git(repo, "-c", "user.name=t", "-c", "user.email=t@t", "commit", "-q", "-m", "tree")
    script = str(BENCHMARKS / "device_tree.sh")

    def device_tree(*args: str) -> subprocess.CompletedProcess:
        return subprocess.run(["bash", script, *args], cwd=repo, check=False, capture_output=True, text=True)

    narrowed = device_tree("narrow", "runs/a/r0")
    assert narrowed.returncode == 0, narrowed.stderr
    present = sorted(
        str(path.relative_to(repo)) for path in repo.rglob("*") if path.is_file() and ".git" not in path.parts
    )
    assert present == ["docs/guide.md", "runs/a/r0/model_5.pt", "src/code.py"]
    assert "0.0 MB would travel" in narrowed.stdout  # 3 kB
    assert device_tree("widen").returncode == 0
    assert all((repo / name).is_file() for name in files)
    missing = device_tree("narrow", "runs/c")
    assert missing.returncode == 2 and "KEEP 'runs/c' holds no tracked file" in missing.stderr
    lone = device_tree("narrow", "policies/a/policy.pt")
    assert lone.returncode == 2
    assert "KEEP 'policies/a/policy.pt' is one file of a shipped policy; allowed: its folder, policies/a" in lone.stderr
    (repo / "runs/b/r0/model_9.pt").write_bytes(b"changed")
    refused = device_tree("narrow")
    assert refused.returncode == 2 and "uncommitted changes under runs" in refused.stderr
    assert (repo / "runs/b/r0/model_9.pt").read_bytes() == b"changed"


def test_device_tree_kit_runs_prepare_wheels_on_the_narrowed_tree_through_a_tolerant_size_count(tmp_path):
    """The shared prepare_wheels.sh counts the tree with ``xargs stat`` under pipefail, which the files a sparse
    checkout leaves out fail; the kit's copy counts them as absent, and it refuses a script without that count."""
    repo = tmp_path / "repo"
    kernel_cache = ".kernel_cache/kernel_cache.tgz.part.aa"  # present: the kit does not compile again
    for name in ["src/code.py", "runs/a/r0/model_5.pt", "policies/a/policy.pt", kernel_cache]:
        (repo / name).parent.mkdir(parents=True, exist_ok=True)
        (repo / name).write_bytes(b"x" * 1000)
    _git(repo.parent, "init", "-q", str(repo))
    _git(repo, "add", "src", "runs", "policies")
    _git(repo, "-c", "user.name=t", "-c", "user.email=t@t", "commit", "-q", "-m", "tree")
    prepare = tmp_path / "kit" / "prepare_wheels.sh"
    prepare.parent.mkdir()
    prepare.write_text(
        "set -euo pipefail\nhere=/nowhere\n"
        "bytes=$(git ls-files -z --cached | xargs -0 -r stat -c %s 2>/dev/null | awk '{s+=$1} END {print s+0}')\n"
        'echo "here=$here bytes=$bytes args=$*"\n'
    )

    def kit() -> subprocess.CompletedProcess:
        return subprocess.run(["bash", str(BENCHMARKS / "device_tree.sh"), "kit", "runs/a/r0"], cwd=repo, check=False,
                              capture_output=True, text=True, env={**os.environ, "PREPARE_WHEELS": str(prepare)})

    made = kit()
    assert made.returncode == 0, made.stderr
    assert f"here={prepare.parent} bytes=2000 args=--max-mib 26 gymnasium==1.4.0" in made.stdout
    assert not (repo / "policies/a/policy.pt").exists()
    assert "/.kernel_cache/" in (repo / ".git/info/exclude").read_text().splitlines()
    prepare.write_text("set -euo pipefail\necho counted otherwise\n")
    refused = kit()
    assert refused.returncode == 2 and "no longer has the size count this patch expects" in refused.stderr


def _fake_suite_repo(tmp_path: Path) -> Path:
    """A tree with only what a plan of no training needs: the suite and the short schedule."""
    repo = tmp_path / "repo"
    (repo / "benchmarks").mkdir(parents=True)
    (repo / "tasks" / "schedule").mkdir(parents=True)
    shutil.copy(BENCHMARKS / "gpu_suite.sh", repo / "benchmarks")
    shutil.copy(BENCHMARKS.parent / "tasks" / "schedule" / "short.yaml", repo / "tasks" / "schedule")
    return repo


def test_gpu_suite_start_continues_from_an_earlier_plans_newer_checkpoint(tmp_path):
    repo, session = _fake_suite_repo(tmp_path), tmp_path / "session"
    for root, task, iteration in [(repo / "runs", "ahead", 5), (session / "logs", "ahead", 9),
                                  (repo / "runs", "behind", 4), (session / "logs", "behind", 3)]:
        (root / task / "r0").mkdir(parents=True, exist_ok=True)
        (root / task / "r0" / f"model_{iteration}.pt").write_bytes(b"")
    env = {**os.environ, "S": str(session), "OUT": str(tmp_path / "out"), "PLAN": "eval", "TASKS": "none",
           "RUN": "r0", "WARP_CACHE_PATH": str(tmp_path / "warp")}
    result = subprocess.run(["bash", "benchmarks/gpu_suite.sh", "start", "60"], check=True, env=env, cwd=repo,
                            capture_output=True, text=True, timeout=120)
    assert "ahead/r0: continuing from the earlier plan's model_9.pt (the tree has model_5.pt)" in result.stderr
    plan_tree = session / "repo" / "runs"
    assert sorted(p.name for p in (plan_tree / "ahead" / "r0").iterdir()) == ["model_5.pt", "model_9.pt"]
    assert sorted(p.name for p in (plan_tree / "behind" / "r0").iterdir()) == ["model_4.pt"]
    assert "plan done" in result.stdout
    assert (session / "run").read_text() == "r0\n"


def test_gpu_suite_stop_interrupts_only_its_own_folders_training(tmp_path):
    bin_dir, work = tmp_path / "bin", tmp_path / "work"
    bin_dir.mkdir()
    work.mkdir()
    (bin_dir / "python").symlink_to(sys.executable)
    # like train.py, its own SIGINT handler: a process started in the background may inherit SIGINT ignored
    (work / "train.py").write_text("import signal, sys, time\nsignal.signal(signal.SIGINT, lambda *_: sys.exit(3))\n"
                                   "while True:\n    time.sleep(0.1)\n")
    env = {**os.environ, "PATH": f"{bin_dir}{os.pathsep}{os.environ['PATH']}"}
    own, other = tmp_path / "own", tmp_path / "own_other"  # the other folder's name extends this one's
    trainers = {folder: subprocess.Popen(["python", "train.py", "task=t", f"train.log_dir={folder}/logs", "seed=0"],
                                         cwd=work, env=env) for folder in (own, other)}
    try:
        time.sleep(1)
        result = subprocess.run(["bash", str(BENCHMARKS / "gpu_suite.sh"), "stop"], check=False, cwd=BENCHMARKS.parent,
                                env={**env, "S": str(own), "OUT": str(tmp_path / "out"), "RUN": "r0"},
                                capture_output=True, text=True, timeout=60)
        assert result.returncode == 0, result.stderr
        assert trainers[own].wait(timeout=10) == 3
        assert trainers[other].poll() is None
    finally:
        for trainer in trainers.values():
            trainer.kill()


def test_gpu_suite_start_refuses_while_a_plan_runs(tmp_path):
    repo, session = _fake_suite_repo(tmp_path), tmp_path / "session"
    session.mkdir()
    running = subprocess.Popen(["sleep", "60"])
    (session / "plan.pid").write_text(f"{running.pid}\n")
    try:
        env = {**os.environ, "S": str(session), "OUT": str(tmp_path / "out"), "PLAN": "eval", "RUN": "r0"}
        result = subprocess.run(["bash", "benchmarks/gpu_suite.sh", "start", "0"], check=False, env=env, cwd=repo,
                                capture_output=True, text=True, timeout=60)
    finally:
        running.kill()
    assert result.returncode == 2 and f"a plan is still running in {session}" in result.stderr
    assert (session / "plan.pid").exists()


def _python_shim(tmp_path: Path, script: str) -> Path:
    """``tmp_path / "bin"`` holding a ``python`` that runs the shell line ``script``, to put first on ``PATH``."""
    shim = tmp_path / "bin"
    shim.mkdir(exist_ok=True)
    (shim / "python").write_text(f"#!/bin/sh\n{script}\n")
    (shim / "python").chmod(0o755)
    return shim


def test_gpu_suite_start_refuses_while_a_plan_runs_after_the_call_that_started_it_ended(tmp_path):
    """The device ends a call's process group when the call returns; the plan (its own session) runs on, and a start
    in a later call must still see it (on 2026-12-25 one did not, and its ``rm -rf $S`` took a running plan's logs)."""
    repo, session = _fake_suite_repo(tmp_path), tmp_path / "session"
    shim = _python_shim(tmp_path, "sleep 20")
    env = {**os.environ, "S": str(session), "OUT": str(tmp_path / "out"), "PATH": f"{shim}:{os.environ['PATH']}",
           "PLAN": "repro", "TASKS": "t", "RUN": "r0", "REPRO_TOTAL": "10", "CUDA_GRAPH": "false",
           "UPDATE_GRAPH": "false", "WARP_CACHE_PATH": str(tmp_path / "warp")}
    first = subprocess.Popen(["bash", "benchmarks/gpu_suite.sh", "start", "0"], env=env, cwd=repo,
                             start_new_session=True, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    groups = [first.pid]
    try:
        assert first.wait(timeout=60) == 0
        plan = int((session / "plan.pid").read_text())
        groups.append(plan)
        assert os.getsid(plan) == plan  # the plan itself, leading its own session, not a process of the call
        os.killpg(first.pid, 9)  # what the call's end does to the start's processes
        time.sleep(0.5)
        result = subprocess.run(["bash", "benchmarks/gpu_suite.sh", "start", "0"], check=False, env=env, cwd=repo,
                                capture_output=True, text=True, timeout=60)
        assert result.returncode == 2 and f"a plan is still running in {session}" in result.stderr
        assert int((session / "plan.pid").read_text()) == plan and (session / "repo" / "benchmarks").is_dir()
    finally:
        for group in groups:
            with contextlib.suppress(ProcessLookupError):
                os.killpg(group, 9)


def _run_with_python_shim(tmp_path: Path, script: str, **settings: str) -> Path:
    """``gpu_suite.sh run`` with ``settings``, every ``python`` it calls replaced by the shell line ``script`` (other
    commands a test shims beforehand go in the same ``tmp_path / "bin"``); returns the session folder."""
    shim = _python_shim(tmp_path, script)
    session = tmp_path / "session"
    env = {**os.environ, "S": str(session), "OUT": str(tmp_path / "out"), "PATH": f"{shim}:{os.environ['PATH']}",
           **settings}
    subprocess.run(["bash", str(BENCHMARKS / "gpu_suite.sh"), "run"], check=True, env=env, cwd=BENCHMARKS.parent,
                   capture_output=True, text=True, timeout=60)
    return session


def test_gpu_suite_sweep_runs_one_physics_benchmark_per_option_with_its_flag(tmp_path):
    session = _run_with_python_shim(tmp_path, 'echo \'{"args": "\'"$*"\'"}\'', PLAN="sweep",
                                    SWEEP="default physics:iterations=5 solver:solver=cg mjw:broadphase=1")
    rows = {row["step"]: row["result"]["args"] for row in map(json.loads, (session / "results.jsonl").open())}
    base = "benchmarks/physics.py --num-envs 4096 --steps 100 --device cuda:0 --tactile"
    assert rows == {
        "sweep_default": base,
        "sweep_physics_iterations_5": f"{base} --physics iterations=5",
        "sweep_solver_solver_cg": f"{base} --solver-option solver=cg",
        "sweep_mjw_broadphase_1": f"{base} --mjw-option broadphase=1",
    }


@pytest.mark.parametrize("option", ["solver:tolerance=1e-4", "physics:iterations", "iterations=5"])
def test_gpu_suite_refuses_a_solver_option_the_env_cannot_take_before_starting_anything(tmp_path, option: str):
    result = _refused_start(tmp_path, PLAN="solver", SOLVER_SWEEP=f"default {option}")
    assert f"SOLVER_SWEEP: bad option '{option}'; allowed: default, physics:FIELD=VALUE" in result.stderr


def test_gpu_suite_update_plan_times_the_old_solver_cap_beside_the_default_when_asked(tmp_path):
    session = _run_with_python_shim(tmp_path, 'echo \'{"args": "\'"$*"\'"}\'', PLAN="update", UPDATE_BENCH="cap10")
    rows = {row["step"]: row["result"]["args"] for row in map(json.loads, (session / "results.jsonl").open())}
    train = "benchmarks/train.py --device cuda:0 --warmup 3 --cuda-graph --num-envs 4096 --iterations 6"
    assert rows["update_train_4096"] == f"{train} --cuda-graph-update"
    assert rows["update_tf32_cap10_train_4096"] == f"{train} --cuda-graph-update --tf32 --physics iterations=10"
    assert "update_tf32_train_4096" not in rows and "update_train_16384" not in rows


def test_gpu_suite_managers_plan_tests_then_times_the_env_step_three_ways_and_training_with_and_without(tmp_path):
    session = _run_with_python_shim(tmp_path, 'echo \'{"args": "\'"$*"\'"}\'', PLAN="managers")
    rows = {row["step"]: row["result"]["args"] for row in map(json.loads, (session / "results.jsonl").open())}
    env = ("benchmarks/env.py --num-envs 4096 --device cuda:0 --steps 200 --graph-managers --cuda-graph"
           " --watchdog-s 200 --task")
    train = "benchmarks/train.py --num-envs 4096 --iterations 6 --warmup 2 --device cuda:0"
    assert list(rows) == ["managers_tests", "managers_env_4096", "managers_go2_env_4096", "managers_base_train_4096",
                          "managers_train_4096"]
    tests = "-o faulthandler_timeout=150 tests/test_cuda_graph.py -k matches_the_eager_step"
    assert rows["managers_tests"].endswith(tests)
    assert rows["managers_env_4096"] == f"{env} TacLoco-Go2-WX250s-Tactile-v0"
    assert rows["managers_go2_env_4096"] == f"{env} TacLoco-Go2-Flat-v0"
    assert rows["managers_base_train_4096"] == train and rows["managers_train_4096"] == f"{train} --graph-managers"


@pytest.mark.parametrize(
    ("name", "argv", "message"),
    [
        ("env", ["--device", "cpu", "--graph-managers"], "--graph-managers needs a CUDA --device, got 'cpu'"),
        ("env", ["--device", "cuda:0", "--graph-managers", "--warmup", "1"], "--graph-managers needs --warmup >= 2"),
        ("train", ["--device", "cpu", "--graph-managers", "--cuda-graph"], "--graph-managers and --cuda-graph exclude"),
        ("env", ["--device", "cpu", "--watchdog-s", "-1"], "--watchdog-s must be >= 0"),
    ],
)
def test_a_benchmark_refuses_the_managers_graph_where_it_cannot_run(name, argv, message, capsys):
    with pytest.raises(SystemExit):
        load(name).main(argv)
    assert message in capsys.readouterr().err


def test_env_benchmark_watchdog_prints_where_the_run_was_and_exits():
    result = subprocess.run([sys.executable, str(BENCHMARKS / "env.py"), "--device", "cpu", "--num-envs", "2",
                             "--steps", "100000", "--watchdog-s", "2"], capture_output=True, text=True, timeout=120,
                            check=False)
    assert result.returncode != 0 and result.stdout == ""
    assert "env benchmark: build (0.0 s)" in result.stderr
    assert "Timeout (0:00:02)!" in result.stderr and 'File "' in result.stderr


def test_gpu_suite_update_plan_times_16384_envs_with_tf32_when_asked(tmp_path):
    session = _run_with_python_shim(tmp_path, 'echo \'{"args": "\'"$*"\'"}\'', PLAN="update",
                                    UPDATE_BENCH="tf32_16384")
    rows = {row["step"]: row["result"]["args"] for row in map(json.loads, (session / "results.jsonl").open())}
    train = "benchmarks/train.py --device cuda:0 --warmup 3 --cuda-graph"
    assert rows["update_tf32_train_16384"] == f"{train} --num-envs 16384 --iterations 3 --cuda-graph-update --tf32"
    assert "update_train_16384" not in rows


def test_gpu_suite_solver_plan_counts_times_and_evaluates_each_option_but_the_default(tmp_path):
    session = _run_with_python_shim(tmp_path, 'echo \'{"args": "\'"$*"\'"}\'', PLAN="solver", EPISODES="100",
                                    SOLVER_SWEEP="default physics:iterations=5")
    rows = {row["step"]: row["result"]["args"] for row in map(json.loads, (session / "results.jsonl").open())}
    counts = "benchmarks/solver_iterations.py --num-envs 4096 --device cuda:0 --steps 100 --warmup 50"
    speed = "benchmarks/env.py --task TacLoco-Go2-WX250s-Tactile-v0 --num-envs 4096 --device cuda:0 --steps 200"
    out = session / "eval" / "solver_physics_iterations_5"
    assert rows == {
        "solver_default": counts,
        "solver_env_default": f"{speed} --cuda-graph",
        "solver_physics_iterations_5": f"{counts} --physics iterations=5",
        "solver_env_physics_iterations_5": f"{speed} --cuda-graph --physics iterations=5",
        "solver_eval_physics_iterations_5": f"evaluate.py task=tac_loco eval.policy=policies/tac_loco/policy.pt "
        f"eval.episodes=100 eval.out={out}/summary.json eval.plots_dir={out} env.scene.physics.iterations=5",
    }


@pytest.mark.parametrize("tests_pass", [True, False])
def test_gpu_suite_graph_tests_alone_decide_whether_a_repro_replays(tmp_path, tests_pass: bool):
    session = _run_with_python_shim(tmp_path, f"exit {0 if tests_pass else 1}", PLAN="graphtests")
    assert (session / "graph.ok").exists() is tests_pass and (session / "update.ok").exists() is tests_pass
    assert "tests/test_cuda_graph.py tests/test_rl_graph_update.py" in (session / "log.txt").read_text()


def test_gpu_suite_start_keeps_the_graph_tests_an_earlier_plan_passed_on_the_machine(tmp_path):
    repo, session = _fake_suite_repo(tmp_path), tmp_path / "session"
    session.mkdir()
    (session / "graph.ok").touch()
    env = {**os.environ, "S": str(session), "OUT": str(tmp_path / "out"), "PLAN": "eval", "TASKS": "none",
           "RUN": "r0", "WARP_CACHE_PATH": str(tmp_path / "warp")}
    result = subprocess.run(["bash", "benchmarks/gpu_suite.sh", "start", "60"], check=True, env=env, cwd=repo,
                            capture_output=True, text=True, timeout=120)
    assert "graph.ok: the graph tests passed in an earlier plan on this machine" in result.stderr
    assert (session / "graph.ok").exists() and not (session / "update.ok").exists()
    assert "plan done" in result.stdout


def test_flung_object_records_the_state_that_tripped_the_speed_bound_before_the_reset():
    result = load("flung_object").main(["--num-envs", "2", "--steps", "3", "--physics", "max_joint_speed=1.0"])
    assert result["max_joint_speed"] == 1.0 and result["tripped"] == 2
    assert result["tripped_with_nonfinite_state"] == 0
    for record in result["tripped_envs"].values():
        assert record["fastest_finite_speed"] > 1.0 and 0 <= record["fastest_dof"] < 32
