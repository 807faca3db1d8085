"""Rerun logging of a running env: bodies in 3D, the pull as an arrow, tactile maps, grasp and tracking series.

Entity layout (one subtree per logged env ``e``), also relied on by tests and docs:

    world/env_e/<body>               body transforms; its collision primitives as static children
    world/env_e/external_force       arrow from the object, 5 cm per newton
    tactile/env_e/raw                both pads' raw maps, rendered (left | right)
    tactile/env_e/normalized         the policy's normalised maps, rendered
    series/env_e/...                 scalar time series (see ``SERIES``)
    events/env_e                     text log: episode start, release of the pull, object lost

Timelines: ``step`` (control steps) and ``sim_time`` (seconds).
"""

from __future__ import annotations

import contextlib
import os
import shutil
import sys
from collections.abc import Iterator
from pathlib import Path
from typing import TYPE_CHECKING, Any

import newton
import numpy as np
import rerun as rr
import torch

from tac_loco.envs.mdp.observations import base_ang_vel, base_lin_vel
from tac_loco.robots.go2_wx250s import GRIPPER_JOINT
from tac_loco.tactile import render_tactile_pair
from tac_loco.tasks.tac_loco.mdp.observations import ee_position_b, grasp_relative_velocity, object_position_ee
from tac_loco.utils.atomic import atomic_path
from tac_loco.utils.math import quat_apply_inverse

if TYPE_CHECKING:
    from tac_loco.envs.manager_based_rl_env import ManagerBasedRlEnv

ARROW_METRES_PER_NEWTON = 0.05
SERIES = (
    "gripper_width", "grasp_force/left", "grasp_force/right", "object_ee/distance", "object_ee/relative_speed",
    "external_force/magnitude", "base_velocity/x", "base_velocity/x_command", "base_velocity/yaw",
    "base_velocity/yaw_command", "ee/x", "ee/y", "ee/z", "ee/x_reference", "ee/y_reference", "ee/z_reference",
    "tactile/sum_left", "tactile/sum_right",
)


