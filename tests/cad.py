"""CAD made in the tests: boxes, the products built of them, written as mesh files in
millimetres as CAD exports them (`from cad import ...`: tests/ is on sys.path, pytest puts
conftest.py's folder there)."""

from pathlib import Path

import trimesh


def box(size, centre) -> trimesh.Trimesh:
    """A box of ``size`` (3,) [m] centred at ``centre`` (3,) [m]."""
    m = trimesh.creation.box(size)
    m.apply_translation(centre)
    return m


def write_meshes(folder: Path, meshes: dict[str, trimesh.Trimesh], scale: float = 1000.0) -> None:
    """Each mesh to ``folder/NAME.stl`` (a new folder), in file units of ``scale`` per metre
    (1000: millimetres)."""
    folder.mkdir(parents=True)
    for name, mesh in meshes.items():
        m = mesh.copy()
        m.apply_scale(scale)
        m.export(folder / f"{name}.stl")


def pin_through_plate(pin_centre=(0.03, 0, -0.01)) -> dict[str, trimesh.Trimesh]:
    """A 2 cm plate with a square through-hole (0.2 mm clearance) and a 4 cm pin through it,
    sticking out 1 cm on each side (at ``pin_centre``: where the hole is, else elsewhere)."""
    plate = trimesh.boolean.difference(
        [box((0.12, 0.08, 0.02), (0, 0, -0.01)), box((0.0124, 0.0124, 0.03), (0.03, 0, -0.01))],
        engine="manifold",
    )
    return {"plate": plate, "pin": box((0.012, 0.012, 0.04), pin_centre)}


def peg_in_pocket() -> dict[str, trimesh.Trimesh]:
    """A 12 cm square plate, 12 mm thick (wider than any gripper opens, so no hand can take it
    where it lies), with a blind square pocket 8 mm deep (0.2 mm clearance), and a 3 cm peg in
    it."""
    plate = trimesh.boolean.difference(
        [box((0.12, 0.12, 0.012), (0, 0, -0.006)), box((0.0124, 0.0124, 0.016), (0.02, 0, 0.0))],
        engine="manifold",
    )
    return {"plate": plate, "peg": box((0.012, 0.012, 0.03), (0.02, 0, 0.007))}


def pin_flush_in_plate(side: float = 0.07) -> dict[str, trimesh.Trimesh]:
    """A square plate ``side`` [m] wide and 12 mm thick with a square through-hole (0.2 mm
    clearance) holding a pin flush with the plate's underside and standing 18 mm out of its top:
    free both ways along the hole, while the table under a plate lying flat blocks the way
    down."""
    plate = trimesh.boolean.difference(
        [box((side, side, 0.012), (0, 0, -0.006)), box((0.0124, 0.0124, 0.03), (0.015, 0, -0.006))],
        engine="manifold",
    )
    return {"plate": plate, "pin": box((0.012, 0.012, 0.03), (0.015, 0, 0.003))}
