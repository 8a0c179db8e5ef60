"""Every example in the README and every bundled config is run."""

from __future__ import annotations

import contextlib
import io
import os
import re
import shlex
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

EXPECTED = {
    # what each README example must print (stdout), or a file it must write with what inside
    "swash dal configs/table1_delta0.toml configs/table1_delta1.yaml": [
        r"Table 1, fixed plate .* 1\.2449 .* 0\.83562 .* 1\.2449 .* stable",
        r"Table 1, frictionless plate .* 0\.83562 .* 0\.83562 .* unstable"],
    "swash dal configs/table1_delta0.toml --lambda 0.9:1.1:0.1 --json": [
        r'"dal0": 1\.1721', r'"dal0": 1\.3226', r'"dal1": 0\.759', r'"dal1": 0\.915'],
    "swash convert configs/table1_delta0.toml --to-delta 1 -o twin.yaml": [
        r"52\.1429", r"3\.95918", r"A_new/A_old = 1\.97959", "file twin.yaml: k: 3.959183673"],
    "swash convert --to-delta 1 < configs/table1_delta0.toml > twin.toml": [
        "file twin.toml: l = 0.05214285714", "file twin.toml: k = 3.959183673"],
    "swash simulate configs/table1_delta1.yaml --omega 0rpm:700rpm --ramp-time 2 --out out/ramp": [
        r"147\.79 \(settled\)", r"left at 550\.\d+ rpm", "file out/ramp/trajectory.csv: t,theta,theta_dot,omega"],
    "swash simulate configs/table1_followers.toml configs/table1_delta0.toml --omega 800rpm --theta0 0deg:20deg:10deg "
    "--out out/batch": [
        r"(Table 1 with 7 pistons .* 19\.917 \(settled\).*\n.*){3}", r"(Table 1, fixed plate .* 13\.848 \(settled\).*\n.*){3}",
        "file out/batch/table1_followers_trajectory.csv: theta0,t,theta,theta_dot,omega,displacement"],
    "swash bifurcate configs/table1_delta1.yaml --param omega --out out/delta1": [
        r"fold .* 494\.114 rpm .* 90\.9", r"fold .* 550\.104 rpm .* 42\.2", r"fold .* 608\.817 rpm .* -102\.5"],
    "swash bifurcate configs/table1_delta0.toml --param lambda --range 0.3:1.5 --omega 1500rpm --theta -10deg:60deg "
    "--out out/lambda": [r"fold .* 0\.390329 .* 29\.17", r"fold .* 0\.718911 .* 22\.98"],
    "swash bifurcate configs/paper/*.toml --out figures": [
        r"branch_point .* 1 .* 0", r"branch_point .* 0\.428571 ", r"branch_point .* 0\.571429 ",
        r"branch_point .* 1\.20349 ", r"fold .* 588\.0\d* rpm", r"fold .* 710\.0\d* rpm", r"fold .* 550\.104 rpm"],
    "swash check configs/table1_delta0.toml configs/table1_followers.toml": [
        r"Table 1, fixed plate .* PASS .* 20 .* 7\.217", r"Table 1 with 7 pistons .* PASS"],
    'swash check configs/table1_delta1.yaml --theta 0deg:60deg --suggest --out out/suggest || echo "design fails"': [
        r"FAIL .* fold at 550\.104 rpm", r"smallest spring k that passes: 14\.87", r"nearest λ that passes: 1\.280",
        "design fails", "file out/suggest/table1_delta1_k.toml: [operating]"],
    "swash map configs/table1_delta1.yaml --x lambda:0.5:1.5 --y omega:0rpm:1500rpm --out out/map": [
        r"0\.741566 .* 536\.815 .* 67\.2128", "file out/map/cusps.csv: type,lambda,omega,theta"],
    "swash tolerance configs/table1_delta0.toml --vary l=0.2mm --vary k=5% --vary mG=2% --samples 20000 --seed 1 "
    "--out out/tolerance": [r"fail: 0 of 20,000", r"nominal Λδ = 1\.2449, passes",
                            "file out/tolerance/tolerance.csv: field,nominal,spread"],
    "swash simulate configs/compressor.toml --omega 3000rpm --t-end 0.3 --theta0 15deg --out out/ripple": [
        r"15\.284 \(settled\) .* 0\.0183 ", "file out/ripple/trajectory.csv: omega,displacement,phi,moment,torque"],
    "swash simulate configs/compressor_loop.toml --omega 1500rpm:4500rpm --ramp-time 2s --out out/loop-ramp": [
        r"13\.521 .* 12\.769 .* 6\.80619 .* 12\.769 .* followed .* finished", r"\(settled\)",
        "file out/loop-ramp/trajectory.csv: omega,displacement,crankcase,phi,moment,torque"],
    "swash cycle configs/compressor.toml --theta 20deg --omega 3000rpm --out out/cycle": [
        r"balance pressure P\*\(θ\) .* 4\.00663", r"mean shaft torque .* 8\.33848", r"indicated power .* 2\.61961",
        r"harmonic order 7 \(n\) .* 0\.9711 / 1\.048", "file out/cycle/cycle.csv: phi,pressure,volume,moment,torque"],
    'swash report configs/compressor.toml configs/table1_delta1.yaml --out out/report || echo "a design fails"': [
        r"A/C compressor, 7 pistons .* PASS .* pass .* yes", r"Table 1, frictionless plate .* FAIL .* leaves window",
        "a design fails", "file out/report/compressor.html: <h1>A/C compressor, 7 pistons</h1>",
        "file out/report/compressor.html: Pc from <span class=\"num\" data-src=\"control:span.0.crankcase_min\" "
        "data-unit=\"bar\" data-fmt=\".4g\">4.965</span>",
        "file out/report/table1_delta1.html: leaves the window at 502.465 rpm",
        "file out/report/index.html: <a href=\"table1_delta1.html\">Table 1, frictionless plate</a>"],
    "swash control configs/compressor.toml --out out/control": [
        r"CONTROLLABLE .* \+1001\.13", r"600 .* 8\.45572 .* 4\.96526", r"6000 .* 8\.37074 .* 5\.42585",
        "file out/control/control.csv: omega,theta,crankcase,stable,displacement,torque"],
    'swash control configs/compressor.toml --omega 600rpm:8000rpm --out out/control-8000 || echo "not controllable"': [
        r"NOT CONTROLLABLE .* fold at 7001\.13 rpm \(θ = 26\.5°, Pc = 5\.59405 bar\)", r"8000 .* 23\.78°, 5\.73505",
        "not controllable"],
    "swash periodic configs/compressor.toml --omega 3000rpm --out out/periodic": [
        r"STABLE", r"θ mean over a period .* 15\.284 ", r"ripple θmax − θmin .* 0\.01826", r"0\.763653, 0\.763653",
        r"mean shaft torque .* 6\.02808", r"torque peak-to-peak .* 1\.86613", r"harmonic order 7 .* 0\.8074",
        "file out/periodic/periodic.csv: omega,crankcase,theta_mean,theta_min,theta_max,ripple"],
    "swash periodic configs/compressor.toml --sweep omega --out out/periodic-sweep": [
        r"STABLE .* stable at all \d{3} points; max \|μ\| = 0\.87", r"0\.8182 at 600 rpm",
        "file out/periodic-sweep/periodic.csv: omega,crankcase,theta_mean"],
    "swash loop configs/compressor_loop.toml --omega 3000rpm --out out/loop": [
        r"STABLE .* stable steady state at 13\.2448°", r"crankcase Pc .* 6\.80137 ", r"-0\.47129 .* τ = 2\.122 s",
        r"-95\.41\+395\.57i", "file out/loop/loop.csv: theta,crankcase,suction,displacement,mean_torque,stable"],
    "swash loop configs/compressor_loop.toml --sweep current:0A:1.2A --speeds 1500rpm,3000rpm,6000rpm "
    "--out out/loop-sweep": [r"fold .* 6000 .* 0\.950434 A .* 29\.5507 .* 171\.057",
                             "file out/loop-sweep/loop.csv: branch,omega,current,theta,crankcase"],
    "swash loop configs/compressor_loop_orifice.toml --omega 3000rpm --step area:0.2mm^2:0.3mm^2 --t-end 60s "
    "--out out/loop-step": [r"rise time 10-90 % .* 5\.557 ", r"settling time 2 % .* 9\.917 ", r"overshoot\s+│\s+0 │",
                            r"steady at U1 θ / Pc .* 8\.61233 / 7\.50673",
                            "file out/loop-step/loop.csv: t,theta,theta_dot,crankcase,suction,displacement"],
    "swash loop configs/compressor_loop_suction.toml --omega 3000rpm --linearize --out out/loop-linear": [
        r"swash angle θ .* 17\.1452", r"suction Ps .* 3\.1104", r"DC gain of the displacement 45\.00\d cm³/rev per A",
        "file out/loop-linear/loop.csv: theta,crankcase"],
    'swash loop configs/compressor_loop_hunting.toml --sweep omega:1000rpm:6000rpm --out out/loop-hunting || echo "the '
    'loop hunts"': [r"hopf .* 2210\.65 rpm .* 14\.8282 .* 11\.39 Hz", "the loop hunts"],
    "swash bifurcate configs/compressor.toml --param crankcase --range 3bar:15bar --omega 8000rpm --theta 0deg:60deg "
    "--out out/pc": [r"fold .* 5\.73505 bar .* 23\.78", "file out/pc/branches.csv: branch,crankcase,theta,stable"],
    "swash check configs/compressor_friction.toml": [
        r"PASS", r"anywhere in 14\.33°-16\.78° at ω_min", r"anywhere in 12\.94°-15\.69° at ω_max"],
    "swash control configs/compressor_friction.toml --out out/control-friction": [
        r"CONTROLLABLE", r"600 rpm: 0\.3966-0\.3185 bar", "file out/control-friction/control.csv: omega,theta"],
    "swash bifurcate configs/compressor_friction.toml --param crankcase --omega 3000rpm --theta 0deg:40deg "
    "--range 3bar:12bar --out out/pc-friction": [
        r"1 branch", "file out/pc-friction/branches.csv: branch,crankcase,theta,stable"],
    "swash loop configs/compressor_loop_friction.toml --omega 3000rpm": [
        r"STABLE", r"friction band θ .* 11\.88\d+ to 14\.58\d+"],
    "swash loop configs/compressor_loop_friction.toml --sweep current:0A:1.2A --speeds 1000rpm,3000rpm,6000rpm "
    "--out out/loop-friction": [
        r"fold +│ 6000 +│ 0\.950", "file out/loop-friction/loop.csv: branch,omega,current,theta,crankcase,suction,displacement,"
                   "mean_torque,stable,edge"],
    "swash map configs/compressor.toml --x crankcase:4bar:9bar --y omega:0rpm:9000rpm --out out/compressor-map": [
        r"fold curves .* 1 ", "file out/compressor-map/folds.csv: curve,crankcase,omega,theta"],
}


