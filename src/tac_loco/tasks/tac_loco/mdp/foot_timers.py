"""Per-foot air and contact timers, shared by the feet air-time and feet gait rewards.

Both rewards read the same timers, and the timers must advance exactly once per env step whichever term asks first,
so one ``FootTimers`` per (env, contact threshold) is kept here and advanced lazily: ``update()`` is a no-op while
``env.state_cache`` holds this step's touchdown mask (the env empties it after each physics step, and the reward
manager calls its terms every step, so none is missed). Keying on the cache rather than on the env's Python step
counter keeps ``torch.compile`` from specialising the reward graph on the counter's value and recompiling every step.
Feet are in ``FOOT_GEOMS`` order (FL, FR, RL, RR).
"""

from __future__ import annotations

import weakref
from typing import TYPE_CHECKING

import torch

from tac_loco.envs.mdp.observations import contact_forces

if TYPE_CHECKING:
    from tac_loco.envs.manager_based_rl_env import ManagerBasedRlEnv

_SHARED: weakref.WeakKeyDictionary = weakref.WeakKeyDictionary()


class FootTimers:
    """Isaac Lab's contact-sensor timers, sampled once per control step from the foot contact forces.

    - ``air_time`` T^a: time since the foot left the ground (0 while in contact);
    - ``contact_time`` T^c: time since it touched down (0 while in the air);
    - ``touchdown``: the foot was in the air at the last step and is in contact now;
    - ``last_air_time``: duration of the swing that ended at the latest touchdown, this step's dt included (the
      touchdown happened somewhere within it), as legged_gym's ``feet_air_time`` counts it.
    """

    def __init__(self, env: ManagerBasedRlEnv, threshold: float) -> None:
        self.env = env
        self.threshold = threshold
        shape = (env.num_envs, 4)
        self.air_time = torch.zeros(shape, device=env.device)
        self.contact_time = torch.zeros(shape, device=env.device)
        self.last_air_time = torch.zeros(shape, device=env.device)
        self.touchdown = torch.zeros(shape, dtype=torch.bool, device=env.device)
        self._cache_key = f"{__name__}.FootTimers.touchdown/{threshold}"

    @staticmethod
    def of(env: ManagerBasedRlEnv, threshold: float) -> FootTimers:
        """The env's timers for this contact threshold, created on first use."""
        per_threshold = _SHARED.setdefault(env, {})
        if threshold not in per_threshold:
            per_threshold[threshold] = FootTimers(env, threshold)
        return per_threshold[threshold]

    def update(self) -> None:
        """Advance by one control step from the current foot forces, at most once per simulation state."""
        if self._cache_key in self.env.state_cache:
            return
        dt = self.env.step_dt
        contact = contact_forces(self.env, group="feet").norm(dim=-1) > self.threshold
        self.touchdown = contact & (self.air_time > 0.0)
        self.last_air_time = torch.where(self.touchdown, self.air_time + dt, self.last_air_time)
        self.air_time = torch.where(contact, 0.0, self.air_time + dt)
        self.contact_time = torch.where(contact, self.contact_time + dt, 0.0)
        self.env.state_cache[self._cache_key] = self.touchdown

    def reset(self, env_mask: torch.Tensor) -> None:
        """A new episode starts with no swing or stance history (the first step then starts the clocks) in the envs
        of ``env_mask`` (N,) bool."""
        selected = env_mask[:, None]
        self.air_time.masked_fill_(selected, 0.0)
        self.contact_time.masked_fill_(selected, 0.0)
        self.last_air_time.masked_fill_(selected, 0.0)
        self.touchdown.masked_fill_(selected, False)
