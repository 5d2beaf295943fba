"""`dualasm bench plan` times the whole plan command from outside, as a user runs it."""

import pytest

from dualasm.bench import time_commands
from dualasm.cli import main
from dualasm.errors import DualasmError


def test_the_plan_command_is_timed_in_a_process_of_its_own():
    (run,) = time_commands("peg", 0, 1, cold=False)
    assert run.status == "solved"
    assert run.command_s > run.plan_s > 0  # the command holds the planning, and more


def test_a_command_that_fails_to_run_says_why():
    with pytest.raises(DualasmError, match=r"exited 2: .*no-such-task"):
        time_commands("no-such-task", 0, 1, cold=False)


def test_negative_runs_are_refused(capsys):
    assert main(["bench", "plan", "--tasks", "peg", "--cold", "-1"]) == 2
    assert "--cold -1: expected a number >= 0" in capsys.readouterr().err
