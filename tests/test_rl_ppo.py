"""Two-stream PPO: advantage mixing per head, per-group GAE, the beta clock, value heads on a toy problem."""

from __future__ import annotations

from types import SimpleNamespace

import pytest
import torch
from rsl_rl.algorithms import PPO
from rsl_rl.runners import OnPolicyRunner
from rsl_rl.storage import RolloutStorage
from test_rl_fake_env import FakeTwoGroupEnv

from tac_loco.rl import TacLocoActor, mixed_surrogate, tac_loco_train_cfg
from tac_loco.rl.ppo import adaptation_action_loss, linear_ramp


def small_cfg(**kwargs) -> dict:
    """The paper's config with narrow layers, so learning tests run in seconds."""
    cfg = tac_loco_train_cfg(**kwargs)
    cfg["actor"].update(
        backbone_dims=[32],
        head_dims=[[32], [32]],
        tactile_encoder_dims=[16],
        privileged_encoder_dims=[32],
        history_encoder_dims=[32],
        latent_dim=8,
    )
    cfg["critic"].update(backbone_dims=[64], head_dims=[[64], [64]])
    return cfg


@pytest.mark.parametrize("beta", [0.0, 0.5, 1.0])
def test_surrogate_couples_heads_to_advantages_by_beta(beta: float) -> None:
    """d(surrogate)/d(log-prob of head h) depends on the other group's advantage exactly through beta."""
    batch = 16
    # log-ratios within +-0.1: inside the clip range (0.8, 1.2), where the surrogate is not flat
    log_prob = (0.05 * torch.randn(batch, 2)).clamp(-0.1, 0.1).requires_grad_()
    advantages = torch.randn(batch, 2, requires_grad=True)  # columns (A_loco, A_manip)
    loss = mixed_surrogate(log_prob, torch.zeros(batch, 2), advantages, beta, clip=0.2)
    (head_grad,) = torch.autograd.grad(loss, log_prob, create_graph=True)  # columns (legs, arm)
    ratio = log_prob.detach().exp()
    leg_wrt_adv = torch.autograd.grad(head_grad[:, 0].sum(), advantages, retain_graph=True)[0]
    arm_wrt_adv = torch.autograd.grad(head_grad[:, 1].sum(), advantages)[0]
    torch.testing.assert_close(leg_wrt_adv[:, 0], -ratio[:, 0] / batch)  # legs: own A_loco, weight 1
    torch.testing.assert_close(leg_wrt_adv[:, 1], -beta * ratio[:, 0] / batch)  # legs: A_manip, weight beta
    torch.testing.assert_close(arm_wrt_adv[:, 1], -ratio[:, 1] / batch)
    torch.testing.assert_close(arm_wrt_adv[:, 0], -beta * ratio[:, 1] / batch)


def _head_grads(beta: float, zero_group: int) -> tuple[float, float]:
    """Gradient norms of the leg and arm heads (and their std entries) with one group's advantage zeroed."""
    torch.manual_seed(0)
    cfg = tac_loco_train_cfg()
    env = FakeTwoGroupEnv(num_envs=32)
    obs = env.get_observations()
    actor_cfg = {k: v for k, v in cfg["actor"].items() if k != "class_name"}
    actor = TacLocoActor(obs, cfg["obs_groups"], "actor", 19, **actor_cfg)
    actor.use_privileged_latent = True
    actions = actor(obs, stochastic_output=True).detach()
    old_log_prob = actor.head_log_prob(actions).detach()
    advantages = torch.randn(32, 2)
    advantages[:, zero_group] = 0.0
    actor(obs, stochastic_output=True)
    mixed_surrogate(actor.head_log_prob(actions), old_log_prob, advantages, beta, clip=0.2).backward()
    std_grad = actor.distribution.std_param.grad
    norms = []
    for head, dims in zip(actor.mlp.heads, (slice(0, 12), slice(12, 19)), strict=True):
        norms.append(sum(p.grad.norm() ** 2 for p in head.parameters()).sqrt().item() + std_grad[dims].norm().item())
    return norms[0], norms[1]


def test_beta_zero_keeps_each_head_on_its_own_advantage() -> None:
    legs, arm = _head_grads(beta=0.0, zero_group=0)  # only A_manip is non-zero
    assert legs == 0.0 and arm > 0.0
    legs, arm = _head_grads(beta=0.0, zero_group=1)  # only A_loco is non-zero
    assert arm == 0.0 and legs > 0.0


def test_beta_one_gives_both_heads_both_advantages() -> None:
    for zero_group in (0, 1):
        legs, arm = _head_grads(beta=1.0, zero_group=zero_group)
        assert legs > 0.0 and arm > 0.0


