"""The browser viewer (a leaf, viser): the plan's robot (its URDF through yourdfpy, the jaws
as the plan opens them), the table and the parts in their own colours, a timeline to scrub and
play, the step and segment on show, each loose part's removal direction against gravity with its
margin to the threshold, and on request a part's grasp candidates and the assembly poses that
pass the gravity filter. Given a task instead of a plan: the parts at their start poses and,
beside them, the product assembled."""

from __future__ import annotations

import threading
import time
from dataclasses import dataclass
from functools import cached_property
from typing import Any

import numpy as np

from ..extras import require
from ..geometry import make_pose
from ..plan import Plan
from ..robot import Robot, robot_urdf_with_meshes
from ..task import Task
from ._poses import Seated, Waypoint, pose_array, waypoints
from ._render import PALETTE, ROBOT_RGBA, camera

#: A removal direction drawn red when its margin to the threshold is under this [deg].
NEAR_DEG = 10.0
#: Arrow length of a removal direction [m].
ARROW_M = 0.08
#: Updates of the page per second while playing.
PLAY_HZ = 30.0
#: The robot's colour (its URDF's own colours are mostly white, like the page).
ROBOT_RGB = ROBOT_RGBA[:3]
#: Chromium's flags to show the page headless on a machine with no GPU, no display and a closed
#: network (software WebGL; no background connections).
HEADLESS_CHROMIUM = (
    "--no-sandbox",
    "--use-gl=swiftshader",
    "--enable-unsafe-swiftshader",
    "--disable-background-networking",
    "--disable-component-update",
    "--disable-sync",
)
#: Where the page's camera starts, world frame [m] (it looks at the render's target; both move
#: with the table, see ``camera``).
EYE = np.array([1.2, -0.62, 0.5])


def _viser() -> Any:
    return require("viser", "the viewer")


def margin_colour(seated: Seated) -> tuple[int, int, int]:
    """Green far from the threshold, amber within :data:`NEAR_DEG` twice over, red within it."""
    margin = seated.angle_deg - seated.threshold_deg
    if margin < NEAR_DEG:
        return (220, 30, 30)
    return (240, 170, 20) if margin < 2 * NEAR_DEG else (30, 170, 60)


@dataclass
class Source:
    """What the page shows: a plan's waypoints, or a task's parts (``plan`` None)."""

    task: Task
    robot: Robot
    frames: list[Waypoint]
    plan: Plan | None = None

    @classmethod
    def of_plan(cls, plan: Plan) -> Source:
        frames = list(waypoints(plan))
        if not frames:  # a plan that failed before any motion: the robot at home, parts at rest
            frames = [_resting(plan.task, plan.robot, float(plan.table_height))]
        return cls(plan.task, plan.robot, frames, plan)

    @classmethod
    def of_task(cls, task: Task, robot: Robot) -> Source:
        return cls(task, robot, [_resting(task, robot, robot.config.table.height)])

    @property
    def duration(self) -> float:
        return self.frames[-1].t

    @cached_property
    def times(self) -> np.ndarray:
        """``(m,)`` the waypoints' times [s]."""
        return np.array([w.t for w in self.frames])

    def at(self, t: float) -> Waypoint:
        """The last waypoint at or before ``t`` [s]."""
        return self.frames[max(int(np.searchsorted(self.times, t, side="right")) - 1, 0)]

    def label(self, w: Waypoint) -> str:
        """What the robot is doing at ``w``, in Markdown."""
        if self.plan is None or not self.plan.segments:
            return "**at rest** (no motion)"
        seg = self.plan.segments[w.segment]
        where = f"step {seg.step}" if seg.step else "regrasp"
        constrained = " · gravity-constrained" if seg.gravity else ""
        return f"**{where}** · segment {w.segment + 1}/{len(self.plan.segments)} `{seg.name}`{constrained}"


def _resting(task: Task, robot: Robot, table_height: float) -> Waypoint:
    parts = {p.name: task.T_world_start(p.name, table_height) for p in task.parts}
    return Waypoint(0.0, 0, robot.home, {}, parts)


