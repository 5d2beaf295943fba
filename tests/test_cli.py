from pathlib import Path

import numpy as np
import pytest

from dualasm.cli import main


def test_show_a_builtin_task(capsys):
    assert main(["show", "rings"]) == 0
    out = capsys.readouterr().out
    assert "ring1" in out and "task file is valid" in out


def test_tasks_lists_every_builtin(capsys):
    assert main(["tasks"]) == 0
    out = capsys.readouterr().out
    for name in ("rings", "blocks", "peg", "bearing", "wheel"):
        assert name in out


def test_bad_input_exits_2_with_one_line_no_traceback(capsys, write_task):
    path = write_task(("removal =", "remvoal ="))
    assert main(["show", str(path)]) == 2
    err = capsys.readouterr().err
    assert err.startswith("dualasm: error: ") and str(path) in err
    assert "Traceback" not in err and err.count("\n") == 1


def test_grasps_writes_the_grasps_of_a_part(capsys, tmp_path, monkeypatch):
    import numpy as np

    monkeypatch.setenv("DUALASM_CACHE", str(tmp_path / "cache"))
    out = tmp_path / "ring1.npz"
    assert main(["grasps", "rings", "--part", "ring1", "--out", str(out)]) == 0
    data = np.load(out)
    assert data["ring1/T_part_tcp"].shape[1:] == (4, 4) and len(data["ring1/width"]) > 0
    assert "ring1" in capsys.readouterr().out
    assert main(["grasps", "rings", "--part", "rng1"]) == 2
    assert "did you mean 'ring1'" in capsys.readouterr().err


def test_every_plan_knob_is_a_flag_with_its_default_and_unit(capsys):
    import dataclasses

    from dualasm.planner import PlanConfig

    with pytest.raises(SystemExit):
        main(["plan", "--help"])
    text = " ".join(capsys.readouterr().out.split())
    for flag in ("--rrt-max-iterations", "--screen-ik-restarts", "--pick-ik-restarts", "--max-backtracks"):
        assert flag in text
    assert "--insert-margin M" in text and "(default: 0.003)" in text  # unit from the field's docstring
    assert "--regrasp-yaws-deg DEG" in text and "--no-gravity" in text

    # every field of every nested config has a flag (counted from the dataclasses themselves)
    def leaves(cls):
        for f in dataclasses.fields(cls):
            default = getattr(cls(), f.name)
            yield from leaves(type(default)) if dataclasses.is_dataclass(default) else [f.name]

    assert text.count(" --") >= len(list(leaves(PlanConfig)))


def test_plan_flags_reach_the_config(tmp_path):
    import argparse

    from dualasm.cli._flags import add_config_flags, config_from_args
    from dualasm.planner import PlanConfig

    parser = argparse.ArgumentParser()
    add_config_flags(parser, PlanConfig)
    args = parser.parse_args(
        ["--rrt-step", "0.2", "--pick-ik-restarts", "9", "--along", "0", "1", "--no-gravity"]
    )
    assert config_from_args(parser.parse_args([]), PlanConfig) == PlanConfig()  # no flags: the defaults
    config = config_from_args(args, PlanConfig)
    assert config.sequence.rrt.step == 0.2 and config.select.pick_ik.restarts == 9
    assert config.select.along == (0.0, 1.0) and config.gravity is False
    assert config.select.screen_ik == PlanConfig().select.screen_ik  # the rest at its defaults


def test_a_bad_knob_names_its_flag(capsys, tmp_path):
    for flags, expected in (
        (["--spacing", "-0.01"], "--spacing -0.01: expected a number > 0"),
        (["--time-limit", "nan"], "--time-limit nan: expected a finite number"),
        (["--rrt-goal-bias", "1.5"], "--rrt-goal-bias 1.5: expected a fraction in [0, 1]"),
        (["--orientations", "cubes"], "--orientations cubes: expected one of"),
        (["--spacing", "0"], "--spacing 0.0: expected a number > 0"),
        (["--spacing", "nan"], "--spacing nan: expected a finite number"),
        (["--max-per-facet", "0"], "--max-per-facet 0: expected a number > 0"),
        (["--approaches", "0"], "--approaches 0: expected a number > 0"),
        (["--max-com-distance", "-1"], "--max-com-distance -1.0: expected a number > 0"),
    ):
        assert main(["plan", "rings", "--out", str(tmp_path / "p"), *flags]) == 2
        err = capsys.readouterr().err
        assert expected in err and err.count("\n") == 1, err
    assert not (tmp_path / "p").exists()  # refused before any planning


