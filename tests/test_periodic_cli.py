"""`swash periodic` end to end: its JSON, CSV and PNG contract, its defaults, exit codes and bad input.

The orbit's physics is tested in test_periodic.py; here the files must hold what the JSON says,
and the sampled orbit must be the orbit (periodic, between the reported extremes, forced by the
cycle's own load at each sample).
"""

from __future__ import annotations

import json
import math
import subprocess
import sys

import numpy as np
import pytest
from typer.testing import CliRunner

from swash.api.periodic import periodic
from swash.cli import make_app
from swash.io.spec_files import load_spec
from swash.model import gas_ripple as gr
from swash.model.gas_load import cycle_of

from support import CONFIGS, ROOT

COMPRESSOR = CONFIGS / "compressor.toml"
RPM = math.pi / 30.0
BAR = 1e5
app = make_app(("periodic",))
JSON_KEYS = {"omega", "crankcase", "period", "theta_mean", "theta_min", "theta_max", "ripple", "multipliers", "stable",
             "averaged_equilibrium", "mean_torque", "torque_peak_to_peak", "status", "message", "found", "file", "name",
             "omega_source", "crankcase_source", "torque_harmonics", "theta_harmonics", "max_abs_multiplier"}
CSV_COLUMNS = ("omega,crankcase,theta_mean,theta_min,theta_max,ripple,averaged_equilibrium,max_abs_multiplier,stable,"
               "mean_torque,torque_peak_to_peak")


def run(*args: str):
    return CliRunner().invoke(app, ["periodic", *args])


@pytest.fixture(scope="module")
def one(tmp_path_factory):
    out = tmp_path_factory.mktemp("one")
    result = run(str(COMPRESSOR), "--omega", "3000rpm", "--out", str(out), "--json")
    return result, out


@pytest.fixture(scope="module")
def swept(tmp_path_factory):
    out = tmp_path_factory.mktemp("sweep")
    result = run(str(COMPRESSOR), "--sweep", "omega:2000rpm:2600rpm", "--out", str(out), "--json")
    return result, out


def read_csv(path):
    lines = path.read_text().splitlines()
    return lines[0], np.array([[float(v) for v in line.split(",")] for line in lines[1:]])


def test_one_orbit_json_and_files(one):
    result, out = one
    assert result.exit_code == 0, result.stderr
    (doc,) = json.loads(result.stdout)
    assert JSON_KEYS <= set(doc)
    assert doc["omega"] == pytest.approx(100 * math.pi, rel=1e-15) and doc["crankcase"] == 6.5e5
    assert (doc["omega_source"], doc["crankcase_source"], doc["status"]) == ("option", "spec", "stable")
    assert doc["period"] == pytest.approx(2 * math.pi / (7 * 100 * math.pi), rel=1e-15)
    assert doc["ripple"] == pytest.approx(doc["theta_max"] - doc["theta_min"], rel=1e-15)
    assert doc["theta_min"] < doc["theta_mean"] < doc["theta_max"]
    mu = np.array([complex(*m) for m in doc["multipliers"]])
    assert len(mu) == 2 and doc["stable"] is True and np.all(np.abs(mu) < 1)
    assert doc["max_abs_multiplier"] == pytest.approx(np.abs(mu).max(), rel=1e-15)
    assert [h["order"] for h in doc["torque_harmonics"]] == [7, 14, 21, 28]
    assert sorted(p.name for p in out.iterdir()) == ["orbit.csv", "periodic.csv", "periodic.png"]
    header, rows = read_csv(out / "periodic.csv")
    assert header == CSV_COLUMNS and rows.shape == (1, 11)
    assert rows[0] == pytest.approx([doc[k] if k != "stable" else 1.0 for k in header.split(",")], rel=1e-15)


def test_orbit_csv_is_one_period_of_the_orbit(one):
    result, out = one
    (doc,) = json.loads(result.stdout)
    header, rows = read_csv(out / "orbit.csv")
    assert header == "t,phi,theta,theta_dot,moment,torque"
    t, phi, theta, theta_dot, moment, torque = rows.T
    assert t[0] == 0.0 and t[-1] == pytest.approx(doc["period"], rel=1e-14)
    assert phi == pytest.approx(doc["omega"] * t, rel=1e-14)
    # periodic to the shooting's tolerance, and it starts where the JSON says
    assert abs(theta[-1] - theta[0]) < 1e-11 and abs(theta_dot[-1] - theta_dot[0]) < 1e-9
    assert theta[0] == pytest.approx(doc["theta0"], abs=1e-15)
    # the extremes are found on the dense output: no sample beyond them, and samples close to them
    assert theta.min() >= doc["theta_min"] - 1e-15 and theta.max() <= doc["theta_max"] + 1e-15
    assert theta.max() - theta.min() == pytest.approx(doc["ripple"], rel=1e-3)
    # the load columns are the cycle's load at each sample (closed form of the gas cycle)
    d = load_spec(str(COMPRESSOR)).to_design()
    load = gr.instantaneous(phi, theta, cycle_of(d), 6.5e5)
    assert moment == pytest.approx(np.asarray(load.moment), rel=1e-12, abs=1e-12)
    assert torque == pytest.approx(np.asarray(load.torque), rel=1e-12, abs=1e-12)
    # the mean over the period by the trapezoid rule on the samples (721 over a smooth orbit)
    assert np.trapezoid(theta, t) / t[-1] == pytest.approx(doc["theta_mean"], abs=1e-8)
    assert np.trapezoid(torque, t) / t[-1] == pytest.approx(doc["mean_torque"], rel=1e-4)
    assert torque.max() - torque.min() == pytest.approx(doc["torque_peak_to_peak"], rel=1e-2)
    assert torque.max() - torque.min() <= doc["torque_peak_to_peak"] + 1e-12


