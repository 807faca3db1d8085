"""A memoised state quantity is computed once per simulation state and never outlives the state it came from."""

from types import SimpleNamespace

import torch

from tac_loco.envs import ManagerBasedRlEnv
from tac_loco.envs.state_cache import state_cached
from tac_loco.tasks.tac_loco import TacLocoTaskCfg, tac_loco_env_cfg
from tac_loco.tasks.tac_loco.mdp.observations import ee_position_b
from tac_loco.utils.math import frame_relative_position


def test_a_cached_quantity_is_computed_once_until_the_cache_is_emptied():
    calls = []

    @state_cached
    def doubled(env):
        calls.append(1)
        return env.value * 2.0

    env = SimpleNamespace(state_cache={}, value=torch.ones(3))
    assert torch.equal(doubled(env), torch.full((3,), 2.0)) and doubled(env) is doubled(env)
    assert len(calls) == 1
    env.state_cache.clear()
    env.value = torch.zeros(3)
    assert torch.equal(doubled(env), torch.zeros(3)) and len(calls) == 2
    assert doubled.__name__ == "doubled"  # terms keep their names in errors and logs


def test_the_ee_command_of_a_reset_env_starts_from_the_new_pose_not_the_cached_old_one():
    torch.manual_seed(0)
    env = ManagerBasedRlEnv(tac_loco_env_cfg(TacLocoTaskCfg(num_envs=2)))
    for _ in range(30):  # move the EE away from where a reset puts it
        env.step(torch.rand(2, env.num_actions) * 2.0 - 1.0)
    before_reset = ee_position_b(env).clone()  # cached for the pre-reset state, as a step's rewards leave it
    env._reset_idx(torch.tensor([0]))
    data = env.sim.data
    fresh = frame_relative_position(data.root_pose, data.body_pose[:, env.sim.ee_body, :3])
    start = env.command_manager.get_term("ee_position").start
    assert torch.allclose(start[0], fresh[0]) and not torch.allclose(start[0], before_reset[0], atol=1e-3)
    assert torch.equal(ee_position_b(env), fresh)
