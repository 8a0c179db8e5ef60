"""`swash control`: the control curve Pc(θ) against independent solves of the averaged equilibrium,
its folds and verdict against brentq and the continuation of `bifurcate`, and the command line."""

from __future__ import annotations

import csv
import json
import math
import struct
from functools import cache

import numpy as np
import pytest
from scipy.optimize import brentq
from typer.testing import CliRunner

from swash import api
from swash.analyses.control import Plant, control_curve
from swash.analyses.envelope import Envelope
from swash.api.control import control
from swash.cli import make_app
from swash.errors import InputError
from swash.io.spec_files import load_spec
from swash.model import static_moment, stiffness
from swash.model.gas import balance_pressure
from swash.model.gas_load import cycle_of

from support import CONFIGS

RPM = math.pi / 30
BAR = 1e5
DEG = math.pi / 180
COMPRESSOR = str(CONFIGS / "compressor.toml")
APP = make_app(("control",))


@cache
def spec():
    return load_spec(COMPRESSOR)


def design(**changes):
    return spec().to_design().with_values(**changes)


def window(theta_lo=3.0, theta_hi=26.5, rpm_lo=600.0, rpm_hi=6000.0) -> Envelope:
    return Envelope(rpm_lo * RPM, rpm_hi * RPM, theta_lo * DEG, theta_hi * DEG)


def run(*args: str):
    return CliRunner().invoke(APP, ["control", *args])


# -- independent oracles, written from the model notes ---------------------------------------

def needed_crankcase(d, theta: float, omega: float) -> float:
    """The Pc that holds θ: the root of the averaged equilibrium f(θ; Pc) = 0 (static_moment)."""
    return brentq(lambda pc: float(static_moment(theta, omega, d.with_values(crankcase=pc))), 1.0, 1e9,
                  xtol=1e-14, rtol=1e-15, maxiter=500)


def slope_by_hand(d, theta, omega):
    """dPc/dθ differentiated by hand from Pc = P* − cos²θ (ω² G + k (θ − θ̄) − M)/(n a r), with the
    exact P*' of balance_pressure; G = [(A − MP) cos θ − B − δJ3] sin θ, MP = n mP r²/2 sec⁴θ."""
    A = d.rho + d.mG * d.l**2
    Bd = d.mG * d.r * d.l + 2 * d.delta * d.rho
    P0 = d.n * d.mP * d.r**2 / 2
    nar = d.n * math.pi * d.bore**2 / 4 * d.r
    t, s, c = np.tan(theta), np.sin(theta), np.cos(theta)
    G = (A * c - Bd) * s - P0 * (t + t**3)
    dG = A * np.cos(2 * theta) - Bd * c - P0 * (1 + t * t) * (1 + 3 * t * t)
    load = omega**2 * G + d.k * (theta - d.theta_bar) - d.moment
    dP = balance_pressure(theta, cycle_of(d), 1)[1]
    return dP + 2 * s * c * load / nar - c * c * (omega**2 * dG + d.k) / nar


def crankcase_by_hand(d, theta, omega):
    A = d.rho + d.mG * d.l**2
    Bd = d.mG * d.r * d.l + 2 * d.delta * d.rho
    P0 = d.n * d.mP * d.r**2 / 2
    nar = d.n * math.pi * d.bore**2 / 4 * d.r
    t = np.tan(theta)
    G = (A * np.cos(theta) - Bd) * np.sin(theta) - P0 * (t + t**3)
    load = omega**2 * G + d.k * (theta - d.theta_bar) - d.moment
    return balance_pressure(theta, cycle_of(d), 0)[0] - np.cos(theta) ** 2 * load / nar


def controllable_at(d, omega, env, near=()):
    """Dense sampling: strictly falling and inside [Ps, Pd] over the window at ω (extra points ``near``)."""
    theta = np.linspace(env.theta_min, env.theta_max, 8001)
    for t in near:
        theta = np.concatenate([theta, np.clip(t + np.linspace(-2e-3, 2e-3, 8001), env.theta_min, env.theta_max)])
    pc, slope = crankcase_by_hand(d, theta, omega), slope_by_hand(d, theta, omega)
    return bool((slope < 0).all() and (pc <= d.discharge).all() and (pc >= d.suction).all())


