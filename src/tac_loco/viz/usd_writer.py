"""A USD animation of a rollout (usd-core): one Xform per body with time-sampled poses and its collision primitives.

Time codes are control steps at 50 per second, so DCC tools and usdview play it in real time.
"""

from __future__ import annotations

from pathlib import Path

import newton
import numpy as np
from pxr import Gf, Usd, UsdGeom


class UsdAnimationWriter:
    """Collects body poses of ``env_ids`` every step and writes ``path`` on ``save``."""

    def __init__(self, env, path: str, env_ids: list[int]) -> None:
        directory = Path(path).resolve().parent
        if not directory.is_dir():
            raise PermissionError(f"play.usd={path!r}: directory {str(directory)!r} does not exist")
        self.sim = env.sim
        self.env_ids = env_ids
        self.stage = Usd.Stage.CreateNew(str(path))
        UsdGeom.SetStageUpAxis(self.stage, UsdGeom.Tokens.z)
        UsdGeom.SetStageMetersPerUnit(self.stage, 1.0)
        self.stage.SetTimeCodesPerSecond(1.0 / env.step_dt)
        self.stage.SetStartTimeCode(0)
        self._ops: dict[tuple[int, int], tuple[UsdGeom.XformOp, UsdGeom.XformOp]] = {}
        self._last_step = 0
        self._build()

    def _build(self) -> None:
        model = self.sim.model
        per_env = (model.shape_count - 1) // self.sim.num_envs
        types, scales = model.shape_type.numpy()[:per_env], model.shape_scale.numpy()[:per_env]
        transforms, bodies = model.shape_transform.numpy()[:per_env], model.shape_body.numpy()[:per_env]
        flags = model.shape_flags.numpy()[:per_env]
        for env_id in self.env_ids:
            for body, name in enumerate(self.sim.body_names):
                xform = UsdGeom.Xform.Define(self.stage, f"/World/env_{env_id}/{name}")
                self._ops[env_id, body] = (xform.AddTranslateOp(), xform.AddOrientOp())
            for shape in range(per_env):
                if flags[shape] & int(newton.ShapeFlags.SITE):
                    continue
                parent = f"/World/env_{env_id}/{self.sim.body_names[bodies[shape]]}/shape_{shape}"
                _add_primitive(self.stage, parent, int(types[shape]), scales[shape], transforms[shape])

    def add_frame(self, step: int) -> None:
        poses = self.sim.data.body_pose.detach().cpu().numpy()
        for (env_id, body), (translate, orient) in self._ops.items():
            x, y, z, qx, qy, qz, qw = (float(v) for v in poses[env_id, body])
            translate.Set(Gf.Vec3d(x, y, z), step)
            orient.Set(Gf.Quatf(qw, qx, qy, qz), step)
        self._last_step = step

    def save(self) -> None:
        self.stage.SetEndTimeCode(self._last_step)
        self.stage.GetRootLayer().Save()


def _add_primitive(stage: Usd.Stage, path: str, geo_type: int, scale: np.ndarray, pose: np.ndarray) -> None:
    xform = UsdGeom.Xform.Define(stage, path)
    xform.AddTranslateOp().Set(Gf.Vec3d(*(float(v) for v in pose[:3])))
    xform.AddOrientOp().Set(Gf.Quatf(float(pose[6]), float(pose[3]), float(pose[4]), float(pose[5])))
    if geo_type == int(newton.GeoType.BOX):
        cube = UsdGeom.Cube.Define(stage, f"{path}/geom")
        cube.CreateSizeAttr(2.0)
        cube.AddScaleOp().Set(Gf.Vec3f(*(float(v) for v in scale)))
    elif geo_type == int(newton.GeoType.SPHERE):
        UsdGeom.Sphere.Define(stage, f"{path}/geom").CreateRadiusAttr(float(scale[0]))
    elif geo_type in (int(newton.GeoType.CAPSULE), int(newton.GeoType.CYLINDER)):
        kind = UsdGeom.Capsule if geo_type == int(newton.GeoType.CAPSULE) else UsdGeom.Cylinder
        prim = kind.Define(stage, f"{path}/geom")
        prim.CreateRadiusAttr(float(scale[0]))
        prim.CreateHeightAttr(2.0 * float(scale[1]))
        prim.CreateAxisAttr(UsdGeom.Tokens.z)
    elif geo_type == int(newton.GeoType.MESH):
        UsdGeom.Sphere.Define(stage, f"{path}/geom").CreateRadiusAttr(0.018)