def test_one_orbit_table_names_the_values_and_their_sources(tmp_path):
    result = run(str(COMPRESSOR), "--omega", "3000rpm", "--no-plot", "--out", str(tmp_path))
    assert result.exit_code == 0, result.stderr
    for text in ("STABLE", "3000 rpm (--omega)", "6.5 bar (the spec's [gas] crankcase)", "ripple", "Floquet |μ|",
                 "mean shaft torque", "harmonic order 7", "averaged equilibrium"):
        assert text in result.stdout, text


def test_defaults_speed_from_the_spec(tmp_path):
    result = run(str(COMPRESSOR), "--json")
    (doc,) = json.loads(result.stdout)
    assert doc["omega"] == pytest.approx(6000 * RPM) and doc["omega_source"] == "spec"


@pytest.mark.parametrize("args, note", [
    (["--omega", "3000rad/s"], "28647.9 rpm outside the spec's [operating] speeds 600 to 6000 rpm"),
    (["--omega", "300rpm"], "300 rpm outside the spec's [operating] speeds 600 to 6000 rpm"),
    (["--crankcase", "20bar", "--omega", "3000rpm"], "Pc = 20 bar lies outside [Ps, Pd] = [3, 15] bar"),
])
def test_notes_on_speeds_and_pressures_outside_the_spec(args, note):
    result = run(str(COMPRESSOR), *args, "--json")
    (doc,) = json.loads(result.stdout)
    assert len(doc["notes"]) == 1 and doc["notes"][0].startswith(note)
    assert result.stderr.splitlines() == [f"note: {doc['name']}: {doc['notes'][0]}"]


def test_a_bare_speed_is_refused_with_the_hint():
    result = run(str(COMPRESSOR), "--omega", "3000")
    assert result.exit_code == 2 and result.stdout == ""
    assert "--omega: 3000 has no unit: write 3000rpm, or 3000rad/s" in result.stderr


@pytest.mark.slow
def test_sweep_json_csv_and_figure(swept):
    result, out = swept
    assert result.exit_code == 0, result.stderr
    (doc,) = json.loads(result.stdout)
    points = doc["points"]
    assert doc["special_points"] == [] and doc["sweep"]["complete"] is True and doc["sweep"]["unlocated"] == []
    assert doc["sweep"]["param"] == "omega" and doc["sweep"]["source"] == "--sweep"
    speeds = np.array([p["omega"] for p in points])
    assert speeds[0] == pytest.approx(2000 * RPM, rel=1e-15) and speeds[-1] == pytest.approx(2600 * RPM, rel=1e-12)
    assert len(points) >= 200 and np.all(np.diff(speeds) > 0)
    for p in points:
        assert JSON_KEYS - {"status", "message", "found", "file", "name", "omega_source", "crankcase_source"} <= set(p)
    # the sweep's least stable orbit is the reported one
    assert doc["max_abs_multiplier"] == max(p["max_abs_multiplier"] for p in points)
    assert sorted(f.name for f in out.iterdir()) == ["periodic.csv", "periodic.png"]
    header, rows = read_csv(out / "periodic.csv")
    assert header == CSV_COLUMNS and len(rows) == len(points)
    assert rows[:, 0] == pytest.approx(speeds, rel=1e-15)
    assert rows[:, 5] == pytest.approx([p["ripple"] for p in points], rel=1e-15)
    # the ripple falls with speed here (the forcing n ω lies far above the plate's natural frequency)
    assert np.all(np.diff(rows[:, 5]) < 0)


