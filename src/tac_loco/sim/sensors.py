"""Sensors: one lifecycle for every simulated measurement, configured on the scene by name.

config (``SensorCfg`` in ``SceneCfg.sensors``) -> ``build(name, sim)`` on the built model (names resolved to indices
once) -> ``update(sim)`` every ``substeps_per_update`` physics substeps, inside the captured step (Warp launches
only) -> ``reset(env_mask)`` -> ``data``, read by observation and reward terms through ``sim.sensor(name).data``.
"""

from __future__ import annotations

import math
from abc import ABC, abstractmethod
from typing import TYPE_CHECKING

import numpy as np
import torch
import warp as wp

from tac_loco.sim.contact_forces import launch_contact_forces
from tac_loco.sim.sensor_cfg import COUNTERPARTS, GROUND, OBJECT, ContactForceSensorCfg, SensorCfg

if TYPE_CHECKING:
    from tac_loco.sim.simulation import Simulation


class Sensor(ABC):
    """A sensor bound to a simulation; ``data`` is a torch view that ``update`` rewrites in place."""

    def __init__(self, name: str, cfg: SensorCfg, sim: Simulation) -> None:
        self.name = name
        self.cfg = cfg
        self.num_envs = sim.num_envs
        self.substeps_per_update = _substeps_per_update(name, cfg.update_period, sim.physics_dt, sim.decimation)

    @property
    @abstractmethod
    def data(self) -> torch.Tensor:
        """(N, ...) the latest reading."""

    @abstractmethod
    def update(self, sim: Simulation) -> None:
        """Recompute ``data`` from the current simulation state: Warp launches only (it runs inside a graph)."""

    def reset(self, env_mask: torch.Tensor) -> None:
        """Clear the readings of the envs of ``env_mask`` (N,) bool, without reading it back to the host."""
        self.data.masked_fill_(env_mask.view(-1, *([1] * (self.data.ndim - 1))), 0.0)

    def captured_arrays(self) -> list[wp.array]:
        """Arrays ``update`` writes, restored after the warm-up pass of graph capture and saved in snapshots."""
        return [wp.from_torch(self.data)]


def _substeps_per_update(name: str, period: float | None, physics_dt: float, decimation: int) -> int:
    if period is None:
        return decimation
    substeps = round(period / physics_dt)
    if substeps < 1 or not math.isclose(substeps * physics_dt, period, rel_tol=1e-6) or decimation % substeps:
        raise ValueError(
            f"sensor {name!r}: update_period={period} s must divide the control step ({decimation} x {physics_dt} s) "
            "into whole sensor updates"
        )
    return substeps


class ContactForceSensor(Sensor):
    """``data`` (N, num_slots, 3): the force on each slot's shapes, in ``cfg.slots`` order."""

    cfg: ContactForceSensorCfg

    def __init__(self, name: str, cfg: ContactForceSensorCfg, sim: Simulation) -> None:
        super().__init__(name, cfg, sim)
        self.slot_names = tuple(cfg.slots)
        self._solver = sim.solver
        self._forces = wp.zeros((sim.num_envs, len(self.slot_names), 3), dtype=float, device=sim.device)
        self._data = wp.to_torch(self._forces)
        self.slot_of_geom, self._class_of_geom = self._geom_tables(sim)
        counterparts = [COUNTERPARTS[slot.against] for slot in cfg.slots.values()]
        self._slot_counterpart = wp.array(counterparts, dtype=int, device=sim.device)
        self._groups = {group: self._slice(group, slots) for group, slots in cfg.groups.items()}

    @property
    def data(self) -> torch.Tensor:
        return self._data

    def group(self, name: str) -> torch.Tensor:
        """(N, k, 3) view of a named group of slots."""
        if name not in self._groups:
            raise KeyError(f"sensor {self.name!r}: unknown slot group {name!r}; allowed: {sorted(self._groups)}")
        return self._data[:, self._groups[name]]

    def slot(self, name: str) -> int:
        if name not in self.slot_names:
            raise KeyError(f"sensor {self.name!r}: unknown slot {name!r}; allowed: {list(self.slot_names)}")
        return self.slot_names.index(name)

    def update(self, sim: Simulation) -> None:
        tables = (self.slot_of_geom, self._class_of_geom, self._slot_counterpart)
        launch_contact_forces(self._solver, *tables, self._forces)

    def captured_arrays(self) -> list[wp.array]:
        return [self._forces]

    def _slice(self, group: str, slots: tuple[str, ...]) -> slice:
        first = self.slot(slots[0]) if slots else -1
        if not slots or [self.slot(s) for s in slots] != list(range(first, first + len(slots))):
            raise ValueError(f"sensor {self.name!r}: slot group {group!r} must name consecutive slots, got {slots}")
        return slice(first, first + len(slots))

    def _geom_tables(self, sim: Simulation) -> tuple[wp.array, wp.array]:
        """Per MuJoCo geom (same indices in every world): its slot or -1, and its class (ground, object or -1)."""
        shapes_per_env, shape_names = sim.shapes_per_env, sim.shape_names
        shape_body = sim.model.shape_body.numpy()
        named = {}
        for index, slot in enumerate(self.cfg.slots.values()):
            for shape in slot.shapes or ():
                if shape not in shape_names:
                    raise ValueError(f"sensor {self.name!r}: shape {shape!r} is unknown; allowed: {shape_names}")
                named[shape] = index
        slot_of_shape = np.full(shapes_per_env, -1, dtype=np.int32)
        for shape, index in named.items():
            slot_of_shape[shape_names.index(shape)] = index
        for index, slot in enumerate(self.cfg.slots.values()):
            if slot.shapes is None:
                for shape_id in range(shapes_per_env):
                    body = int(shape_body[shape_id])
                    excluded = sim.body_names[body] in slot.exclude_bodies or body in sim.object_bodies
                    if not excluded and slot_of_shape[shape_id] < 0 and shape_names[shape_id] not in named:
                        slot_of_shape[shape_id] = index
        geom_to_shape = sim.solver.mjc_geom_to_newton_shape.numpy()[0]
        slots = np.full(len(geom_to_shape), -1, dtype=np.int32)
        classes = np.full(len(geom_to_shape), -1, dtype=np.int32)
        for geom, shape in enumerate(geom_to_shape):
            if 0 <= shape < shapes_per_env:
                slots[geom] = slot_of_shape[shape]
                if int(shape_body[shape]) in sim.object_bodies:
                    classes[geom] = OBJECT
            elif shape == sim.ground_shape:
                classes[geom] = GROUND
        missing = set(range(len(self.slot_names))) - set(slots.tolist())
        if missing:
            names = [self.slot_names[i] for i in sorted(missing)]
            raise ValueError(f"sensor {self.name!r}: contact slots {names} have no MuJoCo geom")
        return wp.array(slots, dtype=int, device=sim.device), wp.array(classes, dtype=int, device=sim.device)
