"""Captured CUDA graphs (``tac_loco.utils.cuda_graph``): the state write-back and the refusals on any machine, the
env step and the training rollout replayed on a GPU (skipped without one)."""

from typing import ClassVar

import pytest
import torch
import warp as wp
from omegaconf import OmegaConf
from tensordict import TensorDict

from tac_loco.envs import rl_cfg, snapshot
from tac_loco.envs.compiled_managers import COMPILED_WARMUP_STEPS
from tac_loco.launch import make_task_env
from tac_loco.managers import TermCfgError
from tac_loco.rl.runner import TacLocoRunner
from tac_loco.run_checks import RunConfigError, check_run_cfg
from tac_loco.utils.cuda_graph import CapturedGraph, copy_all, restore_rebound_state, state_leaves

TASK = "TacLoco-Go2-WX250s-Tactile-v0"
REPLAY_TOLERANCE = 1e-2  # the replayed env step against the eager one after 30 steps (see the test's docstring)
needs_cuda = pytest.mark.skipif(not wp.is_cuda_available(), reason="needs a CUDA device")


def managers_graph(cfg) -> None:
    """The env config edit of ``env.graph_managers=true``."""
    cfg.graph_managers = True


def compiled_managers_graph(cfg) -> None:
    """``env.graph_managers=true`` with ``env.compile_managers=true``: the graph records the compiled managers."""
    cfg.graph_managers = True
    cfg.compile_managers = True


def test_rebound_tensors_are_copied_back_into_the_captured_ones():
    holder = {"buffer": torch.zeros(3), "groups": TensorDict({"policy": torch.zeros(2, 1)}, batch_size=[2]),
              "history": [torch.zeros(2)], "kept": torch.ones(1)}
    old_buffer, old_policy, old_history, kept = (holder["buffer"], holder["groups"]["policy"], holder["history"][0],
                                                 holder["kept"])
    before = state_leaves({"h": holder})
    holder["buffer"] = torch.arange(3.0)
    holder["groups"] = TensorDict({"policy": torch.full((2, 1), 5.0)}, batch_size=[2])
    holder["history"][0] = torch.tensor([7.0, 8.0])
    holder["kept"].add_(1.0)
    restored = restore_rebound_state(before, state_leaves({"h": holder}))
    assert sorted(restored) == ["h.buffer", "h.groups.policy", "h.history.0"]
    assert holder["buffer"] is old_buffer and old_buffer.tolist() == [0.0, 1.0, 2.0]
    assert holder["groups"]["policy"] is old_policy and (old_policy == 5.0).all()
    assert holder["history"][0] is old_history and old_history.tolist() == [7.0, 8.0]
    assert holder["kept"] is kept and kept.item() == 2.0


def test_paths_sharing_a_rebound_tensor_are_restored_with_one_copy(foreach_copy_calls):
    shared = torch.zeros(())
    holder = {"counts": {"a": shared, "b": shared, "c": shared}}
    before = state_leaves({"h": holder})
    fresh = torch.tensor(4.0)
    holder["counts"] = dict.fromkeys("abc", fresh)
    restored = restore_rebound_state(before, state_leaves({"h": holder}))
    assert sorted(restored) == ["h.counts.a", "h.counts.b", "h.counts.c"] and foreach_copy_calls == [1]
    assert all(holder["counts"][key] is shared for key in "abc") and shared.item() == 4.0


def test_rebound_tensors_are_copied_back_in_one_call_per_dtype(foreach_copy_calls):
    holder = {"x": torch.zeros(2), "y": torch.zeros(3, 2), "done": torch.zeros(2, dtype=torch.bool),
              "steps": torch.zeros(2, dtype=torch.long)}
    old = dict(holder)
    before = state_leaves({"h": holder})
    fresh = {"x": torch.ones(2), "y": torch.full((3, 2), 2.0).t().contiguous().t(),  # a non-contiguous source
             "done": torch.ones(2, dtype=torch.bool), "steps": torch.full((2,), 7)}
    holder.update(fresh)
    restore_rebound_state(before, state_leaves({"h": holder}))
    assert sorted(foreach_copy_calls) == [1, 1, 2]  # float32 (x, y), bool, int64
    for key, tensor in old.items():
        assert holder[key] is tensor and torch.equal(tensor, fresh[key]), key


