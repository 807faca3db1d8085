"""The tactile sensor: two 12 x 32 taxel arrays, their raw force maps, normalisation and domain randomisation."""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
import torch
import warp as wp

from tac_loco.robots.go2_wx250s import TAXEL_GRID
from tac_loco.tactile.kernels import BOX, CAPSULE, CYLINDER, MESH, SPHERE, MeshGrid, mesh_grid_samples, taxel_forces
from tac_loco.tactile.layout import NUM_TAXELS, TaxelLayout, flat_layout
from tac_loco.tactile.sensor_cfg import TactileSensorCfg
from tac_loco.utils.masked import as_env_mask, assign_where

NUM_FINGERS = 2
"""Finger 0 is the left pad, finger 1 the right."""
OBS_DIM = NUM_FINGERS * NUM_TAXELS
SHAPES: dict[str, int] = {"sphere": SPHERE, "box": BOX, "capsule": CAPSULE, "cylinder": CYLINDER, "mesh": MESH}
"""Object shape names and their ids (Newton's ``GeoType`` values)."""


def _check(name: str, t: torch.Tensor, shape: tuple[int, ...], dtype: torch.dtype, device: torch.device) -> None:
    if not isinstance(t, torch.Tensor) or t.shape != shape or t.dtype != dtype or t.device != device:
        got = f"{t.dtype} {tuple(t.shape)} on {t.device}" if isinstance(t, torch.Tensor) else type(t).__name__
        raise ValueError(f"{name} must be a {dtype} tensor of shape {shape} on {device}, got {got}")


