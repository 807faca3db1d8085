"""PPO with a locomotion and a manipulation reward stream, advantage mixing and Regularized Online Adaptation.

Two streams (Fu et al. 2022, used by the TAC-LOCO paper): rewards, values, GAE and advantages are kept per reward
group ("loco", "manip"), and each action head gets its own clipped ratio weighted by a mixed advantage,
    legs:  A_loco + beta * A_manip,        arm + gripper:  A_manip + beta * A_loco,
with beta rising linearly over ``beta_steps`` updates. rsl_rl's ``update()`` gets no iteration number, so this class
counts its own updates (saved in checkpoints) for beta and for the adaptation schedule.

Regularized Online Adaptation as in Deep Whole-Body Control's reference code: every ``adaptation_interval``-th
iteration (0, 20, 40, ...) collects its rollout with the history latent and only trains the history encoder toward
the detached privileged latent; the other iterations collect with the privileged latent and add
``roa_coef * ||z_priv - sg(z_hist)||`` to the PPO loss, ``roa_coef`` ramping linearly per ``roa_coef_schedule``.

The update never waits for the GPU inside its mini-batch loop: losses are summed on the device and read once per
update, the learning rate is a float64 device tensor that the adaptive-KL rule updates in place (rsl_rl's exact
rule, as ``torch.where``) and a fused Adam reads directly (fused optimizers take a tensor learning rate). Its inputs
(the mini-batch order, beta, the ROA coefficient, the rollout) sit in tensors that keep their memory, so with
``graph_update`` the whole update (epochs x mini-batches) is captured once as a CUDA graph and replayed.
"""

from __future__ import annotations

import inspect
from collections.abc import Iterator, Sequence
from itertools import chain

import torch
from rsl_rl.algorithms import PPO
from rsl_rl.env import VecEnv
from rsl_rl.storage import RolloutStorage
from rsl_rl.utils import reduce_gradients_in_buckets, resolve_class, resolve_obs_groups, resolve_optimizer
from tensordict import TensorDict
from torch import nn

from tac_loco.rl.models import TacLocoActor, TwoHeadCritic
from tac_loco.rl.storage import GroupRolloutStorage
from tac_loco.utils.cuda_graph import CapturedGraph


def linear_ramp(step: int, start: float, end: float, delay: int, duration: int) -> float:
    """``start`` until ``delay``, then linear to ``end`` over ``duration`` steps, then ``end``."""
    progress = min(max(step - delay, 0) / duration, 1.0) if duration > 0 else float(step >= delay)
    return start + (end - start) * progress


def mixed_advantages(advantages: torch.Tensor, beta: float | torch.Tensor) -> torch.Tensor:
    """(B, 2) advantages (loco, manip) -> (B, 2) head weights (legs, arm): own group plus beta x the other."""
    return advantages + beta * advantages.flip(-1)


def mixed_surrogate(
    log_prob: torch.Tensor,
    old_log_prob: torch.Tensor,
    advantages: torch.Tensor,
    beta: float | torch.Tensor,
    clip: float,
) -> torch.Tensor:
    """Clipped PPO surrogate loss summed over the two heads, each with its own ratio and mixed advantage.

    ``log_prob`` and ``old_log_prob`` are (B, 2) per-head log-probabilities (legs, arm); ``advantages`` (B, 2) is
    (A_loco, A_manip). The sum of the heads' terms is the paper's objective J with PPO's clipping per head.
    """
    weights = mixed_advantages(advantages, beta)
    ratio = torch.exp(log_prob - old_log_prob)
    surrogate = -weights * ratio
    surrogate_clipped = -weights * ratio.clamp(1.0 - clip, 1.0 + clip)
    return torch.max(surrogate, surrogate_clipped).mean(dim=0).sum()


PPO_LOSS_KEYS = ("surrogate", "value_loco", "value_manip", "entropy", "roa", "kl", "action_bound")
"""The mean losses of a PPO update, in the order they are summed on the device."""


