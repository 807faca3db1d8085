"""The tactile arrays as a scene sensor, fed from the simulation inside the captured graph.

Newton's ``body_qd`` holds the COM's linear velocity; the tactile model wants each frame origin's, hence the lever arm
in ``_frame_velocity``.
"""

from __future__ import annotations

import newton
import torch
import warp as wp

from tac_loco.sim.object_cfg import ObjectCfg, strawberry_mesh
from tac_loco.sim.sensor_cfg import TactileArrayCfg
from tac_loco.sim.sensors import Sensor
from tac_loco.tactile import NUM_FINGERS, TactileSensor, TactileSensorCfg, shape_id


@wp.func
def _frame_velocity(pose: wp.transform, com_local: wp.vec3, body_qd: wp.spatial_vector, frame_pos: wp.vec3):
    com_world = wp.transform_point(pose, com_local)
    omega = wp.spatial_bottom(body_qd)
    return wp.spatial_vector(wp.spatial_top(body_qd) + wp.cross(omega, frame_pos - com_world), omega)


@wp.kernel
def gather_tactile_inputs(
    body_q: wp.array[wp.transform],
    body_qd: wp.array[wp.spatial_vector],
    body_com: wp.array[wp.vec3],
    bodies_per_env: int,
    finger_bodies: wp.array[int],
    site_offsets: wp.array[wp.transform],
    object_body: int,
    sensor_pose: wp.array2d[wp.transform],
    sensor_vel: wp.array2d[wp.spatial_vector],
    object_pose: wp.array[wp.transform],
    object_vel: wp.array[wp.spatial_vector],
):
    env, finger = wp.tid()
    body = env * bodies_per_env + finger_bodies[finger]
    site = body_q[body] * site_offsets[finger]
    sensor_pose[env, finger] = site
    sensor_vel[env, finger] = _frame_velocity(
        body_q[body], body_com[body], body_qd[body], wp.transform_get_translation(site)
    )
    if finger == 0:
        obj = env * bodies_per_env + object_body
        object_pose[env] = body_q[obj]
        object_vel[env] = _frame_velocity(
            body_q[obj], body_com[obj], body_qd[obj], wp.transform_get_translation(body_q[obj])
        )


def pad_solref_stiffness(stiffness: torch.Tensor, cfg: TactileSensorCfg, nominal: float) -> torch.Tensor:
    """MuJoCo direct-form contact stiffness (``solref[0]``, negative, 1/s^2) for a pad stiffness: proportional to
    it around the nominal pair (``cfg.reference_stiffness``, the MJCF's ``nominal``). The damping ``solref[1]``
    stays the MJCF's, so a soft pad is not also a slow one (a time constant would grow as 1 / sqrt(stiffness))."""
    if nominal >= 0.0:
        raise ValueError(f"the pad's MJCF solref[0]={nominal} must be a direct-form stiffness (negative)")
    return nominal * stiffness / cfg.reference_stiffness


