"""Net contact force per (env, slot) from MuJoCo Warp's solved contacts, in one graph-capturable launch.

A slot is a set of geoms (e.g. a pad, a foot, the trunk) and the counterpart it is measured against (the object for
the pads, the ground for the rest), so an object knocking against the arm does not read as the robot falling. The
slots are configured on the scene's ``ContactForceSensorCfg``. The kernel walks every active contact, decodes its
world-frame force with mujoco_warp's ``contact_force_fn`` and adds it to the slot of each geom it touches, with the
sign that makes the result the force *on* that slot's body.
"""

from __future__ import annotations

import warp as wp
from mujoco_warp._src.support import contact_force_fn
from mujoco_warp._src.types import vec5


@wp.kernel
def accumulate_contact_forces(
    opt_cone: int,
    contact_frame: wp.array[wp.mat33],
    contact_friction: wp.array[vec5],
    contact_dim: wp.array[int],
    contact_efc_address: wp.array2d[int],
    contact_adhesion: wp.array[float],
    contact_geom: wp.array[wp.vec2i],
    contact_worldid: wp.array[int],
    efc_force: wp.array2d[float],
    njmax: int,
    nacon: wp.array[int],
    slot_of_geom: wp.array[int],
    class_of_geom: wp.array[int],
    slot_counterpart: wp.array[int],
    out_force: wp.array3d[float],
):
    contact_id = wp.tid()
    if contact_id >= nacon[0]:
        return
    geoms = contact_geom[contact_id]
    slot1 = slot_of_geom[geoms[0]]
    slot2 = slot_of_geom[geoms[1]]
    if slot1 >= 0 and class_of_geom[geoms[1]] != slot_counterpart[slot1]:
        slot1 = -1
    if slot2 >= 0 and class_of_geom[geoms[0]] != slot_counterpart[slot2]:
        slot2 = -1
    if slot1 < 0 and slot2 < 0:
        return
    world = contact_worldid[contact_id]
    wrench = contact_force_fn(
        opt_cone, contact_frame, contact_friction, contact_dim, contact_efc_address, contact_adhesion, efc_force,
        njmax, nacon, world, contact_id, True,
    )
    force = wp.spatial_top(wrench)
    # MuJoCo's contact normal points from geom1 to geom2, so the decoded force acts on geom2.
    if slot1 >= 0:
        for k in range(3):
            wp.atomic_add(out_force, world, slot1, k, -force[k])
    if slot2 >= 0:
        for k in range(3):
            wp.atomic_add(out_force, world, slot2, k, force[k])


def launch_contact_forces(
    solver, slot_of_geom: wp.array, class_of_geom: wp.array, slot_counterpart: wp.array, out_force: wp.array
) -> None:
    """Zero ``out_force`` (N, slots, 3) and fill it from the solver's current contacts."""
    model, data = solver.mjw_model, solver.mjw_data
    out_force.zero_()
    wp.launch(
        accumulate_contact_forces,
        dim=data.naconmax,
        inputs=[
            model.opt.cone, data.contact.frame, data.contact.friction, data.contact.dim, data.contact.efc_address,
            data.contact.adhesion, data.contact.geom, data.contact.worldid, data.efc.force, data.njmax, data.nacon,
            slot_of_geom, class_of_geom, slot_counterpart, out_force,
        ],
        device=out_force.device,
    )
