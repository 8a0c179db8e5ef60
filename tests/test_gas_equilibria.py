"""The averaged gas moment in every equilibrium analysis, each against an independent value.

Oracles: the gas-free model (with Ps = Pd = Pc the gas moment vanishes), finite differences
and the model's exact parameter gradient of P*, scipy's brentq on the static moment, the
same fold found by three routes (the check's closed form in ω, continuation in ω and
continuation in Pc), and CoolProp called directly for refrigerant pressures.
"""

from __future__ import annotations

import json
import math
from dataclasses import replace

import numpy as np
import pytest
from scipy.optimize import brentq
from typer.testing import CliRunner

from swash import api
from swash.cli import make_app
from swash.io.spec_files import load_spec
from swash.model import EquilibriumProblem, static_moment, stiffness
from swash.model.gas import _balance_pressure, balance_pressure, balance_pressure_gradient
from swash.model.gas_load import cycle_of

from support import CONFIGS

RPM = math.pi / 30.0
BAR = 1e5
COMPRESSOR = str(CONFIGS / "compressor.toml")
APP = make_app()


def run(*args: str):
    return CliRunner().invoke(APP, list(args))


@pytest.fixture(scope="module")
def design():
    return load_spec(COMPRESSOR).to_design()


def spec_text(**gas) -> str:
    table = {"suction": '"3 bar"', "discharge": '"15 bar"', "crankcase": '"6.5 bar"', "kappa": "1.13",
             "clearance": '"0.5 cm^3"'} | gas
    return ('name = "c"\nmG = 0.5\nrho = 1.5e-4\nr = "35 mm"\nlambda = 1.0\ndelta = 0\nc = 0.2\nk = 120\n'
            'theta_bar = "35 deg"\n[followers]\nn = 7\nmP = "20 g"\nbore = "28 mm"\n[gas]\n'
            + "".join(f"{key} = {value}\n" for key, value in table.items() if value is not None))


def write(tmp_path, text: str, name: str = "c.toml") -> str:
    path = tmp_path / name
    path.write_text(text, encoding="utf-8")
    return str(path)


# -- the equilibrium problem and its derivatives --------------------------------------------

@pytest.mark.parametrize("name", ["omega", "k", "theta_bar", "moment", "lambda", "mP", "crankcase", "suction",
                                  "discharge", "kappa", "clearance", "r"])
def test_the_problem_is_the_static_moment_with_its_derivatives(design, name):
    w = 3000 * RPM
    problem = EquilibriumProblem.for_design(design, w, name)
    p0 = w if name == "omega" else design.lam if name == "lambda" else float(getattr(design, name))

    def f(x, p):
        return static_moment(x, p, design) if name == "omega" else static_moment(x, w, design.with_values(**{name: p}))

    for x in (0.1, 0.3, 0.45):
        assert problem.f(x, p0) == pytest.approx(f(x, p0), rel=1e-13, abs=1e-12)
        assert problem.f_x(x, p0) == pytest.approx(stiffness(x, w, design) if name != "omega" else
                                                   stiffness(x, p0, design), rel=1e-12)
        h = 1e-4 * (abs(p0) or 1.0)
        diff = (f(x, p0 - 2 * h) - 8 * f(x, p0 - h) + 8 * f(x, p0 + h) - f(x, p0 + 2 * h)) / (12 * h)
        assert problem.f_p(x, p0) == pytest.approx(diff, rel=1e-7, abs=1e-9 * abs(problem.f(x, p0)) + 1e-12)
        k = 1e-4
        cross = (problem.f_p(x + k, p0) - problem.f_p(x - k, p0)) / (2 * k)
        assert problem.f_xp(x, p0) == pytest.approx(cross, rel=1e-5, abs=1e-10)


def test_the_crankcase_enters_exactly_and_the_cycle_parameters_as_their_gradient(design):
    problem = EquilibriumProblem.for_design(design, 0.0, "crankcase")
    nar = design.n * math.pi * design.bore**2 / 4 * design.r
    gradient = balance_pressure_gradient(0.3, cycle_of(design))
    for x in (0.05, 0.3, 0.45):
        assert problem.f_p(x, 6e5) == pytest.approx(nar / math.cos(x) ** 2, rel=1e-14)
        assert problem.f_pp(x, 6e5) == 0.0
    for name in ("suction", "discharge", "kappa", "clearance"):
        p = EquilibriumProblem.for_design(design, 0.0, name)
        exact = -nar / math.cos(0.3) ** 2 * float(gradient[name])  # −∂M_gas/∂q = −n a r sec²θ ∂P*/∂q
        assert p.f_p(0.3, float(getattr(design, name))) == pytest.approx(exact, rel=1e-7)


