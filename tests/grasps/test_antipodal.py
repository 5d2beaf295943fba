"""Antipodal grasps on curved faces: on the surface, inside the friction cone, clear of the part,
and only where the planar facets leave a part short of grasps (or a task asks for them)."""

from __future__ import annotations

import numpy as np
import pytest
import trimesh

from dualasm.collision import exact_hands_free
from dualasm.errors import DualasmError
from dualasm.geometry.tolerances import OPEN_MARGIN
from dualasm.grasps import GraspConfig, antipodal_grasps, parallel_grasps, part_grasps
from dualasm.parts import Part
from dualasm.space import part_grasp_config
from dualasm.task import load_task


@pytest.fixture(scope="module")
def gripper(nextage):
    return nextage.arm("left").gripper


@pytest.fixture(scope="module")
def button():
    """A round pin: a cylinder 24 mm across (64 sides, strips too narrow for a facet grasp's
    contact) and 100 mm long (its ends too far apart for the jaws)."""
    mesh = trimesh.creation.cylinder(radius=0.012, height=0.1, sections=64)
    return Part.from_trimesh("pin", mesh, [mesh])


def test_a_round_part_gets_antipodal_grasps_where_facets_give_none(button, gripper):
    config = GraspConfig()
    assert len(parallel_grasps(button, gripper, config)) == 0
    g = part_grasps(button, gripper, config)
    assert len(g) > 0 and g.antipodal == len(g) and g.facet_pairs == 0
    _, distance, tri = trimesh.proximity.closest_point(button.mesh, g.contacts.reshape(-1, 3))
    assert distance.max() < 1e-6  # both contacts on the surface
    axis = (g.contacts[:, 1] - g.contacts[:, 0]) / g.width[:, None]
    normals = button.mesh.face_normals[tri].reshape(-1, 2, 3)
    cos = np.cos(np.radians(config.cone_deg))
    assert np.all(np.einsum("ij,ij->i", -axis, normals[:, 0]) >= cos - 1e-9)  # inside both cones
    assert np.all(np.einsum("ij,ij->i", axis, normals[:, 1]) >= cos - 1e-9)
    assert np.allclose(np.abs(np.einsum("ij,ij->i", axis, g.T_part_tcp[:, :3, 1])), 1.0)
    assert np.all(g.width <= gripper.stroke - 2 * OPEN_MARGIN)
    assert np.allclose(g.width, 0.024, atol=1e-3)  # across the diameter
    assert exact_hands_free(gripper, g.T_part_tcp, g.width, button.pieces).all()
    centred = np.linalg.norm(g.T_part_tcp[:, :3, 3] - g.contacts.mean(axis=1), axis=1) < 1e-9
    assert centred.any() and (~centred).any()  # deep grasps and shallow ones (fingertips just past)


def test_antipodal_grasps_are_repeatable_and_not_added_where_facets_suffice(gripper):
    ring = load_task("rings").part("ring1").part
    facet = parallel_grasps(ring, gripper)
    assert len(facet) >= GraspConfig().antipodal_below
    assert len(part_grasps(ring, gripper)) == len(facet)  # the paper's tasks keep their grasps
    base = load_task("rings").part("base").part
    a, b = antipodal_grasps(base, gripper), antipodal_grasps(base, gripper)
    assert len(a) > 0 and np.array_equal(a.T_part_tcp, b.T_part_tcp)  # seeded: the same grasps


def test_a_task_sets_a_part_s_grasp_settings(write_task):
    task = load_task(
        write_task(
            ('name = "block"\n', 'name = "block"\ngrasps = { spacing = 0.003, antipodal_below = 1000 }\n')
        )
    )
    config = part_grasp_config(GraspConfig(), task, "block")
    assert config.spacing == 0.003 and config.antipodal_below == 1000
    assert part_grasp_config(GraspConfig(), task, "plate") == GraspConfig()
    bad = [
        ("spacng = 0.003", r"parts\[block\]\.grasps\.spacng: unknown key; did you mean 'spacing'"),
        ("approaches = 2.5", r"grasps\.approaches: found 2.5; expected an integer"),
        ("cone_deg = 95", r"grasps\.cone_deg: found 95.0; expected degrees in \(0, 90\)"),
    ]
    for text, message in bad:
        task = load_task(write_task(('name = "block"\n', f'name = "block"\ngrasps = {{ {text} }}\n')))
        with pytest.raises(DualasmError, match=message):
            part_grasp_config(GraspConfig(), task, "block")
    with pytest.raises(DualasmError, match=r"grasps\.spacing: found 'x'; expected a finite number"):
        load_task(write_task(('name = "block"\n', 'name = "block"\ngrasps = { spacing = "x" }\n')))