def test_gae_per_group_equals_rsl_rl_gae_on_each_group_alone() -> None:
    torch.manual_seed(1)
    runner = OnPolicyRunner(FakeTwoGroupEnv(num_envs=6), small_cfg(), None, "cpu")
    alg, st = runner.alg, runner.alg.storage
    st.rewards.normal_()
    st.values.normal_()
    st.dones.copy_(torch.rand_like(st.dones, dtype=torch.float) < 0.2)
    obs = runner.env.get_observations()
    last_values = alg.critic(obs).detach()
    alg.compute_returns(obs)
    for group in range(2):
        column = SimpleNamespace(
            num_transitions_per_env=st.num_transitions_per_env,
            dones=st.dones,
            rewards=st.rewards[..., group : group + 1],
            values=st.values[..., group : group + 1],
            returns=torch.zeros_like(st.values[..., :1]),
        )
        reference = SimpleNamespace(
            storage=column,
            gamma=alg.gamma,
            lam=alg.lam,
            normalize_advantage_per_mini_batch=False,
            critic=_FixedCritic(last_values[:, group : group + 1]),
        )
        PPO.compute_returns(reference, obs)  # rsl_rl's own single-stream GAE and normalisation
        torch.testing.assert_close(st.returns[..., group : group + 1], column.returns)
        torch.testing.assert_close(st.advantages[..., group : group + 1], column.advantages)


class _FixedCritic:
    """Just enough critic for ``PPO.compute_returns``: fixed last values, no hidden state."""

    def __init__(self, values: torch.Tensor) -> None:
        self.values = values

    def __call__(self, obs: object) -> torch.Tensor:
        return self.values

    def get_hidden_state(self) -> None:
        return None

    def reset(self, hidden_state: None = None) -> None:
        pass


def test_beta_and_roa_coefficient_schedules() -> None:
    assert [linear_ramp(s, 0.0, 1.0, 0, 9000) for s in (0, 4500, 9000, 20000)] == [0.0, 0.5, 1.0, 1.0]
    assert [linear_ramp(s, 0.0, 0.1, 3000, 7000) for s in (0, 3000, 10000)] == [0.0, 0.0, 0.1]
    runner = OnPolicyRunner(
        FakeTwoGroupEnv(num_envs=4), small_cfg(beta_steps=4, adaptation_interval=3, num_steps_per_env=4), None, "cpu"
    )
    betas, adapting = [], []
    for _ in range(5):
        adapting.append(runner.alg.is_adaptation_iteration)
        runner.learn(1)
        betas.append(runner.alg.beta)
    assert betas == [0.25, 0.5, 0.75, 1.0, 1.0]
    assert adapting == [True, False, False, True, False]


def test_an_adaptation_interval_of_one_trains_the_history_encoder_alone() -> None:
    """``adaptation_interval=1`` (the student's encoder-only continuation): every update is an adaptation step, so
    the history encoder moves towards the privileged latent while the policy, its other encoders and the critic keep
    their weights (the running normalisers still update, as in any rollout)."""
    torch.manual_seed(3)
    runner = OnPolicyRunner(
        FakeTwoGroupEnv(num_envs=8), small_cfg(adaptation_interval=1, num_steps_per_env=8), None, "cpu"
    )
    networks = {"actor": runner.alg._raw_actor, "critic": runner.alg.critic}

    def weights() -> dict[str, torch.Tensor]:
        return {
            f"{net}.{name}": value.clone()
            for net, module in networks.items()
            for name, value in module.state_dict().items()
        }

    before = weights()
    runner.learn(3)
    after = weights()
    changed = {name for name in before if not torch.equal(before[name], after[name]) and "normalizer" not in name}
    assert changed and all(name.startswith("actor.history_encoder.") for name in changed), sorted(changed)
    assert runner.alg.num_updates == 3


def test_the_adaptation_action_loss_reaches_the_student_latent_alone() -> None:
    """The action-matching term is zero when the student's latent equals the teacher's, equals the plain squared
    action gap otherwise, and sends gradient to the latent only: the policy MLP and the tactile encoder get no
    grads, so the adaptation step can never move the policy."""
    torch.manual_seed(4)
    env = FakeTwoGroupEnv(num_envs=6)
    runner = OnPolicyRunner(env, small_cfg(adaptation_interval=1, num_steps_per_env=4), None, "cpu")
    actor = runner.alg._raw_actor
    obs = env.get_observations()
    teacher = actor.privileged_latent(obs).detach()
    assert adaptation_action_loss(actor, obs, teacher.clone(), teacher).item() == 0.0
    student = (teacher + 0.5 * torch.randn_like(teacher)).requires_grad_(True)
    loss = adaptation_action_loss(actor, obs, student, teacher)
    loss.backward()
    assert loss.item() > 0.0 and student.grad is not None and student.grad.abs().sum() > 0.0
    assert all(p.grad is None for p in (*actor.mlp.parameters(), *actor.tactile_encoder.parameters()))
    expected = (actor.mlp(actor.get_latent(obs, student)) - actor.mlp(actor.get_latent(obs, teacher))).square()
    torch.testing.assert_close(loss, expected.sum(-1).mean())


