"""The object's external force: the paper's spring-damper law and its release latch, kernel and in simulation."""

import numpy as np
import pytest
import warp as wp

from tac_loco.tasks.tac_loco.mdp.external_force import pull_object


def launch(position, velocity, stiffness, damping, threshold, anchor, released=0, needs_anchor=0):
    """One kernel call for one env whose object is body 0; returns (force, released, anchor)."""
    body_q = wp.array([wp.transform(wp.vec3(*position), wp.quat_identity())], dtype=wp.transform)
    body_qd = wp.array([wp.spatial_vector(*velocity, 0.0, 0.0, 0.0)], dtype=wp.spatial_vector)
    arrays = {
        "anchor": wp.array([wp.vec3(*anchor)], dtype=wp.vec3),
        "needs": wp.array([needs_anchor], dtype=wp.int32),
        "released": wp.array([released], dtype=wp.int32),
        "force": wp.zeros(1, dtype=wp.vec3),
        "wrench": wp.zeros(1, dtype=wp.spatial_vector),
    }
    wp.launch(
        pull_object,
        dim=1,
        inputs=[body_q, body_qd, 0, 1, wp.array([stiffness], dtype=float), wp.array([damping], dtype=float),
                wp.array([threshold], dtype=float), arrays["anchor"], arrays["needs"], arrays["released"]],
        outputs=[arrays["force"], arrays["wrench"]],
        device="cpu",
    )
    wrench = arrays["wrench"].numpy()[0]
    assert np.allclose(wrench[:3], arrays["force"].numpy()[0]) and np.allclose(wrench[3:], 0.0)
    return arrays["force"].numpy()[0], int(arrays["released"].numpy()[0]), arrays["anchor"].numpy()[0]


def test_spring_pulls_toward_the_anchor_with_stiffness_times_offset():
    force, released, _ = launch((0.1, 0.02, 0.0), (0, 0, 0), 12.0, 0.0, 100.0, anchor=(0.0, 0.0, 0.0))
    assert force == pytest.approx([-1.2, -0.24, 0.0], abs=1e-6)
    assert released == 0


def test_damping_term_is_the_velocity_component_along_the_offset_direction():
    # p_e = (-0.1, 0, 0), p_hat = (-1, 0, 0); v = (0.4, 0.3, 0): (v . p_hat) p_hat = (0.4, 0, 0).
    force, _, _ = launch((0.1, 0.0, 0.0), (0.4, 0.3, 0.0), 10.0, 0.5, 100.0, anchor=(0.0, 0.0, 0.0))
    assert force == pytest.approx([-1.0 + 0.5 * 0.4, 0.0, 0.0], abs=1e-6)


def test_force_above_threshold_is_applied_once_then_latched_off():
    force, released, _ = launch((0.5, 0.0, 0.0), (0, 0, 0), 18.0, 0.1, 5.0, anchor=(0.0, 0.0, 0.0))
    assert np.linalg.norm(force) == pytest.approx(9.0, abs=1e-5) and released == 1
    force, released, _ = launch((0.1, 0.0, 0.0), (0, 0, 0), 18.0, 0.1, 5.0, anchor=(0.0, 0.0, 0.0), released=1)
    assert np.allclose(force, 0.0) and released == 1


def test_anchor_latches_the_first_position_after_reset():
    force, _, anchor = launch((0.3, -0.2, 0.4), (0, 0, 0), 10.0, 0.3, 10.0, anchor=(9, 9, 9), needs_anchor=1)
    assert anchor == pytest.approx([0.3, -0.2, 0.4]) and np.allclose(force, 0.0)


def test_zero_offset_gives_zero_force_without_nan():
    force, _, _ = launch((0.0, 0.0, 0.0), (1.0, 0.0, 0.0), 10.0, 0.5, 10.0, anchor=(0.0, 0.0, 0.0))
    assert np.all(np.isfinite(force)) and np.allclose(force, 0.0)