# -- the curve -------------------------------------------------------------------------------

@pytest.mark.parametrize("theta_deg", [0.0, 1.0, 2.5, 10.0, 26.5, 45.0])
@pytest.mark.parametrize("rpm", [0.0, 3000.0, 8000.0])
def test_curve_matches_an_independent_solve_of_the_equilibrium(theta_deg, rpm):
    d = design()
    plant = Plant.of(d)
    c, e = plant.jets(theta_deg * DEG, 0)
    w = rpm * RPM
    assert float(c[0] + w * w * e[0]) == pytest.approx(needed_crankcase(d, theta_deg * DEG, w), rel=1e-10)


def test_output_curves_match_the_solve_and_the_listed_speeds():
    r = control_curve(design(), window(), [600 * RPM, 3000 * RPM])
    assert [k.omega for k in r.curves] == pytest.approx([600 * RPM, 3000 * RPM], rel=1e-15)
    k = r.curves[1]
    assert 300 <= len(k.theta) <= 320 and np.all(np.diff(k.theta) >= 0)
    assert k.theta[0] == 3 * DEG and k.theta[-1] == pytest.approx(26.5 * DEG, rel=1e-15)
    for i in (0, 77, 150, len(k.theta) - 1):
        assert k.crankcase[i] == pytest.approx(needed_crankcase(design(), k.theta[i], k.omega), rel=1e-10)
    d = design()
    a = math.pi * d.bore**2 / 4
    assert k.displacement == pytest.approx(d.n * a * 2 * d.r * np.tan(k.theta), rel=1e-14)
    assert k.power == pytest.approx(k.torque * 3000 * RPM, rel=1e-15)
    assert k.gain == pytest.approx(1 / slope_by_hand(d, k.theta, k.omega), rel=1e-9)


def test_stability_labels_agree_with_the_stiffness_at_the_equilibrium():
    d = design()
    r = control_curve(d, window(), [8000 * RPM])
    k = r.curves[0]
    assert (~k.stable).sum() > 10 and k.stable.sum() > 10
    for t, pc, stable, slope in zip(k.theta, k.crankcase, k.stable, k.slope):
        if abs(slope) < 1e-3 * BAR:  # the fold itself
            continue
        f_theta = float(stiffness(t, k.omega, d.with_values(crankcase=float(pc))))
        assert (f_theta > 0) == bool(stable)


# -- folds -----------------------------------------------------------------------------------

def test_fold_at_8000_rpm_against_brentq_on_the_slope_and_bifurcate():
    d = design()
    w = 8000 * RPM
    r = control_curve(d, window(), [w])
    (fold,) = r.folds
    theta = brentq(lambda t: slope_by_hand(d, t, w), 20 * DEG, 26 * DEG, xtol=1e-15, rtol=1e-15)
    assert fold.theta == pytest.approx(theta, rel=1e-10)
    assert fold.crankcase == pytest.approx(needed_crankcase(d, theta, w), rel=1e-10)
    assert fold.crankcase / BAR == pytest.approx(5.73505, abs=5e-6) and fold.theta / DEG == pytest.approx(23.78, abs=5e-3)
    diagram = api.bifurcate(spec(), "crankcase", range="3bar:15bar", omega="8000rpm", theta="0deg:60deg")
    found = min((s for s in diagram.special_points if s.type == "fold"), key=lambda s: abs(s.y[0] - fold.theta))
    assert found.param == pytest.approx(fold.crankcase, rel=1e-8)
    assert found.y[0] == pytest.approx(fold.theta, rel=1e-8)
    span = r.spans[0]
    assert span.lowest == fold.crankcase and span.at_theta_max > fold.crankcase


