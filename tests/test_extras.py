"""On a plain install (no extras), every command works or says in one line which extra it needs:
each command run with the optional modules made unimportable."""

import subprocess
import sys

import pytest

#: The modules the extras bring (viz, export, bench, ray, robots) and the browser driver.
OPTIONAL = ("imageio", "imageio_ffmpeg", "viser", "rosbags", "pinocchio", "matplotlib", "ray", "playwright")

HIDDEN_RUN = (
    "import sys\n"
    f"for name in {OPTIONAL!r}:\n"
    "    sys.modules[name] = None  # an import of it fails as if it were not installed\n"
    "from dualasm.cli import main\n"
    "sys.exit(main(sys.argv[1:]))\n"
)


def _run(*args: str) -> subprocess.CompletedProcess:
    return subprocess.run(
        [sys.executable, "-c", HIDDEN_RUN, *args], capture_output=True, text=True, timeout=600, check=False
    )


@pytest.mark.parametrize(
    ("command", "extra"),
    [
        (["render", "{bundle}", "--out", "{tmp}/plan.png"], "viz"),
        (["view", "{bundle}", "--port", "0"], "viz"),
        (["export", "{bundle}", "--out", "{tmp}/plan_bag"], "export"),
        (["verify", "{bundle}", "--video", "{tmp}/replay.mp4"], "viz"),
        (["bench", "fk", "--configs", "10", "--runs", "1"], "bench"),
        (["bench", "paper", "--quick", "--ray", "auto", "--out", "{tmp}/paper"], "ray"),
    ],
)
def test_a_command_without_its_extra_says_which_to_install(built_bundle, tmp_path, command, extra):
    folder = built_bundle("peg")[1]
    done = _run(*(a.format(bundle=folder, tmp=tmp_path) for a in command))
    assert done.returncode == 2, done.stderr
    assert done.stderr.count("\n") == 1 and f"pip install 'dualasm[{extra}]'" in done.stderr, done.stderr
    assert "Traceback" not in done.stderr


def test_the_core_commands_need_no_extra(built_bundle, tmp_path):
    folder = built_bundle("peg")[1]
    csv = _run("export", str(folder), "--format", "csv", "--out", str(tmp_path / "plan.csv"))
    assert csv.returncode == 0, csv.stderr
    assert (tmp_path / "plan.csv").read_text().count("\n") > 10
    check = _run("check", str(folder), "--no-collisions")
    assert check.returncode == 0 and "passes every check" in check.stdout, check.stderr