def test_sweep_agrees_with_single_orbits(swept):
    """A point of the sweep (1e-10 tolerances) is the orbit found alone at its speed (1e-12)."""
    (doc,) = json.loads(swept[0].stdout)
    p = doc["points"][len(doc["points"]) // 2]
    (alone,) = periodic(load_spec(str(COMPRESSOR)), omega=p["omega"])
    assert alone.orbit.theta_mean == pytest.approx(p["theta_mean"], abs=1e-10)
    assert alone.orbit.ripple == pytest.approx(p["ripple"], rel=1e-7)
    assert alone.orbit.max_abs_multiplier == pytest.approx(p["max_abs_multiplier"], abs=1e-8)


def test_no_orbit_exits_1_and_says_why(tmp_path):
    """At Pc = Ps the gas drives the plate onto its stroke limit: no equilibrium, no orbit."""
    result = run(str(COMPRESSOR), "--crankcase", "3bar", "--out", str(tmp_path), "--json")
    assert result.exit_code == 1, result.output
    (doc,) = json.loads(result.stdout)
    assert doc["found"] is False and doc["status"] == "no_equilibrium" and doc["stable"] is False
    assert "no stable averaged equilibrium" in doc["message"] and doc["theta_mean"] is None
    header, rows = read_csv(tmp_path / "periodic.csv")
    assert header == CSV_COLUMNS and rows.size == 0


@pytest.mark.slow
def test_crankcase_sweep_defaults_to_the_control_curve():
    (r,) = periodic(load_spec(str(COMPRESSOR)), omega="3000rpm", sweep="crankcase")
    from swash.api import control

    (c,) = control(load_spec(str(COMPRESSOR)), speeds="3000rpm")
    span = c.spans[0]
    assert (r.sweep.start, r.sweep.stop) == (span.at_theta_min, span.at_theta_max)
    assert "control curve" in r.sweep_source and r.sweep.complete
    means = [p.theta_mean for p in r.sweep.points]
    assert means[0] == pytest.approx(math.radians(3.0), abs=2e-3)  # the orbit's mean, not the averaged angle
    assert means[-1] == pytest.approx(math.radians(26.5), abs=2e-3)


@pytest.mark.parametrize("args, needle", [
    (["--omega", "0rpm"], "--omega must be positive"),
    (["--omega", "-5rpm"], "--omega must be positive"),
    (["--omega", "3000kg"], "--omega"),
    (["--omega", "1e9rpm"], "--omega"),
    (["--crankcase", "0bar"], "--crankcase must be positive"),
    (["--sweep", "theta:1:2"], "--sweep must be PARAM"),
    (["--sweep", "omega:600rpm"], "--sweep"),
    (["--sweep", "omega:600rpm:600rpm"], "needs two different ends; got 600 rpm and 600 rpm"),
    (["--sweep", "omega:0rpm:600rpm"], "--sweep (LO) must be positive"),
    (["--sweep", "omega:1bar:2bar"], "--sweep"),
    (["--sweep", "omega", "--omega", "3000rpm"], "--omega is the fixed speed of a crankcase sweep"),
    (["--sweep", "crankcase:5bar:7bar", "--crankcase", "6bar"], "--crankcase is the fixed pressure"),
])
def test_bad_input_exits_2_with_one_line(tmp_path, args, needle):
    result = run(str(COMPRESSOR), *args, "--out", str(tmp_path))
    assert result.exit_code == 2, result.output
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1 and needle in lines[0] and lines[0].startswith("error:"), result.stderr
    assert "Traceback" not in result.output and result.stdout == ""
    assert list(tmp_path.iterdir()) == []


def test_spec_without_gas_or_crankcase_is_named(tmp_path):
    spec = str(CONFIGS / "table1_delta0.toml")
    result = run(spec, "--out", str(tmp_path))
    assert result.exit_code == 2
    (line,) = result.stderr.strip().splitlines()
    assert line.startswith(f"error: {spec}: ") and "[gas] table" in line
    free = tmp_path / "free.toml"
    free.write_text(COMPRESSOR.read_text().replace('crankcase = "6.5 bar"', ""))
    result = run(str(free))
    assert result.exit_code == 2 and "crankcase pressure is needed" in result.stderr
    assert [p.name for p in tmp_path.iterdir()] == ["free.toml"]


def test_json_run_does_not_load_matplotlib():
    code = ("import sys; from swash.cli import make_app\n"
            f"sys.argv = ['swash', 'periodic', {str(COMPRESSOR)!r}, '--omega', '3000rpm', '--json']\n"
            "try:\n    make_app(('periodic',))()\nexcept SystemExit:\n    pass\n"
            "print('MODULES', 'matplotlib' in sys.modules)")
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, cwd=ROOT, check=False)
    assert done.stdout.strip().splitlines()[-1] == "MODULES False", done.stderr


def test_figures_draw_the_orbit_and_the_sweep(swept):
    from swash.plots.periodic import figure

    (r,) = periodic(load_spec(str(COMPRESSOR)), omega="3000rpm")
    fig = figure(r)
    theta_ax, torque_ax, mu_ax = fig.axes
    line = theta_ax.get_lines()[0]
    assert np.allclose(line.get_xdata(), np.degrees(r.curve.phi)) and np.allclose(line.get_ydata(),
                                                                                 np.degrees(r.curve.theta))
    assert np.allclose(torque_ax.get_lines()[0].get_ydata(), r.curve.torque)
    crosses = [ln for ln in mu_ax.get_lines() if ln.get_marker() == "x"][0]
    assert np.allclose(crosses.get_xdata(), r.orbit.multipliers.real)
    from matplotlib.image import imread

    image = imread(swept[1] / "periodic.png")
    assert float(image[..., :3].std()) > 0.05  # not blank