def test_corner_fold_at_the_no_flow_angle():
    """A large clearance puts θ_nf at 20°, where speed lifts the slope: between the speeds at which the
    flow side and the no-flow side of the corner reach dPc/dθ = 0, Pc(θ) has its minimum at the corner."""
    d = design(clearance=5e-6)
    plant = Plant.of(d)
    w = 13000 * RPM
    r = control_curve(d, window(10, 30), [w])
    (fold,) = r.folds
    assert fold.kind == "corner" and fold.theta == plant.theta_nf
    h = 1e-7
    right, left = crankcase_by_hand(d, plant.theta_nf + h, w), crankcase_by_hand(d, plant.theta_nf - h, w)
    assert right > fold.crankcase and left > fold.crankcase
    assert fold.crankcase == pytest.approx(needed_crankcase(d, plant.theta_nf, w), rel=1e-10)


def test_flow_side_slope_at_the_corner_against_secants():
    """The one-sided slope on the flow side of θ_nf, against secants extrapolated in √h."""
    d = design()
    plant = Plant.of(d)
    (c0, c1), _ = plant.flow_side()
    nf = plant.theta_nf
    secant = [(crankcase_by_hand(d, nf + m * 1e-9, 0.0) - crankcase_by_hand(d, nf, 0.0)) / (m * 1e-9) for m in (1, 4, 16)]
    limit = (8 * secant[0] - 6 * secant[1] + secant[2]) / 3
    assert c1 == pytest.approx(limit, rel=1e-6)
    assert abs(c1 - float(plant.jets(nf, 1)[0][1])) > 0.3 * abs(c1)  # the slope does jump


# -- the verdict -----------------------------------------------------------------------------

def test_bundled_compressor_is_controllable_with_its_margin():
    (r,) = control(spec())
    assert r.controllable and r.failure is None
    assert r.envelope.omega_min == pytest.approx(600 * RPM) and r.envelope.theta_max == pytest.approx(26.5 * DEG)
    assert [k.omega / RPM for k in r.curves] == pytest.approx([600, 1950, 3300, 4650, 6000], rel=1e-12)
    assert r.critical.reason == "fold" and r.critical.speed / RPM == pytest.approx(7001.13, abs=0.01)
    assert r.spans[0].at_theta_min / BAR == pytest.approx(8.45572, abs=1e-5)
    assert r.spans[0].at_theta_max / BAR == pytest.approx(4.96526, abs=1e-5)


@pytest.mark.parametrize("changes, theta, where", [
    ({}, (3.0, 26.5), "edge"),                                                    # slope 0 at θ_max
    ({"k": 83.0, "theta_bar": 46 * DEG, "moment": 16.0, "mP": 0.002, "l": 0.0204}, (3.0, 45.0), "interior"),
    ({}, (0.5, 10.0), "unreachable"),                                             # Pc falls to Ps at θ_max
])
def test_fail_speed_brackets_the_change_of_verdict(changes, theta, where):
    d = design(**changes)
    env = window(*theta, rpm_hi=30000)
    r = control_curve(d, env, [])
    f = r.failure
    assert f is not None and f.speed > env.omega_min
    assert (f.reason == "unreachable") == (where == "unreachable")
    if where == "interior":
        assert env.theta_min + 1e-3 < f.theta < env.theta_max - 1e-3
        assert slope_by_hand(d, f.theta, f.speed) == pytest.approx(0.0, abs=1e-9 * BAR)
    assert controllable_at(d, f.speed * (1 - 1e-7), env, near=[f.theta])
    assert not controllable_at(d, f.speed * (1 + 1e-6), env, near=[f.theta])
    assert f.crankcase == pytest.approx(needed_crankcase(d, f.theta, f.speed), rel=1e-10)


def test_verdict_agrees_with_bifurcate_at_the_fail_speed():
    (r,) = control(spec(), omega="600rpm:8000rpm")
    f = r.failure
    assert not r.controllable and f.reason == "fold"
    assert f.speed / RPM == pytest.approx(7001.13, abs=0.01) and f.theta == pytest.approx(26.5 * DEG, rel=1e-14)
    diagram = api.bifurcate(spec(), "crankcase", range="3bar:15bar", omega=f.speed, theta="0deg:60deg")
    found = min((s for s in diagram.special_points if s.type == "fold"), key=lambda s: abs(s.y[0] - f.theta))
    assert found.y[0] == pytest.approx(f.theta, rel=1e-8)
    assert found.param == pytest.approx(f.crankcase, rel=1e-8)


