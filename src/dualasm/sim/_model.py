"""A bundle's physical world in MuJoCo: the table, every part as a free body made of its convex
pieces (with the part's own mass, centre of mass and inertia), and for each hand a kinematic
handle (a mocap body at its tool-centre point) with a weld to every part, off until that hand
closes on the part."""

from __future__ import annotations

import functools
from collections.abc import Iterable
from dataclasses import dataclass
from typing import Any

import numpy as np

from ..extras import mujoco
from ..geometry import Array, matrix_to_wxyz
from ..precedence import fitted_pieces
from ..robot import ARMS
from ..task import Task
from ._settings import CONTACT_SOLREF, FRICTION, IMPRATIO, TIMESTEP, WELD_SOLREF


@dataclass
class World:
    """A compiled MuJoCo model and its data, with the ids a replay needs."""

    mj: Any
    model: Any
    data: Any
    body: dict[str, int]
    """Part name -> body id."""
    qpos: dict[str, int]
    """Part name -> the address of its free joint in ``qpos``."""
    handle: dict[str, int]
    """Arm -> mocap index of its handle."""
    weld: dict[tuple[str, str], int]
    """(arm, part) -> equality id of the weld between that hand's handle and the part."""
    seat_weld: dict[str, int]
    """Part -> equality id of a weld keeping it on its seat on the base (parts whose seat the
    pieces cannot show, see :func:`build_world`)."""
    rest_weld: dict[str, int]
    """Part -> equality id of a weld keeping it where it rests on the table (see :meth:`rest`)."""
    geoms: dict[str, np.ndarray]
    """Part name -> the ids of its pieces' geoms."""

    def part_poses(self) -> dict[str, Array]:
        """Part name -> ``T_world_part`` now."""
        out = {}
        for name, b in self.body.items():
            T = np.eye(4)
            T[:3, :3] = self.data.xmat[b].reshape(3, 3)
            T[:3, 3] = self.data.xpos[b]
            out[name] = T
        return out

    def set_part(self, name: str, T: Array) -> None:
        a = self.qpos[name]
        self.data.qpos[a : a + 3] = T[:3, 3]
        self.data.qpos[a + 3 : a + 7] = matrix_to_wxyz(T[:3, :3])

    def set_handle(self, arm: str, pos: Array, quat: Array) -> None:
        self.data.mocap_pos[self.handle[arm]] = pos
        self.data.mocap_quat[self.handle[arm]] = quat

    def hold(self, arm: str, part: str, T_tcp_part: Array | None) -> None:
        """Close ``arm``'s weld on ``part`` at ``T_tcp_part`` (``None``: open it)."""
        self._weld(self.weld[arm, part], T_tcp_part)

    def fix_to_seat(self, part: str, T_base_part: Array) -> None:
        """Keep ``part`` at ``T_base_part`` on the base from now on."""
        self._weld(self.seat_weld[part], T_base_part)

    def rest(self, part: str, T_world_part: Array | None) -> None:
        """Hold ``part`` still at ``T_world_part`` on the table, out of contact with the table
        (still in contact with the other parts), or (``None``) let it go. A part that waits on the
        table for its hand is not judged, and its contacts with the table were most of the
        simulation's (61 of 140 on rings)."""
        self._weld(self.rest_weld[part], T_world_part)
        bits = (PART, PART) if T_world_part is not None else (PART | TABLE, PART | TABLE)
        self.model.geom_contype[self.geoms[part]], self.model.geom_conaffinity[self.geoms[part]] = bits

    def _weld(self, e: int, T_tcp_part: Array | None) -> None:
        if T_tcp_part is None:
            self.data.eq_active[e] = 0
            return
        self.model.eq_data[e] = weld_data(T_tcp_part, len(self.model.eq_data[e]))
        self.data.eq_active[e] = 1


#: Contact bits: a part touches the table and the other parts (both bits), the table only parts
#: with the table's bit; a part held at rest touches only parts (see :meth:`World.rest`).
PART, TABLE = 1, 2


def weld_data(T_1_2: Array, size: int) -> Array:
    """MuJoCo's data of a weld that keeps body 2 at ``T_1_2`` in body 1's frame: the anchor (3,
    at body 2's origin), that pose (position 3, quaternion wxyz 4), the torque scale (1)."""
    data = np.zeros(size)
    data[3:6], data[6:10], data[10] = T_1_2[:3, 3], matrix_to_wxyz(T_1_2[:3, :3]), 1.0
    return data


@functools.lru_cache(maxsize=8)
def physics_pieces(task: Task) -> dict[str, list[Any]]:
    """Each part's convex pieces as the simulation has them: cut back where they reach into a
    mate at the assembled pose (:func:`dualasm.precedence.fitted_pieces`), so that a seat is
    judged where the meshes touch, not where the pieces over-fill a hole."""
    return fitted_pieces(task)


