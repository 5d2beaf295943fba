"""The small CAD product the init tests share: a plate with a square blind hole, a block
resting on it, a peg in the hole."""

import pytest
import trimesh


def box(size, centre) -> trimesh.Trimesh:
    m = trimesh.creation.box(size)
    m.apply_translation(centre)
    return m


def _write_product(folder, scale: float) -> None:
    """The product in file units of ``scale`` per metre (1000: mm)."""
    plate = box((0.12, 0.08, 0.02), (0, 0, -0.01))
    plate = trimesh.boolean.difference(
        [plate, box((0.0124, 0.0124, 0.016), (0.03, 0, -0.006))], engine="manifold"
    )
    meshes = {
        "plate": plate,
        "block": box((0.03, 0.03, 0.02), (-0.03, 0, 0.01)),
        "peg": box((0.012, 0.012, 0.04), (0.03, 0, 0.006)),
    }
    folder.mkdir()
    for name, m in meshes.items():
        m.apply_scale(scale)
        m.export(folder / f"{name}.stl")


@pytest.fixture
def write_product():
    """Writes the product as STL files into a new folder, in file units of ``scale`` per metre."""
    return _write_product
