"""``OnPolicyRunner`` whose checkpoints carry the resolved config and the env's full state, so ``resume``
continues bit for bit: a 2-iteration run resumed for 1 ends with the parameters of a 3-iteration run."""

from __future__ import annotations

from typing import Any

from rsl_rl.runners import OnPolicyRunner

from tac_loco.envs import snapshot


class TacLocoRunner(OnPolicyRunner):
    """Adds to every checkpoint: ``config`` (the resolved run config), ``env_state`` (``tac_loco.envs.snapshot``)
    and the adaptive learning rate, which rsl_rl keeps outside the optimizer state."""

    def __init__(self, env, train_cfg: dict, log_dir: str | None, device: str, run_config: dict[str, Any]) -> None:
        super().__init__(env, train_cfg, log_dir=log_dir, device=device)
        self.run_config = run_config

    def save(self, path: str, infos: dict | None = None) -> None:
        extra = {
            "config": self.run_config,
            "env_state": snapshot.capture(self.env),
            "learning_rate": self.alg.learning_rate,
        }
        super().save(path, {**(infos or {}), **extra})

    def resume(self, path: str) -> None:
        """Load a checkpoint of this run's config and continue after its last iteration."""
        infos = self.load(path, map_location=self.device)
        if not infos or "env_state" not in infos:
            raise ValueError(f"train.resume={path!r} is not a tac-loco training checkpoint (no env_state in it)")
        snapshot.restore(self.env, infos["env_state"])
        self.alg.learning_rate = infos["learning_rate"]
        self.current_learning_iteration += 1  # rsl_rl stores the index of the last finished iteration
