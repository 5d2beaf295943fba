"""Still images and videos of a plan, headless, in MuJoCo (its offscreen renderer works on the
CPU with ``MUJOCO_GL=egl``): the robot's visual geometry (mounted grippers included) posed link
by link by dualasm's own kinematics, the table and every part (in its own colour) at each
waypoint, seen from a fixed camera in front of the robot."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np

from ..collision import link_shapes
from ..errors import DualasmError
from ..extras import mujoco
from ..geometry import Array
from ..plan import Plan
from ..robot import MOUNT_PREFIX, MOUNT_RGBA, TableConfig
from ._poses import Waypoint, pose_array, waypoints

#: Part colours (RGBA) in the order of the task's parts.
PALETTE = (
    (0.85, 0.22, 0.18, 1.0),
    (0.18, 0.65, 0.28, 1.0),
    (0.18, 0.42, 0.90, 1.0),
    (0.95, 0.75, 0.12, 1.0),
    (0.65, 0.28, 0.80, 1.0),
    (0.10, 0.75, 0.80, 1.0),
)
#: The camera: where it is and what it looks at [m], for a table top centred at TABLE (world
#: frame, NEXTAGE's); another table moves both with it (:func:`camera`).
EYE, TARGET = np.array([0.98, -0.42, 0.36]), np.array([0.33, 0.0, 0.03])
TABLE = np.array([0.45, 0.0, -0.08])
#: The robot's colour (a gripper the config mounts has its own, ``MOUNT_RGBA``).
ROBOT_RGBA = (0.62, 0.65, 0.7, 1.0)


def camera(table: TableConfig, eye: Array = EYE) -> tuple[Array, Array]:
    """Where the camera is and what it looks at for a robot's table [m]."""
    shift = np.array([*table.center, table.height]) - TABLE
    return eye + shift, TARGET + shift


def _look_at(eye: Array, target: Array) -> Array:
    """MuJoCo's ``xyaxes`` of a camera at ``eye`` looking at ``target`` (z up in the image)."""
    forward = (target - eye) / np.linalg.norm(target - eye)
    x = np.cross(forward, [0.0, 0.0, 1.0])
    x /= np.linalg.norm(x)
    return np.concatenate([x, np.cross(x, forward)])


class Scene:
    """The plan's robot, table and parts in MuJoCo, rendered at ``width`` × ``height`` pixels."""

    def __init__(self, plan: Plan, width: int = 640, height: int = 480):
        mj = mujoco()
        self.mj, self.plan, self.width, self.height = mj, plan, width, height
        robot, task = plan.robot, plan.task
        spec = mj.MjSpec()
        spec.visual.global_.offwidth, spec.visual.global_.offheight = max(width, 640), max(height, 480)
        world = spec.worldbody
        self._links = self._add_robot(spec)
        world.add_light(pos=[0.4, -0.3, 1.6], dir=[0.0, 0.2, -1.0], diffuse=[0.8, 0.8, 0.8])
        world.add_light(pos=[1.2, 0.6, 1.0], dir=[-0.7, -0.4, -0.5], diffuse=[0.4, 0.4, 0.4])
        table = robot.config.table
        world.add_geom(
            type=mj.mjtGeom.mjGEOM_BOX,
            size=[table.size[0] / 2, table.size[1] / 2, table.thickness / 2],
            pos=[table.center[0], table.center[1], table.height - table.thickness / 2],
            rgba=[0.55, 0.5, 0.45, 1.0],
        )
        eye, target = camera(table)
        world.add_camera(name="front", pos=eye.tolist(), xyaxes=_look_at(eye, target).tolist(), fovy=45.0)
        for i, p in enumerate(task.parts):
            mesh = p.part.mesh
            spec.add_mesh(name=f"part_{p.name}", uservert=mesh.vertices.ravel(), userface=mesh.faces.ravel())
            body = world.add_body(name=f"part_{p.name}", mocap=True)
            body.add_geom(
                type=mj.mjtGeom.mjGEOM_MESH,
                meshname=f"part_{p.name}",
                rgba=list(PALETTE[i % len(PALETTE)]),
                contype=0,
                conaffinity=0,
            )
        self.model = spec.compile()
        self.data = mj.MjData(self.model)
        self._link_mocap = np.array(
            [self.model.body(f"link_{robot.links[i]}").mocapid[0] for i in self._links]
        )
        self._mocap = {p.name: self.model.body(f"part_{p.name}").mocapid[0] for p in task.parts}
        self._renderer = mj.Renderer(self.model, height, width)

    def _add_robot(self, spec: Any) -> list[int]:
        """A mocap body per link with visual geometry, its meshes in the link's frame -> those
        links' indices."""
        robot, mj = self.plan.robot, self.mj
        bodies: dict[str, Any] = {}
        for k, shape in enumerate(link_shapes(robot.config, visual=True)):
            mesh = shape.mesh.copy().apply_transform(shape.T_link_shape)
            if len(mesh.faces) == 0:
                continue
            if shape.link not in bodies:
                bodies[shape.link] = spec.worldbody.add_body(name=f"link_{shape.link}", mocap=True)
            spec.add_mesh(name=f"robot_{k}", uservert=mesh.vertices.ravel(), userface=mesh.faces.ravel())
            bodies[shape.link].add_geom(
                type=mj.mjtGeom.mjGEOM_MESH,
                meshname=f"robot_{k}",
                rgba=list(MOUNT_RGBA if shape.link.startswith(MOUNT_PREFIX) else ROBOT_RGBA),
                contype=0,
                conaffinity=0,
                group=1,
            )
        return [robot.tree.link_index(name) for name in bodies]

    def pose(self, w: Waypoint) -> None:
        """Put the robot and the parts where waypoint ``w`` has them."""
        Ts = self.plan.robot.fk(w.q[None], w.opening)[0, self._links]
        for m, T in zip(self._link_mocap, Ts, strict=True):
            self.data.mocap_pos[m], self.data.mocap_quat[m] = pose_array(T)
        for name, T in w.parts.items():
            pos, quat = pose_array(T)
            self.data.mocap_pos[self._mocap[name]], self.data.mocap_quat[self._mocap[name]] = pos, quat
        self.mj.mj_forward(self.model, self.data)

    def render(self, w: Waypoint) -> np.ndarray:
        """``(height, width, 3) uint8`` image of waypoint ``w``."""
        self.pose(w)
        self._renderer.update_scene(self.data, camera="front")
        return self._renderer.render().copy()

    def project(self, point: Array) -> tuple[float, float]:
        """Pixel (column, row) where the world ``point`` [m] appears."""
        cam = self.model.camera("front").id
        pos, R = self.data.cam_xpos[cam], self.data.cam_xmat[cam].reshape(3, 3)
        p = R.T @ (np.asarray(point, dtype=float) - pos)  # camera frame: looks along -z
        f = 0.5 * self.height / np.tan(np.radians(self.model.cam_fovy[cam]) / 2)
        return self.width / 2 + f * p[0] / -p[2], self.height / 2 - f * p[1] / -p[2]