def test_the_lean_balance_pressure_is_the_jet_one(design):
    gas = cycle_of(design)
    theta = np.concatenate([[0.0], np.linspace(0.0, 1.5, 301), [0.036581, 0.0366]])
    lean, jets = _balance_pressure(theta, gas, 1, lean=True), _balance_pressure(theta, gas, 1, lean=False)
    np.testing.assert_allclose(lean[0], jets[0], rtol=1e-14)
    np.testing.assert_allclose(lean[1], jets[1], rtol=1e-11, atol=1e-9)
    np.testing.assert_allclose(balance_pressure(theta, gas, 3)[:2], jets, rtol=1e-14, atol=1e-9)


# -- with no pressure difference, the gas-free model ---------------------------------------

@pytest.fixture(scope="module")
def neutral_pair(design):
    neutral = design.with_values(suction=4e5, discharge=4e5 * (1 + 1e-15), crankcase=4e5)
    plain = replace(design, suction=None, discharge=None, crankcase=None, kappa=None, clearance=None)
    return neutral, plain


def test_no_pressure_difference_is_the_gas_free_model(neutral_pair):
    neutral, plain = neutral_pair
    th = np.linspace(0.0, 1.5, 101)
    np.testing.assert_allclose(static_moment(th, 300.0, neutral), static_moment(th, 300.0, plain), rtol=1e-9,
                               atol=1e-9)
    (a,), (b,) = api.check(neutral, omega="0rpm:9000rpm", theta="1deg:60deg"), api.check(
        plain, omega="0rpm:9000rpm", theta="1deg:60deg")
    da, db = a.as_dict(), b.as_dict()
    for key in ("passed", "reason", "critical_type"):
        assert da[key] == db[key]
    for key in ("fail_speed", "fail_theta", "critical_speed", "critical_theta", "theta_at_min", "min_stiffness"):
        assert (da[key] is None) == (db[key] is None) and (da[key] is None or da[key] == pytest.approx(db[key],
                                                                                                       rel=1e-8))
    fa = api.bifurcate(neutral, "omega", range="0rpm:9000rpm", theta="0deg:89deg").special_points
    fb = api.bifurcate(plain, "omega", range="0rpm:9000rpm", theta="0deg:89deg").special_points
    assert [s.type for s in fa] == [s.type for s in fb]
    np.testing.assert_allclose([s.param for s in fa], [s.param for s in fb], rtol=1e-8)
    (ra,), (rb,) = (api.simulate(x, omega="2000rpm", t_end=0.5, theta0="15deg") for x in (neutral, plain))
    assert ra.summary.final_theta == pytest.approx(rb.summary.final_theta, rel=1e-7)


# -- one fold, three routes -----------------------------------------------------------------

def test_the_check_fold_is_the_continuation_fold_in_speed_and_in_crankcase(design):
    setting = design.with_values(crankcase=5.8 * BAR)
    (report,) = api.check(setting, omega="600rpm:9000rpm", theta="1deg:40deg")
    r = report.as_dict()
    assert r["reason"] == "fold" and r["critical_type"] == "fold"
    w_fold, t_fold = r["critical_speed"], r["critical_theta"]
    in_speed = api.bifurcate(setting, "omega", range="0rpm:9000rpm", theta="0deg:60deg").special_points
    (fold,) = [s for s in in_speed if s.type == "fold"]
    assert fold.param == pytest.approx(w_fold, rel=1e-10) and fold.y[0] == pytest.approx(t_fold, abs=1e-9)
    in_pressure = api.bifurcate(design, "crankcase", range="3bar:15bar", omega=w_fold, theta="0deg:60deg")
    (fold,) = [s for s in in_pressure.special_points if s.type == "fold"]
    assert fold.param == pytest.approx(5.8 * BAR, rel=1e-10) and fold.y[0] == pytest.approx(t_fold, abs=1e-9)
    # and the fold is where f = f_θ = 0
    assert abs(static_moment(t_fold, w_fold, setting)) < 1e-9 and abs(stiffness(t_fold, w_fold, setting)) < 1e-6


@pytest.mark.slow
def test_the_operating_angle_is_the_root_of_the_static_moment(design):
    (report,) = api.check(design, omega="600rpm:6000rpm")
    r = report.as_dict()
    assert r["passed"]
    for w, theta in ((600 * RPM, r["theta_at_min"]), (6000 * RPM, r["theta_at_max"])):
        root = brentq(lambda t: static_moment(t, w, design), math.radians(3), math.radians(26.5), xtol=1e-15)
        assert theta == pytest.approx(root, abs=1e-11)
    rest = brentq(lambda t: static_moment(t, 0.0, design), 0.0, math.radians(35), xtol=1e-15)
    (run_,) = api.simulate(design, omega="0rpm", t_end=2.0, forcing="averaged")
    assert run_.summary.equilibrium == pytest.approx(rest, abs=1e-9)
    assert run_.summary.final_theta == pytest.approx(rest, abs=1e-6)