def action_bound_loss(mean: torch.Tensor, low: torch.Tensor, high: torch.Tensor) -> torch.Tensor:
    """``mean_b sum_j max(0, mu_bj - high_j)^2 + max(0, low_j - mu_bj)^2`` for the (B, A) Gaussian means ``mu`` and
    the (A,) bounds: zero inside them. Past a bound the env clips every sample to the same action, so the surrogate
    gives the mean no gradient there and only this term pulls it back (our addition, not the paper's PPO;
    docs/results.md, "The gripper action beyond its clip")."""
    return (torch.clamp_min(mean - high, 0.0).square() + torch.clamp_min(low - mean, 0.0).square()).sum(-1).mean()


def adaptation_action_loss(
    actor: TacLocoActor, obs: TensorDict, history_latent: torch.Tensor, privileged_latent: torch.Tensor
) -> torch.Tensor:
    """``mean_b sum_j (mu_j(o_b, z_hist_b) - mu_j(o_b, z_priv_b))^2``: how far the (B, A) action means of the frozen
    policy move when the student's (B, latent) latent replaces the teacher's. Gradients reach ``history_latent``
    only: the proprio and tactile context is computed without them and ``TacLocoActor.frozen_mean`` runs the policy
    on detached weights. Ours, not DWBC's: its latent L2 weighs every latent dimension alike, whether the policy
    reads it or not (docs/results.md, "What the student misses")."""
    with torch.no_grad():
        context = actor.policy_context(obs)
        target = actor.frozen_mean(context, privileged_latent)
    return (actor.frozen_mean(context, history_latent) - target).square().sum(dim=-1).mean()


