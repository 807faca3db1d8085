"""Unbiased episode selection, and the probes that record each counted episode's quantities while it runs.

Which episodes count is fixed before they run: each round starts with one synchronised reset of every env (fresh
observations), and the first episode of the first ``size`` envs of the round counts, whatever its length or
outcome. Rounds of ``num_envs`` follow until ``episodes`` are done; the last one counts only the first
``episodes - done`` envs. Counting "the first N episodes to finish" instead would over-represent short (mostly
failed) episodes.

Everything stays on the env's device during a round; probes copy their per-env results (only the counted rows) to
the host once per round, and the traced rows once at the end of the first round.
"""

from __future__ import annotations

import sys
from collections.abc import Callable
from typing import TYPE_CHECKING, Protocol, TypeVar

import torch

from tac_loco.envs.mdp.observations import base_ang_vel, base_lin_vel
from tac_loco.tasks.tac_loco.constants import TacLocoRewardCfg
from tac_loco.tasks.tac_loco.mdp.disturbance import ObjectDisturbance
from tac_loco.tasks.tac_loco.mdp.external_force import ObjectPullForce
from tac_loco.tasks.tac_loco.mdp.observations import ee_position_b, object_velocity_ee
from tac_loco.tasks.tac_loco.mdp.rewards import grasp_force_norm, object_slip
from tac_loco.tasks.tac_loco.mdp.terminations import GRIPPER, GraspMonitor

if TYPE_CHECKING:
    from tac_loco.envs import ManagerBasedRlEnv
    from tac_loco.policies import Policy

GRASP_MONITOR = "object_lost"
VELOCITY_COMMAND = "base_velocity"
EE_COMMAND = "ee_position"
GRASP_KEYS = {
    "success": ("success", 1.0),
    "held": ("held", 1.0),
    "final_ee_error_m": ("final_ee_error", 1.0),
    "progress_at_failure": ("progress_at_failure", 1.0),
    "grasp_force_n": ("mean_grasp_force", 1.0),
    "gripper_width_mm": ("mean_gripper_width", 1000.0),
}
"""Per-episode keys of the summary and the ``GraspMonitor.last_episode`` entry (and unit scale) each reads."""
PULL_KEYS = ("peak_pull_force_n", "pull_released")
"""Per-episode pull keys of the summary (``PullProbe``): peak |F_ext| (N) and 1 where the pull snapped."""
SLIP_KEY = "slip_fraction"
"""Per episode, the share of its steps with the object held in which it slid faster than the slip reward's v_c."""
TRACKING_KEYS = ("lin_vel_error_mps", "yaw_rate_error_radps", "ee_position_error_m")
"""Per-episode mean tracking errors: |v_x - v_x*| (m/s), |omega_z - omega_z*| (rad/s), ||p_ee - p_ee*|| (m)."""


class EpisodeProbe(Protocol):
    """Records quantities of the counted episodes; ``pending`` marks the envs still in their counted episode."""

    def start_round(self, round_index: int, counted: torch.Tensor) -> None: ...

    def after_step(self, pending: torch.Tensor, dones: torch.Tensor) -> None: ...

    def end_round(self, size: int) -> None: ...


def round_sizes(episodes: int, num_envs: int) -> list[int]:
    """How many envs count in each round: ``num_envs`` per round, the remainder in the last."""
    if episodes < 1 or num_envs < 1:
        raise ValueError(f"episodes={episodes} and num_envs={num_envs} must both be >= 1")
    full, remainder = divmod(episodes, num_envs)
    return [num_envs] * full + ([remainder] if remainder else [])