@pytest.mark.slow
def test_the_map_fold_curve_crosses_where_continuation_folds(design):
    m = api.stability_map(design, "crankcase:4bar:9bar", "omega:0rpm:9000rpm", grid=8)
    ((pc, w, theta),) = m.folds.crossings("y", 8000 * RPM)
    (fold,) = api.bifurcate(design, "crankcase", range="3bar:15bar", omega=8000 * RPM,
                            theta="0deg:60deg").special_points
    assert pc == pytest.approx(fold.param, rel=1e-10) and theta == pytest.approx(fold.y[0], abs=1e-9)


@pytest.mark.slow
def test_a_map_in_a_nonlinear_cycle_parameter_traces_folds(design):
    m = api.stability_map(design, "suction:2bar:5bar", "k:60:200", grid=6, fold_speed="6000rpm")
    assert m.folds.curves
    c = m.folds.curves[0]
    i = len(c.x) // 2
    d = design.with_values(suction=float(c.x[i]), k=float(c.y[i]))
    w = 6000 * RPM
    assert abs(static_moment(c.theta[i], w, d)) < 1e-8 and abs(stiffness(c.theta[i], w, d)) < 1e-5


@pytest.mark.slow
def test_tolerance_with_gas_agrees_with_a_loop_of_checks(design):
    from swash.analyses.tolerance.sampling import Plan, draw, sample_columns
    from swash.io import options

    found = options.variations(["clearance=30%", "crankcase=0.6bar", "k=10%"], design, "normal")
    result = api.tolerance(design, list(found), samples=300, seed=3)
    plan = Plan(design, found, result.envelope, 300, 3, 65536)
    cols = sample_columns(design, found, draw(plan, 0, 300), 300)
    fails = 0
    for i in range(300):
        values = {name: float(cols[name][i]) for name in ("clearance", "crankcase", "k")}
        if min(values.values()) <= 0.0:  # non-physical: a failure without a check
            fails += 1
            continue
        (report,) = api.check(design.with_values(**values))
        fails += not report.passed
    assert result.failures == fails and 0 < fails < 300


# -- specs and options ---------------------------------------------------------------------

@pytest.mark.parametrize("text, needle", [
    (spec_text().replace("[followers]\nn = 7\nmP = \"20 g\"\nbore = \"28 mm\"\n", ""), "[gas] needs a [followers]"),
    (spec_text().replace('bore = "28 mm"\n', ""), "with `bore`"),
    (spec_text().replace('"28 mm"', '"31 mm"'), "`followers.bore` must fit on the pitch circle"),
    (spec_text(discharge='"2 bar"'), "`discharge` must be above `suction`"),
    (spec_text(kappa="1.8"), "`gas.kappa`"),
    (spec_text(clearance='"0 cc"'), "`gas.clearance`"),
    (spec_text(suction=None), "`suction` is missing"),
    (spec_text(crankcase='"3 kg"'), "`gas.crankcase`"),
    (spec_text(refrigerant='"R134a"'), "not both"),
    (spec_text(suction=None, discharge=None, refrigerant='"R134a"', evaporating='"0 degC"'), "`condensing` is missing"),
    (spec_text(suction=None, discharge=None, refrigerant='"R999"', evaporating='"0 degC"', condensing='"50 degC"'),
     "`gas.refrigerant`: unknown fluid 'R999'"),
    (spec_text(suction=None, discharge=None, refrigerant='"R134a"', evaporating='"40 degC"', condensing='"30 degC"'),
     "`condensing` must be above `evaporating`"),
    (spec_text(suction=None, discharge=None, refrigerant='"R134a"', evaporating='"0 degC"', condensing='"110 degC"'),
     "critical point"),
    (spec_text() + "[operating]\ntheta_min = \"-2 deg\"\n", "`operating.theta_min` must be >= 0 deg with [gas]"),
])
def test_bad_gas_specs_are_refused_naming_the_field(tmp_path, text, needle):
    done = run("check", write(tmp_path, text))
    assert done.exit_code == 2 and "Traceback" not in done.output, done.output
    lines = done.stderr.strip().splitlines()
    assert len(lines) == 1 and needle in lines[0], lines


