"""Property tests over bad input, bounded in examples and time: whatever a file or a flag holds,
the loaders either load it or raise DualasmError (never another exception), and a bundle with a
waypoint moved never passes the check."""

import argparse
import copy
import dataclasses
import json
import shutil
import tomllib
from importlib import resources

import pytest
import tomli_w
from conftest import MINIMAL_TASK  # tests/ is on sys.path (pytest puts conftest.py's folder there)
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from dualasm.cli._flags import add_config_flags, config_from_args
from dualasm.errors import DualasmError
from dualasm.plan import check_plan, read_bundle
from dualasm.planner import PlanConfig
from dualasm.robot import Robot
from dualasm.task import load_task

FUZZ = settings(
    max_examples=40,
    deadline=None,
    suppress_health_check=[HealthCheck.function_scoped_fixture],
    derandomize=True,
)

#: Values a hostile file may hold in place of any other.
values = st.one_of(
    st.floats(allow_nan=True, allow_infinity=True),
    st.integers(min_value=-(10**20), max_value=10**20),
    st.booleans(),
    st.text(max_size=8),
    st.lists(st.floats(allow_nan=True, allow_infinity=True, width=32), max_size=4),
    st.dictionaries(st.text(max_size=4), st.integers(), max_size=2),
)


def _paths(data, prefix=()):
    """Every key path of nested tables and arrays."""
    items = data.items() if isinstance(data, dict) else enumerate(data) if isinstance(data, list) else ()
    for k, v in items:
        yield (*prefix, k)
        yield from _paths(v, (*prefix, k))


def _replaced(data, path, value):
    out = copy.deepcopy(data)
    node = out
    for k in path[:-1]:
        node = node[k]
    node[path[-1]] = value
    return out


def _toml(data) -> str | None:
    try:
        return tomli_w.dumps(data)
    except (TypeError, ValueError):  # not every value is TOML (None, a list of mixed tables)
        return None


TASK = tomllib.loads(MINIMAL_TASK)
TASK_PATHS = list(_paths(TASK))


@FUZZ
@given(st.sampled_from(TASK_PATHS), values)
def test_a_task_file_loads_or_names_its_error(tmp_path, path, value):
    text = _toml(_replaced(TASK, path, value))
    if text is None:
        return
    (tmp_path / "task.toml").write_text(text)
    try:
        load_task(tmp_path / "task.toml")
    except DualasmError as exc:
        assert str(tmp_path / "task.toml") in str(exc)


ROBOT = tomllib.loads((resources.files("dualasm.robot") / "data" / "nextage.toml").read_text())
ROBOT_PATHS = [p for p in _paths(ROBOT) if p[0] != "urdf"]


@FUZZ
@given(st.sampled_from(ROBOT_PATHS), values)
def test_a_robot_config_loads_or_names_its_error(tmp_path, path, value):
    data = _replaced(ROBOT, path, value)
    data["urdf"] = str(resources.files("dualasm.robot") / "data" / "nextage.urdf")
    text = _toml(data)
    if text is None:
        return
    (tmp_path / "robot.toml").write_text(text)
    try:
        Robot.load(tmp_path / "robot.toml")
    except DualasmError as exc:
        assert "robot.toml" in str(exc)


def _plan_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(exit_on_error=False)
    add_config_flags(parser, PlanConfig)
    return parser


FLAGS = [a.option_strings[0] for a in _plan_parser()._actions if a.option_strings and a.nargs != 0][1:]


@FUZZ
@given(st.sampled_from(FLAGS), st.one_of(st.floats().map(str), st.integers().map(str), st.text(max_size=6)))
def test_a_flag_value_gives_a_config_or_names_the_flag(flag, value):
    parser = _plan_parser()
    try:
        args = parser.parse_args([flag, value])
    except (argparse.ArgumentError, SystemExit):
        return  # argparse's own refusal (a value of the wrong type): exit 2 from the command
    try:
        config = config_from_args(args, PlanConfig)
    except DualasmError as exc:
        assert str(exc).startswith(flag), exc
        return
    assert isinstance(config, PlanConfig)


@pytest.fixture(scope="module")
def peg_bundle(built_bundle):
    return built_bundle("peg")[1]  # read only here: the mutations are written to copies


@pytest.fixture(scope="module")
def peg_json(peg_bundle):
    return json.loads((peg_bundle / "plan.json").read_text())


@FUZZ
@given(data=st.data())
def test_a_mutated_plan_json_reads_or_names_its_error(peg_bundle, peg_json, tmp_path, data):
    paths = [p for p in _paths(peg_json) if not (p[0] == "segments" and len(p) > 3)]  # few waypoint paths
    path = data.draw(st.sampled_from(paths))
    folder = tmp_path / "b"
    if not folder.exists():
        shutil.copytree(peg_bundle, folder)
    try:
        text = json.dumps(_replaced(peg_json, path, data.draw(values)))
    except (TypeError, ValueError):
        return
    (folder / "plan.json").write_text(text)
    try:
        read_bundle(folder)
    except DualasmError as exc:
        assert "plan.json" in str(exc) or str(folder) in str(exc)


@FUZZ
@given(data=st.data())
def test_a_moved_waypoint_never_passes_the_check(peg_bundle, data):
    bundle = read_bundle(peg_bundle)
    long = [i for i, s in enumerate(bundle.segments) if len(s.q) >= 3]
    i = data.draw(st.sampled_from(long))
    seg = bundle.segments[i]
    k = data.draw(st.integers(1, len(seg.q) - 2))
    j = data.draw(st.integers(0, bundle.robot.dof - 1))
    delta = data.draw(st.floats(0.05, 1.0)) * data.draw(st.sampled_from([-1.0, 1.0]))
    q = seg.q.copy()
    q[k, j] += delta
    segments = list(bundle.segments)
    segments[i] = dataclasses.replace(seg, q=q)
    report = check_plan(dataclasses.replace(bundle, segments=tuple(segments)), collisions=False)
    assert not report.ok and "continuity" in {f.check for f in report.findings}
