"""Capture and restore everything that decides an env's future, so a resumed training run continues bit for bit.

That is: every torch tensor and plain number held by the env, its managers and their term instances (episode
counters, command and event state, history buffers, foot timers, the pull's latch), the simulation's Warp state
and control, the per-env model parameters that randomisation changed, every array of MuJoCo Warp's model (constants
derived from them at the time of the change) and data (its warm start steers the next solve) and torch's random
generators. Restoring copies values into the existing buffers, so captured graphs and zero-copy views stay valid.
"""

from __future__ import annotations

from typing import Any

import newton
import torch
import warp as wp

from tac_loco.utils.state_tree import walk_state
from tac_loco.utils.warp_arrays import dataclass_arrays

MODEL_ARRAYS = (
    "shape_material_mu", "body_mass", "body_inv_mass", "body_inertia", "body_inv_inertia", "joint_target_ke",
    "joint_target_kd",
)
SKIPPED_KEYS: tuple[str, ...] = ("cfg", "sim", "env", "_env", "extras", "reset_buf", "reward_buf", "state_cache")
SKIPPED_KEYS += ("_curriculum_log", "_reset_order", "host_checks", "graph_managers")
"""Back-references, per-step outputs, derived caches (which the next step recomputes) and the device policies."""
MODEL_FLAGS = (
    newton.ModelFlags.SHAPE_PROPERTIES | newton.ModelFlags.BODY_INERTIAL_PROPERTIES
    | newton.ModelFlags.JOINT_DOF_PROPERTIES
)


def capture(env) -> dict[str, Any]:
    """A CPU copy of the env's complete dynamic state."""
    snapshot: dict[str, Any] = {"objects": {}, "warp": {}, "rng": torch.get_rng_state()}
    if torch.cuda.is_available():
        snapshot["cuda_rng"] = torch.cuda.get_rng_state_all()
    for path, _owner, _name, value in _walk(env):
        snapshot["objects"][path] = value.detach().cpu().clone() if isinstance(value, torch.Tensor) else value
    for path, array in _warp_arrays(env.sim):
        snapshot["warp"][path] = array.numpy().copy()
    return snapshot


def restore(env, snapshot: dict[str, Any]) -> None:
    """Write ``snapshot`` (from ``capture`` on an env built from the same config) back into ``env``."""
    live = {path: (owner, name, value) for path, owner, name, value in _walk(env)}
    missing = set(snapshot["objects"]) ^ set(live)
    if missing:
        raise ValueError(
            f"the checkpoint's env state does not match this env (differing entries: {sorted(missing)[:5]})"
        )
    for path, saved in snapshot["objects"].items():
        owner, name, value = live[path]
        if isinstance(value, torch.Tensor):
            value.copy_(saved.to(value.device))
        else:
            _assign(owner, name, saved)
    arrays = dict(_warp_arrays(env.sim))
    env.state_cache.clear()
    env.sim.solver.notify_model_changed(MODEL_FLAGS)  # first, so the restored MuJoCo model arrays are final
    for path, saved in snapshot["warp"].items():
        arrays[path].assign(wp.array(saved, dtype=arrays[path].dtype, device=arrays[path].device))
    torch.set_rng_state(snapshot["rng"].cpu())  # a checkpoint loaded with map_location=cuda moved it
    if "cuda_rng" in snapshot:
        torch.cuda.set_rng_state_all([state.cpu() for state in snapshot["cuda_rng"]])


def _assign(owner: Any, name: Any, value: Any) -> None:
    if isinstance(owner, dict):
        owner[name] = value
    else:
        setattr(owner, name, value)


def _walk(root) -> list[tuple[str, Any, Any, Any]]:
    """(path, owner, key, value) of every tensor and number reachable from the env's own objects, sim excluded
    (its sensors included), in a deterministic order."""
    return walk_state({"env": root, "sim.sensors": root.sim.sensors}, SKIPPED_KEYS, scalars=True)


def _warp_arrays(sim) -> list[tuple[str, wp.array]]:
    """The simulation's Warp arrays that carry state from one step to the next, by a stable path."""
    arrays = [
        *((f"state.{name}", getattr(sim.state, name)) for name in ("joint_q", "joint_qd", "body_q", "body_qd")),
        ("control.joint_target_q", sim.control.joint_target_q),
        ("sim.object_wrench", sim._object_wrench),
        *((f"model.{name}", getattr(sim.model, name)) for name in MODEL_ARRAYS),
        ("model.mujoco.solref", sim.model.mujoco.solref),
    ]
    arrays += dataclass_arrays(sim.solver.mjw_data, "mjw_data")
    arrays += dataclass_arrays(sim.solver.mjw_model, "mjw_model")
    return arrays