@pytest.mark.parametrize("args, needle", [
    (["check", "--theta", "-5deg:20deg"], "must not go below 0 deg with [gas]"),
    (["bifurcate", "--param", "omega", "--theta", "-5deg:20deg"], "must not go below 0 deg with [gas]"),
    (["simulate", "--omega", "1000rpm", "--theta0", "-1deg", "--t-end", "0.1"], "--theta0 must be >= 0 deg with [gas]"),
    (["map", "--x", "kappa:1:1.3", "--y", "clearance:0.2cc:1cc"], "has no fold curves to trace"),
])
def test_options_outside_the_gas_model_are_refused(args, needle):
    done = run(args[0], COMPRESSOR, *args[1:])
    assert done.exit_code == 2, done.output
    assert needle in done.stderr and len(done.stderr.strip().splitlines()) == 1, done.stderr


def test_commands_that_need_the_crankcase_pressure_say_so(tmp_path):
    path = write(tmp_path, spec_text(crankcase=None))
    for args in (["check", path], ["simulate", path, "--omega", "1000rpm", "--t-end", "0.1"],
                 ["bifurcate", path, "--param", "omega"]):
        done = run(*args)
        assert done.exit_code == 2 and "`gas.crankcase` is needed" in done.stderr, done.output
    swept = run("bifurcate", path, "--param", "crankcase", "--range", "4bar:9bar", "--omega", "3000rpm", "--json")
    assert swept.exit_code == 0 and json.loads(swept.stdout)[0]["param"] == "crankcase"


def test_refrigerant_pressures_are_coolprop_saturation_pressures(tmp_path):
    from CoolProp.CoolProp import PropsSI

    for fluid, written in (("R1234yf", "r1234yf"), ("R134a", "R134a"), ("CarbonDioxide", "R744")):
        text = spec_text(suction=None, discharge=None, refrigerant=f'"{written}"', evaporating='"0 degC"',
                         condensing='"25 degC"')
        d = load_spec(write(tmp_path, text)).to_design()
        assert d.suction == pytest.approx(PropsSI("P", "T", 273.15, "Q", 1, fluid), rel=1e-12)
        assert d.discharge == pytest.approx(PropsSI("P", "T", 298.15, "Q", 0, fluid), rel=1e-12)
    text = spec_text(suction=None, discharge=None, refrigerant='"R1234yf"', evaporating='"0 degC"',
                     condensing='"50 degC"')
    d = load_spec(write(tmp_path, text)).to_design()
    assert (round(d.suction / BAR, 3), round(d.discharge / BAR, 3)) == (3.159, 13.023)  # MODEL.md's figures


def test_without_coolprop_the_message_says_what_to_install(tmp_path, monkeypatch):
    import sys

    from swash.io import refrigerant

    refrigerant._names.cache_clear()
    monkeypatch.setitem(sys.modules, "CoolProp", None)
    text = spec_text(suction=None, discharge=None, refrigerant='"R134a"', evaporating='"0 degC"',
                     condensing='"50 degC"')
    done = run("check", write(tmp_path, text))
    refrigerant._names.cache_clear()
    assert done.exit_code == 2 and 'pip install "swash[refrigerant]"' in done.stderr, done.output


def test_the_bundled_compressor(design):
    assert design.n * math.pi * design.bore**2 / 4 * 2 * design.r * math.tan(math.radians(26.5)) == pytest.approx(
        150.4e-6, rel=1e-3)
    done = run("check", COMPRESSOR, "--json")
    assert done.exit_code == 0 and json.loads(done.stdout)[0]["passed"]
    done = run("check", COMPRESSOR, "--theta", "3deg:15deg", "--json")  # it runs at 15.6° at 600 rpm
    doc = json.loads(done.stdout)[0]
    assert done.exit_code == 1 and doc["reason"] == "outside_window"
    assert doc["fail_theta"] == pytest.approx(math.radians(15.57), abs=1e-4)


@pytest.mark.slow
def test_a_run_up_that_loses_its_branch_tracks_no_angle_outside_the_model(tmp_path):
    """At Pc = 4 bar the gas opens the plate past 89.9° on the way up: the quasi-static equilibrium the
    summary follows is lost (reported), not chased by Newton out of the gas cycle's range. A 2 s ramp
    samples the speeds as a slow one does (501 samples either way) in a tenth of the steps, and is the
    case an unbounded Newton fails on (an overflow in the cycle's polytrope)."""
    import warnings

    spec = tmp_path / "open.toml"
    spec.write_text((CONFIGS / "compressor.toml").read_text().replace('crankcase = "6.5 bar"', 'crankcase = "4 bar"'))
    with warnings.catch_warnings():
        warnings.simplefilter("error", RuntimeWarning)
        (run,) = api.simulate([load_spec(str(spec))], "600rpm:6000rpm", ramp_time="2s", theta0="35.42deg",
                              forcing="averaged", samples=501)
    assert run.summary.status == "model limit" and run.summary.tracked is None
    assert run.summary.branch_lost_speed is not None and run.summary.branch_lost_speed < 600 * math.pi / 30 * 10
