"""Every usage error of the command line is one line on stderr and exit code 2, typer's
own (an unknown option, a value out of range) as lkbench's."""

from __future__ import annotations

import pytest

from lkbench.testing import run_cli


@pytest.mark.slow
@pytest.mark.parametrize(
    ("argv", "says"),
    [
        (("bench", "--workers", "0"), "--workers"),
        (("train", "--steps", "-5", "--out", "x", "--algo", "dqn"), "--steps"),
        (("no-such-command",), "No such command"),
        (("drive", "racetrack", "--no-such-option"), "--no-such-option"),
    ],
)
def test_usage_errors_are_one_line_and_exit_2(argv, says):
    done = run_cli(*argv, timeout=120)
    assert done.returncode == 2
    lines = done.stderr.strip().splitlines()
    assert len(lines) == 1 and says in lines[0], done.stderr
    assert "Traceback" not in done.stderr
