"""``train.cuda_graph_update``: the PPO update captured once as a CUDA graph and replayed. On the CPU, the checks
that refuse it where it cannot run and the property it relies on (every input of the update keeps its memory from
one update to the next); on a GPU, that the replayed updates give the eager updates' losses and weights."""

from __future__ import annotations

from types import SimpleNamespace

import pytest
import torch
from test_rl_fake_env import FakeTwoGroupEnv
from test_rl_ppo import small_cfg

from tac_loco.rl.ppo import TwoStreamPPO
from tac_loco.rl.runner import TacLocoRunner
from tac_loco.tasks.go2_flat import go2_flat_rl_cfg


def test_a_graphed_update_needs_a_cuda_device() -> None:
    with pytest.raises(ValueError, match=r"train\.cuda_graph_update\) needs a CUDA device, got device='cpu'"):
        TacLocoRunner(FakeTwoGroupEnv(), small_cfg(cuda_graph_update=True), None, "cpu", run_config={})


def test_a_learner_without_a_graphed_update_refuses_it() -> None:
    cfg = go2_flat_rl_cfg(None, cuda_graph_update=True)  # type: ignore[arg-type]  # it reads no env config
    cfg["obs_groups"] = {"actor": ["policy"], "critic": ["policy"]}  # the fake env's groups
    with pytest.raises(ValueError, match=r"replays TwoStreamPPO's update; this task's algorithm is PPO"):
        TacLocoRunner(FakeTwoGroupEnv(), cfg, None, "cpu", run_config={})


def _update_inputs(alg: TwoStreamPPO) -> dict[str, torch.Tensor]:
    """Every tensor a captured update reads besides the learner's parameters and buffers (which the runner keeps in
    place): the rollout, the mini-batch order, the schedule coefficients and the learning rate."""
    st = alg.storage
    assert st.distribution_params is not None and alg._mini_batch_order is not None
    inputs = {f"observations.{key}": value for key, value in st.observations.items()}
    inputs |= {name: getattr(st, name) for name in ("actions", "values", "returns", "advantages", "actions_log_prob")}
    inputs |= {f"distribution_params.{i}": p for i, p in enumerate(st.distribution_params)}
    inputs |= {
        "mini_batch_order": alg._mini_batch_order,
        "beta": alg._beta_tensor,
        "roa_coef": alg._roa_coef_tensor,
        "learning_rate": alg._optimizer_learning_rate,
    }
    return inputs


def test_every_input_of_the_update_keeps_its_memory_across_updates() -> None:
    torch.manual_seed(0)
    runner = TacLocoRunner(FakeTwoGroupEnv(num_envs=8), small_cfg(num_steps_per_env=4), None, "cpu", run_config={})
    runner.learn(2)  # an adaptation iteration, then the first PPO update
    before = _update_inputs(runner.alg)
    order = before["mini_batch_order"].clone()
    runner.learn(2)
    after = _update_inputs(runner.alg)
    assert after.keys() == before.keys()
    for name, tensor in before.items():
        assert after[name] is tensor and after[name].data_ptr() == tensor.data_ptr(), name
    assert not torch.equal(after["mini_batch_order"], order)  # drawn anew, into the same tensor


@pytest.mark.skipif(not torch.cuda.is_available(), reason="needs CUDA")
@pytest.mark.parametrize(("adaptation_interval", "action_bound_coef"), [(0, 0.0), (2, 0.0), (2, 0.01)])
def test_replayed_updates_give_the_eager_updates_losses_and_weights(
    adaptation_interval: int, action_bound_coef: float
) -> None:
    """With ``action_bound_coef`` the clips are tight (1e-3), so the fresh actor's means lie past them and the bound
    term is part of every replayed loss."""
    from test_rl_sync_free import DeviceEnv

    def train(graph_update: bool) -> tuple[list[dict[str, float]], torch.Tensor, TwoStreamPPO]:
        torch.manual_seed(0)
        cfg = small_cfg(num_steps_per_env=8, adaptation_interval=adaptation_interval, cuda_graph_update=graph_update)
        cfg["algorithm"]["action_bound_coef"] = action_bound_coef
        env = DeviceEnv(num_envs=256)
        bounds = (torch.full((env.num_actions,), -1e-3), torch.full((env.num_actions,), 1e-3))
        env.action_manager = SimpleNamespace(clip_bounds=lambda: bounds)  # type: ignore[attr-defined]
        runner = TacLocoRunner(env, cfg, None, "cuda:0", run_config={})
        losses: list[dict[str, float]] = []
        update = runner.alg.update
        runner.alg.update = lambda: losses.append(update()) or losses[-1]  # type: ignore[method-assign]
        runner.learn(6)
        weights = torch.cat([p.detach().flatten() for p in runner.alg.actor.parameters()])
        return losses, weights, runner.alg

    eager_losses, eager_weights, _ = train(False)
    graph_losses, graph_weights, graphed = train(True)
    assert graphed._update_graph is not None and graphed._update_graph.captured
    for iteration, (eager, graph) in enumerate(zip(eager_losses, graph_losses, strict=True)):
        assert graph.keys() == eager.keys()
        if "action_bound" in eager:  # a PPO update, not an adaptation one
            assert (eager["action_bound"] > 0.0) == (action_bound_coef > 0.0), (iteration, eager["action_bound"])
        for key, value in eager.items():
            assert graph[key] == pytest.approx(value, rel=1e-5, abs=1e-7), (iteration, key)
    torch.testing.assert_close(graph_weights, eager_weights, rtol=1e-5, atol=1e-6)


@pytest.mark.skipif(not torch.cuda.is_available(), reason="needs CUDA")
def test_a_graphed_update_follows_captured_rollouts() -> None:
    """Training's configuration: replayed rollouts run no Python, so the actor's distribution still holds the eager
    update's autograd graph when the update is captured (its nodes must be on the capture's stream)."""
    from tac_loco.envs import rl_cfg
    from tac_loco.launch import make_task_env

    task = "TacLoco-Go2-WX250s-Tactile-v0"
    env = make_task_env(task, 64, "cuda:0", seed=0)
    cfg = rl_cfg(task)(env.cfg, cuda_graph=True, cuda_graph_update=True)
    runner = TacLocoRunner(env, cfg, log_dir=None, device="cuda:0", run_config={})
    losses: list[dict[str, float]] = []
    update = runner.alg.update
    runner.alg.update = lambda: losses.append(update()) or losses[-1]  # type: ignore[method-assign]
    runner.learn(4)  # an adaptation update, the eager PPO update, the captured one, a replayed one
    graph = runner.alg._update_graph
    assert graph is not None and graph.captured and runner.rollout_graphs
    assert all(torch.isfinite(torch.tensor(list(loss.values()))).all() for loss in losses[1:])
    assert losses[3] != losses[2]  # the replay ran on the new rollout
    assert torch.isfinite(torch.cat([p.detach().flatten() for p in runner.alg.actor.parameters()])).all()
