"""A reader that closes the pipe early (`swash ... --json | head`) stops swash quietly with 141, as a Unix
filter does; `check --out` without `--suggest` (which is what writes there) is refused before any analysis."""

from __future__ import annotations

import json
import subprocess
import sys

import pytest
from typer.testing import CliRunner

from swash.cli import make_app
from swash.cli.common import EXIT_BROKEN_PIPE, EXIT_USAGE

from support import CONFIGS


def test_a_closed_pipe_ends_the_command_quietly():
    """The reader takes one line of a long JSON list and closes the pipe: no message, status 141."""
    cmd = [sys.executable, "-m", "swash", "dal", str(CONFIGS / "table1_delta0.toml"), "--lambda", "0.5:1.5:0.0001",
           "--json"]
    with subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE) as proc:
        assert proc.stdout is not None and proc.stderr is not None
        assert proc.stdout.readline().strip()
        proc.stdout.close()
        err = proc.stderr.read()
        code = proc.wait(timeout=60)
    assert code == EXIT_BROKEN_PIPE == 141
    assert err == b""


FULL = """
import errno, io, sys
class Full(io.RawIOBase):
    def writable(self):
        return True
    def write(self, b):
        raise OSError(errno.ENOSPC, "No space left on device")
sys.stdout = io.TextIOWrapper(io.BufferedWriter(Full()), encoding="utf-8")
sys.argv = ["swash", "--version"]
from swash.cli import script
script()
"""


def test_an_output_that_fails_at_the_last_flush_is_one_line_and_status_2():
    """The version line sits in stdout's buffer until the process ends; a full disk there is one line on stderr
    and status 2, as for any output that cannot be written, not a traceback."""
    done = subprocess.run([sys.executable, "-c", FULL], capture_output=True, text=True, timeout=60)
    assert done.returncode == EXIT_USAGE
    assert done.stderr == "error: cannot write the standard output: No space left on device\n"


def test_the_tables_console_hands_a_broken_pipe_to_the_command():
    """rich's console would exit 1 itself on a broken pipe ("the design fails" for check): swash's raises
    BrokenPipeError, which the command turns into 141, and goes quiet."""
    import os

    from swash.cli.common import _Out

    read, write = os.pipe()
    os.close(read)
    with os.fdopen(write, "w") as pipe:
        console = _Out(file=pipe, highlight=False)
        with pytest.raises(BrokenPipeError):
            console.print("x" * 100_000, soft_wrap=True)  # (no wrapping work: the write is the point)
        assert console.quiet


def test_check_out_without_suggest_is_refused(tmp_path):
    out = tmp_path / "suggested"
    done = CliRunner().invoke(make_app(), ["check", str(CONFIGS / "compressor.toml"), "--out", str(out)])
    assert done.exit_code == EXIT_USAGE
    assert "--out" in done.stderr and "only with --suggest" in done.stderr and not out.exists()


def test_main_ends_with_a_catchable_system_exit(monkeypatch, capsys):
    """`swash.cli.main()` in-process (an embedding) ends with SystemExit and the status; only the console
    script leaves without the interpreter's teardown."""
    from swash.cli import main

    monkeypatch.setattr(sys, "argv", ["swash", "dal", str(CONFIGS / "table1_delta0.toml"), "--json"])
    with pytest.raises(SystemExit) as done:
        main()
    assert done.value.code in (0, None) and json.loads(capsys.readouterr().out)[0]["verdict"] == "stable"