def test_an_adaptation_action_coefficient_trains_the_encoder_alone_and_logs_its_term() -> None:
    torch.manual_seed(5)
    cfg = small_cfg(adaptation_interval=1, num_steps_per_env=8)
    cfg["algorithm"]["adaptation_action_coef"] = 1.0
    runner = OnPolicyRunner(FakeTwoGroupEnv(num_envs=8), cfg, None, "cpu")
    actor = runner.alg._raw_actor
    policy = {name: p.clone() for name, p in actor.mlp.named_parameters()}
    encoder = {name: p.clone() for name, p in actor.history_encoder.named_parameters()}
    update, logged = runner.alg.update, []
    runner.alg.update = lambda: logged.append(update()) or logged[-1]
    runner.learn(2)
    assert all(torch.equal(policy[name], p) for name, p in actor.mlp.named_parameters())
    assert any(not torch.equal(encoder[name], p) for name, p in actor.history_encoder.named_parameters())
    assert [set(losses) for losses in logged] == [{"adaptation", "adaptation_action", "beta"}] * 2
    assert all(losses["adaptation_action"] > 0.0 for losses in logged)


def test_a_negative_adaptation_action_coefficient_is_refused() -> None:
    cfg = small_cfg()
    cfg["algorithm"]["adaptation_action_coef"] = -1.0
    with pytest.raises(ValueError, match="adaptation_action_coef"):
        OnPolicyRunner(FakeTwoGroupEnv(num_envs=2), cfg, None, "cpu")


def test_value_heads_learn_their_own_returns() -> None:
    """r_loco = a and r_manip = b per env (a, b in the privileged obs): V_loco -> 2a and V_manip -> 2b at gamma 0.5.

    Predicting zero would be off by E|2a| = 1; swapping the heads' targets by about 1.3."""
    torch.manual_seed(2)
    cfg = small_cfg(tactile=False, adaptation_interval=0)
    cfg["algorithm"].update(
        gamma=0.5, use_clipped_value_loss=False, schedule="fixed", learning_rate=3e-3, num_mini_batches=2
    )
    runner = OnPolicyRunner(FakeTwoGroupEnv(num_envs=16, episode_length=8, tactile=False), cfg, None, "cpu")
    runner.learn(15)
    probe = FakeTwoGroupEnv(num_envs=256, tactile=False, seed=7)
    values = runner.alg.critic(probe.get_observations()).detach()
    target = 2.0 * probe.coef
    errors = (values - target).abs().mean(dim=0)
    crossed = (values - target.flip(-1)).abs().mean(dim=0)
    assert (errors < 0.15).all(), errors
    assert (crossed > 0.8).all(), crossed


def test_storage_keeps_each_transition_at_its_step_with_one_copy_per_dtype(foreach_copy_calls) -> None:
    runner = OnPolicyRunner(FakeTwoGroupEnv(num_envs=3), small_cfg(), None, "cpu")
    st = runner.alg.storage
    st.clear()
    transitions = []
    for _ in range(2):
        transition = RolloutStorage.Transition()
        transition.observations = runner.env.get_observations().apply(lambda x: torch.randn_like(x))
        transition.actions = torch.randn_like(st.actions[0])
        transition.rewards, transition.values = torch.randn(3, 2), torch.randn(3, 2)
        transition.actions_log_prob = torch.randn(3, 2)
        transition.dones = torch.tensor([True, False, True])
        transition.distribution_params = (torch.randn_like(st.actions[0]), torch.rand_like(st.actions[0]))
        transitions.append(transition)
    foreach_copy_calls.clear()  # only the stored transitions' copies
    for transition in transitions:
        st.add_transition(transition)
    assert len(foreach_copy_calls) == 2 * len({st.dones.dtype, torch.float32})  # float buffers, the dones' buffer
    for step, transition in enumerate(transitions):
        for key in st.observations.keys():  # noqa: SIM118 (a TensorDict iterates its keys only so)
            assert torch.equal(st.observations[key][step], transition.observations[key]), key
        assert torch.equal(st.actions[step], transition.actions) and torch.equal(st.values[step], transition.values)
        assert torch.equal(st.rewards[step], transition.rewards)
        assert torch.equal(st.actions_log_prob[step], transition.actions_log_prob)
        assert st.dones[step].flatten().tolist() == [1, 0, 1]
        for buffer, p in zip(st.distribution_params, transition.distribution_params, strict=True):
            assert torch.equal(buffer[step], p)
