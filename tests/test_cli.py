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