def test_zero_stroke_start_is_unreachable_at_the_lowest_speed():
    (r,) = control(spec(), theta="0deg:26.5deg")
    f = r.failure
    assert f.reason == "unreachable" and f.speed == pytest.approx(600 * RPM) and f.theta == 0.0
    assert f.crankcase > spec().to_design().discharge
    assert f.crankcase == pytest.approx(needed_crankcase(design(), 0.0, 600 * RPM), rel=1e-10)


def test_a_spring_that_needs_less_than_suction_is_unreachable():
    d = design(theta_bar=0.0)  # the spring pulls towards zero stroke: the gas must be helped from below Ps
    (r,) = control(d, omega="600rpm:6000rpm", theta="3deg:26.5deg")
    f = r.failure
    assert f.reason == "unreachable" and f.speed == pytest.approx(600 * RPM)
    assert f.crankcase < d.suction and f.theta == pytest.approx(26.5 * DEG)


# -- API inputs ------------------------------------------------------------------------------

def test_envelope_field_by_field_and_speeds():
    (r,) = control(spec(), omega="1000rpm:2000rpm", speeds="1500rpm,600rpm, 8000 rpm")
    e = r.envelope
    assert (e.omega_min, e.omega_max) == pytest.approx((1000 * RPM, 2000 * RPM))
    assert (e.theta_min, e.theta_max) == pytest.approx((3 * DEG, 26.5 * DEG))  # the spec's window kept
    assert [k.omega / RPM for k in r.curves] == pytest.approx([600, 1500, 8000])
    assert [k.in_envelope for k in r.curves] == [False, True, False]
    assert control(spec(), speeds=[62.8, "1500rpm"])[0].curves[1].omega == pytest.approx(1500 * RPM)


@pytest.mark.parametrize("kwargs, needle", [
    ({"theta": "-1deg:20deg"}, "--theta"),
    ({"theta": "3deg:89.95deg"}, "--theta"),
    ({"speeds": "600rpm,,3000rpm"}, "--speeds"),
    ({"speeds": "3 kg"}, "--speeds"),
    ({"speeds": []}, "--speeds"),
    ({"omega": "6000rpm:600rpm"}, "--omega"),
])
def test_bad_inputs_name_the_option(kwargs, needle):
    with pytest.raises(InputError, match=needle):
        control(spec(), **kwargs)


def test_a_spec_without_gas_is_refused():
    with pytest.raises(InputError, match=r"\[gas\]"):
        control(load_spec(str(CONFIGS / "table1_followers.toml")))


# -- the command line ------------------------------------------------------------------------

def png_size(path):
    data = path.read_bytes()
    assert data[:8] == b"\x89PNG\r\n\x1a\n" and data[12:16] == b"IHDR"
    return struct.unpack(">II", data[16:24])


def test_cli_controllable_writes_csv_and_png(tmp_path):
    result = run(COMPRESSOR, "--out", str(tmp_path))
    assert result.exit_code == 0, result.output
    assert "CONTROLLABLE" in result.stdout and "7001.13 rpm" in result.stdout
    with (tmp_path / "control.csv").open() as fh:
        rows = list(csv.DictReader(fh))
    assert list(rows[0]) == ["omega", "theta", "crankcase", "stable", "displacement", "torque", "power", "gain"]
    assert sorted({float(r["omega"]) for r in rows}) == pytest.approx([w * RPM for w in (600, 1950, 3300, 4650, 6000)])
    assert all(r["stable"] == "1" for r in rows)
    width, height = png_size(tmp_path / "control.png")
    assert width >= 1200 and height >= 700
    from matplotlib.image import imread

    pixels = imread(tmp_path / "control.png")
    assert pixels.shape[:2] == (height, width) and pixels[..., :3].std() > 0.05