def check_evaluable(env: ManagerBasedRlEnv, task: str) -> tuple[GraspMonitor, ObjectPullForce]:
    """The task's ``GraspMonitor`` and ``ObjectPullForce``; raises when the task lacks a term the evaluation reads."""
    commands = env.command_manager.term_names
    missing = [f"command '{name}'" for name in (VELOCITY_COMMAND, EE_COMMAND) if name not in commands]
    has_monitor = GRASP_MONITOR in env.termination_manager.term_names
    monitor = env.termination_manager.get_term(GRASP_MONITOR) if has_monitor else None
    if not isinstance(monitor, GraspMonitor):
        missing.append(f"GraspMonitor termination '{GRASP_MONITOR}'")
    pull = _event_instance(env, ObjectPullForce)
    if pull is None:
        missing.append("ObjectPullForce event")
    if missing:
        raise ValueError(f"task {task!r} cannot be evaluated: it has no {' and no '.join(missing)}")
    assert isinstance(monitor, GraspMonitor) and pull is not None  # else ``missing`` names them
    return monitor, pull


def run_episodes(
    env: ManagerBasedRlEnv,
    policy: Policy,
    episodes: int,
    probes: list[EpisodeProbe],
    report: Callable[[str], None] | None = None,
) -> None:
    """Run exactly ``episodes`` counted episodes (see the module docstring), feeding every probe."""
    report = report or (lambda line: print(line, file=sys.stderr, flush=True))
    env_index = torch.arange(env.num_envs, device=env.device)
    done = 0
    with torch.inference_mode():
        for round_index, size in enumerate(round_sizes(episodes, env.num_envs)):
            obs, _ = env.reset()
            counted = env_index < size
            pending = counted.clone()
            for probe in probes:
                probe.start_round(round_index, counted)
            steps = 0
            while bool(pending.any()):
                if steps > env.max_episode_length:
                    raise RuntimeError(
                        f"{int(pending.sum())} counted envs are still in their first episode after {steps} steps, "
                        f"past the episode cap of {env.max_episode_length} steps"
                    )
                obs, _, dones, _ = env.step(policy(obs))
                for probe in probes:
                    probe.after_step(pending, dones)
                pending &= ~dones
                steps += 1
            for probe in probes:
                probe.end_round(size)
            done += size
            report(f"evaluate: {done}/{episodes} episodes")


class GraspProbe:
    """Success, held, final EE error, progress at failure, mean grasp force and width (``GraspMonitor.last_episode``)
    and which terminations ended each counted episode (``TerminationManager.term_dones`` of its last step)."""

    def __init__(self, env: ManagerBasedRlEnv, monitor: GraspMonitor) -> None:
        self._env, self._monitor = env, monitor
        n = env.num_envs
        self._values = {key: torch.zeros(n, device=env.device) for key in GRASP_KEYS}
        self._ended_by = torch.zeros(n, len(env.termination_manager.term_names), dtype=torch.bool, device=env.device)
        self.results: dict[str, list[torch.Tensor]] = {key: [] for key in (*GRASP_KEYS, "ended_by")}

    def start_round(self, round_index: int, counted: torch.Tensor) -> None:
        """Nothing to clear: every counted env's row is written when its episode ends."""

    def after_step(self, pending: torch.Tensor, dones: torch.Tensor) -> None:
        finished = pending & dones
        for key, (source, scale) in GRASP_KEYS.items():
            self._values[key] = torch.where(finished, self._monitor.last_episode[source] * scale, self._values[key])
        term_dones = self._env.termination_manager.term_dones
        self._ended_by = torch.where(finished.unsqueeze(1), term_dones, self._ended_by)

    def end_round(self, size: int) -> None:
        for key, value in self._values.items():
            self.results[key].append(value[:size].cpu())
        self.results["ended_by"].append(self._ended_by[:size].cpu())

    def collect(self) -> dict[str, torch.Tensor]:
        return {key: torch.cat(values) for key, values in self.results.items()}