def test_every_readme_example_says_what_it_must_print():
    assert set(SHELL_EXAMPLES) == set(EXPECTED)


OR_ECHO = re.compile(r'^(swash [^<>|&;*$`\'"]*?)(?: \|\| echo "([^"]*)")?$')
"""A plain `swash ...` line, maybe followed by `|| echo "..."`: run in this process (the shell's
meaning kept: the echo prints when the command exits non-zero), which spares each example the
start of an interpreter and the imports of scipy and matplotlib. Lines that need the shell
(redirections, globs) run in bash."""


def run_in_process(command: str, cwd: Path) -> tuple[int, str, str]:
    from typer.testing import CliRunner

    from swash.cli import make_app

    line, echo = OR_ECHO.match(command).groups()
    here = os.getcwd()
    os.chdir(cwd)
    try:
        done = CliRunner().invoke(make_app(), shlex.split(line)[1:], env={"COLUMNS": "200"})
    finally:
        os.chdir(here)
    if done.exception is not None and not isinstance(done.exception, SystemExit):
        raise done.exception
    stdout, code = done.stdout, done.exit_code
    if echo is not None and code != 0:
        stdout, code = stdout + echo + "\n", 0
    return code, stdout, done.stderr


def run_in_bash(command: str, cwd: Path) -> tuple[int, str, str]:
    env = dict(os.environ, PATH=f"{Path(sys.executable).parent}{os.pathsep}{os.environ['PATH']}", COLUMNS="200")
    done = subprocess.run(["bash", "-c", command], cwd=cwd, env=env, capture_output=True, text=True)
    return done.returncode, done.stdout, done.stderr