def add_part_body(mj: Any, spec: Any, parent: Any, task: Task, name: str, friction: float, **body: Any):
    """Add ``name``'s body to ``parent``: one mesh geom per convex piece (:func:`physics_pieces`),
    the part's mass properties given explicitly (the pieces may cover the mesh only roughly)."""
    part = task.part(name).part
    b = parent.add_body(name=f"part_{name}", **body)
    b.explicitinertial = True
    b.mass, b.ipos = part.mass, np.asarray(part.com).tolist()
    I = np.asarray(part.inertia)  # noqa: E741
    b.fullinertia = [I[0, 0], I[1, 1], I[2, 2], I[0, 1], I[0, 2], I[1, 2]]
    for k, piece in enumerate(physics_pieces(task)[name]):
        mesh = spec.add_mesh(
            name=f"{name}_piece{k}",
            uservert=np.asarray(piece.vertices, dtype=float).ravel().tolist(),
            userface=np.asarray(piece.faces).ravel().tolist(),
        )
        mesh.inertia = mj.mjtMeshInertia.mjMESH_INERTIA_CONVEX
        b.add_geom(
            type=mj.mjtGeom.mjGEOM_MESH,
            meshname=f"{name}_piece{k}",
            friction=[friction, 0.005, 0.0001],
            solref=list(CONTACT_SOLREF),
            density=0.0,
            group=1,
            contype=PART | TABLE,
            conaffinity=PART | TABLE,
        )
    return b


def _add_table_and_parts(mj: Any, spec: Any, task: Task, table: Any, friction: float) -> None:
    """The table top and every part as a free body at its start pose."""
    world = spec.worldbody
    world.add_geom(
        name="table",
        type=mj.mjtGeom.mjGEOM_BOX,
        size=[table.size[0] / 2, table.size[1] / 2, table.thickness / 2],
        pos=[table.center[0], table.center[1], table.height - table.thickness / 2],
        friction=[friction, 0.005, 0.0001],
        solref=list(CONTACT_SOLREF),
        rgba=[0.55, 0.5, 0.45, 1.0],
        contype=TABLE,
        conaffinity=TABLE,
    )
    h = table.height
    for p in task.parts:
        T = task.T_world_start(p.name, h)
        b = add_part_body(
            mj, spec, world, task, p.name, friction, pos=T[:3, 3].tolist(), quat=matrix_to_wxyz(T[:3, :3])
        )
        b.add_freejoint(name=f"free_{p.name}")


def _add_welds(mj: Any, spec: Any, task: Task, unseen: list[tuple[str, str]]) -> list[str]:
    """A handle per hand welded (when closed) to each part; the ``unseen`` pairs kept from
    touching, and each such part welded to its seat. Returns those parts."""

    def weld(name: str, body1: str, body2: str) -> None:  # open until the replay closes it
        spec.add_equality(
            name=name,
            type=mj.mjtEq.mjEQ_WELD,
            objtype=mj.mjtObj.mjOBJ_BODY,
            name1=body1,
            name2=body2,
            active=False,
            solref=list(WELD_SOLREF),
        )

    for arm in ARMS:
        spec.worldbody.add_body(name=f"handle_{arm}", mocap=True)
        for p in task.parts:
            weld(f"weld_{arm}_{p.name}", f"handle_{arm}", f"part_{p.name}")
    for p in task.parts:
        weld(f"rest_{p.name}", "world", f"part_{p.name}")
    for part, mate in unseen:
        spec.add_exclude(bodyname1=f"part_{part}", bodyname2=f"part_{mate}")
    seats = sorted({part for part, _ in unseen})
    for part in seats:
        weld(f"seat_{part}", f"part_{task.base.name}", f"part_{part}")
    return seats


def build_world(
    task: Task,
    table: Any,
    *,
    friction: float = FRICTION,
    timestep: float = TIMESTEP,
    unseen: Iterable[tuple[str, str]] = (),
    spec: Any = None,
) -> World:
    """The table (``table``: the robot config's), the task's parts as free bodies at their start
    poses, a handle per hand and the welds (all open). ``unseen``: pairs (part, mate) whose convex
    pieces overlap at the assembled pose: they do not touch in the simulation, and the part gets
    a weld to its seat on the base (``World.fix_to_seat``) so that it stays a mate of the others
    without being judged. ``spec``: an ``MjSpec`` to add all this to (e.g. one holding the robot's
    links for display); default a new one."""
    mj = mujoco()
    spec = spec if spec is not None else mj.MjSpec()
    spec.option.timestep = timestep
    spec.option.cone = mj.mjtCone.mjCONE_ELLIPTIC
    spec.option.impratio = IMPRATIO  # frictional constraints as stiff as normal ones: no creep
    _add_table_and_parts(mj, spec, task, table, friction)
    unseen = list(unseen)
    seats = _add_welds(mj, spec, task, unseen)
    model = spec.compile()
    data = mj.MjData(model)
    mj.mj_forward(model, data)
    names = [p.name for p in task.parts]
    return World(
        mj,
        model,
        data,
        body={n: model.body(f"part_{n}").id for n in names},
        qpos={n: int(model.joint(f"free_{n}").qposadr[0]) for n in names},
        handle={arm: int(model.body(f"handle_{arm}").mocapid[0]) for arm in ARMS},
        weld={(arm, n): model.equality(f"weld_{arm}_{n}").id for arm in ARMS for n in names},
        seat_weld={n: model.equality(f"seat_{n}").id for n in seats},
        rest_weld={n: model.equality(f"rest_{n}").id for n in names},
        geoms={n: np.flatnonzero(model.geom_bodyid == model.body(f"part_{n}").id) for n in names},
    )