def tracking_errors(env: ManagerBasedRlEnv) -> torch.Tensor:
    """(N, 3) per-step tracking errors in ``TRACKING_KEYS`` order, as the command terms measure them for their
    episode logs (measured state after the step against the command advanced to it)."""
    command = env.command_manager.get_command(VELOCITY_COMMAND)
    measured = torch.stack((base_lin_vel(env)[:, 0], base_ang_vel(env)[:, 2]), dim=1)
    ee_error = (ee_position_b(env) - env.command_manager.get_command(EE_COMMAND)).norm(dim=1)
    return torch.cat(((measured - command).abs(), ee_error.unsqueeze(1)), dim=1)


class TrackingProbe:
    """Per-episode mean of ``tracking_errors`` over the steps of each counted episode.

    A step that ends an episode reports the next episode's state (the env resets inside ``step``), so it is left
    out, as the command terms leave it out of their own episode means.
    """

    def __init__(self, env: ManagerBasedRlEnv) -> None:
        self._env = env
        n = env.num_envs
        self._sum = torch.zeros(n, len(TRACKING_KEYS), device=env.device)
        self._steps = torch.zeros(n, device=env.device)
        self._mean = torch.zeros_like(self._sum)
        self.results: list[torch.Tensor] = []

    def start_round(self, round_index: int, counted: torch.Tensor) -> None:
        self._sum.zero_()
        self._steps.zero_()

    def after_step(self, pending: torch.Tensor, dones: torch.Tensor) -> None:
        active = pending & ~dones
        self._sum += torch.where(active.unsqueeze(1), tracking_errors(self._env), 0.0)
        self._steps += active.float()
        finished = (pending & dones).unsqueeze(1)
        self._mean = torch.where(finished, self._sum / self._steps.clamp(min=1.0).unsqueeze(1), self._mean)

    def end_round(self, size: int) -> None:
        self.results.append(self._mean[:size].cpu())

    def collect(self) -> dict[str, torch.Tensor]:
        errors = torch.cat(self.results)
        return {key: errors[:, column] for column, key in enumerate(TRACKING_KEYS)}


class PullProbe:
    """Per counted episode, the peak magnitude of the external pull (N) and whether it snapped (passed its
    threshold): a policy that never stretches the spring never meets the force the task is about.

    Like ``TrackingProbe`` it leaves out the step that ends an episode (the env has already reset the pull).
    """

    def __init__(self, env: ManagerBasedRlEnv, pull: ObjectPullForce) -> None:
        self._pull = pull
        n = env.num_envs
        self._peak = torch.zeros(n, device=env.device)
        self._released = torch.zeros(n, dtype=torch.bool, device=env.device)
        self.results: dict[str, list[torch.Tensor]] = {key: [] for key in PULL_KEYS}

    def start_round(self, round_index: int, counted: torch.Tensor) -> None:
        self._peak.zero_()
        self._released.zero_()

    def after_step(self, pending: torch.Tensor, dones: torch.Tensor) -> None:
        active = pending & ~dones
        force = self._pull.force.norm(dim=1)
        self._peak = torch.where(active, torch.maximum(self._peak, force), self._peak)
        self._released |= active & self._pull.released

    def end_round(self, size: int) -> None:
        self.results["peak_pull_force_n"].append(self._peak[:size].clone().cpu())  # .cpu() of a CPU tensor is itself
        self.results["pull_released"].append(self._released[:size].float().cpu())

    def collect(self) -> dict[str, torch.Tensor]:
        return {key: torch.cat(values) for key, values in self.results.items()}