class TwoStreamPPO(PPO):
    """PPO on ``TacLocoActor`` / ``TwoHeadCritic`` with per-group GAE, advantage mixing and ROA."""

    actor: TacLocoActor
    critic: TwoHeadCritic
    storage: GroupRolloutStorage

    def __init__(
        self,
        actor: TacLocoActor,
        critic: TwoHeadCritic,
        storage: GroupRolloutStorage,
        reward_groups: Sequence[str] = ("loco", "manip"),
        beta_start: float = 0.0,
        beta_end: float = 1.0,
        beta_steps: int = 9000,
        adaptation_interval: int = 20,
        roa_coef_schedule: Sequence[float] = (0.0, 0.1, 3000, 7000),
        graph_update: bool = False,
        action_bound_coef: float = 0.0,
        action_bounds: tuple[torch.Tensor, torch.Tensor] | None = None,
        adaptation_action_coef: float = 0.0,
        **ppo_kwargs,
    ) -> None:
        """``roa_coef_schedule`` is (start, end, delay, duration) in updates; ``adaptation_interval`` 0 disables the
        adaptation iterations (the history encoder is then never trained). ``graph_update`` (ours; the run key
        ``cuda_graph_update``; CUDA and one GPU only) replays each PPO update from the second on as one captured
        CUDA graph: the same kernels on the same inputs, without the host launching the kernels of some 20
        mini-batch steps one by one. ``action_bound_coef`` (ours; 0, the default, is the paper's PPO) weighs
        ``action_bound_loss`` of the actor's means against ``action_bounds``, the (A,) low and high bounds past which
        the env clips each action (``ActionManager.clip_bounds``). ``adaptation_action_coef`` (ours; 0, the default,
        is DWBC's adaptation step) adds ``adaptation_action_loss`` to the adaptation step's latent loss: the student
        is then also judged by the actions its latent makes the frozen policy take."""
        super().__init__(actor, critic, storage, **ppo_kwargs)
        if not adaptation_action_coef >= 0.0:
            raise ValueError(
                f"algorithm.adaptation_action_coef must be >= 0 (0: latent loss only), got {adaptation_action_coef}"
            )
        self.adaptation_action_coef = float(adaptation_action_coef)
        if not action_bound_coef >= 0.0:
            raise ValueError(f"algorithm.action_bound_coef must be >= 0 (0: no bound loss), got {action_bound_coef}")
        if action_bound_coef > 0.0 and action_bounds is None:
            raise ValueError("algorithm.action_bound_coef > 0 needs action_bounds (the env's action clip bounds)")
        self.action_bound_coef = float(action_bound_coef)
        self._action_bounds = (
            tuple(b.to(self.device) for b in action_bounds) if action_bound_coef > 0.0 and action_bounds else None
        )
        if graph_update and torch.device(self.device).type != "cuda":
            raise ValueError(
                f"cuda_graph_update=true (train.cuda_graph_update) needs a CUDA device, got device={self.device!r}"
            )
        if graph_update and self.is_multi_gpu:
            raise ValueError(
                "cuda_graph_update=true (train.cuda_graph_update) runs on one GPU only: a multi-GPU update averages "
                "gradients across ranks at every mini-batch step; set it to false under torchrun"
            )
        self.graph_update = graph_update
        self.optimizer = _fused_optimizer(
            ppo_kwargs.get("optimizer", "adam"),
            chain(self.actor.parameters(), self.critic.parameters()),
            self._optimizer_learning_rate,
        )
        if self.rnd or self.symmetry or self.use_mixed_precision:
            raise ValueError("TwoStreamPPO supports neither RND, symmetry augmentation nor mixed precision")
        if len(reward_groups) != 2:
            raise ValueError(f"Advantage mixing needs exactly two reward groups, got {tuple(reward_groups)}")
        self.reward_groups = tuple(reward_groups)
        self.beta_start, self.beta_end, self.beta_steps = beta_start, beta_end, beta_steps
        self.adaptation_interval = adaptation_interval
        self.roa_coef_schedule = tuple(roa_coef_schedule)
        self._history_learning_rate = self._optimizer_learning_rate.clone()
        """The history encoder's Adam keeps the initial learning rate (DWBC's adaptation step)."""
        self.history_optimizer = _fused_optimizer(
            "adam", self._raw_actor.history_encoder.parameters(), self._history_learning_rate
        )
        self.num_updates = 0
        """Completed ``update()`` calls: the clock of beta, the ROA coefficient and the adaptation iterations."""
        self._beta_tensor = torch.zeros((), device=self.device)
        self._roa_coef_tensor = torch.zeros((), device=self.device)
        self._mini_batch_order: torch.Tensor | None = None
        """This update's permutation of the rollout's samples (rsl_rl's: one draw per update, the same order in every
        epoch), drawn into the same tensor every update."""
        self._made_optimizer_state = False
        """Whether an eager PPO update has run in this process, creating the optimizer state a capture needs."""
        self._update_graph: CapturedGraph[torch.Tensor] | None = None
        self._update_stream = torch.cuda.Stream(device=self.device) if graph_update else None
        """With ``graph_update``, the stream of every PPO update, the eager first one and the capture alike: the
        actor's last distribution keeps the autograd nodes of an update alive into the next (a replayed rollout runs
        no Python to replace it), and a capture fails on nodes made on the default stream."""

    @property
    def learning_rate(self) -> float:
        """The adaptive learning rate (reading it waits for the device; the update itself never does)."""
        return float(self._learning_rate)

    @learning_rate.setter
    def learning_rate(self, value: float) -> None:
        """The schedule's value lives in a float64 tensor (rsl_rl's rule on a Python float, without the host); the
        fused optimizers read a float32 copy, since CUDA's fused kernels take a float32 learning-rate tensor."""
        if not hasattr(self, "_learning_rate"):
            self._learning_rate = torch.tensor(float(value), dtype=torch.float64, device=self.device)
            self._optimizer_learning_rate = self._learning_rate.to(torch.float32)
        else:
            self._learning_rate.fill_(float(value))
            self._optimizer_learning_rate.copy_(self._learning_rate)

    @property
    def beta(self) -> float:
        return linear_ramp(self.num_updates, self.beta_start, self.beta_end, 0, self.beta_steps)

    @property
    def roa_coef(self) -> float:
        start, end, delay, duration = self.roa_coef_schedule
        return linear_ramp(self.num_updates, start, end, int(delay), int(duration))

    @property
    def is_adaptation_iteration(self) -> bool:
        return self.adaptation_interval > 0 and self.num_updates % self.adaptation_interval == 0

    @property
    def rollout_variant(self) -> bool:
        """The host-side branch ``act`` takes this iteration (the environment latent's source); the runner keeps
        one captured rollout per value."""
        return self.is_adaptation_iteration

    def act(self, obs: TensorDict) -> torch.Tensor:
        self._raw_actor.use_privileged_latent = not self.is_adaptation_iteration
        t = self.transition
        t.actions = self.actor(obs, stochastic_output=True).detach()
        t.values = self.critic(obs).detach()
        t.actions_log_prob = self._raw_actor.head_log_prob(t.actions).detach()
        t.distribution_params = tuple(p.detach() for p in self.actor.output_distribution_params)
        t.observations = obs
        return t.actions

    def process_env_step(self, obs: TensorDict, rewards: torch.Tensor, dones: torch.Tensor, extras: dict) -> None:
        """Store the per-group rewards of ``extras["reward_groups"]`` (N, 2); ``rewards`` (N,) is only logged."""
        if "reward_groups" not in extras:
            raise KeyError('TwoStreamPPO needs extras["reward_groups"] (num_envs, 2) from the env')
        group_rewards = extras["reward_groups"].to(self.device).float()
        self.transition.rewards = group_rewards.clone()
        self.transition.dones = dones
        if "time_outs" in extras:
            time_outs = extras["time_outs"].to(self.device).unsqueeze(1)
            self.transition.rewards += self.gamma * self.transition.values * time_outs
        self.storage.add_transition(self.transition)
        self.transition.clear()
        # rsl_rl's logger averages every "log" (or "episode") entry over the rollout and prints keys with a "/".
        log_key = "episode" if "episode" in extras else "log"
        extras[log_key] = {
            **extras.get(log_key, {}),
            **{f"Train/step_reward_{name}": group_rewards[:, i].mean() for i, name in enumerate(self.reward_groups)},
        }

    def compute_returns(self, obs: TensorDict) -> None:
        """GAE per reward group, then advantages normalised per group."""
        st = self.storage
        last_values = self.critic(obs).detach()
        advantage = torch.zeros_like(last_values)
        for step in reversed(range(st.num_transitions_per_env)):
            next_values = last_values if step == st.num_transitions_per_env - 1 else st.values[step + 1]
            not_terminal = 1.0 - st.dones[step].float()
            delta = st.rewards[step] + not_terminal * self.gamma * next_values - st.values[step]
            advantage = delta + not_terminal * self.gamma * self.lam * advantage
            st.returns[step] = advantage + st.values[step]
        st.advantages.copy_(st.returns - st.values)  # in place: a captured update reads this tensor's memory
        if not self.normalize_advantage_per_mini_batch:
            st.advantages.copy_(_normalize_per_group(st.advantages.flatten(0, 1)).view_as(st.advantages))

    def update(self) -> dict[str, float]:
        """One PPO update, or a history-encoder update on adaptation iterations; advances the update counter."""
        losses = self._update_history_encoder() if self.is_adaptation_iteration else self._update_ppo()
        obs = self.storage.observations.flatten(0, 1)
        self.actor.update_normalization(obs)
        self.critic.update_normalization(obs)
        self.storage.clear()
        self.num_updates += 1
        return losses

    def _update_ppo(self) -> dict[str, float]:
        beta, roa_coef = self.beta, self.roa_coef
        self._raw_actor.use_privileged_latent = True
        self._beta_tensor.fill_(beta)
        self._roa_coef_tensor.fill_(roa_coef)
        st = self.storage
        num_samples = st.num_envs * st.num_transitions_per_env // self.num_mini_batches * self.num_mini_batches
        if self._mini_batch_order is None:
            self._mini_batch_order = torch.empty(num_samples, dtype=torch.long, device=self.device)
        torch.randperm(num_samples, out=self._mini_batch_order)
        sums = self._graphed_update() if self.graph_update else self._ppo_loss_sums()
        means = (sums / (self.num_learning_epochs * self.num_mini_batches)).tolist()
        losses = dict(zip(PPO_LOSS_KEYS, means, strict=True))
        return {**losses, "beta": beta, "roa_coef": roa_coef}  # the runner logs the learning rate itself

    def _graphed_update(self) -> torch.Tensor:
        """``_ppo_loss_sums`` on the update stream: eager the first time (it makes the optimizer state), replayed
        from one capture after; the default stream waits for it, so the rollout that follows sees the new weights."""
        assert self._update_stream is not None
        caller = torch.cuda.current_stream(self.device)
        self._update_stream.wait_stream(caller)
        with torch.cuda.stream(self._update_stream):
            if self._made_optimizer_state:
                sums = self._replay_update()
            else:
                self._made_optimizer_state = True
                sums = self._ppo_loss_sums()
        caller.wait_stream(self._update_stream)
        return sums

    def _replay_update(self) -> torch.Tensor:
        """``_ppo_loss_sums`` as one CUDA graph, captured on the update stream on the first call (the optimizer must
        allow it then) and replayed after; nothing it rebinds is read outside it, so no state needs restoring."""
        if self._update_graph is None:
            self._update_graph = CapturedGraph(self._ppo_loss_sums, str(self.device), dict, self._update_stream)
            for group in self.optimizer.param_groups:  # fused Adam runs the same kernels either way
                group["capturable"] = True
            try:
                return self._update_graph()
            finally:
                for group in self.optimizer.param_groups:
                    group["capturable"] = False
        return self._update_graph()

    def _ppo_loss_sums(self) -> torch.Tensor:
        """(len(PPO_LOSS_KEYS),) sums over every mini-batch step of the update (epochs x mini-batches), each step
        taken on the samples ``_mini_batch_order`` puts in its slice, with beta and the ROA coefficient from their
        tensors: every input is a tensor that keeps its memory from one update to the next."""
        sums = torch.zeros(len(PPO_LOSS_KEYS), device=self.device)
        for _ in range(self.num_learning_epochs):
            for batch in self._mini_batches():
                sums += self._ppo_step(batch)
        return sums

    def _mini_batches(self) -> Iterator[RolloutStorage.Batch]:
        """The update's mini-batches in ``_mini_batch_order``: those of rsl_rl's ``mini_batch_generator`` for the
        same permutation."""
        st, order = self.storage, self._mini_batch_order
        assert order is not None and st.distribution_params is not None
        observations = {group: value.flatten(0, 1) for group, value in st.observations.items()}
        old_distribution_params = tuple(p.flatten(0, 1) for p in st.distribution_params)
        size = len(order) // self.num_mini_batches
        for start in range(0, len(order), size):
            index = order[start : start + size]
            yield RolloutStorage.Batch(
                # the indexed groups under a given batch size, the way the env builds observations inside captured
                # rollouts, rather than TensorDict indexing, whose bookkeeping no capture has run yet
                observations=TensorDict(
                    {group: value[index] for group, value in observations.items()}, batch_size=[size], device=st.device
                ),
                actions=st.actions.flatten(0, 1)[index],
                values=st.values.flatten(0, 1)[index],
                advantages=st.advantages.flatten(0, 1)[index],
                returns=st.returns.flatten(0, 1)[index],
                old_actions_log_prob=st.actions_log_prob.flatten(0, 1)[index],
                old_distribution_params=tuple(p[index] for p in old_distribution_params),
            )

    def _ppo_step(self, batch: RolloutStorage.Batch) -> torch.Tensor:
        """One mini-batch step: the mixed clipped surrogate, both value losses, the entropy bonus and the ROA term,
        the action bound, one optimizer step; returns the detached ``PPO_LOSS_KEYS``."""
        actor = self._raw_actor
        advantages = batch.advantages
        if self.normalize_advantage_per_mini_batch:
            advantages = _normalize_per_group(advantages)
        privileged_latent = actor.privileged_latent(batch.observations)
        actor.distribution.update(actor.mlp(actor.get_latent(batch.observations, privileged_latent)))
        log_prob = actor.head_log_prob(batch.actions)
        values = self.critic(batch.observations)
        entropy = actor.output_entropy.mean()
        kl = self._adapt_learning_rate(batch.old_distribution_params, actor.output_distribution_params)
        beta = self._beta_tensor
        surrogate = mixed_surrogate(log_prob, batch.old_actions_log_prob, advantages, beta, self.clip_param)
        value_losses = self._value_losses(values, batch)
        with torch.no_grad():
            history_latent = actor.history_latent(batch.observations)
        roa = (privileged_latent - history_latent).norm(dim=-1).mean()
        loss = (
            surrogate
            + self.value_loss_coef * value_losses.sum()
            - self.entropy_coef * entropy
            + self._roa_coef_tensor * roa
        )
        bound = surrogate.new_zeros(())  # logged as 0 where the bound is off: the paper's loss, no ops added to it
        if self._action_bounds is not None:
            bound = action_bound_loss(actor.output_mean, *self._action_bounds)
            loss = loss + self.action_bound_coef * bound
        self.optimizer.zero_grad()
        loss.backward()
        if self.is_multi_gpu:
            self.reduce_parameters()
        nn.utils.clip_grad_norm_(self.actor.parameters(), self.max_grad_norm)
        nn.utils.clip_grad_norm_(self.critic.parameters(), self.max_grad_norm)
        self.optimizer.step()
        with torch.no_grad():
            return torch.stack((surrogate, *value_losses, entropy, roa, kl, bound))

    def _update_history_encoder(self) -> dict[str, float]:
        """DWBC's adaptation step: the history latent regresses onto the detached privileged latent (plus, with
        ``adaptation_action_coef``, the frozen policy's actions under the two latents)."""
        totals = torch.zeros(2, device=self.device)
        encoder = self._raw_actor.history_encoder
        for batch in self.storage.mini_batch_generator(self.num_mini_batches, self.num_learning_epochs):
            with torch.no_grad():
                target = self.actor.privileged_latent(batch.observations)
            latent = self.actor.history_latent(batch.observations)
            latent_loss = (target - latent).norm(dim=-1).mean()
            action_loss = torch.zeros((), device=self.device)
            if self.adaptation_action_coef > 0.0:
                action_loss = adaptation_action_loss(self._raw_actor, batch.observations, latent, target)
            loss = latent_loss + self.adaptation_action_coef * action_loss
            self.history_optimizer.zero_grad()
            loss.backward()
            if self.is_multi_gpu:
                reduce_gradients_in_buckets(encoder.parameters(), self.gpu_world_size, self.grad_reduce_bucket_mb)
            nn.utils.clip_grad_norm_(encoder.parameters(), self.max_grad_norm)
            self.history_optimizer.step()
            totals += torch.stack((latent_loss, action_loss)).detach()
        latent_mean, action_mean = (totals / (self.num_learning_epochs * self.num_mini_batches)).tolist()
        losses = {"adaptation": latent_mean, "beta": self.beta}
        if self.adaptation_action_coef > 0.0:
            losses["adaptation_action"] = action_mean
        return losses

    def _value_losses(self, values: torch.Tensor, batch: RolloutStorage.Batch) -> torch.Tensor:
        """(2,) mean squared value errors per head, clipped around the rollout values like rsl_rl's PPO."""
        if not self.use_clipped_value_loss:
            return (batch.returns - values).pow(2).mean(dim=0)
        clipped = batch.values + (values - batch.values).clamp(-self.clip_param, self.clip_param)
        return torch.max((values - batch.returns).pow(2), (clipped - batch.returns).pow(2)).mean(dim=0)

    def _adapt_learning_rate(
        self, old_params: tuple[torch.Tensor, ...], new_params: tuple[torch.Tensor, ...]
    ) -> torch.Tensor:
        """KL(old || new) over the whole action (0-dim tensor), and rsl_rl's adaptive learning-rate rule on it:
        /1.5 (at least 1e-5) above twice the desired KL, x1.5 (at most 1e-2) within (0, half of it), applied to the
        float64 learning-rate tensor the optimizer reads, so no host sync."""
        with torch.no_grad():
            kl_mean = self.actor.get_kl_divergence(old_params, new_params).mean()
            if self.is_multi_gpu:
                torch.distributed.all_reduce(kl_mean, op=torch.distributed.ReduceOp.SUM)
                kl_mean /= self.gpu_world_size
            if self.desired_kl is None or self.schedule != "adaptive":
                return kl_mean
            lr = self._learning_rate
            lowered = (lr / 1.5).clamp(min=1e-5)
            raised = (lr * 1.5).clamp(max=1e-2)
            low_kl = (kl_mean > 0.0) & (kl_mean < self.desired_kl / 2.0)
            lr.copy_(torch.where(kl_mean > self.desired_kl * 2.0, lowered, torch.where(low_kl, raised, lr)))
            if self.is_multi_gpu:
                torch.distributed.broadcast(lr, src=0)
            self._optimizer_learning_rate.copy_(lr)
        return kl_mean

    def eval_mode(self) -> None:
        """Evaluation runs the deployable history path."""
        super().eval_mode()
        self._raw_actor.use_privileged_latent = False

    def save(self) -> dict:
        saved = super().save()
        saved["history_optimizer_state_dict"] = self.history_optimizer.state_dict()
        saved["num_updates"] = self.num_updates
        return saved

    def load(self, loaded_dict: dict, load_cfg: dict | None, strict: bool) -> bool:
        """Also restores the history optimizer (with "optimizer") and the update counter (with "iteration")."""
        load_iteration = super().load(loaded_dict, load_cfg, strict)
        if load_cfg is None or load_cfg.get("optimizer"):
            self.history_optimizer.load_state_dict(loaded_dict["history_optimizer_state_dict"])
            _keep_learning_rate(self.optimizer, self._optimizer_learning_rate)
            _keep_learning_rate(self.history_optimizer, self._history_learning_rate)
        if load_iteration:
            self.num_updates = loaded_dict["num_updates"]
        return load_iteration

    @staticmethod
    def construct_algorithm(obs: TensorDict, env: VecEnv, cfg: dict, device: str) -> TwoStreamPPO:
        """Like ``PPO.construct_algorithm``: a critic with one output per reward group and the group storage."""
        alg_class, alg_cfg = resolve_class(cfg["algorithm"])
        actor_class, actor_cfg = resolve_class(cfg["actor"])
        critic_class, critic_cfg = resolve_class(cfg["critic"])
        cfg["obs_groups"] = resolve_obs_groups(obs, cfg["obs_groups"], ["actor", "critic"])
        num_groups = len(alg_cfg.get("reward_groups", ("loco", "manip")))
        actor = actor_class(obs, cfg["obs_groups"], "actor", env.num_actions, **actor_cfg).to(device)
        critic = critic_class(obs, cfg["obs_groups"], "critic", num_groups, **critic_cfg).to(device)
        if cfg.get("print_model", False):
            print(f"Actor Model: {actor}\nCritic Model: {critic}")
        storage = GroupRolloutStorage(
            env.num_envs, cfg["num_steps_per_env"], obs, [env.num_actions], num_groups, device
        )
        bounds = None
        if alg_cfg.get("action_bound_coef", 0.0) > 0.0:
            manager = getattr(env, "action_manager", None)  # our envs are registered and used unwrapped
            if manager is None:
                raise ValueError("algorithm.action_bound_coef > 0 needs an env with an action_manager (its clips)")
            bounds = manager.clip_bounds()
        alg = alg_class(
            actor,
            critic,
            storage,
            device=device,
            **alg_cfg,
            graph_update=cfg.get("cuda_graph_update", False),
            action_bounds=bounds,
            multi_gpu_cfg=cfg["multi_gpu"],
        )
        alg.compile(cfg.get("torch_compile_mode"))
        return alg


def _fused_optimizer(name: str, params, learning_rate: torch.Tensor) -> torch.optim.Optimizer:
    """rsl_rl's optimizer ``name`` in its fused form, reading the learning rate from the float32 tensor
    ``learning_rate`` (which the adaptive schedule updates in place)."""
    optimizer_class = resolve_optimizer(name)
    if "fused" not in inspect.signature(optimizer_class).parameters:
        raise ValueError(f"algorithm.optimizer={name!r} has no fused form; allowed: adam, adamw, sgd")
    return optimizer_class(params, lr=learning_rate, fused=True)


def _keep_learning_rate(optimizer: torch.optim.Optimizer, learning_rate: torch.Tensor) -> None:
    """``load_state_dict`` replaces the param groups' learning-rate tensors by the loaded ones; ``PPO.load`` has
    copied the loaded value into the live tensor (the ``learning_rate`` setter), so point the groups back at it."""
    for group in optimizer.param_groups:
        group["lr"] = learning_rate


def _normalize_per_group(advantages: torch.Tensor) -> torch.Tensor:
    """Zero mean, unit std per column of a (B, G) tensor, so beta mixes groups of comparable scale."""
    return (advantages - advantages.mean(dim=0)) / (advantages.std(dim=0) + 1e-8)