class TactileSensor:
    """Owns the per-env buffers of two taxel arrays and computes their maps with one Warp launch per update.

    ``update`` allocates nothing on the device and launches one kernel, so it can be captured in a CUDA graph when
    the same input tensors are passed on every call. ``stiffness`` and ``offset`` are per-env tensors, written in
    place by ``randomize``; the simulation reads ``stiffness`` to set the pad's contact stiffness. Mesh objects are
    given at construction (``meshes``, on ``device``, unscaled, in the object frame); their signed-distance grids are
    built then, and ``update``'s ``mesh_ids`` index this list.
    """

    def __init__(
        self,
        cfg: TactileSensorCfg,
        num_envs: int,
        device: str | torch.device,
        layout: TaxelLayout | None = None,
        meshes: Sequence[wp.Mesh] = (),
    ) -> None:
        self.cfg = cfg
        self.num_envs = num_envs
        self._wp_device = wp.get_device(str(device))
        self.device = torch.device(wp.device_to_torch(self._wp_device))  # "cuda" resolved to "cuda:<index>"
        layout = layout or flat_layout()
        self._taxel_points = wp.array(layout.points, dtype=wp.vec3, device=self._wp_device)
        self._taxel_normals = wp.array(layout.normals, dtype=wp.vec3, device=self._wp_device)
        self.forces = torch.zeros(num_envs, NUM_FINGERS, *TAXEL_GRID, device=self.device)
        """Raw normal forces (N, 2, 12, 32), written by ``update``."""
        self.stiffness = torch.full((num_envs,), cfg.reference_stiffness, device=self.device)
        """Pad contact stiffness per env; the taxel stiffness is kn * stiffness / reference_stiffness."""
        self.offset = torch.full((num_envs,), cfg.offset, device=self.device)
        """Penetration allowance per env (m): a taxel reads contact once the object is this close."""
        self._no_mesh = torch.full((num_envs,), -1, dtype=torch.int32, device=self.device)
        self._mesh_grids, self._mesh_samples = build_mesh_grids(meshes, cfg.mesh_voxel_size, cfg.mesh_padding,
                                                               self._wp_device)
        self._forces_wp = wp.from_torch(self.forces.view(num_envs, NUM_FINGERS, NUM_TAXELS))

    def decimation(self, physics_dt: float) -> int:
        """Physics steps per sensor update; the update period must be a whole number of them."""
        ratio = self.cfg.update_period / physics_dt
        steps = round(ratio)
        if steps < 1 or abs(steps - ratio) > 1e-6 * ratio:
            raise ValueError(
                f"update_period {self.cfg.update_period} s must be a whole multiple of physics_dt {physics_dt} s"
            )
        return steps

    def update(
        self,
        sensor_poses: torch.Tensor,
        sensor_vels: torch.Tensor,
        object_pose: torch.Tensor,
        object_vel: torch.Tensor,
        shape_ids: torch.Tensor,
        shape_params: torch.Tensor,
        mesh_ids: torch.Tensor | None = None,
    ) -> torch.Tensor:
        """Recompute the raw maps from world-frame states; returns ``self.forces``.

        Args:
            sensor_poses: (N, 2, 7) float32 sensor-site poses (x, y, z, qx, qy, qz, qw).
            sensor_vels: (N, 2, 6) float32 (linear velocity of the site origin, angular velocity).
            object_pose: (N, 7) float32 object-frame pose.
            object_vel: (N, 6) float32 (linear velocity of the object-frame origin, angular velocity).
            shape_ids: (N,) int32 ids from ``SHAPES`` (Newton ``GeoType`` values), so a batch can mix shapes.
            shape_params: (N, 4) float32: sphere (r), box (hx, hy, hz), capsule and cylinder (r, half height),
                mesh (sx, sy, sz) scale; unused entries are ignored.
            mesh_ids: (N,) int32 index into the constructor's ``meshes`` per env, needed where the shape is a mesh
                (envs with an index out of range, e.g. -1, read zero).
        """
        n, dev = self.num_envs, self.device
        _check("sensor_poses", sensor_poses, (n, NUM_FINGERS, 7), torch.float32, dev)
        _check("sensor_vels", sensor_vels, (n, NUM_FINGERS, 6), torch.float32, dev)
        _check("object_pose", object_pose, (n, 7), torch.float32, dev)
        _check("object_vel", object_vel, (n, 6), torch.float32, dev)
        _check("shape_ids", shape_ids, (n,), torch.int32, dev)
        _check("shape_params", shape_params, (n, 4), torch.float32, dev)
        if mesh_ids is None:
            mesh_ids = self._no_mesh
        _check("mesh_ids", mesh_ids, (n,), torch.int32, dev)
        inputs = [
            wp.from_torch(sensor_poses, dtype=wp.transform),
            wp.from_torch(sensor_vels, dtype=wp.spatial_vector),
            wp.from_torch(object_pose, dtype=wp.transform),
            wp.from_torch(object_vel, dtype=wp.spatial_vector),
            wp.from_torch(shape_ids),
            wp.from_torch(shape_params, dtype=wp.vec4),
            wp.from_torch(mesh_ids),
            self._mesh_grids,
            self._mesh_samples,
            wp.from_torch(self.stiffness),
            wp.from_torch(self.offset),
            self._taxel_points,
            self._taxel_normals,
            self.cfg.kn / self.cfg.reference_stiffness,
            self.cfg.kd,
        ]
        wp.launch(
            taxel_forces,
            dim=(n, NUM_FINGERS, NUM_TAXELS),
            inputs=inputs,
            outputs=[self._forces_wp],
            device=self._wp_device,
        )
        return self.forces

    def normalized(self, generator: torch.Generator | None = None) -> torch.Tensor:
        """The policy observation (N, 768): each frame over F_ref below tau, else over its peak; clipped to [0, 1].

        Finger 0's 384 taxels come first, each frame row-major. Noise and dropout, when enabled, are drawn anew.
        """
        frames = self.forces.view(self.num_envs, NUM_FINGERS, NUM_TAXELS)
        peak = frames.amax(dim=-1, keepdim=True)
        obs = frames / torch.where(peak < self.cfg.tau, self.cfg.f_ref, peak)
        if self.cfg.noise_std > 0.0:
            obs += self.cfg.noise_std * torch.randn(obs.shape, device=self.device, generator=generator)
        if self.cfg.dropout_prob > 0.0:
            obs *= torch.rand(obs.shape, device=self.device, generator=generator) >= self.cfg.dropout_prob
        return obs.clamp_(0.0, 1.0).view(self.num_envs, OBS_DIM)

    def reset(self, envs: torch.Tensor | None = None) -> None:
        """Clear the maps of ``envs`` (an (N,) bool mask or an index tensor; all envs if None), so a new episode
        starts without stale contact."""
        if envs is None:
            self.forces.zero_()
        else:
            self.forces.masked_fill_(as_env_mask(envs, self.num_envs, self.device)[:, None, None, None], 0.0)

    def randomize(self, envs: torch.Tensor | None = None, generator: torch.Generator | None = None) -> None:
        """Draw pad stiffness and penetration allowance uniformly from the cfg ranges for ``envs`` (an (N,) bool
        mask or an index tensor; all if None). Draws are made for every env and kept where selected, so nothing is
        read back from the device; the buffers are written in place (the captured sensor kernel reads them)."""
        mask = as_env_mask(envs, self.num_envs, self.device)
        for buffer, (lo, hi) in ((self.stiffness, self.cfg.stiffness_range), (self.offset, self.cfg.offset_range)):
            u = torch.rand(self.num_envs, device=self.device, generator=generator)
            assign_where(buffer, mask, lo + (hi - lo) * u)