class SlipProbe:
    """Per counted episode, the share of its held steps in which the object slid against the gripper faster than
    v_c (``TacLocoRewardCfg.slip_velocity``, the slip reward's threshold): what that reward term counts, per episode.

    A step counts while the episode runs and the grasp monitor has not latched a loss; like ``TrackingProbe`` it
    leaves out the step that ends an episode. An episode without a held step reads 0.
    """

    def __init__(self, env: ManagerBasedRlEnv, monitor: GraspMonitor) -> None:
        self._env, self._monitor = env, monitor
        self._velocity = TacLocoRewardCfg().slip_velocity
        """v_c (m/s) of the slip reward, which ``object_slip`` compares the object's speed in the gripper with."""
        n = env.num_envs
        self._slipping = torch.zeros(n, device=env.device)
        self._held = torch.zeros(n, device=env.device)
        self._fraction = torch.zeros(n, device=env.device)
        self.results: list[torch.Tensor] = []

    def start_round(self, round_index: int, counted: torch.Tensor) -> None:
        self._slipping.zero_()
        self._held.zero_()

    def after_step(self, pending: torch.Tensor, dones: torch.Tensor) -> None:
        held = pending & ~dones & ~self._monitor.lost
        self._slipping += torch.where(held, object_slip(self._env, self._velocity), 0.0)
        self._held += held.float()
        finished = pending & dones
        self._fraction = torch.where(finished, self._slipping / self._held.clamp(min=1.0), self._fraction)

    def end_round(self, size: int) -> None:
        self.results.append(self._fraction[:size].clone().cpu())

    def collect(self) -> dict[str, torch.Tensor]:
        return {SLIP_KEY: torch.cat(self.results)}


class TraceProbe:
    """Time series of the grasp adaptation (the paper's width figure) for the first ``count`` envs of the first
    round: external pull, extra push (when the scenario has one), object-EE relative speed, grasp force and width.

    Samples of the traced rows stay on the device until the round ends; a trace stops with its counted episode.
    """

    def __init__(self, env: ManagerBasedRlEnv, count: int) -> None:
        self._env = env
        self._rows = torch.arange(count, device=env.device)
        self._pull = _event_instance(env, ObjectPullForce)
        self._disturbance = _event_instance(env, ObjectDisturbance)
        self._samples: list[torch.Tensor] = []
        self._valid: list[torch.Tensor] = []
        self._recording = False
        self.traces: list[dict[str, object]] = []
        """Per traced env: ``env`` (its index) and (steps,) tensors ``time_s`` and one per ``keys``."""

    @property
    def keys(self) -> tuple[str, ...]:
        keys = ("pull_force_n",) + (("disturbance_force_n",) if self._disturbance is not None else ())
        return (*keys, "relative_speed_mps", "grasp_force_n", "gripper_width_mm")

    def _sample(self) -> torch.Tensor:
        env, rows = self._env, self._rows
        zeros = torch.zeros(len(rows), device=env.device)
        columns = [self._pull.force[rows].norm(dim=1) if self._pull is not None else zeros]
        if self._disturbance is not None:
            columns.append(self._disturbance.force[rows].norm(dim=1))
        columns += [
            object_velocity_ee(env)[rows].norm(dim=1),
            0.5 * grasp_force_norm(env)[rows],
            2000.0 * env.sim.data.joint_pos[rows, GRIPPER],
        ]
        return torch.stack(columns, dim=1)

    def start_round(self, round_index: int, counted: torch.Tensor) -> None:
        self._recording = round_index == 0

    def after_step(self, pending: torch.Tensor, dones: torch.Tensor) -> None:
        if self._recording:
            self._valid.append((pending & ~dones)[self._rows])
            self._samples.append(self._sample())

    def end_round(self, size: int) -> None:
        if not self._recording:
            return
        self._recording = False
        samples = torch.stack(self._samples).cpu()  # (T, count, keys)
        valid = torch.stack(self._valid).cpu()
        time_s = (torch.arange(len(samples), dtype=torch.float64) + 1.0) * self._env.step_dt
        for row in range(len(self._rows)):
            steps = valid[:, row]
            trace: dict[str, object] = {"env": row, "time_s": time_s[steps]}
            trace.update({key: samples[steps, row, column] for column, key in enumerate(self.keys)})
            self.traces.append(trace)
        self._samples, self._valid = [], []


EventT = TypeVar("EventT")


def _event_instance(env: ManagerBasedRlEnv, cls: type[EventT]) -> EventT | None:
    """The event term instance of class ``cls``, or None when the task has none."""
    return next(iter(env.event_manager.instances_of(cls)), None)
