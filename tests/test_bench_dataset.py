"""`dualasm bench dataset`: a folder of assemblies (here one, a pin through a plate, made in the
test) through init, plan, check and verify, each a process of its own, as a table."""

from pathlib import Path

from cad import pin_through_plate, write_meshes  # tests/ is on sys.path (conftest.py's folder)

from dualasm.cli import main


def _pin_through_plate(folder: Path) -> None:
    write_meshes(folder, pin_through_plate(), scale=1.0)  # in metres (the unit is guessed)


def _rows(table: str) -> dict[str, list[str]]:
    rows = [
        line for line in table.splitlines() if line.startswith("| ") and not line.startswith("| assembly")
    ]
    return {cells[0]: cells for cells in ([c.strip() for c in r.strip("|").split("|")] for r in rows)}


def test_a_folder_of_assemblies_becomes_a_table(tmp_path: Path, capsys):
    _pin_through_plate(tmp_path / "data" / "pin")
    (tmp_path / "data" / "notes").mkdir()  # no meshes: not an assembly
    out = tmp_path / "dataset.md"
    assert main(["bench", "dataset", "--folder", str(tmp_path / "data"), "--out", str(out)]) == 0
    table = out.read_text()
    cells = _rows(table)["pin"]
    assert cells[1] == "2" and cells[5:9] == ["yes", "ok", "1 / 1 / 1", "-"], cells
    assert float(cells[2]) > 0 and float(cells[4]) > 50  # init seconds, peak MiB of a real process
    assert "notes" not in table


def test_assemblies_run_at_once_in_workers_give_the_same_rows_in_order(tmp_path: Path):
    _pin_through_plate(tmp_path / "data" / "b")
    _pin_through_plate(tmp_path / "data" / "a")  # the same product twice: its pieces are cached once
    out = tmp_path / "dataset.md"
    args = ["bench", "dataset", "--folder", str(tmp_path / "data"), "--out", str(out), "--workers", "2"]
    assert main(args) == 0
    rows = _rows(out.read_text())
    assert list(rows) == ["a", "b"]  # the assemblies' order, whichever ended first
    for cells in rows.values():
        assert cells[1] == "2" and cells[5:9] == ["yes", "ok", "1 / 1 / 1", "-"], cells


def test_no_folder_is_refused(capsys):
    assert main(["bench", "dataset"]) == 2
    assert "--folder: not given" in capsys.readouterr().err


def test_cold_runs_give_each_assembly_an_empty_cache_and_leave_the_users_alone(tmp_path: Path, monkeypatch):
    from dualasm.bench import DatasetBench, bench_dataset

    users = tmp_path / "users-cache"
    monkeypatch.setenv("DUALASM_CACHE", str(users))
    _pin_through_plate(tmp_path / "data" / "pin")
    (row,) = bench_dataset(DatasetBench(folder=str(tmp_path / "data"), cold=True), tmp_path / "work")
    assert row.solved and row.check_ok and (row.kept, row.judged, row.placed) == (1, 1, 1), row
    made = {p.name.split("-")[0] for p in (tmp_path / "work" / "pin" / "cache").iterdir()}
    assert {"pieces", "blocking"} <= made  # decomposed and swept there, as on a first run
    assert not users.exists()
