"""The plan exported for a robot reads back as it was planned: every waypoint of every segment
within 1e-9, the joint names and the times, with the reader of the same library (rosbags)."""

import csv

import numpy as np
import pytest

from dualasm.cli import main
from dualasm.export import TOPICS, trajectories
from dualasm.plan import read_bundle


@pytest.fixture(scope="module")
def rings_folder(built_bundle):
    return built_bundle("rings")[1]


@pytest.fixture(scope="module")
def rings_bundle(rings_folder):
    return read_bundle(rings_folder)


def _read_bag(path):
    from rosbags.rosbag2 import Reader
    from rosbags.typesys import Stores, get_typestore

    types = get_typestore(Stores.ROS2_HUMBLE)
    out = {topic: [] for topic in TOPICS}
    with Reader(path) as reader:
        assert {c.topic: c.msgtype for c in reader.connections} == TOPICS
        for conn, stamp, raw in reader.messages():
            out[conn.topic].append((stamp, types.deserialize_cdr(raw, conn.msgtype)))
    return out


@pytest.mark.parametrize("fmt", ["ros2-bag", "mcap"])
def test_a_bag_round_trips_every_waypoint(rings_folder, rings_bundle, tmp_path, fmt, capsys):
    out = tmp_path / "plan_bag"
    assert main(["export", str(rings_folder), "--format", fmt, "--out", str(out)]) == 0
    assert "messages" in capsys.readouterr().out
    read = _read_bag(out)
    segments = rings_bundle.segments
    assert len(read["/dualasm/trajectory"]) == len(read["/dualasm/gripper"]) == len(segments)
    for (stamp, msg), seg in zip(read["/dualasm/trajectory"], segments, strict=True):
        assert msg.joint_names == list(rings_bundle.robot.joint_names) and msg.header.frame_id == seg.name
        assert abs(stamp * 1e-9 - seg.t[0]) < 1e-9
        q = np.array([p.positions for p in msg.points])
        t = np.array([p.time_from_start.sec + p.time_from_start.nanosec * 1e-9 for p in msg.points])
        assert q.shape == seg.q.shape and np.abs(q - seg.q).max() <= 1e-9
        assert np.abs(t + seg.t[0] - seg.t).max() <= 1e-9
        v = np.array([p.velocities for p in msg.points])
        assert np.array_equal(v, trajectories(rings_bundle)[segments.index(seg)].velocities)
    _assert_at_rest_where_motions_start_and_stop(rings_bundle)
    for (_, msg), seg in zip(read["/dualasm/gripper"], segments, strict=True):
        assert msg.name == ["left_gripper", "right_gripper"]
        assert np.allclose(msg.position, [seg.opening.get("left", 0.085), seg.opening.get("right", 0.085)])
    # a second export to the same path is refused: nothing is overwritten
    assert main(["export", str(rings_folder), "--format", fmt, "--out", str(out)]) == 2


def _assert_at_rest_where_motions_start_and_stop(plan):
    """Each arm's velocity is zero at a segment's end unless it moves on, in the same kind of
    motion, in the segment next to it (the segment was cut where the other arm's began)."""
    segments, robot = plan.segments, plan.robot
    doing = lambda s, arm: s.kind if s.arm == arm else s.also  # noqa: E731
    cut = 0
    for i, (seg, traj) in enumerate(zip(segments, trajectories(plan), strict=True)):
        for arm in ("left", "right"):
            v = traj.velocities[:, robot.arm_columns[arm]]
            for end, j in ((0, i - 1), (-1, i + 1)):
                goes_on = (
                    0 <= j < len(segments) and doing(seg, arm) and doing(segments[j], arm) == doing(seg, arm)
                )
                assert goes_on or np.all(v[end] == 0), (seg.name, arm, end)
                cut += bool(goes_on and np.any(v[end] != 0))
    assert cut > 0  # both arms moved at once somewhere, across a cut


def test_velocities_follow_the_waypoints(rings_bundle):
    seg = max(trajectories(rings_bundle), key=lambda s: len(s.positions))
    t, q, v = seg.time_from_start, seg.positions, seg.velocities
    # integrated over the segment, the velocities give back the distance each joint travels
    travel = q[-1] - q[0]
    assert np.abs(travel).max() > 0.1
    assert np.allclose(np.trapezoid(v, t, axis=0), travel, atol=0.05 * np.abs(travel).max())
    assert np.all(np.abs(v) <= rings_bundle.robot.velocity + 1e-6)  # within the joints' speed limits


def test_csv_has_one_row_per_waypoint(rings_folder, rings_bundle, tmp_path, capsys):
    out = tmp_path / "plan.csv"
    assert main(["export", str(rings_folder), "--format", "csv", "--out", str(out)]) == 0
    with out.open() as f:
        rows = list(csv.reader(f))
    joints = list(rings_bundle.robot.joint_names)
    assert rows[0] == ["t", "step", "segment", "kind", *joints, "left_gripper", "right_gripper"]
    q = np.vstack([s.q for s in rings_bundle.segments])
    t = np.concatenate([s.t for s in rings_bundle.segments])
    assert len(rows) - 1 == len(q)
    data = np.array([[float(x) for x in r[4 : 4 + len(joints)]] for r in rows[1:]])
    assert (
        np.abs(data - q).max() <= 1e-9 and np.abs(np.array([float(r[0]) for r in rows[1:]]) - t).max() <= 1e-9
    )
    assert rows[1][2] == rings_bundle.segments[0].name
