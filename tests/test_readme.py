"""Every example in the README and every bundled config is run."""

from __future__ import annotations

import contextlib
import io
import os
import re
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

from swash.io.spec_files import load_spec

from support import CONFIGS, ROOT

README = (ROOT / "README.md").read_text(encoding="utf-8")
BLOCKS = re.findall(r"```(\w+)\n(.*?)```", README, flags=re.S)


def test_readme_starts_with_the_two_setup_commands():
    lang, body = BLOCKS[0]
    lines = body.strip().splitlines()
    assert lang == "bash" and len(lines) == 2
    assert "pip install ." in lines[0] and "configs/" in lines[0]
    assert "pytest" in lines[1]
    ci = (ROOT / ".ci" / "run").read_text()
    test_command = lines[1].split("&&")[-1].strip().replace("python3", "python")
    assert test_command in ci, "CI must run the README's test command"


SHELL_EXAMPLES = [
    line.strip()
    for lang, body in BLOCKS[1:]
    if lang == "bash"
    for line in body.splitlines()
    if line.strip().startswith("swash ")
]


@pytest.mark.parametrize("command", SHELL_EXAMPLES)
def test_readme_shell_example_runs(command, tmp_path):
    shutil.copytree(CONFIGS, tmp_path / "configs")
    env = dict(os.environ, PATH=f"{Path(sys.executable).parent}{os.pathsep}{os.environ['PATH']}")
    done = subprocess.run(["bash", "-c", command], cwd=tmp_path, env=env, capture_output=True, text=True)
    assert done.returncode == 0, done.stderr
    assert "Traceback" not in done.stderr


def test_readme_python_example_prints_what_it_says(monkeypatch):
    (code,) = [body for lang, body in BLOCKS if lang == "python"]
    monkeypatch.chdir(ROOT)
    buffer = io.StringIO()
    with contextlib.redirect_stdout(buffer):
        exec(compile(code, "README.md", "exec"), {})
    printed = buffer.getvalue().splitlines()
    expected = [m.strip() for m in re.findall(r"print\(.*\)\s+# (.*)", code)]
    assert printed == expected


@pytest.mark.parametrize("path", sorted(p.name for p in CONFIGS.rglob("*") if p.suffix in (".toml", ".yaml", ".yml")))
def test_bundled_config_is_valid(path):
    (match,) = [p for p in CONFIGS.rglob(path)]
    spec = load_spec(match)
    assert spec.name, "every bundled config has a name"
    spec.to_design()
