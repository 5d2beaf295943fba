"""`dualasm bench paper --quick`: the five tables with the paper's figures beside ours, every
plan in the CSV, the plots, and a second run that plans nothing."""

import csv
import re

import matplotlib.image

from dualasm.bench._paper import PaperCells, PaperSizes, step_one_poses
from dualasm.cli import main


def _section(md: str, title: str) -> str:
    start = md.index(title)
    end = md.find("\n## ", start + 1)
    return md[start : end if end > 0 else len(md)]


def test_the_quick_run_writes_every_table_and_a_rerun_plans_nothing(tmp_path, capsys):
    out = tmp_path / "results"
    assert main(["bench", "paper", "--quick", "--out", str(out)]) == 0
    md = (out / "paper.md").read_text(encoding="utf-8")
    for n in range(2, 7):
        assert f"## Table {n}:" in md
    assert "## Where the paper disagrees with itself" in md and "14913" in md

    t2 = _section(md, "## Table 2:")
    row = next(line for line in t2.splitlines() if line.startswith("| First assembly pose and IK"))
    cols = [c.strip() for c in row.strip("|").split("|")]
    assert cols[2] == "34.95 s" and cols[4] == "12.34 s"  # the paper's figures beside ours
    assert re.fullmatch(r"[\d.e-]+ s", cols[1]) and re.fullmatch(r"[\d.e-]+ s", cols[3])
    assert "| Plans solved | 1/1 |  | 1/1 |  |" in t2  # both sets plan at the paper's settings

    t3 = _section(md, "## Table 3:")
    pairs = next(line for line in t3.splitlines() if line.startswith("| Candidate pairs"))
    by_order = [c.strip() for c in pairs.strip("|").split("|")][1:5]
    assert by_order[0].startswith("1·") and by_order[2].startswith("1·")  # order 1: one holding grasp
    assert "Feasible only at trial 3" in t3

    t4 = _section(md, "## Table 4:")  # two densities x two position counts per set, more grasps per column
    labels = re.findall(r"(\d+) approaches: (\d+) · (\d+)", t4)
    assert (
        len(labels) == 4 and int(labels[1][1]) > int(labels[0][1]) and int(labels[3][2]) > int(labels[2][2])
    )
    assert len(re.findall(r"^\| [345] \|", t4, flags=re.M)) == 2 * 2 + 3  # ours, then the paper's 3 rows

    t5 = _section(md, "## Table 5:")
    n, kept = step_one_poses("rings", "tetrahedron", 6, 1)
    assert re.search(
        rf"^\| tetrahedron \| 24 \| {n} \| {len(kept)} \| [\d.]+ s \| [\d.]+% \|", t5, flags=re.M
    )

    cells = PaperCells.build(PaperSizes.of(1, quick=True))
    unique = {c.key for c in cells.all()}
    with (out / "paper.csv").open(encoding="utf-8") as f:
        rows = list(csv.DictReader(f))
    assert len(rows) == len(unique)
    assert {r["task"] for r in rows} == {"rings", "blocks"}
    assert all(float(r["wall_s"]) > 0 for r in rows if r["status"] == "solved")
    for name in ("paper-grasps.png", "paper-orientations.png"):
        image = matplotlib.image.imread(out / name)
        assert image.shape[0] > 200 and image.shape[1] > 300
        assert f"({name})" in md

    capsys.readouterr()
    assert main(["bench", "paper", "--quick", "--out", str(out)]) == 0
    said = capsys.readouterr().out
    assert re.search(r"0 to run", said) and "already in" in said