class Viewer:
    """The page of one :class:`Source` on a running viser server."""

    def __init__(self, server: Any, source: Source):
        self.server, self.source = server, source
        self._lock = threading.Lock()
        self._grasps: Any = None
        self.updates = 0
        """Scene updates sent so far (one per :meth:`show`)."""
        self._robot = self._add_robot()
        self._parts = self._add_parts()
        self._add_table()
        self._add_gui()
        eye, target = camera(source.robot.config.table, EYE)
        server.initial_camera.position = tuple(eye)
        server.initial_camera.look_at = tuple(target)
        self.show(0.0)

    # scene
    def _add_robot(self) -> Any:
        from viser.extras import ViserUrdf

        robot = self.source.robot
        self.server.scene.add_frame("/robot", show_axes=False)
        urdf = ViserUrdf(
            self.server,
            robot_urdf_with_meshes(robot.config),
            root_node_name="/robot",
            mesh_color_override=ROBOT_RGB,
        )
        names = list(robot.tree.joints)
        self._urdf_order = np.array([names.index(j) for j in urdf.get_actuated_joint_names()])
        return urdf

    def _add_parts(self) -> dict[str, Any]:
        handles = {}
        for i, p in enumerate(self.source.task.parts):
            rgba = PALETTE[i % len(PALETTE)]
            handles[p.name] = self.server.scene.add_mesh_simple(
                f"/parts/{p.name}",
                p.part.mesh.vertices,
                p.part.mesh.faces,
                color=tuple(int(255 * c) for c in rgba[:3]),
            )
        if self.source.plan is None:  # a task: the product assembled, beside the robot's reach
            from ..space import SpaceConfig

            T_world_asm = make_pose(np.eye(3), np.asarray(SpaceConfig().center))
            for i, p in enumerate(self.source.task.parts):
                pos, wxyz = pose_array(T_world_asm @ self.source.task.T_asm_part(p.name))
                self.server.scene.add_mesh_simple(
                    f"/assembled/{p.name}",
                    p.part.mesh.vertices,
                    p.part.mesh.faces,
                    color=tuple(int(255 * c) for c in PALETTE[i % len(PALETTE)][:3]),
                    opacity=0.6,
                    position=pos,
                    wxyz=wxyz,
                )
        return handles

    def _add_table(self) -> None:
        table = self.source.robot.config.table
        self.server.scene.add_box(
            "/table",
            dimensions=(table.size[0], table.size[1], table.thickness),
            color=(140, 128, 115),
            position=(table.center[0], table.center[1], table.height - table.thickness / 2),
        )

    # controls
    def _add_gui(self) -> None:
        gui, src = self.server.gui, self.source
        task = src.task
        plan = src.plan
        if plan is None:
            head = f"### {task.name}\n{task.description}\n\nthe task: parts at rest, and assembled"
        else:
            head = f"### {task.name} · seed {plan.seed} · **{plan.status}**"
            reason = plan.reason
            head += f"\n\n{reason}\n\n(the timeline ends at the last state reached)" if reason else ""
        self.header = gui.add_markdown(head)
        with gui.add_folder("Timeline"):
            self.time = gui.add_slider(
                "time [s]",
                min=0.0,
                max=max(np.ceil(src.duration * 100) / 100, 0.01),
                step=0.01,
                initial_value=0.0,
            )
            self.playing = gui.add_checkbox("play", initial_value=False)
            self.speed = gui.add_number("speed [×]", initial_value=1.0, min=0.1, max=20.0, step=0.1)
            self.where = gui.add_markdown("")
        with gui.add_folder("Gravity"):
            self.gravity = gui.add_markdown("")
        with gui.add_folder("Show"):
            self.show_robot = gui.add_checkbox("robot", initial_value=True)
            self.show_parts = gui.add_checkbox("parts", initial_value=True)
            self.grasp_part = gui.add_dropdown("grasps of", [p.name for p in task.parts])
            self.show_grasps = gui.add_checkbox("grasp candidates", initial_value=False)
            self.show_poses = gui.add_checkbox("assembly poses (gravity filter)", initial_value=False)
            self.shown = gui.add_markdown("")
        self.time.on_update(lambda _: self.show(self.time.value))
        self.show_robot.on_update(lambda _: self._set_robot_visible(self.show_robot.value))
        self.show_parts.on_update(lambda _: self._set_parts_visible(self.show_parts.value))
        self.show_grasps.on_update(lambda _: self._draw_grasps())
        self.grasp_part.on_update(lambda _: self._draw_grasps())
        self.show_poses.on_update(lambda _: self._draw_poses())

    def _set_robot_visible(self, visible: bool) -> None:
        self._robot.show_visual = visible

    def _set_parts_visible(self, visible: bool) -> None:
        for h in self._parts.values():
            h.visible = visible

    # state
    def show(self, t: float) -> None:
        """Pose the scene at time ``t`` [s] of the plan."""
        with self._lock:
            w = self.source.at(t)
            full = self.source.robot.full_q(w.q[None], w.opening)[0]
            self._robot.update_cfg(full[self._urdf_order])
            for name, T in w.parts.items():
                pos, wxyz = pose_array(T)
                self._parts[name].position, self._parts[name].wxyz = pos, wxyz
            self.where.content = f"{self.source.label(w)}\n\nt = {w.t:.2f} s of {self.source.duration:.2f} s"
            self._draw_gravity(w)
            self.current = w
            self.updates += 1

    def _draw_gravity(self, w: Waypoint) -> None:
        scene = self.server.scene
        if not w.loose:
            scene.remove_by_name("/gravity")
            self.gravity.content = "no part is seated on a carried sub-assembly here"
            return
        starts = np.array([w.parts[s.part][:3, 3] for s in w.loose])
        ends = starts + ARROW_M * np.array([s.removal_world for s in w.loose])
        colours = np.array([margin_colour(s) for s in w.loose], dtype=np.uint8)
        scene.add_arrows(
            "/gravity",
            np.stack([starts, ends], axis=1),
            colours,
            shaft_radius=0.002,
            head_radius=0.005,
            head_length=0.012,
        )
        rows = [
            f"| {s.part} | {s.angle_deg:.1f}° | {s.threshold_deg:.1f}° | {margin:+.1f}° |"
            for s, margin in ((s, s.angle_deg - s.threshold_deg) for s in w.loose)
        ]
        self.gravity.content = "\n".join(
            [
                "removal direction to gravity (arrows)",
                "",
                "| part | angle | threshold | margin |",
                "|---|---|---|---|",
                *rows,
            ]
        )

    def _ga(self) -> Any:
        if self._grasps is None:
            from ..space import GASpace

            src = self.source
            self._grasps = GASpace.build(src.task, src.robot.arm("left").gripper)
        return self._grasps

    def _draw_grasps(self) -> None:
        scene = self.server.scene
        for p in self.source.task.parts:
            scene.remove_by_name(f"/parts/{p.name}/grasps")
        if not self.show_grasps.value:
            return
        name = self.grasp_part.value
        self.shown.content = f"synthesising the grasps of {name} …"
        g = self._ga().grasps[name]
        self.shown.content = f"{len(g)} grasp candidates of {name} (TCP frames, x: approach)"
        if not len(g):
            return
        positions, wxyzs = pose_array(g.T_part_tcp)  # children of the part: they move with it
        scene.add_batched_axes(
            f"/parts/{name}/grasps",
            batched_wxyzs=wxyzs,
            batched_positions=positions,
            axes_length=0.02,
            axes_radius=0.0015,
        )

    def _draw_poses(self) -> None:
        scene = self.server.scene
        scene.remove_by_name("/poses")
        if not self.show_poses.value:
            return
        src = self.source
        seg_step = src.plan.segments[self.current.segment].step if src.plan and src.plan.segments else 0
        step = max(seg_step, 1)
        space = self._ga().assembly
        idx = space.for_step(src.task, step)
        self.shown.content = (
            f"{len(idx)} of {len(space)} assembly poses keep the parts of step {step} seated "
            "(frames of the assembly)"
        )
        positions, wxyzs = pose_array(space.T_world_asm[idx].reshape(-1, 4, 4))
        scene.add_batched_axes(
            "/poses",
            batched_wxyzs=wxyzs.reshape(-1, 4),
            batched_positions=positions.reshape(-1, 3),
            axes_length=0.025,
            axes_radius=0.0015,
        )

    def play(self, stop: threading.Event) -> None:
        """Advance the timeline while ``play`` is ticked, ``speed`` times real time, until ``stop``."""
        last = time.perf_counter()
        while not stop.wait(1.0 / PLAY_HZ):
            now = time.perf_counter()
            if self.playing.value:
                t = self.time.value + (now - last) * float(self.speed.value)
                if t >= self.source.duration:
                    t, self.playing.value = self.source.duration, False
                self.time.value = t  # its callback poses the scene
            last = now


def serve(source: Source, host: str = "127.0.0.1", port: int = 8080) -> tuple[Any, Viewer]:
    """Start a viser server on ``host``:``port`` showing ``source``; returns it and the page."""
    viser = _viser()
    server = viser.ViserServer(host=host, port=port, verbose=False)
    server.scene.set_up_direction("+z")
    return server, Viewer(server, source)
