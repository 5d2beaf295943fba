"""The plan as a ROS 2 bag, written with rosbags (pure Python, no ROS installation): per segment
one ``trajectory_msgs/msg/JointTrajectory`` on ``/dualasm/trajectory`` and the jaw openings as a
``sensor_msgs/msg/JointState`` on ``/dualasm/gripper``, both stamped at the segment's start."""

from __future__ import annotations

from pathlib import Path
from typing import Any, Literal

import numpy as np

from ..errors import DualasmError
from ..extras import require
from ..plan import Plan
from ..robot import ARMS
from ._trajectory import trajectories

#: The bag's topics and their message types.
TOPICS = {
    "/dualasm/trajectory": "trajectory_msgs/msg/JointTrajectory",
    "/dualasm/gripper": "sensor_msgs/msg/JointState",
}


def _stamp(types, seconds: float, kind: str):
    ns = round(seconds * 1e9)
    return types[kind](sec=ns // 1_000_000_000, nanosec=ns % 1_000_000_000)


def write_ros2_bag(plan: Plan, path: str | Path, storage: Literal["sqlite3", "mcap"] = "sqlite3") -> int:
    """Write the bag folder ``path`` (it must not exist yet); returns the number of messages.
    Message times are seconds from the start of the plan (as nanoseconds from zero); the
    trajectory's points carry ``time_from_start`` from the segment's start."""
    require("rosbags", "dualasm export")
    from rosbags.rosbag2 import StoragePlugin, Writer
    from rosbags.typesys import Stores, get_typestore

    path = Path(path)
    if path.exists():
        raise DualasmError(f"--out {path}: exists already; expected a new path for the bag folder")
    types = get_typestore(Stores.ROS2_HUMBLE)
    T = types.types
    joints = list(plan.robot.joint_names)
    plugin = StoragePlugin.MCAP if storage == "mcap" else StoragePlugin.SQLITE3
    count = 0
    with Writer(path, version=9, storage_plugin=plugin) as writer:
        conns = {topic: writer.add_connection(topic, kind, typestore=types) for topic, kind in TOPICS.items()}
        for seg in trajectories(plan):
            header = T["std_msgs/msg/Header"](
                stamp=_stamp(T, seg.start, "builtin_interfaces/msg/Time"), frame_id=seg.name
            )
            points: list[Any] = [
                T["trajectory_msgs/msg/JointTrajectoryPoint"](
                    positions=np.asarray(q, dtype=np.float64),
                    velocities=np.asarray(v, dtype=np.float64),
                    accelerations=np.zeros(0),
                    effort=np.zeros(0),
                    time_from_start=_stamp(T, float(dt), "builtin_interfaces/msg/Duration"),
                )
                for dt, q, v in zip(seg.time_from_start, seg.positions, seg.velocities, strict=True)
            ]
            trajectory = T["trajectory_msgs/msg/JointTrajectory"](
                header=header, joint_names=joints, points=points
            )
            gripper = T["sensor_msgs/msg/JointState"](
                header=header,
                name=[f"{side}_gripper" for side in ARMS],
                position=np.array([seg.gripper[side] for side in ARMS]),
                velocity=np.zeros(0),
                effort=np.zeros(0),
            )
            ns = round(seg.start * 1e9)
            for topic, msg in (("/dualasm/trajectory", trajectory), ("/dualasm/gripper", gripper)):
                writer.write(conns[topic], ns, types.serialize_cdr(msg, TOPICS[topic]))
                count += 1
    return count