def viewer_unavailable() -> str | None:
    """Why a rerun viewer cannot be spawned here (no executable, or Linux without a display), or None."""
    if shutil.which("rerun") is None:
        return "the rerun viewer executable is not on PATH"
    if sys.platform.startswith("linux") and not (os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY")):
        return "there is no display (DISPLAY and WAYLAND_DISPLAY are unset)"
    return None


@contextlib.contextmanager
def recording(rrd_path: str | os.PathLike[str] | None, application: str = "tac_loco") -> Iterator[Path | None]:
    """A rerun recording for the ``with`` block: into ``rrd_path``, or to a spawned viewer when it is None.

    A file recording goes to a temporary file beside ``rrd_path`` that replaces it only when the block completes
    (footer written), so a run that fails, e.g. on loading its policy, leaves an existing file as it was.
    """
    rr.init(application)
    if rrd_path is None:
        rr.spawn()
        try:
            yield None
        finally:
            rr.disconnect()
        return
    with atomic_path(rrd_path) as temporary:
        rr.save(str(temporary))
        try:
            yield Path(rrd_path)
        finally:
            rr.disconnect()


class RerunLogger:
    """Logs ``env_ids`` of a ``ManagerBasedRlEnv`` each control step (call ``log_step`` after ``env.step``)."""

    def __init__(self, env: ManagerBasedRlEnv, env_ids: list[int]) -> None:
        self.env = env
        self.env_ids = env_ids
        self.sim = env.sim
        self._pull = _find_instance(env.event_manager, "ObjectPullForce")
        self._rows = torch.tensor(env_ids, device=env.device)
        """Only these envs' rows are copied to the host each step."""
        self._released = torch.zeros(env.num_envs, dtype=torch.bool, device=env.device)
        self._log_static_geometry()

    def _log_static_geometry(self) -> None:
        model = self.sim.model
        per_env = (model.shape_count - 1) // self.sim.num_envs
        types = model.shape_type.numpy()[:per_env]
        scales = model.shape_scale.numpy()[:per_env]
        transforms = model.shape_transform.numpy()[:per_env]
        bodies = model.shape_body.numpy()[:per_env]
        flags = model.shape_flags.numpy()[:per_env]
        for env_id in self.env_ids:
            for shape in range(per_env):
                if flags[shape] & int(newton.ShapeFlags.SITE):
                    continue
                entity = f"world/env_{env_id}/{self.sim.body_names[bodies[shape]]}/shape_{shape}"
                pose = transforms[shape]
                rr.log(
                    entity, rr.Transform3D(translation=pose[:3], quaternion=rr.Quaternion(xyzw=pose[3:])), static=True
                )
                primitive = _primitive(
                    int(types[shape]), scales[shape], self.sim.body_names[bodies[shape]], model.shape_source[shape]
                )
                if primitive is not None:
                    rr.log(entity, primitive, static=True)
        rr.log("world/ground", rr.Boxes3D(half_sizes=[[3.0, 3.0, 0.001]], colors=[[90, 90, 90]]), static=True)

    def log_step(self, step: int, dones: torch.Tensor | None = None) -> None:
        rr.set_time("step", sequence=step)
        rr.set_time("sim_time", duration=step * self.env.step_dt)
        data = self.sim.data
        body_pose = data.body_pose[self._rows].cpu().numpy()
        for row, env_id in enumerate(self.env_ids):
            for body, name in enumerate(self.sim.body_names):
                pose = body_pose[row, body]
                rr.log(
                    f"world/env_{env_id}/{name}",
                    rr.Transform3D(translation=pose[:3], quaternion=rr.Quaternion(xyzw=pose[3:])),
                )
        series = self._series()
        for row, env_id in enumerate(self.env_ids):
            for key, values in series.items():
                rr.log(f"series/env_{env_id}/{key}", rr.Scalars(float(values[row])))
        self._log_force_arrows()
        self._log_tactile()
        self._log_events(dones)

    def _series(self) -> dict[str, torch.Tensor]:
        """The ``SERIES`` this scene has: the base's always, the EE's with an end effector, the grasp's with an
        object, pads and a gripper (the Go2-only task logs only the base)."""
        env, sim = self.env, self.sim
        series = {"base_velocity/x": base_lin_vel(env)[:, 0], "base_velocity/yaw": base_ang_vel(env)[:, 2]}
        commands = env.command_manager.term_names
        if "base_velocity" in commands:
            command = env.command_manager.get_command("base_velocity")
            series["base_velocity/x_command"], series["base_velocity/yaw_command"] = command[:, 0], command[:, 1]
        if sim.ee_body is not None:
            series |= self._ee_series()
        if sim.tactile is not None:
            sums = sim.tactile.sensor.forces.sum(dim=(2, 3))
            series["tactile/sum_left"], series["tactile/sum_right"] = sums[:, 0], sums[:, 1]
        return {key: value[self._rows].detach().cpu() for key, value in series.items()}

    def _ee_series(self) -> dict[str, torch.Tensor]:
        """The EE in the body frame and its reference; the gripper, the pads and the object where the scene has them."""
        env, data, sim = self.env, self.sim.data, self.sim
        ee_pose = data.body_pose[:, sim.ee_body]
        ee_body = ee_position_b(env)
        series = {"ee/x": ee_body[:, 0], "ee/y": ee_body[:, 1], "ee/z": ee_body[:, 2]}
        if "ee_position" in env.command_manager.term_names:
            reference = env.command_manager.get_command("ee_position")
            for axis, label in enumerate("xyz"):
                series[f"ee/{label}_reference"] = reference[:, axis]
        if GRIPPER_JOINT in sim.joint_names:
            series["gripper_width"] = 2.0 * data.joint_pos[:, sim.joint_names.index(GRIPPER_JOINT)]
        contacts = sim.sensor("contact_forces") if "contact_forces" in sim.sensors else None
        if contacts is not None and "pads" in contacts.cfg.groups:
            pad_local = quat_apply_inverse(ee_pose[:, None, 3:7].expand(-1, 2, -1), contacts.group("pads"))
            series["grasp_force/left"], series["grasp_force/right"] = pad_local[:, 0, 1].abs(), pad_local[:, 1, 1].abs()
        if sim.object_body is not None:
            series["object_ee/distance"] = object_position_ee(env).norm(dim=1)
            series["object_ee/relative_speed"] = grasp_relative_velocity(env).norm(dim=1)  # as the slip reward reads it
        if self._pull is not None:
            series["external_force/magnitude"] = self._pull.force.norm(dim=1)
        return series

    def _log_force_arrows(self) -> None:
        if self._pull is None:
            return
        origins = self.sim.data.object_pose[self._rows, :3].cpu().numpy()
        vectors = (self._pull.force[self._rows] * ARROW_METRES_PER_NEWTON).cpu().numpy()
        for row, env_id in enumerate(self.env_ids):
            rr.log(
                f"world/env_{env_id}/external_force",
                rr.Arrows3D(origins=[origins[row]], vectors=[vectors[row]], colors=[[230, 60, 40]]),
            )

    def _log_tactile(self) -> None:
        tactile = self.sim.tactile
        if tactile is None:
            return
        raw = tactile.sensor.forces[self._rows].cpu().numpy()
        normalized = tactile.sensor.normalized()[self._rows].view(-1, 2, *raw.shape[2:]).cpu().numpy()
        for row, env_id in enumerate(self.env_ids):
            rr.log(f"tactile/env_{env_id}/raw", rr.Image(render_tactile_pair(raw[row])))
            rr.log(f"tactile/env_{env_id}/normalized", rr.Image(render_tactile_pair(normalized[row], vmax=1.0)))

    def _log_events(self, dones: torch.Tensor | None) -> None:
        monitor = _find_instance(self.env.termination_manager, "GraspMonitor")
        for env_id in self.env_ids:
            if dones is not None and bool(dones[env_id]):
                rr.log(f"events/env_{env_id}", rr.TextLog("episode start", level="INFO"))
                self._released[env_id] = False
            if self._pull is not None and bool(self._pull.released[env_id]) and not bool(self._released[env_id]):
                rr.log(f"events/env_{env_id}", rr.TextLog("pull released (threshold exceeded)", level="WARN"))
                self._released[env_id] = True
            if (
                monitor is not None
                and bool(monitor.lost[env_id])
                and float(monitor.time_since_loss[env_id]) <= self.env.step_dt
            ):
                rr.log(f"events/env_{env_id}", rr.TextLog("object lost", level="ERROR"))


def _primitive(geo_type: int, scale: np.ndarray, body: str, source: Any):  # source: the newton.Mesh, or None
    color = (
        [[200, 60, 60]]
        if body == "object"
        else [[70, 130, 200]]
        if "pad" in body or "finger" in body
        else [[180, 180, 180]]
    )
    if geo_type == int(newton.GeoType.BOX):
        return rr.Boxes3D(half_sizes=[scale], colors=color)
    if geo_type == int(newton.GeoType.SPHERE):
        return rr.Ellipsoids3D(half_sizes=[[scale[0]] * 3], colors=color)
    if geo_type == int(newton.GeoType.CAPSULE):
        return rr.Capsules3D(
            lengths=[2.0 * scale[1]], radii=[scale[0]], translations=[[0.0, 0.0, -scale[1]]], colors=color
        )
    if geo_type == int(newton.GeoType.CYLINDER):
        return rr.Cylinders3D(lengths=[2.0 * scale[1]], radii=[scale[0]], colors=color)
    if geo_type == int(newton.GeoType.MESH):
        vertices = np.asarray(source.vertices) * scale
        return rr.Mesh3D(vertex_positions=vertices, triangle_indices=np.asarray(source.indices).reshape(-1, 3),
                         albedo_factor=color[0])
    return None


def _find_instance(manager, class_name: str):
    """The first class-term instance of ``class_name`` in a manager, or None (tasks without it still play)."""
    for name in manager.term_names:
        try:
            instance = manager.get_term(name)
        except KeyError:
            continue
        if type(instance).__name__ == class_name:
            return instance
    return None
