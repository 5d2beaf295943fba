"""``dualasm verify``, ``dualasm probe`` and ``dualasm plan --verify`` from the command line."""

from __future__ import annotations

import json

from dualasm.cli import main


def test_verify_writes_its_report_and_fails_a_plan_without_gravity(tmp_path, capsys):
    kept, lost = tmp_path / "kept", tmp_path / "lost"
    assert main(["plan", "rings", "--out", str(kept), "--verify"]) == 0
    out = capsys.readouterr().out
    assert "physics: passed: 2 of 2 seats kept" in " ".join(out.split())
    assert json.loads((kept / "verify.json").read_text())["verdict"] == "passed"
    assert main(["plan", "rings", "--no-gravity", "--out", str(lost)]) == 0
    capsys.readouterr()
    video = tmp_path / "lost.gif"
    assert main(["verify", str(lost), "--video", str(video), "--fps", "2", "--speed", "20"]) == 1
    out = " ".join(capsys.readouterr().out.split())
    import imageio.v2 as imageio

    from dualasm.plan import read_bundle

    # a frame every 10 s of the plan's motion (--speed 20 at 2 frames/s)
    assert len(imageio.mimread(video)) >= int(read_bundle(lost).duration / 10.0)
    assert "ring2 left its seat" in out and "step2/" in out and "failed: 1 of 2 seats kept" in out
    report = json.loads((lost / "verify.json").read_text())
    assert report["verdict"] == "failed" and report["format"] == "dualasm.verify/1"
    seats = {s["part"]: s for s in report["seats"]}
    assert seats["ring2"]["status"] == "left" and seats["ring2"]["left"]["segment"].startswith("step2/")
    assert report["asap"]["stable"] < report["asap"]["of"]


def test_verify_refuses_what_it_cannot_replay(tmp_path, capsys):
    assert main(["verify", str(tmp_path)]) == 2
    assert "no plan.json here" in capsys.readouterr().err
    assert main(["verify", str(tmp_path), "--video", str(tmp_path / "x.avi")]) == 2
    assert "expected a .mp4 or .gif" in capsys.readouterr().err


def test_probe_writes_thresholds_into_a_task_file_and_refuses_a_builtin(tmp_path, capsys, write_task):
    assert main(["probe", "rings", "--write"]) == 2
    assert "built-in task" in capsys.readouterr().err
    path = write_task()
    assert main(["probe", str(path), "--axes", "1", "--write"]) == 0
    out = " ".join(capsys.readouterr().out.split())
    assert "block" in out and "wrote 1 step thresholds" in out
    text = path.read_text()
    assert "threshold_deg = " in text and "dualasm probe: left its seat at" in text
    assert main(["show", str(path)]) == 0  # still a valid task


def test_verify_exits_3_when_a_seat_is_not_judged(tmp_path, capsys, monkeypatch):
    """No part left its seat, but one seat could not be judged: not a pass (exit 3), with the
    reason for that seat."""
    import dualasm.sim._replay as replay_module

    bundle = tmp_path / "rings"
    assert main(["plan", "rings", "--out", str(bundle)]) == 0
    monkeypatch.setattr(replay_module, "seat_overlaps", lambda task: {("ring2", "base"): 0.002})
    capsys.readouterr()
    assert main(["verify", str(bundle)]) == 3
    out = " ".join(capsys.readouterr().out.split())
    assert "ring2: unverifiable: the convex pieces of it and a mate still overlap by 2.0 mm" in out
    assert "unverifiable: 1 of 1 seats kept (1 more unverifiable)" in out
    assert json.loads((bundle / "verify.json").read_text())["verdict"] == "unverifiable"
