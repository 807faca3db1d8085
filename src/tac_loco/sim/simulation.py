"""Batched Newton simulation of a scene (one robot entity, an optional grasped object, sensors) with zero-copy torch
views.

One ``step()`` is one control step: ``decimation`` SolverMuJoCo substeps, the per-substep callbacks (Warp kernels
such as the object's external force) and the sensor updates at their rates, captured once as a Warp graph and
replayed. Robot structure (joint order and groups, bodies, shapes, sites) comes from the scene's ``ArticulationCfg``,
resolved to indices here once.
Writes into the torch views (``joint_target``, ``object_wrench``) are seen by the replayed graph because the views
alias the Warp arrays the graph reads.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import newton
import numpy as np
import torch
import warp as wp
from mujoco_warp import OverflowType

from tac_loco.sim.scene import SceneCfg, body_index, build_model, default_joint_pos, env_origins
from tac_loco.sim.sensors import Sensor
from tac_loco.sim.tactile_bridge import TactileArraySensor
from tac_loco.utils.masked import as_env_mask, assign_where, per_env_rows, rows
from tac_loco.utils.math import quat_apply, quat_mul
from tac_loco.utils.names import columns_of
from tac_loco.utils.warp_arrays import dataclass_arrays

SubstepCallback = Callable[["Simulation"], None]
"""Called inside the captured graph before every physics substep; it may only launch Warp work."""
ROOT_STATE_SHAPES = {"root_pose": (7,), "root_vel": (6,)}
"""Per-env shape of the root overrides of a reset; ``joint_pos`` and ``joint_vel`` are (num_joints,)."""


@dataclass
class SimData:
    """Torch views (num_envs, ...) of the simulation state. World frame unless said otherwise."""

    joint_pos: torch.Tensor
    """(N, J) actuated joint positions in ``Simulation.joint_names`` order (rad, or m for prismatic joints)."""
    joint_vel: torch.Tensor
    joint_torque: torch.Tensor
    """(N, J) actuator torque/force of the last substep, after effort clipping (MuJoCo's ``actuator_force``)."""
    joint_target: torch.Tensor
    """(N, J) writable PD position targets; mimic joints' targets follow their leaders'."""
    root_pose: torch.Tensor
    """(N, 7) trunk (x, y, z, qx, qy, qz, qw)."""
    root_vel: torch.Tensor
    """(N, 6) trunk linear velocity of the COM, angular velocity."""
    body_pose: torch.Tensor
    """(N, B, 7) every body of one world (``Simulation.body_names``: the robot's, then the object's)."""
    body_vel: torch.Tensor
    body_com: torch.Tensor
    """(N, B, 3) each body's centre of mass in its own frame (m), the point ``body_vel``'s linear part is of."""
    object_pose: torch.Tensor | None
    """(N, 7) the grasped object, or None in a scene without one; so are ``object_vel`` and ``object_wrench``."""
    object_vel: torch.Tensor | None
    object_wrench: torch.Tensor | None
    """(N, 6) external force and torque applied to the object's COM every substep (world frame), writable."""


class Simulation:
    """N worlds of a scene, stepped by SolverMuJoCo."""

    def __init__(self, cfg: SceneCfg) -> None:
        self.cfg = cfg
        self.num_envs = cfg.num_envs
        self.device = cfg.device
        self.physics_dt = cfg.physics.physics_dt
        self.decimation = cfg.physics.decimation
        self.control_dt = self.physics_dt * self.decimation
        if self.decimation < 1:
            raise ValueError(f"physics.decimation={self.decimation} must be >= 1")
        self.model = build_model(cfg)
        self.solver = newton.solvers.SolverMuJoCo(
            self.model,
            use_mujoco_contacts=True,
            iterations=cfg.physics.iterations,
            ls_iterations=cfg.physics.ls_iterations,
            cone=cfg.physics.cone,
            impratio=cfg.physics.impratio,
            enable_multiccd=cfg.physics.enable_multiccd,
            nconmax=cfg.physics.nconmax,
            njmax=cfg.physics.njmax,
            **cfg.physics.solver_options,
        )
        if not cfg.physics.warn_on_iteration_limits:
            options = self.solver.mjw_model.opt
            options.warn_overflow = int(options.warn_overflow) & ~int(
                OverflowType.ITERATIONS | OverflowType.LS_ITERATIONS
            )
        self.state = self.model.state()
        self._next_state = self.model.state()
        self.control = self.model.control()
        newton.eval_fk(self.model, self.model.joint_q, self.model.joint_qd, self.state)
        self._substep_callbacks: list[SubstepCallback] = []
        self._callback_state: list[torch.Tensor] = []
        self._init_indices()
        self._init_views()
        self._initial_joint_q = wp.to_torch(self.model.joint_q).clone().view(self.num_envs, -1)
        self.initial_joint_pos = self._initial_joint_q[0, self.actuated_coords].clone()
        """(J,) the joint positions of a reset (with an object: pads just inside its surface)."""
        self.sensors: dict[str, Sensor] = {name: sensor.build(name, self) for name, sensor in cfg.sensors.items()}
        """The scene's sensors by name, built on the model; ``sensor(name)`` looks one up with a clear error."""
        self._nominal = {
            "body_mass": wp.to_torch(self.model.body_mass).clone(),
            "body_inertia": wp.to_torch(self.model.body_inertia).clone(),
            "ke": wp.to_torch(self.model.joint_target_ke).clone(),
            "kd": wp.to_torch(self.model.joint_target_kd).clone(),
        }
        self._shape_mu = wp.to_torch(self.model.shape_material_mu)
        self._target_ke = wp.to_torch(self.model.joint_target_ke)
        self._target_kd = wp.to_torch(self.model.joint_target_kd)
        self._all_envs = torch.arange(self.num_envs, device=self.device)
        self._index_cache: dict[tuple[str, str], torch.Tensor] = {}
        # Reset masks in the layouts the solver reset (worlds plus the global one) and forward kinematics
        # (articulations) take, written in place so the Warp views stay valid.
        self._world_mask = torch.zeros(self.num_envs + 1, dtype=torch.bool, device=self.device)
        self._world_mask_wp = wp.from_torch(self._world_mask)
        if self.model.articulation_count % self.num_envs:
            raise RuntimeError(f"{self.model.articulation_count} articulations do not split into {self.num_envs} envs")
        self._fk_mask = torch.zeros(self.model.articulation_count, dtype=torch.bool, device=self.device)
        self._fk_mask_wp = wp.from_torch(self._fk_mask)
        self._graph = None
        self._pending_model_flags = 0
        """``newton.ModelFlags`` of model arrays the setters changed since the solver was last told."""

    # ------------------------------------------------------------------ layout
    def _init_indices(self) -> None:
        n, robot = self.num_envs, self.cfg.robot
        self.coords_per_env = self.model.joint_coord_count // n
        self.dofs_per_env = self.model.joint_dof_count // n
        self.bodies_per_env = self.model.body_count // n
        labels = self.model.body_label[: self.bodies_per_env]
        self.body_names = [label.rsplit("/", 1)[-1] for label in labels]
        joint_labels = [label.rsplit("/", 1)[-1] for label in self.model.joint_label[: self.model.joint_count // n]]
        q_start = self.model.joint_q_start.numpy()
        qd_start = self.model.joint_qd_start.numpy()
        joint_child = self.model.joint_child.numpy()
        self.joint_names: tuple[str, ...] = robot.joint_names
        """The actuated joints: the column order of every (N, J) joint array, action and export."""
        joints = [joint_labels.index(name) for name in self.joint_names]
        self.actuated_coords = torch.tensor(q_start[joints], device=self.device)
        self.actuated_dofs = torch.tensor(qd_start[joints], device=self.device)
        self._mimics = [
            (int(q_start[joint_labels.index(m.joint)]), self.joint_names.index(m.leader), m.ratio)
            for m in robot.mimic_joints
        ]
        """(coordinate, leader column, ratio) of each mimic joint."""
        self.trunk_body = body_index(labels, robot.root_body)
        root_joint = int(np.flatnonzero(joint_child[: len(joint_labels)] == self.trunk_body)[0])
        self._root_coord, self._root_dof = int(q_start[root_joint]), int(qd_start[root_joint])
        self.ee_body = body_index(labels, robot.ee_body) if robot.ee_body is not None else None
        """The end-effector body (robot.ee_body), or None for a robot without one."""
        self.object_body = body_index(labels, "object") if self.cfg.object is not None else None
        self.object_bodies = () if self.object_body is None else (self.object_body,)
        if self.object_body is not None:
            object_joint = int(np.flatnonzero(joint_child[: len(joint_labels)] == self.object_body)[0])
            self._object_coord, self._object_dof = int(q_start[object_joint]), int(qd_start[object_joint])
            self._grasp_index = self.joint_names.index(robot.grasp_joint)
        origins = env_origins(self.model, n, self._root_coord)
        self.env_origins = torch.tensor(origins, device=self.device, dtype=torch.float32)
        self.default_joint_pos = torch.tensor(default_joint_pos(self.cfg), device=self.device)
        """(J,) the default PD targets (with an object, the grasp joint squeezed past it)."""
        lower = self.model.joint_limit_lower.numpy()[: self.dofs_per_env]
        upper = self.model.joint_limit_upper.numpy()[: self.dofs_per_env]
        dofs = qd_start[joints]
        self.joint_limits = torch.tensor(np.stack([lower[dofs], upper[dofs]], axis=1), device=self.device)
        self.shapes_per_env = (self.model.shape_count - 1) // n
        self.ground_shape = self.model.shape_count - 1
        """The ground plane, added after the replicated worlds."""
        self.shape_names = [label.rsplit("/", 1)[-1] for label in self.model.shape_label[: self.shapes_per_env]]
        """Names of one env's shapes; env ``e``'s shape ``i`` has model index ``e * shapes_per_env + i``."""
        self._local_shapes: dict[tuple[str, ...], torch.Tensor] = {}
        self._object_wrench = wp.zeros(n, dtype=wp.spatial_vector, device=self.device)
        self._joint_columns: dict[tuple[str, ...], slice | torch.Tensor] = {}
        joint_shape = (len(self.joint_names),)
        self._reset_state_shapes = {"joint_pos": joint_shape, "joint_vel": joint_shape, **ROOT_STATE_SHAPES}

    def joint_index(self, joint_names: tuple[str, ...] | None = None) -> slice | torch.Tensor:
        """Columns of the (N, J) joint arrays for ``joint_names`` (None: all), built once per name tuple: a slice (a
        view, no gather kernel) when the joints are contiguous, else an index tensor already on the device."""
        if joint_names is None:
            return slice(None)
        key = tuple(joint_names)
        if key not in self._joint_columns:
            self._joint_columns[key] = columns_of(key, self.joint_names, self.device)
        return self._joint_columns[key]

    def sensor(self, name: str) -> Sensor:
        """The scene sensor named ``name``."""
        if name not in self.sensors:
            raise KeyError(f"the scene has no sensor {name!r}; sensors: {sorted(self.sensors)}")
        return self.sensors[name]

    @property
    def tactile(self) -> TactileArraySensor | None:
        """The scene's tactile array sensor, or None (what the exporter and the viewer read)."""
        return next((s for s in self.sensors.values() if isinstance(s, TactileArraySensor)), None)

    def site_frames(self, sites: tuple[str, ...]) -> tuple[torch.Tensor, torch.Tensor]:
        """(k,) the bodies carrying the named MJCF sites and (k, 7) each site's pose in its body's frame."""
        unknown = [site for site in sites if site not in self.shape_names]
        if unknown:
            raise ValueError(f"sites {unknown} are unknown; allowed: {self.shape_names}")
        indices = [self.shape_names.index(name) for name in sites]
        shape_body = self.model.shape_body.numpy()
        bodies = torch.tensor([int(shape_body[i]) for i in indices], device=self.device)
        offsets = torch.tensor(self.model.shape_transform.numpy()[indices], device=self.device)
        return bodies, offsets

    def site_pose(self, sites: tuple[str, ...]) -> torch.Tensor:
        """(N, k, 7) world poses of the named MJCF sites."""
        if sites not in self._site_frames:
            self._site_frames[sites] = self.site_frames(sites)
        bodies, offsets = self._site_frames[sites]
        body = self.data.body_pose[:, bodies]
        offset = offsets.expand_as(body)
        position = body[..., :3] + quat_apply(body[..., 3:7], offset[..., :3])
        return torch.cat((position, quat_mul(body[..., 3:7], offset[..., 3:7])), dim=-1)

    def _init_views(self) -> None:
        n = self.num_envs
        joint_q = wp.to_torch(self.state.joint_q).view(n, self.coords_per_env)
        joint_qd = wp.to_torch(self.state.joint_qd).view(n, self.dofs_per_env)
        target_q = wp.to_torch(self.control.joint_target_q).view(n, self.coords_per_env)
        body_q = wp.to_torch(self.state.body_q).view(n, self.bodies_per_env, 7)
        body_qd = wp.to_torch(self.state.body_qd).view(n, self.bodies_per_env, 6)
        self._joint_q, self._joint_qd, self._target_q = joint_q, joint_qd, target_q
        first, last = int(self.actuated_coords[0]), int(self.actuated_coords[-1]) + 1
        first_dof, last_dof = int(self.actuated_dofs[0]), int(self.actuated_dofs[-1]) + 1
        count = len(self.joint_names)
        if last - first != count or last_dof - first_dof != count:
            raise RuntimeError("actuated joints are not contiguous in the model; views would need copies")
        self._actuated_coord_slice, self._actuated_dof_slice = slice(first, last), slice(first_dof, last_dof)
        actuator_force = wp.to_torch(self.solver.mjw_data.actuator_force)
        order = self._actuator_permutation()
        if not torch.equal(order, torch.arange(count, device=self.device)):
            raise RuntimeError(f"MuJoCo actuators are not in the actuated-joint order ({order.tolist()})")
        has_object = self.object_body is not None
        self.data = SimData(
            joint_pos=joint_q[:, first:last],
            joint_vel=joint_qd[:, first_dof:last_dof],
            joint_torque=actuator_force[:, :count],  # driven mimic joints' actuators come after these
            joint_target=target_q[:, first:last],
            root_pose=body_q[:, self.trunk_body],
            root_vel=body_qd[:, self.trunk_body],
            body_pose=body_q,
            body_vel=body_qd,
            body_com=wp.to_torch(self.model.body_com).view(n, self.bodies_per_env, 3),
            object_pose=body_q[:, self.object_body] if has_object else None,
            object_vel=body_qd[:, self.object_body] if has_object else None,
            object_wrench=wp.to_torch(self._object_wrench) if has_object else None,
        )
        self._site_frames: dict[tuple[str, ...], tuple[torch.Tensor, torch.Tensor]] = {}

    def _actuator_permutation(self) -> torch.Tensor:
        """Column of ``mjw_data.actuator_force`` for each actuated joint."""
        to_target = self.solver.mjc_actuator_to_newton_target_q_idx.numpy()
        coords = (to_target % self.coords_per_env) if to_target.ndim == 1 else to_target[0]
        order = [int(np.flatnonzero(coords == c)[0]) for c in self.actuated_coords.tolist()]
        return torch.tensor(order, device=self.device)

    # ------------------------------------------------------------------ stepping
    @property
    def object_wrench_array(self) -> wp.array:
        """The Warp array behind ``data.object_wrench``, for substep callbacks that compute the wrench on device."""
        return self._object_wrench

    def add_substep_callback(self, callback: SubstepCallback, state: tuple[torch.Tensor, ...] = ()) -> None:
        """Run ``callback(sim)`` before every substep (inside the graph); invalidates the captured graph.

        ``state`` lists the tensors the callback writes, so graph capture can undo its warm-up pass on them."""
        self._substep_callbacks.append(callback)
        self._callback_state.extend(state)
        self._graph = None

    def _sync_targets(self) -> None:
        """Mirror the leaders' targets onto the mimic joints (an MJCF equality couples the positions)."""
        for coord, leader, ratio in self._mimics:
            self._target_q[:, coord] = ratio * self.data.joint_target[:, leader]

    def _simulate(self) -> None:
        for substep in range(self.decimation):
            self.state.clear_forces()
            for callback in self._substep_callbacks:
                callback(self)
            if self.object_body is not None:
                wp.launch(
                    apply_object_wrench,
                    dim=self.num_envs,
                    inputs=[self._object_wrench, self.object_body, self.bodies_per_env, self.state.body_f],
                    device=self.device,
                )
            self.solver.step(self.state, self._next_state, self.control, None, self.physics_dt)
            self.state, self._next_state = self._next_state, self.state
            for sensor in self.sensors.values():
                if (substep + 1) % sensor.substeps_per_update == 0:
                    sensor.update(self)
        if self.decimation % 2 == 1:
            self._next_state.assign(self.state)
            self.state, self._next_state = self._next_state, self.state

    def step(self) -> None:
        """Advance one control step (``decimation`` physics substeps).

        Inside a capture that includes this step (``tac_loco.utils.cuda_graph``) the substeps launch eagerly and
        become part of that graph: a Warp graph cannot be launched while a stream is capturing."""
        self.apply_model_changes()
        self._sync_targets()
        if not self.cfg.physics.use_graph or wp.get_device(self.device).is_capturing:
            self._simulate()
        else:
            if self._graph is None:
                self._capture()
            wp.capture_launch(self._graph)

    def _capture(self) -> None:
        # One eager pass loads every kernel module (capture records launches only); afterwards the state, MuJoCo's
        # data (its warm start) and the sensor readings are put back, so capturing does not advance the simulation.
        state = self.state
        arrays = [state.joint_q, state.joint_qd, state.body_q, state.body_qd, self._object_wrench]
        arrays += [array for _, array in dataclass_arrays(self.solver.mjw_data, "data")]
        arrays += [array for sensor in self.sensors.values() for array in sensor.captured_arrays()]
        arrays += [wp.from_torch(tensor) for tensor in self._callback_state]
        snapshot = [wp.clone(a) for a in arrays]
        self._simulate()
        for saved, live in zip(snapshot, arrays, strict=True):
            wp.copy(live, saved)
        with wp.ScopedCapture(device=self.device) as capture:
            self._simulate()
        self._graph = capture.graph

    # ------------------------------------------------------------------ resets and checks
    def reset_envs(
        self,
        env_ids: torch.Tensor,
        joint_pos: torch.Tensor | None = None,
        joint_vel: torch.Tensor | None = None,
        root_pose: torch.Tensor | None = None,
        root_vel: torch.Tensor | None = None,
    ) -> None:
        """``reset_masked`` for the envs of an index tensor; the state overrides have one row per index."""
        env_ids = torch.as_tensor(env_ids, device=self.device, dtype=torch.long)
        count = env_ids.numel()
        state = {"joint_pos": joint_pos, "joint_vel": joint_vel, "root_pose": root_pose, "root_vel": root_vel}
        for name, value in state.items():
            _check_shape(name, value, (count, *self._reset_state_shapes[name]))
        rows_per_env = {
            name: None if value is None else per_env_rows(value, env_ids, self.num_envs)
            for name, value in state.items()
        }
        self.reset_masked(as_env_mask(env_ids, self.num_envs, self.device), **rows_per_env)

    def reset_masked(
        self,
        env_mask: torch.Tensor,
        joint_pos: torch.Tensor | None = None,
        joint_vel: torch.Tensor | None = None,
        root_pose: torch.Tensor | None = None,
        root_vel: torch.Tensor | None = None,
    ) -> None:
        """Reset the envs of ``env_mask`` (N,) bool to the initial state (or the given one), re-grasp the object if the
        scene has one, and clear the sensors.

        The overrides have one row per env (N, ...); rows of envs outside the mask are ignored. ``root_pose`` is
        relative to each env's origin. The object is placed at the end effector of the new configuration with the
        grasp joint's target closed ``initial_gripper_squeeze`` past the object's surface. Nothing is read back to the
        host: the new state is computed for all envs and written where the mask is set, and the solver reset and
        forward kinematics take the mask themselves, so an all-False mask changes nothing.
        """
        self.apply_model_changes()
        n = self.num_envs
        if env_mask.shape != (n,) or env_mask.dtype != torch.bool:
            raise ValueError(f"env_mask must be a ({n},) bool tensor, got {env_mask.dtype} {tuple(env_mask.shape)}")
        state = {"joint_pos": joint_pos, "joint_vel": joint_vel, "root_pose": root_pose, "root_vel": root_vel}
        for name, value in state.items():
            _check_shape(name, value, (n, *self._reset_state_shapes[name]))
        q = self._initial_joint_q.clone()
        if joint_pos is not None:
            q[:, self._actuated_coord_slice] = joint_pos
            for coord, leader, ratio in self._mimics:
                q[:, coord] = ratio * joint_pos[:, leader]
        root = self._root_coord
        if root_pose is not None:
            q[:, root : root + 7] = root_pose
            q[:, root : root + 3] += self.env_origins
        qd = torch.zeros(n, self.dofs_per_env, device=self.device)
        if joint_vel is not None:
            qd[:, self._actuated_dof_slice] = joint_vel
        if root_vel is not None:
            qd[:, self._root_dof : self._root_dof + 6] = root_vel
        selected = env_mask[:, None]
        self._world_mask[:n].copy_(env_mask)
        # Clears MuJoCo's warm start and applied-force buffers, which would carry a NaN past the reset.
        self.solver.reset(self.state, world_mask=self._world_mask_wp, flags=0)
        assign_where(self._joint_q, env_mask, q)
        assign_where(self._joint_qd, env_mask, qd)
        self._fk_mask.view(n, -1).copy_(selected.expand(n, self._fk_mask.numel() // n))
        newton.eval_fk(self.model, self.state.joint_q, self.state.joint_qd, self.state, mask=self._fk_mask_wp)
        target = q[:, self._actuated_coord_slice].clone()
        if self.object_body is not None:
            object_q = self._joint_q[:, self._object_coord : self._object_coord + 7]
            assign_where(object_q, env_mask, self.data.body_pose[:, self.ee_body])
            self._joint_qd[:, self._object_dof : self._object_dof + 6].masked_fill_(selected, 0.0)
            newton.eval_fk(self.model, self.state.joint_q, self.state.joint_qd, self.state, mask=self._fk_mask_wp)
            target[:, self._grasp_index] = self.default_joint_pos[self._grasp_index]
            assert self.data.object_wrench is not None  # set whenever the scene has an object
            self.data.object_wrench.masked_fill_(selected, 0.0)
        assign_where(self.data.joint_target, env_mask, target)
        self.data.joint_torque.masked_fill_(selected, 0.0)  # MuJoCo's last forces, possibly NaN; recomputed next step
        for sensor in self.sensors.values():
            sensor.reset(env_mask)

    # ------------------------------------------------------------------ per-env randomisation
    def mark_model_changed(self, flags: int) -> None:
        """Record that model arrays of ``flags`` (``newton.ModelFlags``) changed; the solver is told once, by
        ``apply_model_changes``, since each notification re-converts the arrays of every world."""
        self._pending_model_flags |= int(flags)

    def apply_model_changes(self) -> None:
        """Tell the solver about the recorded model changes; ``step`` and ``reset_masked`` call it first, so the
        reset events of one step cost one notification together.

        PD gains skip ``notify_model_changed``: for ``JOINT_DOF_FORCE_PROPERTIES`` it reads the joint-limit solref
        arrays back to the host on every call (a validation in ``_update_solref_from_invweight0``), which would stall
        the GPU queue on every step, since reset randomisation now runs on every step. The gains are published by
        the solver's own actuator-gain conversion (``_update_joint_dof_force_properties``: Warp launches only).
        Friction and pad stiffness (``SHAPE_PROPERTIES``) notify as usual: that path launches kernels only, reads
        nothing back and does not rerun ``set_const`` (checked in Newton 1.8's source and by ``tests/test_sim.py``).
        """
        if not self._pending_model_flags:
            return
        flags, self._pending_model_flags = self._pending_model_flags, 0
        gains = int(newton.ModelFlags.JOINT_DOF_FORCE_PROPERTIES)
        if flags & ~gains:
            self.solver.notify_model_changed(flags & ~gains)
        if flags & gains:
            self.solver._update_joint_dof_force_properties()

    def env_shapes(self, names: tuple[str, ...], env_ids: torch.Tensor) -> torch.Tensor:
        """(len(env_ids), len(names)) model shape indices of the named shapes in each of ``env_ids``."""
        if names not in self._local_shapes:
            unknown = [name for name in names if name not in self.shape_names]
            if unknown:
                raise ValueError(f"shapes {unknown} are unknown; allowed: {self.shape_names}")
            self._local_shapes[names] = torch.tensor([self.shape_names.index(n) for n in names], device=self.device)
        return env_ids[:, None] * self.shapes_per_env + self._local_shapes[names][None]

    def set_friction(self, envs: torch.Tensor, group: str, mu: torch.Tensor) -> None:
        """Per-env sliding friction of one of the robot's ``shape_groups`` (a group of feet that outrank the ground
        plane in MuJoCo's contact priority sets the foot-ground coefficient).

        ``envs`` is an (N,) bool mask with ``mu`` (N,), or an index tensor with one ``mu`` per index; the other envs
        keep their values bit for bit. So are the other setters'."""
        groups = self.cfg.robot.shape_groups
        if group not in groups:
            raise ValueError(f"friction group {group!r} is unknown; allowed: {sorted(groups)}")
        mask, mu = self._selection(envs, mu)
        shapes = self._every_env(("shapes", group), lambda: self.env_shapes(groups[group], self._all_envs))
        self._shape_mu[shapes] = torch.where(mask[:, None], mu.float()[:, None], self._shape_mu[shapes])
        self.mark_model_changed(newton.ModelFlags.SHAPE_PROPERTIES)

    def set_body_mass_offset(self, envs: torch.Tensor, body: str, delta_kg: torch.Tensor) -> None:
        """Add ``delta_kg`` to a body's nominal mass per env, scaling its inertia in proportion.

        A mass change reruns MuJoCo's ``set_const`` (thousands of launches): randomise masses at startup, not at
        reset, which on CUDA runs on every step."""
        if body not in self.body_names:
            raise ValueError(f"body {body!r} is unknown; allowed: {self.body_names}")
        mask, delta_kg = self._selection(envs, delta_kg)
        index = self._all_envs * self.bodies_per_env + self.body_names.index(body)
        nominal = self._nominal["body_mass"][index]
        mass = (nominal + delta_kg).clamp_min(1e-3)
        inertia = self._nominal["body_inertia"][index] * (mass / nominal)[:, None, None]
        inverse_inertia = torch.linalg.inv_ex(inertia).inverse  # inv_ex: no error check, so no sync
        new = {"body_mass": mass, "body_inv_mass": 1.0 / mass, "body_inertia": inertia}
        new["body_inv_inertia"] = inverse_inertia
        for name, value in new.items():
            array = wp.to_torch(getattr(self.model, name))
            array[index] = torch.where(rows(mask, value.ndim), value, array[index])
        self.mark_model_changed(newton.ModelFlags.BODY_INERTIAL_PROPERTIES)

    def set_pd_gain_scale(self, envs: torch.Tensor, joint_group: str, scale: torch.Tensor) -> None:
        """Scale the nominal PD stiffness and damping of one of the robot's actuator groups (e.g. ``legs``) per env."""
        columns = self.joint_index(self.cfg.robot.group_joints(joint_group))
        mask, scale = self._selection(envs, scale)
        dofs = self._every_env(
            ("dofs", joint_group),
            lambda: self._all_envs[:, None] * self.dofs_per_env + self.actuated_dofs[columns][None],
        )
        for key, array in (("ke", self._target_ke), ("kd", self._target_kd)):
            array[dofs] = torch.where(mask[:, None], self._nominal[key][dofs] * scale.float()[:, None], array[dofs])
        # JOINT_DOF_PROPERTIES would also recompute MuJoCo's inertia-dependent constants (set_const: thousands of
        # launches), which gains do not change; apply_model_changes publishes only the actuator gains.
        self.mark_model_changed(newton.ModelFlags.JOINT_DOF_FORCE_PROPERTIES)

    def randomize_tactile(self, envs: torch.Tensor | None = None, generator: torch.Generator | None = None) -> None:
        """Draw each env's pad stiffness and penetration allowance and apply the stiffness to the pad contacts."""
        tactile = self.tactile
        if tactile is None:
            raise RuntimeError("this scene has no tactile sensor (no TactileArrayCfg in SceneCfg.sensors)")
        tactile.randomize(self, as_env_mask(envs, self.num_envs, self.device), generator)

    def _every_env(self, key: tuple[str, str], build: Callable[[], torch.Tensor]) -> torch.Tensor:
        """An (N, k) model index tensor of every env, built once per key: the setters run on every step on CUDA."""
        if key not in self._index_cache:
            self._index_cache[key] = build()
        return self._index_cache[key]

    def _selection(self, envs: torch.Tensor, values: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
        """A setter's (N,) mask and (N,) values from a mask or an index tensor and its values."""
        envs = torch.as_tensor(envs, device=self.device)
        values = torch.as_tensor(values, device=self.device)
        return as_env_mask(envs, self.num_envs, self.device), per_env_rows(values, envs, self.num_envs)

    @property
    def generalized_state(self) -> tuple[torch.Tensor, torch.Tensor]:
        """(N, coords_per_env) coordinates and (N, dofs_per_env) velocities of every joint, the free joints of the
        trunk and the object included, as ``nonfinite_envs`` checks them; views for reading (write through the
        setters, which keep the solver's copy in step)."""
        return self._joint_q, self._joint_qd

    def nonfinite_envs(self) -> torch.Tensor:
        """(N,) bool: envs whose joint state is NaN/inf or spins faster than ``physics.max_joint_speed``.

        The speed test catches a NaN or inf velocity too (``amax`` propagates NaN, and NaN or inf <= limit is
        false), so only the positions need their own finiteness check."""
        calm = self._joint_qd.abs().amax(dim=1) <= self.cfg.physics.max_joint_speed
        return ~(calm & torch.isfinite(self._joint_q).all(dim=1))


@wp.kernel
def apply_object_wrench(
    wrench: wp.array[wp.spatial_vector], object_body: int, bodies_per_env: int, body_f: wp.array[wp.spatial_vector]
):
    env = wp.tid()
    body_f[env * bodies_per_env + object_body] = body_f[env * bodies_per_env + object_body] + wrench[env]


def _check_shape(name: str, value: torch.Tensor | None, shape: tuple[int, ...]) -> None:
    if value is not None and tuple(value.shape) != shape:
        raise ValueError(f"{name} has shape {tuple(value.shape)}; expected {shape}")