def key_waypoints(plan: Plan) -> list[Waypoint]:
    """Each step's assembly pose (the end of its insertion) and the finished product."""
    every = list(waypoints(plan))
    last_of = {}
    for w in every:
        last_of[w.segment] = w
    keys = [last_of[i] for i, s in enumerate(plan.segments) if s.kind.seats]
    return [*keys, every[-1]] if every else []


def contact_sheet(images: list[np.ndarray], columns: int = 3) -> np.ndarray:
    """Images of one size tiled in rows of ``columns`` (white where a row is short)."""
    h, w, _ = images[0].shape
    columns = min(columns, len(images))
    rows = -(-len(images) // columns)
    sheet = np.full((rows * h, columns * w, 3), 255, dtype=np.uint8)
    for k, image in enumerate(images):
        r, c = divmod(k, columns)
        sheet[r * h : (r + 1) * h, c * w : (c + 1) * w] = image
    return sheet


def frames_at(plan: Plan, fps: float, speed: float) -> list[Waypoint]:
    """The waypoints shown by a video at ``fps`` frames per second, ``speed`` times real time
    (the last waypoint at or before each frame's time, and the final one)."""
    every = list(waypoints(plan))
    t = np.array([w.t for w in every])
    times = np.arange(0.0, t[-1], speed / fps)
    idx = np.clip(np.searchsorted(t, times, side="right") - 1, 0, len(every) - 1)
    return [every[i] for i in idx] + [every[-1]]


def render_replay(
    plan: Plan,
    frames: list[tuple[float, dict[str, Array]]],
    out: str | Path,
    *,
    fps: float = 15.0,
    width: int = 640,
    height: int = 480,
) -> int:
    """Write ``out`` (GIF or MP4, ``fps`` frames per second): the robot where the plan has it and
    the parts where a simulation put them, ``frames`` being ``(t, part -> T_world_part)``.
    Returns the number of images."""
    import imageio.v2 as imageio

    every = list(waypoints(plan))
    t = np.array([w.t for w in every])
    scene = Scene(plan, width, height)
    images: list[Any] = []
    for time, parts in frames:
        w = every[int(np.clip(np.searchsorted(t, time, side="right") - 1, 0, len(every) - 1))]
        images.append(scene.render(w._replace(parts=parts)))
    if Path(out).suffix == ".gif":
        imageio.mimwrite(out, images, duration=1000.0 / fps, loop=0)
    else:
        imageio.mimwrite(out, images, fps=fps, macro_block_size=1)
    return len(images)


def render_file(
    plan: Plan,
    out: str | Path,
    *,
    width: int = 640,
    height: int = 480,
    fps: float = 15.0,
    speed: float = 4.0,
) -> int:
    """Write ``out``: a PNG contact sheet of the key poses, or a GIF/MP4 of the whole plan at
    ``speed`` times real time. Returns the number of images rendered."""
    import imageio.v2 as imageio

    out = Path(out)
    if not plan.segments:
        raise DualasmError(f"{plan.task.name}: the plan has no motion to render ({plan.reason})")
    scene = Scene(plan, width, height)
    if out.suffix == ".png":
        images = [scene.render(w) for w in key_waypoints(plan)]
        imageio.imwrite(out, contact_sheet(images))
        return len(images)
    frames: list[Any] = [scene.render(w) for w in frames_at(plan, fps, speed)]
    if out.suffix == ".gif":
        imageio.mimwrite(out, frames, duration=1000.0 / fps, loop=0)
    else:
        imageio.mimwrite(out, frames, fps=fps, macro_block_size=1)
    return len(frames)