def build_mesh_grids(
    meshes: Sequence[wp.Mesh], voxel_size: float, padding: float, device: wp.context.Device
) -> tuple[wp.array, wp.array]:
    """Sample each mesh's signed distance and gradient on a grid over its bounding box plus ``padding``, packed
    into one array.

    Returns the per-mesh ``MeshGrid`` descriptors and the samples they index; built once, so updates only read them.
    """
    grids, start = [], 0
    for k, mesh in enumerate(meshes):
        if mesh.device != device:
            raise ValueError(f"meshes[{k}] must live on device {device}, got {mesh.device}")
        points = mesh.points.numpy()
        lo, hi = points.min(axis=0) - padding, points.max(axis=0) + padding
        dims = np.ceil((hi - lo) / voxel_size).astype(int) + 1
        grids.append(MeshGrid())
        grids[-1].origin, grids[-1].voxel = wp.vec3(*lo), voxel_size
        grids[-1].dims, grids[-1].start = wp.vec3i(*dims), start
        start += int(np.prod(dims))
    samples = wp.empty(start, dtype=wp.vec4, device=device)
    for mesh, grid in zip(meshes, grids, strict=True):
        diagonal = float(np.linalg.norm(np.array(grid.dims) * voxel_size))
        wp.launch(mesh_grid_samples, dim=tuple(grid.dims), inputs=[mesh.id, grid, diagonal], outputs=[samples],
                  device=device)
    return wp.array(grids, dtype=MeshGrid, device=device), samples


def shape_id(name: str) -> int:
    """The id of a shape name in ``SHAPES``."""
    if name not in SHAPES:
        raise ValueError(f"shape must be one of {sorted(SHAPES)}, got {name!r}")
    return SHAPES[name]