@pytest.mark.slow
@pytest.mark.parametrize("command", SHELL_EXAMPLES)
def test_readme_shell_example_runs(command, tmp_path):
    shutil.copytree(CONFIGS, tmp_path / "configs")
    code, stdout, stderr = (run_in_process if OR_ECHO.match(command) else run_in_bash)(command, tmp_path)
    assert code == 0, stderr
    assert "Traceback" not in stderr
    for expect in EXPECTED[command]:
        if expect.startswith("file "):
            name, _, text = expect[5:].partition(": ")
            assert text in (tmp_path / name).read_text(encoding="utf-8"), (name, text)
        else:
            assert re.search(expect, stdout), (expect, stdout)


def test_the_readme_runs_a_command_in_bash_as_in_this_process():
    """The in-process route prints what the installed `swash` prints (one example both ways)."""
    command = "swash dal configs/table1_delta0.toml --lambda 0.9:1.1:0.1 --json"
    assert run_in_process(command, ROOT)[:2] == run_in_bash(command, ROOT)[:2]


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


@pytest.mark.parametrize("path", sorted(p.name for p in CONFIGS.rglob("*") if p.suffix in (".toml", ".yaml", ".yml")))
def test_bundled_config_validates_against_the_published_schema(path):
    import tomllib

    import jsonschema
    import yaml

    from swash.io.spec import json_schema

    (match,) = [p for p in CONFIGS.rglob(path)]
    text = match.read_text(encoding="utf-8")
    data = tomllib.loads(text) if match.suffix == ".toml" else yaml.safe_load(text)
    jsonschema.validate(data, json_schema())