def test_outputs_and_sizes_are_checked_before_any_work(tmp_path, capsys):
    assert main(["grasps", "rings", "--out", str(tmp_path / "missing" / "g.npz")]) == 2
    assert "does not exist" in capsys.readouterr().err
    assert main(["plan", "peg", "--out", str(tmp_path / "p"), "--positions", "2000000"]) == 2
    err = capsys.readouterr().err
    assert "1,008,000,000 poses" in err and "GiB" in err and err.count("\n") == 1
    assert main(["bench", "fk", "--configs", "-5"]) == 2  # the bench's config refuses a count below 1
    assert "--configs -5: expected a whole number >= 1" in capsys.readouterr().err


def test_the_light_commands_start_without_the_planner():
    """`dualasm --help` and `dualasm tasks` import neither the planner nor any of the heavy
    libraries (a fast start)."""
    import subprocess
    import sys

    probe = (
        "import sys\nfrom dualasm.cli import main\n"
        "for argv in (['tasks'], ['--help']):\n"
        "    try:\n        main(argv)\n    except SystemExit:\n        pass\n"
        "heavy = ('dualasm.planner', 'trimesh', 'numba', 'scipy.spatial', 'mujoco', 'viser', 'ray',\n"
        "         'ompl', 'coal', 'pinocchio', 'networkx', 'coacd')\n"
        "print(sorted(m for m in heavy if m in sys.modules))\n"
    )
    out = subprocess.run([sys.executable, "-c", probe], capture_output=True, text=True, check=True).stdout
    assert out.strip().splitlines()[-1] == "[]"


def test_a_command_still_gets_its_generated_flags(capsys):
    with pytest.raises(SystemExit):
        main(["plan", "--help"])
    out = capsys.readouterr().out
    assert "--edge-margin" in out and "--orientations" in out  # from GraspConfig and SpaceConfig
    with pytest.raises(SystemExit):
        main(["bench", "plan", "--help"])
    assert "--edge-margin" in capsys.readouterr().out


def test_grasp_counts_that_stop_a_plan_are_named():
    from dualasm.cli._tasks import grasp_warnings

    assert grasp_warnings("a", 40, 10, 12, 5) == []
    assert "no grasp: no pair of parallel flat faces" in grasp_warnings("a", 0, 0, 0, 0)[0]
    assert "none of its 8 grasps is clear of the other parts" in grasp_warnings("a", 8, 3, 0, 0)[0]
    assert "regrasp" in grasp_warnings("a", 8, 3, 2, 0)[0]
    assert "start pose" in grasp_warnings("a", 8, 0, 8, 0)[0]


def test_grasps_names_the_parts_without_a_usable_grasp(capsys):
    assert main(["grasps", "fabrica-gamepad", "--antipodal-below", "0"]) == 0  # planar facets only
    out = " ".join(capsys.readouterr().out.split())
    assert "part1: no grasp: no pair of parallel flat faces" in out  # a round button
    assert "part2: none of its" in out and "clear of the other parts in the assembly" in out
    assert main(["grasps", "fabrica-gamepad"]) == 0  # with antipodal grasps on the curved faces
    out = " ".join(capsys.readouterr().out.split())
    assert "part1: no grasp" not in out and "part2: none of its" not in out


def test_the_plan_summary_names_its_regrasps(tmp_path, capsys):
    assert main(["plan", "regrasp", "--out", str(tmp_path / "b")]) == 0
    out = " ".join(capsys.readouterr().out.split())
    assert "regrasps before step 1, through stable placements: bolt (1 placement)" in out