def compute_taxel_forces(
    sensor_poses: np.ndarray | torch.Tensor,
    object_pose: np.ndarray | torch.Tensor,
    shape: str | Sequence[str],
    shape_params: np.ndarray | torch.Tensor | Sequence[float],
    *,
    sensor_vels: np.ndarray | torch.Tensor | None = None,
    object_vel: np.ndarray | torch.Tensor | None = None,
    mesh: wp.Mesh | None = None,
    kn: float = 1.0,
    kd: float = 3.0e-3,
    offset: float = 0.0,
    layout: TaxelLayout | None = None,
    device: str = "cpu",
) -> np.ndarray | torch.Tensor:
    """Raw taxel maps for given pad and object states, without an env: a probe of the sensor model.

    Poses are (x, y, z, qx, qy, qz, qw) in one common frame; velocities (linear, angular) in that frame.

    Args:
        sensor_poses: (2, 7) or batched (N, 2, 7): the left and right sensor-site poses.
        object_pose: (7,) or (N, 7).
        shape: a name from ``SHAPES``, or one per env.
        shape_params: see ``TactileSensor.update``; (4,) or (N, 4), shorter rows are zero-padded.
        sensor_vels, object_vel: (2, 6) / (6,) or batched; zero if None.
        mesh: the object mesh (on ``device``) for shape "mesh", vertices in the object frame, unscaled; its
            signed-distance grid is built on every call.
        kn, kd: taxel stiffness and damping; offset: penetration allowance (m).
        layout: taxel layout, default the flat pad.

    Returns:
        (2, 12, 32) or (N, 2, 12, 32) raw forces: numpy if ``sensor_poses`` was numpy, else torch.
    """
    as_numpy = not isinstance(sensor_poses, torch.Tensor)
    poses, obj = _float_tensor(sensor_poses, device), _float_tensor(object_pose, device)
    batched = poses.dim() == 3 or obj.dim() == 2
    n = poses.shape[0] if poses.dim() == 3 else obj.shape[0] if obj.dim() == 2 else 1
    params = _float_tensor(shape_params, device)
    if not 1 <= params.shape[-1] <= 4:
        raise ValueError(f"shape_params rows must have 1 to 4 entries, got shape {tuple(params.shape)}")
    params = torch.nn.functional.pad(params, (0, 4 - params.shape[-1]))
    names = [shape] * n if isinstance(shape, str) else list(shape)
    if len(names) != n:
        raise ValueError(f"shape must be one name or {n} names, got {len(names)}")
    ids = torch.tensor([shape_id(s) for s in names], dtype=torch.int32, device=device)
    if mesh is None and "mesh" in names:
        raise ValueError("shape 'mesh' needs the mesh argument (a wp.Mesh)")
    if mesh is not None and mesh.device != wp.get_device(device):
        raise ValueError(f"mesh must live on device {device!r}, got {mesh.device}")
    sensor_vels = torch.zeros(NUM_FINGERS, 6) if sensor_vels is None else sensor_vels
    object_vel = torch.zeros(6) if object_vel is None else object_vel

    cfg = TactileSensorCfg(kn=kn, kd=kd, offset=offset)
    sensor = TactileSensor(cfg, n, device, layout, meshes=() if mesh is None else (mesh,))
    forces = sensor.update(
        _broadcast(poses, "sensor_poses", (NUM_FINGERS, 7), n),
        _broadcast(_float_tensor(sensor_vels, device), "sensor_vels", (NUM_FINGERS, 6), n),
        _broadcast(obj, "object_pose", (7,), n),
        _broadcast(_float_tensor(object_vel, device), "object_vel", (6,), n),
        ids,
        _broadcast(params, "shape_params", (4,), n),
        torch.full((n,), -1 if mesh is None else 0, dtype=torch.int32, device=device),
    )
    forces = forces if batched else forces[0]
    return forces.cpu().numpy() if as_numpy else forces


def _float_tensor(x: np.ndarray | torch.Tensor | Sequence[float], device: str) -> torch.Tensor:
    t = x if isinstance(x, torch.Tensor) else torch.from_numpy(np.asarray(x, dtype=np.float32))
    return t.to(device=device, dtype=torch.float32)


def _broadcast(t: torch.Tensor, name: str, row: tuple[int, ...], n: int) -> torch.Tensor:
    """``t`` as a contiguous (n, *row) tensor: one row shared by all envs, or one per env."""
    if t.shape == row:
        t = t.expand(n, *row)
    if t.shape != (n, *row):
        raise ValueError(f"{name} must have shape {row} or {(n, *row)}, got {tuple(t.shape)}")
    return t.contiguous()