def test_copies_between_state_that_swapped_run_in_order(foreach_copy_calls):
    """previous <- current, current <- fresh: one fused copy would read ``current`` while writing it."""
    previous, current, fresh = torch.zeros(3), torch.ones(3), torch.full((3,), 2.0)
    copy_all([(previous, current), (current, fresh)])
    assert foreach_copy_calls == [] and previous.tolist() == [1.0] * 3 and current.tolist() == [2.0] * 3


def test_rebound_tensor_of_another_shape_is_an_error_naming_its_path():
    holder = {"buffer": torch.zeros(3)}
    before = state_leaves({"env": holder})
    holder["buffer"] = torch.zeros(4)
    with pytest.raises(RuntimeError, match=r"env\.buffer changed from torch.float32 \(3,\) to torch.float32 \(4,\)"):
        restore_rebound_state(before, state_leaves({"env": holder}))


def test_objects_of_other_packages_are_not_walked():
    module = torch.nn.Linear(2, 2)
    assert state_leaves({"m": {"module": module}}) == {}
    assert list(state_leaves({"m": {"weight": module.weight}})) == ["m.weight"]


def test_an_env_step_rebinds_state_that_the_write_back_restores_into_the_old_tensors():
    """What a capture does after recording the step, here eagerly on the CPU: every tensor the step rebound goes
    back into the tensor of before, holding the step's values."""
    env = make_task_env(TASK, 2, "cpu", seed=0)
    roots = env.graph_state_roots()
    before = state_leaves(roots)
    assert "env.step_count" in before and any(path.startswith("env.obs_buf.") for path in before)
    assert not any(".state_cache." in path for path in before)
    env.step(torch.zeros(2, env.num_actions))
    stepped = {path: leaf.tensor.clone() for path, leaf in state_leaves(roots).items()}
    restored = restore_rebound_state(before, state_leaves(roots))
    assert any(path.startswith("env.obs_buf.") for path in restored)
    after = state_leaves(roots)
    for path in restored:
        assert after[path].tensor is before[path].tensor and torch.equal(after[path].tensor, stepped[path]), path
    assert env.get_observations()["policy"] is before["env.obs_buf.policy"].tensor


def test_a_state_walk_does_not_enter_a_captured_graph():
    """An env holds its managers' graph; the graph's outputs are the graph's, so neither a capture's write-back nor a
    snapshot may treat them as the env's state."""
    graph = object.__new__(CapturedGraph)
    graph._outputs = (torch.zeros(2),)
    assert state_leaves({"env": {"_managers_graph": graph, "kept": torch.ones(1)}}).keys() == {"env.kept"}


def test_cuda_graphs_refuse_a_cpu_device():
    with pytest.raises(ValueError, match="CUDA graphs need a CUDA device, got device='cpu'"):
        CapturedGraph(lambda: None, "cpu", dict)


def test_runner_refuses_cuda_graph_on_the_cpu():
    env = make_task_env(TASK, 2, "cpu", seed=0)
    train_cfg = rl_cfg(TASK)(env.cfg, logger="tensorboard", cuda_graph=True)
    with pytest.raises(ValueError, match=r"cuda_graph=true \(train.cuda_graph\) needs a CUDA device, got device='cpu'"):
        TacLocoRunner(env, train_cfg, log_dir=None, device="cpu", run_config={})


