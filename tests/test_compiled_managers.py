"""``env.compile_managers`` (``tac_loco.envs.compiled_managers``): a compiled env computes what the eager one does,
draws the same random numbers, and compiles once, not at every step. On the CPU always, on a GPU when there is one."""

import pytest
import torch
import torch._dynamo
import warp as wp

from tac_loco.envs.compiled_managers import COMPILED_MANAGERS, COMPILED_WARMUP_STEPS
from tac_loco.launch import make_task_env

TASK = "TacLoco-Go2-WX250s-Tactile-v0"
DEVICES = ["cpu", pytest.param("cuda:0", marks=pytest.mark.skipif(not wp.is_cuda_available(), reason="needs CUDA"))]


def _env(device: str, compiled: bool):
    return make_task_env(TASK, 2, device, seed=0, cfg_transform=lambda cfg: setattr(cfg, "compile_managers", compiled))


def _rng_state(device: str) -> torch.Tensor:
    """The state of the generator the env's terms draw from (the CPU's or the GPU's)."""
    return torch.cuda.get_rng_state(device) if device.startswith("cuda") else torch.get_rng_state()


def _step(env, actions: torch.Tensor, rng_state: torch.Tensor) -> tuple:
    """One step from the given generator state; returns the step's outputs and the state it left."""
    if env.device.startswith("cuda"):
        torch.cuda.set_rng_state(rng_state, env.device)
    else:
        torch.set_rng_state(rng_state)
    obs, reward, dones, _ = env.step(actions)
    return obs.clone(), reward.clone(), dones.clone(), _rng_state(env.device)


@pytest.mark.parametrize("device", DEVICES)
def test_a_compiled_env_steps_like_the_eager_one_and_compiles_once(device):
    torch._dynamo.reset()
    eager, compiled = _env(device, False), _env(device, True)
    for name in COMPILED_MANAGERS:
        assert getattr(compiled, name).compute is not getattr(eager, name).compute
    assert (eager.managers_graph_warmup_steps, compiled.managers_graph_warmup_steps) == (1, COMPILED_WARMUP_STEPS)
    generator = torch.Generator().manual_seed(1)
    rng = _rng_state(device)
    graphs_after_warmup = None
    for step in range(12):
        actions = (torch.rand(2, eager.num_actions, generator=generator) * 2.0 - 1.0).to(device)
        obs_e, reward_e, dones_e, rng_e = _step(eager, actions, rng)
        obs_c, reward_c, dones_c, rng_c = _step(compiled, actions, rng)
        assert torch.equal(rng_c, rng_e), f"step {step}: the compiled env drew other random numbers"
        assert torch.equal(dones_c, dones_e), f"step {step}"
        torch.testing.assert_close(reward_c, reward_e, rtol=1e-5, atol=1e-6, msg=f"step {step}: reward")
        for group, expected in obs_e.items():
            torch.testing.assert_close(obs_c[group], expected, rtol=1e-5, atol=1e-5, msg=f"step {step}: {group}")
        rng = rng_e
        if step == COMPILED_WARMUP_STEPS - 1:  # the first steps fill lazy lookups (joint columns): one recompile
            graphs_after_warmup = torch._dynamo.utils.counters["stats"]["unique_graphs"]
    assert graphs_after_warmup >= len(COMPILED_MANAGERS)
    assert torch._dynamo.utils.counters["stats"]["unique_graphs"] == graphs_after_warmup, "recompiled after warm-up"
