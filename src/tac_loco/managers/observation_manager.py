"""Observation groups: per-term noise, clip, scale and history, each group concatenated or kept as a dict."""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import TYPE_CHECKING

import gymnasium
import numpy as np
import torch
from tensordict import TensorDict

from tac_loco.managers.manager_base import ManagerBase
from tac_loco.managers.manager_term_cfg import ManagerTermCfg
from tac_loco.managers.term_resolution import Term, TermCfgError, TermError, TermSpec, resolve_term

if TYPE_CHECKING:
    from tac_loco.envs.manager_based_rl_env import ManagerBasedRlEnv


@dataclass(kw_only=True)
class UniformNoiseCfg:
    """Additive noise drawn uniformly from [low, high] per element."""

    low: float
    high: float

    def __call__(self, value: torch.Tensor) -> torch.Tensor:
        return value + torch.empty_like(value).uniform_(self.low, self.high)


@dataclass(kw_only=True)
class GaussianNoiseCfg:
    """Additive Gaussian noise per element."""

    std: float
    mean: float = 0.0

    def __call__(self, value: torch.Tensor) -> torch.Tensor:
        return value + torch.randn_like(value) * self.std + self.mean


@dataclass(kw_only=True)
class ObservationTermCfg(ManagerTermCfg):
    """``func(env, **params) -> (num_envs, ...)``; processed as noise -> clip -> scale -> history."""

    noise: UniformNoiseCfg | GaussianNoiseCfg | None = None
    """Applied only when the group's ``enable_corruption`` is set, so one term config serves actor and critic."""
    clip: tuple[float, float] | None = None
    scale: float = 1.0
    history_length: int = 0
    """Frames kept, the newest last; 0 keeps only the current frame without a history axis."""


@dataclass(kw_only=True)
class ObservationGroupCfg:
    """A named set of observation terms, e.g. ``policy`` or ``critic``."""

    terms: dict[str, ObservationTermCfg]
    concatenate: bool = True
    """Flatten each term and concatenate into one (num_envs, D) tensor; else keep a dict of terms."""
    history_length: int | None = None
    """When set, overrides every term's ``history_length``."""
    enable_corruption: bool = False


class HistoryBuffer:
    """The last ``length`` frames of one term, oldest first.

    The first frame after a reset fills the whole history, so an episode never sees frames of the previous one.
    """

    def __init__(self, num_envs: int, length: int, frame_shape: torch.Size, device: str) -> None:
        self.frames = torch.zeros(num_envs, length, *frame_shape, device=device)
        self._fresh = torch.ones(num_envs, dtype=torch.bool, device=device)
        self._fresh_view = (num_envs,) + (1,) * (1 + len(frame_shape))

    def reset(self, env_mask: torch.Tensor) -> None:
        self._fresh.logical_or_(env_mask)

    def append(self, frame: torch.Tensor) -> torch.Tensor:
        newest = frame.unsqueeze(1)
        shifted = torch.cat((self.frames[:, 1:], newest), dim=1)
        self.frames = torch.where(self._fresh.view(self._fresh_view), newest, shifted)
        self._fresh.zero_()
        return self.frames


