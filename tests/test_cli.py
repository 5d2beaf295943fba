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