class TactileArraySensor(Sensor):
    """``data`` (N, 2, 12, 32): the raw pad maps; ``sensor`` is the tactile model (normalisation, randomisation).

    The gather kernel copies, from the *current* substep's state, the two site poses and velocities and the object's
    pose and velocity into fixed buffers, so ``TactileSensor.update`` reads the same addresses on every replay."""

    def __init__(self, name: str, cfg: TactileArrayCfg, sim) -> None:
        if cfg.update_period != cfg.tactile.update_period:
            raise ValueError(
                f"sensor {name!r}: update_period={cfg.update_period} disagrees with tactile.update_period="
                f"{cfg.tactile.update_period}"
            )
        super().__init__(name, cfg, sim)
        object_cfg = sim.cfg.object
        if object_cfg is None:
            raise ValueError(f"sensor {name!r}: a tactile array needs an object in the scene (SceneCfg.object)")
        n, device = sim.num_envs, sim.device
        meshes = []
        if object_cfg.shape == "mesh":
            vertices, faces = strawberry_mesh(object_cfg.size[0])
            points = wp.array(vertices, dtype=wp.vec3, device=device)
            meshes.append(wp.Mesh(points=points, indices=wp.array(faces.ravel(), dtype=wp.int32, device=device)))
        self.sensor = TactileSensor(cfg.tactile, n, device, meshes=meshes)
        self.sensor_pose = torch.zeros(n, NUM_FINGERS, 7, device=device)
        self.sensor_vel = torch.zeros(n, NUM_FINGERS, 6, device=device)
        self.object_pose = torch.zeros(n, 7, device=device)
        self.object_vel = torch.zeros(n, 6, device=device)
        bodies, offsets = sim.site_frames(cfg.sites)
        self._finger_bodies = wp.from_torch(bodies.to(torch.int32))
        self._site_offsets = wp.from_torch(offsets.contiguous(), dtype=wp.transform)
        self._object_body = sim.object_body
        self.shape_ids = torch.full((n,), shape_id(object_cfg.shape), dtype=torch.int32, device=device)
        self.shape_params = torch.tensor([_sdf_params(object_cfg)], device=device).repeat(n, 1)
        self.mesh_ids = torch.zeros(n, dtype=torch.int32, device=device) if meshes else None
        self._pad_shapes = sim.env_shapes(cfg.pad_shapes, torch.arange(n, device=device))  # (N, 2)
        self._nominal_solref = float(sim.model.mujoco.solref.numpy()[int(self._pad_shapes[0, 0])][0])
        self._solref = wp.to_torch(sim.model.mujoco.solref)

    @property
    def data(self) -> torch.Tensor:
        return self.sensor.forces

    def update(self, sim) -> None:
        """Gather the inputs from ``sim.state`` and recompute the raw maps (Warp launches only)."""
        wp.launch(
            gather_tactile_inputs,
            dim=(sim.num_envs, NUM_FINGERS),
            inputs=[
                sim.state.body_q,
                sim.state.body_qd,
                sim.model.body_com,
                sim.bodies_per_env,
                self._finger_bodies,
                self._site_offsets,
                self._object_body,
            ],
            outputs=[
                wp.from_torch(self.sensor_pose, dtype=wp.transform),
                wp.from_torch(self.sensor_vel, dtype=wp.spatial_vector),
                wp.from_torch(self.object_pose, dtype=wp.transform),
                wp.from_torch(self.object_vel, dtype=wp.spatial_vector),
            ],
            device=sim.device,
        )
        inputs = (self.sensor_pose, self.sensor_vel, self.object_pose, self.object_vel)
        self.sensor.update(*inputs, self.shape_ids, self.shape_params, self.mesh_ids)

    def normalized(self, generator: torch.Generator | None = None) -> torch.Tensor:
        """(N, 768) the normalised maps with the model's noise and dropout (``TactileSensor.normalized``)."""
        return self.sensor.normalized(generator)

    def reset(self, env_mask: torch.Tensor) -> None:
        self.sensor.reset(env_mask)

    def randomize(self, sim, env_mask: torch.Tensor, generator: torch.Generator | None = None) -> None:
        """Draw the pad stiffness and penetration allowance of the envs of ``env_mask`` and apply the stiffness to
        the pads' MuJoCo contacts; the other envs keep theirs bit for bit."""
        self.sensor.randomize(env_mask, generator)
        self.apply_pad_stiffness(sim, env_mask)

    def apply_pad_stiffness(self, sim, env_mask: torch.Tensor) -> None:
        """Write the sensor's pad stiffness into the pads' MuJoCo contact stiffness (direct-form ``solref[0]``)
        for the envs of ``env_mask`` (N,) bool; the other envs keep theirs bit for bit."""
        stiffness = pad_solref_stiffness(self.sensor.stiffness, self.sensor.cfg, self._nominal_solref)
        shapes = self._pad_shapes.flatten()
        current = self._solref[shapes, 0].view(sim.num_envs, NUM_FINGERS)
        new = torch.where(env_mask[:, None], stiffness[:, None], current)
        self._solref[shapes, 0] = new.flatten()
        sim.mark_model_changed(newton.ModelFlags.SHAPE_PROPERTIES)


def _sdf_params(cfg: ObjectCfg) -> list[float]:
    """The tactile kernel's (N, 4) shape parameters for an object config."""
    if cfg.shape == "mesh":
        return [1.0, 1.0, 1.0, 0.0]  # the strawberry's vertices already carry the scale
    return [*cfg.size, *([0.0] * (4 - len(cfg.size)))]