class ObservationManager(ManagerBase):
    """Computes every observation group once per step; the env caches the result for ``get_observations``."""

    term_kind = "observation term"

    @staticmethod
    def resolve(cfg: dict[str, ObservationGroupCfg]) -> dict[str, list]:
        """Static checks of all groups; returns the term specs per group."""
        if not cfg:
            raise TermCfgError("observations: no observation groups; rsl_rl needs at least a 'policy' group")
        specs: dict[str, list[TermSpec[ObservationTermCfg]]] = {}
        for group_name, group in cfg.items():
            if not group.terms:
                raise TermCfgError(f"observation group '{group_name}' has no terms")
            if group.history_length is not None and group.history_length < 0:
                raise TermCfgError(f"observation group '{group_name}': history_length must be >= 0")
            specs[group_name] = []
            for term_name, term in group.terms.items():
                label = f"observation term '{group_name}/{term_name}'"
                if term.history_length < 0:
                    raise TermCfgError(f"{label}: history_length must be >= 0")
                specs[group_name].append(resolve_term(label, term_name, term, positional=("env",)))
        return specs

    def __init__(self, cfg: dict[str, ObservationGroupCfg], env: ManagerBasedRlEnv) -> None:
        specs = self.resolve(cfg)
        super().__init__(cfg, env, [spec for group in specs.values() for spec in group])
        bound = iter(self._bound)
        self._terms: dict[str, list[Term[ObservationTermCfg]]] = {
            name: [next(bound) for _ in group] for name, group in specs.items()
        }
        self._histories: dict[str, dict[str, HistoryBuffer]] = {}
        self.term_shapes: dict[str, dict[str, tuple[int, ...]]] = {}
        """Per group and term, the shape of one env's observation, history axis included."""
        for group_name, terms in self._terms.items():
            group = cfg[group_name]
            self._histories[group_name] = {}
            self.term_shapes[group_name] = {}
            for term in terms:
                frame = self._probe(term)
                length = group.history_length if group.history_length is not None else term.cfg.history_length
                shape = frame.shape[1:]
                if length > 0:
                    self._histories[group_name][term.name] = HistoryBuffer(env.num_envs, length, shape, env.device)
                    shape = torch.Size((length, *shape))
                self.term_shapes[group_name][term.name] = tuple(shape)

    @property
    def terms(self) -> dict[str, list[Term[ObservationTermCfg]]]:
        """Per group, its terms bound to the env, in concatenation order."""
        return self._terms

    @property
    def term_slices(self) -> dict[str, dict[str, slice]]:
        """Per group, each term's columns in the group's concatenated (num_envs, D) tensor, in concatenation order."""
        slices: dict[str, dict[str, slice]] = {}
        for group, shapes in self.term_shapes.items():
            start, slices[group] = 0, {}
            for name, shape in shapes.items():
                end = start + math.prod(shape)
                slices[group][name], start = slice(start, end), end
        return slices

    @property
    def group_dims(self) -> dict[str, tuple[int, ...] | dict[str, tuple[int, ...]]]:
        """Per group, the (D,) of a concatenated group or the dict of term shapes."""
        return {
            name: (sum(math.prod(s) for s in shapes.values()),) if self.cfg[name].concatenate else dict(shapes)
            for name, shapes in self.term_shapes.items()
        }

    @property
    def single_observation_space(self) -> gymnasium.spaces.Dict:
        def box(shape: tuple[int, ...]) -> gymnasium.spaces.Box:
            return gymnasium.spaces.Box(-np.inf, np.inf, shape=shape, dtype=np.float32)

        return gymnasium.spaces.Dict(
            {
                name: box(dims)
                if isinstance(dims, tuple)
                else gymnasium.spaces.Dict({t: box(s) for t, s in dims.items()})
                for name, dims in self.group_dims.items()
            }
        )

    def compute(self) -> TensorDict:
        """All groups for all envs; appends one frame to every history buffer."""
        groups = {}
        for group_name, terms in self._terms.items():
            group = self.cfg[group_name]
            histories = self._histories[group_name]
            values = {}
            for term in terms:
                value = term(self._env)
                if group.enable_corruption and term.cfg.noise is not None:
                    value = term.cfg.noise(value)
                if term.cfg.clip is not None:
                    value = value.clamp(*term.cfg.clip)
                if term.cfg.scale != 1.0:
                    value = value * term.cfg.scale
                if term.name in histories:
                    value = histories[term.name].append(value)
                values[term.name] = value
            if group.concatenate:
                groups[group_name] = torch.cat([v.reshape(self._env.num_envs, -1) for v in values.values()], dim=-1)
            else:  # cloned: a term may return a view of live state (sim.data, the last action) that steps overwrite
                values = {name: value.clone() for name, value in values.items()}
                groups[group_name] = TensorDict(values, batch_size=[self._env.num_envs])
        return TensorDict(groups, batch_size=[self._env.num_envs], device=self._env.device)

    def _reset_buffers(self, env_mask: torch.Tensor) -> dict[str, torch.Tensor]:
        for histories in self._histories.values():
            for history in histories.values():
                history.reset(env_mask)
        return {}

    def _probe(self, term: Term[ObservationTermCfg]) -> torch.Tensor:
        """One evaluation at construction: the term's shape sizes the buffers and spaces."""
        value = term(self._env)
        if not isinstance(value, torch.Tensor) or value.ndim < 2 or value.shape[0] != self._env.num_envs:
            shape = tuple(value.shape) if isinstance(value, torch.Tensor) else type(value).__name__
            raise TermError(f"{term.label} must return a (num_envs={self._env.num_envs}, ...) tensor, got {shape}")
        return value