@needs_cuda
def test_replayed_env_step_matches_the_eager_step():
    """Two envs built alike step from the same generator state: one eagerly, one through a captured graph.

    The GPU physics sums contacts with atomics, so even two eager envs drift apart: after these 30 steps, on an H200
    at the solver cap of 7 (2026-12-24), two eager envs differed by up to 4.1e-4 in an observation and the replayed
    one from the eager one by 2.0e-3 and 2.2e-3 (two runs); on the CPU, a 1e-6 nudge of one step's actions grows to
    3.0e-4 over them. ``REPLAY_TOLERANCE`` sits above that drift and below what a stale or skipped replay leaves:
    one step changes the policy observations of 16 envs by up to 0.38 (CPU, the same actions)."""
    envs = [make_task_env(TASK, 16, "cuda:0", seed=0) for _ in range(2)]
    actions = 0.3 * torch.randn(16, envs[0].num_actions, device="cuda:0", generator=torch.Generator("cuda:0"))
    for env in envs:  # eager warm-up of both: every kernel loaded, every lazy buffer built
        torch.manual_seed(1)
        for _ in range(3):
            env.step(actions)
    eager, replayed = envs
    graph = CapturedGraph(lambda: replayed.step(actions), "cuda:0", replayed.graph_state_roots)
    torch.manual_seed(2)
    for _ in range(30):
        eager_obs, eager_reward, eager_dones, _ = eager.step(actions)
    torch.manual_seed(2)
    for _ in range(30):
        graph_obs, graph_reward, graph_dones, _ = graph()
    torch.cuda.synchronize()
    assert graph.captured and int(replayed.step_count) == int(eager.step_count) == 33
    assert torch.equal(graph_dones, eager_dones)
    for group, eager_group in eager_obs.items():
        difference = (graph_obs[group] - eager_group).abs().max().item()
        assert difference < REPLAY_TOLERANCE, f"observation group {group!r} differs by {difference}"
    assert torch.allclose(graph_reward, eager_reward, atol=REPLAY_TOLERANCE)
    assert torch.allclose(replayed.sim.data.root_pose, eager.sim.data.root_pose, atol=REPLAY_TOLERANCE)


def test_the_managers_graph_refuses_a_cpu_device_before_the_scene_is_built():
    with pytest.raises(TermCfgError, match=r"graph_managers=true .* needs a CUDA device .* got device 'cpu'; "
                                           r"allowed on this device: graph_managers=false"):
        make_task_env(TASK, 2, "cpu", seed=0, cfg_transform=managers_graph)


def test_the_managers_graph_refuses_to_run_inside_another_capture(monkeypatch):
    env = make_task_env(TASK, 2, "cpu", seed=0)
    env.graph_managers = True
    monkeypatch.setattr(torch.cuda, "is_available", lambda: True)
    monkeypatch.setattr(torch.cuda, "is_current_stream_capturing", lambda: True)
    with pytest.raises(RuntimeError, match=r"env.graph_managers=true .* cannot run inside another capture .* "
                                           r"set one of the two false"):
        env.step(torch.zeros(2, env.num_actions))


class EagerGraph:
    """Stands in for ``CapturedGraph`` on the CPU: each call runs the function, so the env's use of the graph (when
    it is made, called and dropped) is tested without CUDA."""

    made: ClassVar[list["EagerGraph"]] = []

    def __init__(self, fn, device, state_roots):
        self.fn, self.calls = fn, 0
        EagerGraph.made.append(self)

    def __call__(self):
        self.calls += 1
        return self.fn()


@pytest.mark.parametrize("warmup", [1, COMPILED_WARMUP_STEPS])  # the default, and compile_managers'
def test_the_managers_graph_is_made_after_its_eager_steps_used_after_and_dropped_by_a_reset(monkeypatch, warmup):
    monkeypatch.setattr("tac_loco.envs.manager_based_rl_env.CapturedGraph", EagerGraph)
    monkeypatch.setattr(EagerGraph, "made", [])
    eager, graphed = (make_task_env(TASK, 2, "cpu", seed=0) for _ in range(2))
    graphed.graph_managers = True
    graphed.managers_graph_warmup_steps = warmup
    actions = 0.3 * torch.randn(2, eager.num_actions, generator=torch.Generator().manual_seed(0))
    torch.manual_seed(1)  # each env from the same generator state: their terms draw from the global one
    eager_steps = [eager.step(actions) for _ in range(5)]
    torch.manual_seed(1)
    for step, eager_out in enumerate(eager_steps):
        out = graphed.step(actions)
        made = step + 1 >= warmup  # made by the last eager step, replayed from the next one on
        assert len(EagerGraph.made) == made and (not made or EagerGraph.made[0].calls == step + 1 - warmup)
        for group, value in eager_out[0].items():
            assert torch.equal(out[0][group], value), (step, group)
        assert torch.equal(out[1], eager_out[1]) and torch.equal(out[2], eager_out[2])
    out[3]["log"].clear()
    assert graphed.extras["log"], "a caller's edit of the returned extras must not reach the env's"
    assert graphed.common_step_counter == int(graphed.step_count) == 5
    graphed.reset()
    assert graphed._managers_graph is None
    graphed.step(actions)
    graphed.step(actions)
    assert len(EagerGraph.made) == 2 and EagerGraph.made[1].calls == 1