def test_a_flag_given_wins_over_the_task_s_assembly_space():
    from dualasm.cli import build_parser
    from dualasm.cli._common import plan_config
    from dualasm.task import load_task

    task = load_task("regrasp")  # its [space] asks for icosphere2
    words = ["plan", "regrasp", "--out", "x"]
    args = build_parser(words).parse_args(words)
    args.given = set()
    assert plan_config(args, task).space.orientations == "icosphere2"
    words += ["--orientations", "icosphere1"]
    args = build_parser(words).parse_args(words)
    args.given = {"--orientations"}
    assert plan_config(args, task).space.orientations == "icosphere1"


def test_show_names_a_part_with_no_grasp(write_task, capsys):
    path = write_task(
        ('name = "block"\n', 'name = "block"\ngrasps = { antipodal_below = 0, edge_margin = 0.02 }\n')
    )
    assert main(["show", str(path)]) == 0
    out = " ".join(capsys.readouterr().out.split())
    assert "block: no grasp: no pair of parallel flat faces" in out and "plate: no grasp" not in out


def test_bench_peers_writes_its_tables(tmp_path, capsys):
    import csv

    assert main(["bench", "peers", "--quick", "--repeats", "1", "--out", str(tmp_path)]) == 0
    assert "wrote" in capsys.readouterr().out
    md = (tmp_path / "peers.md").read_text()
    assert md.startswith("# dualasm against its peers") and "machine: " in md and "mujoco" in md
    rows = [line for line in md.splitlines() if line.startswith("| ") and not line.startswith("| stage")]
    stages = [r.split(" | ")[0].lstrip("| ") for r in rows]
    assert stages[:3] == ["FK, every link's pose", "IK, left arm", "collision, robot + scene"]
    assert any(s.startswith("RRT-Connect, held part") for s in stages[3:])
    assert all(len(r.split(" | ")) == 9 for r in rows)  # every cell filled, none broken by a "|"
    with (tmp_path / "peers.csv").open() as f:
        records = list(csv.DictReader(f))
    assert len(records) == len(rows) and all(float(r["dualasm"]) > 0 for r in records)
    for r, line in zip(records, rows, strict=True):  # a planner peer may solve no query in its time
        peer = float(r["peer_value"])
        assert peer > 0 or (r["stage"].startswith("RRT") and np.isnan(peer) and "vs 0%" in line)


def test_warnings_come_after_the_output_and_never_before_an_error_line(tmp_path, capsys):
    """A start pose that has to be settled onto the table is reported (a warning), after what the
    command prints; when the command ends in an error, its one line is all there is."""
    from dualasm.task import load_task

    text = load_task("peg").source.read_text().replace("xyz = [0.30, 0.16, 0.0]", "xyz = [0.30, 0.16, 0.02]")
    task = tmp_path / "peg.toml"
    task.write_text(text)
    assert main(["show", str(task)]) == 0
    captured = capsys.readouterr()
    assert "task file is valid" in captured.out and "settled onto the table by" in captured.err
    # the same task, then an error: the bundle may not go into the task's own folder
    assert main(["plan", str(task), "--out", str(tmp_path)]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and err.startswith("dualasm: error:") and "settled" not in err, err


def test_a_bundle_folder_is_not_taken_for_meshes(tmp_path, capsys, monkeypatch):
    """``dualasm plan rings`` where an earlier ``--out rings`` left a bundle: the built-in task
    is meant (the bundle holds meshes that would otherwise be inferred as a product)."""
    from rich.console import Console

    from dualasm.cli._plan import _bundle_not_meshes
    from dualasm.plan._schema import FORMAT

    monkeypatch.chdir(tmp_path)
    for name in ("rings", "mine"):
        (tmp_path / name).mkdir()
        (tmp_path / name / "plan.json").write_text(f'{{"format": "{FORMAT}"}}')
        for mesh in ("base", "ring1"):
            (tmp_path / name / f"{mesh}.ply").write_text("")
    console = Console(record=True, width=200)
    assert _bundle_not_meshes(Path("rings"), console)
    assert "plan bundle, not meshes: planning the built-in task rings" in console.export_text()
    (tmp_path / "meshes").mkdir()
    assert not _bundle_not_meshes(Path("meshes"), console)  # no plan.json: a folder of meshes
    assert main(["plan", "mine", "--out", str(tmp_path / "out")]) == 2
    assert "mine: a plan bundle (plan.json), not a task file or a folder of meshes" in capsys.readouterr().err
