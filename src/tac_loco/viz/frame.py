"""Rendered frames of a rollout: MuJoCo's offscreen renderer on the robot MJCF plus the object, with tactile panels.

Newton and MuJoCo share the robot's joint layout, so one env's Newton coordinates map onto MuJoCo's ``qpos`` after
reordering the free joints' quaternions from (x, y, z, w) to (w, x, y, z). Needs an offscreen GL: set
``MUJOCO_GL=egl`` (GPU) or ``MUJOCO_GL=osmesa`` (CPU, Debian package libosmesa6).

    MUJOCO_GL=osmesa python -m tac_loco.viz.frame --task TacLoco-Go2-WX250s-Tactile-v0 --steps 150 \
        --out docs/images/rollout.png
"""

from __future__ import annotations

import argparse

import mujoco
import numpy as np
import torch
from PIL import Image, ImageDraw

from tac_loco.robots.go2_wx250s import MJCF_PATH
from tac_loco.sim.object_cfg import ObjectCfg, strawberry_mesh
from tac_loco.tactile import render_tactile_pair


def scene_model(object_cfg: ObjectCfg) -> mujoco.MjModel:
    """The robot MJCF with the object as a free body appended last (as in the Newton scene) and a lit floor."""
    spec = mujoco.MjSpec.from_file(str(MJCF_PATH))
    body = spec.worldbody.add_body(name="object", mass=object_cfg.mass, inertia=[1e-5, 1e-5, 1e-5])
    body.add_freejoint()
    red = [0.85, 0.15, 0.15, 1.0]
    if object_cfg.shape == "mesh":
        vertices, faces = strawberry_mesh(object_cfg.size[0])
        spec.add_mesh(name="strawberry", uservert=vertices.ravel().tolist(), userface=faces.ravel().tolist())
        body.add_geom(type=mujoco.mjtGeom.mjGEOM_MESH, meshname="strawberry", rgba=red)
    else:
        kind = {"cylinder": mujoco.mjtGeom.mjGEOM_CYLINDER, "capsule": mujoco.mjtGeom.mjGEOM_CAPSULE,
                "sphere": mujoco.mjtGeom.mjGEOM_SPHERE, "box": mujoco.mjtGeom.mjGEOM_BOX}[object_cfg.shape]
        body.add_geom(type=kind, size=[*object_cfg.size, *([0.0] * (3 - len(object_cfg.size)))], rgba=red)
    spec.worldbody.add_geom(type=mujoco.mjtGeom.mjGEOM_PLANE, size=[5, 5, 0.1], rgba=[0.55, 0.57, 0.6, 1])
    spec.worldbody.add_light(pos=[0, -1, 3], dir=[0, 0.3, -1])
    return spec.compile()


def newton_to_qpos(joint_q: np.ndarray) -> np.ndarray:
    """One env's Newton coordinates (robot free joint, 20 hinges/slides, object free joint) as MuJoCo qpos."""
    qpos = joint_q.astype(np.float64).copy()
    for start in (0, len(qpos) - 7):
        qpos[start + 3 : start + 7] = np.roll(joint_q[start + 3 : start + 7], 1)
    return qpos


def render_frame(sim, env_id: int = 0, size: tuple[int, int] = (480, 640), model=None, renderer=None) -> np.ndarray:
    """An RGB frame of ``env_id`` with its tactile maps underneath (raw, left | right)."""
    model = model or scene_model(sim.cfg.object)
    data = mujoco.MjData(model)
    joint_q = sim.generalized_state[0][env_id].detach().cpu().numpy().copy()
    joint_q[:2] -= sim.env_origins[env_id, :2].cpu().numpy()
    joint_q[-7:-5] -= sim.env_origins[env_id, :2].cpu().numpy()
    data.qpos[:] = newton_to_qpos(joint_q)
    mujoco.mj_forward(model, data)
    renderer = renderer or mujoco.Renderer(model, *size)
    camera = mujoco.MjvCamera()
    camera.lookat[:] = data.body("fingers_link").xpos
    camera.distance, camera.azimuth, camera.elevation = 1.1, 145.0, -18.0
    options = mujoco.MjvOption()
    options.geomgroup[3] = 1
    renderer.update_scene(data, camera, scene_option=options)
    image = Image.fromarray(renderer.render())
    if sim.tactile is None:
        return np.asarray(image)
    panel = Image.fromarray(render_tactile_pair(sim.tactile.sensor.forces[env_id].cpu().numpy()))
    panel = panel.resize((size[1], int(panel.height * size[1] / panel.width)), Image.Resampling.NEAREST)
    canvas = Image.new("RGB", (size[1], size[0] + panel.height), "white")
    canvas.paste(image, (0, 0))
    canvas.paste(panel, (0, size[0]))
    ImageDraw.Draw(canvas).text((8, 8), "TAC-LOCO rollout (tactile maps below: left | right)", fill=(255, 255, 255))
    return np.asarray(canvas)


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description="Render one frame of a rollout with its tactile maps.")
    parser.add_argument("--task", default="TacLoco-Go2-WX250s-Tactile-v0")
    parser.add_argument("--steps", type=int, default=150, help="control steps to run before the frame")
    parser.add_argument("--policy", default="zero", choices=("zero", "random"))
    parser.add_argument("--out", required=True)
    parser.add_argument("--seed", type=int, default=0)
    args = parser.parse_args(argv)

    from tac_loco.launch import make_task_env

    env = make_task_env(args.task, num_envs=1, device="cpu", seed=args.seed)
    env.get_observations()
    for _ in range(args.steps):
        action = torch.zeros(env.num_envs, env.num_actions)
        if args.policy == "random":
            action.uniform_(-1.0, 1.0)
        env.step(action)
    Image.fromarray(render_frame(env.sim)).save(args.out)
    print(f"frame after {args.steps} steps written to {args.out}")


if __name__ == "__main__":
    main()