def test_the_run_config_refuses_the_managers_graph_inside_a_captured_rollout():
    cfg = OmegaConf.create({"env": {"graph_managers": True}, "train": {"cuda_graph": True}})
    with pytest.raises(RunConfigError, match=r"env.graph_managers=true and train.cuda_graph=true exclude each other"):
        check_run_cfg(cfg, "train")
    cfg.train.cuda_graph = False
    check_run_cfg(cfg, "train")


def test_a_snapshot_leaves_the_managers_graph_setting_out():
    """It is a device policy like ``host_checks``: resuming on another machine must not inherit it."""
    env = make_task_env(TASK, 2, "cpu", seed=0)
    env.step(torch.zeros(2, env.num_actions))
    paths = snapshot.capture(env)["objects"]
    assert not any("graph_managers" in path or "host_checks" in path for path in paths)


@needs_cuda
@pytest.mark.parametrize("edit", [managers_graph, compiled_managers_graph], ids=["eager_managers", "compiled"])
def test_the_managers_graph_matches_the_eager_step_and_a_reset_drops_it(edit):
    """The post-physics managers (as written, or compiled) replayed as their own graph, the physics as its Warp graph
    in between, against an eager env built alike: the same drift bound as the whole-step replay above."""
    eager = make_task_env(TASK, 16, "cuda:0", seed=0)
    replayed = make_task_env(TASK, 16, "cuda:0", seed=0, cfg_transform=edit)
    actions = 0.3 * torch.randn(16, eager.num_actions, device="cuda:0", generator=torch.Generator("cuda:0"))
    outputs = {}
    for name, env in (("eager", eager), ("replayed", replayed)):
        torch.manual_seed(2)
        for _ in range(30):
            outputs[name] = env.step(actions)
    torch.cuda.synchronize()
    graph = replayed._managers_graph
    assert graph is not None and graph.captured
    assert int(replayed.step_count) == int(eager.step_count) == 30 == replayed.common_step_counter
    (eager_obs, eager_reward, eager_dones, eager_extras), (obs, reward, dones, extras) = outputs.values()
    assert torch.equal(dones, eager_dones) and sorted(extras["log"]) == sorted(eager_extras["log"])
    for group, eager_group in eager_obs.items():
        difference = (obs[group] - eager_group).abs().max().item()
        assert difference < REPLAY_TOLERANCE, f"observation group {group!r} differs by {difference}"
    assert torch.allclose(reward, eager_reward, atol=REPLAY_TOLERANCE)
    assert torch.allclose(replayed.sim.data.root_pose, eager.sim.data.root_pose, atol=REPLAY_TOLERANCE)
    assert torch.equal(replayed.get_observations()["policy"], obs["policy"])
    replayed.reset()
    assert replayed._managers_graph is None
    for _ in range(3):
        obs, *_ = replayed.step(actions)
    assert replayed._managers_graph is not graph and replayed._managers_graph.captured
    assert all(torch.isfinite(value).all() for value in obs.values())


@needs_cuda
def test_training_with_captured_rollouts_learns_and_logs(tmp_path):
    env = make_task_env(TASK, 64, "cuda:0", seed=0)
    train_cfg = rl_cfg(TASK)(env.cfg, logger="tensorboard", cuda_graph=True)
    runner = TacLocoRunner(env, train_cfg, log_dir=str(tmp_path), device="cuda:0", run_config={})
    std_before = runner.alg.actor.obs_normalizer._std
    runner.learn(4)
    steps = 4 * train_cfg["num_steps_per_env"]
    assert runner.rollout_graphs and all(graph.captured for graph in runner.rollout_graphs.values())
    assert env.common_step_counter == int(env.step_count) == steps
    assert runner.alg.actor.obs_normalizer._std is std_before  # the update kept the tensor the graph reads
    assert not torch.equal(std_before, torch.ones_like(std_before))
    rewards, lengths = runner.logger.finished_episodes()
    assert all(torch.isfinite(torch.tensor(rewards))) and all(0 < length <= steps for length in lengths)
    assert torch.isfinite(torch.cat([p.flatten() for p in runner.alg.actor.parameters()])).all()