def test_cli_fold_exits_1_and_json_is_si(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    result = run(COMPRESSOR, "--omega", "600rpm:8000rpm", "--json")
    assert result.exit_code == 1, result.output
    assert list(tmp_path.iterdir()) == []  # --json without --out: no files
    (doc,) = json.loads(result.stdout)
    keys = {"file", "name", "envelope", "controllable", "reason", "fail_speed", "fail_theta", "fail_crankcase",
            "critical_speed", "margin", "curves", "folds", "span", "suction", "discharge", "no_flow_angle"}
    assert keys <= set(doc)
    assert doc["controllable"] is False and doc["reason"] == "fold"
    assert doc["fail_speed"] == pytest.approx(7001.13 * RPM, abs=0.01 * RPM)
    assert doc["fail_theta"] == pytest.approx(26.5 * DEG) and doc["fail_crankcase"] == pytest.approx(5.59405e5, rel=1e-5)
    assert doc["envelope"]["omega_max"] == pytest.approx(8000 * RPM)
    curve = doc["curves"][-1]
    assert {"omega", "theta", "crankcase", "stable", "displacement", "torque"} <= set(curve)
    assert curve["omega"] == pytest.approx(8000 * RPM) and len(curve["theta"]) == len(curve["crankcase"])
    assert max(curve["displacement"]) == pytest.approx(150.4e-6, rel=1e-3)  # m³/rev
    (fold,) = doc["folds"]
    assert fold["crankcase"] == pytest.approx(5.73505e5, rel=1e-6) and fold["omega"] == pytest.approx(8000 * RPM)
    assert set(doc["span"][0]) >= {"omega", "crankcase_at_theta_min", "crankcase_at_theta_max"}
    assert doc["span"][0]["crankcase_at_theta_min"] == pytest.approx(8.45572e5, rel=1e-6)


def test_cli_no_plot_and_speeds_outside_the_envelope(tmp_path):
    result = run(COMPRESSOR, "--speeds", "600rpm,8000rpm", "--no-plot", "--out", str(tmp_path))
    assert result.exit_code == 0, result.output
    assert sorted(p.name for p in tmp_path.iterdir()) == ["control.csv"]
    assert "8000 rpm outside the envelope" in result.stderr
    assert "23.78°, 5.73505" in result.stdout  # the fold of the 8000 rpm curve


@pytest.mark.parametrize("args, needle", [
    (["--speeds", "600rpm,,3000rpm"], "--speeds"),
    (["--speeds", "3 kg"], "--speeds"),
    (["--speeds", "-600rpm"], "--speeds"),
    (["--theta", "-2deg:20deg"], "--theta"),
    (["--omega", "600rpm"], "--omega"),
])
def test_cli_bad_input_exits_2_with_one_line(args, needle, tmp_path):
    result = run(COMPRESSOR, *args, "--out", str(tmp_path))
    assert result.exit_code == 2, result.output
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("error:") and needle in lines[0]
    assert list(tmp_path.iterdir()) == []


def test_cli_spec_without_gas_exits_2(tmp_path):
    result = run(str(CONFIGS / "table1_followers.toml"), "--out", str(tmp_path))
    assert result.exit_code == 2
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1 and "[gas]" in lines[0] and "table1_followers.toml" in lines[0]


def test_json_run_writes_nothing_and_does_not_import_matplotlib(tmp_path):
    import subprocess
    import sys

    code = ("import sys\nfrom swash.cli import make_app\nsys.argv = ['swash', 'control', %r, '--json']\n"
            "try:\n    make_app(('control',))()\nexcept SystemExit:\n    pass\n"
            "print('MODULES', ' '.join(sorted({m.split('.')[0] for m in sys.modules})))") % COMPRESSOR
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, cwd=tmp_path)
    line = [ln for ln in done.stdout.splitlines() if ln.startswith("MODULES")][-1]
    assert "matplotlib" not in line.split()[1:]
    assert list(tmp_path.iterdir()) == []


def test_several_specs_prefix_their_files(tmp_path):
    other = tmp_path / "stiff.toml"
    other.write_text((CONFIGS / "compressor.toml").read_text().replace('k = "120 N*m/rad"', 'k = "400 N*m/rad"'))
    out = tmp_path / "out"
    result = run(COMPRESSOR, str(other), "--no-plot", "--out", str(out))
    assert result.exit_code == 1  # the stiff spring needs more than Pd at small strokes
    assert sorted(p.name for p in out.iterdir()) == ["compressor_control.csv", "stiff_control.csv"]
    assert "unreachable at 600 rpm" in result.stdout and "above Pd" in result.stdout
