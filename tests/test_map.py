"""`swash map`: the verdict grid against swash.check, the fold curves against one-parameter
continuation and the fold conditions, cusps, the Λδ = 1 line, and the command line."""

from __future__ import annotations

import csv
import json
import math
import subprocess
import sys

import numpy as np
import pytest
import typer
from typer.testing import CliRunner

from swash.api import bifurcate
from swash import api
from swash.analyses.check import check
from swash.analyses.envelope import Envelope
from swash.analyses.stability_map import Axis, dal_one_curves, design_at, fold_curves, stability_map, verdict_grid
from swash.cli.map import command as map_command
from swash.errors import InputError
from swash.model import EquilibriumProblem, dal_value, static_moment
from swash.model.basis import basis
from swash.model.polynomial import parameter_coefficients


def coefficients_2d(d, omega, x, y):
    return parameter_coefficients(d, omega, (x, y))

from support import CONFIGS, table1

RPM = math.pi / 30.0
DELTA0 = str(CONFIGS / "table1_delta0.toml")
DELTA1 = str(CONFIGS / "table1_delta1.yaml")
FOLLOWERS = str(CONFIGS / "table1_followers.toml")
ENV = Envelope(0.0, 1500 * RPM, 0.0, math.radians(30.0))
W_AXIS = Axis("omega", 0.0, 1500 * RPM)


def followers_design(**extra):
    return table1(1.0, delta=0, n=7, mP=0.02, **extra)


def folds_of(d, param, p_range=None, omega=None):
    """The fold parameter values of the one-parameter diagram (bifurcate)."""
    diagram = bifurcate(d, param, p_range, None, omega)
    return sorted(s.param for s in diagram.special_points if s.type == "fold")


def f_terms(d, omega, theta):
    """f, f_θ, f_θθ of eq. 10/11 at one design and speed, and the size of their terms."""
    prob = EquilibriumProblem.for_design(d, omega, "k")  # any parameter: evaluated at the design's own
    p = d.k
    g, g1, g2 = (np.array(row) for row in basis(np.array(theta), 2))
    coef = prob.a[:, 0] + p * prob.a[:, 1] + p * p * prob.a[:, 2]
    size = [float(np.sum(np.abs(coef * gi))) for gi in (g, g1, g2)]
    return float(prob.f(theta, p)), float(prob.f_x(theta, p)), float(prob.f_xx(theta, p)), size


# --- the two-parameter static moment ---------------------------------------------------

PAIRS = [
    ("lambda", "omega", table1(1.0, delta=1)),
    ("k", "omega", table1(1.0, delta=0)),
    ("rho", "mG", table1(1.0, delta=1)),
    ("lambda", "r", followers_design()),
    ("l", "r", followers_design()),
    ("mP", "lambda", followers_design()),
    ("theta_bar", "moment", table1(0.9, delta=1)),
]


RANGES = {
    "omega": (0.0, 3000 * RPM), "lambda": (0.5, 1.5), "l": (0.02, 0.05), "r": (0.02, 0.05), "k": (0.5, 4.0),
    "theta_bar": (-0.5, 0.8), "rho": (0.0, 3e-4), "mG": (0.2, 1.0), "moment": (-1.0, 1.0), "mP": (0.0, 0.05),
}


@pytest.mark.parametrize("x, y, d", PAIRS, ids=[f"{x}-{y}" for x, y, _ in PAIRS])
def test_coefficients_2d_reproduce_the_static_moment(x, y, d):
    rng = np.random.default_rng(7)
    w_fixed = 900 * RPM
    a = coefficients_2d(d, w_fixed, x, y)
    for _ in range(20):
        xv, yv, th = rng.uniform(*RANGES[x]), rng.uniform(*RANGES[y]), rng.uniform(-1.4, 1.4)
        dd, w = design_at(d, x, xv, y, yv)
        powers = np.array([[xv**i * yv**m for m in range(3)] for i in range(3)])
        f = float(np.einsum("jim,im,j->", a, powers, np.array(basis(np.array(th), 0)[0])))
        ref = float(static_moment(th, w_fixed if w is None else w, dd))
        assert f == pytest.approx(ref, rel=1e-11, abs=1e-12)


# --- fold curves against one-parameter continuation ----------------------------------

@pytest.mark.parametrize("lam", [0.6, 0.8, 0.95, 1.0, 1.1, 1.2, 1.4])
def test_lambda_omega_fold_curves_cross_at_the_bifurcate_folds(lam):
    """Table 1, δ = 1 (Fig. 7 at λ = 1: 494.1, 550.1, 608.8 rpm)."""
    d = table1(1.0, delta=1)
    folds = fold_curves(d, Axis("lambda", 0.5, 1.5), W_AXIS)
    crossing = [w for _, w, _ in folds.crossings("x", lam)]
    expected = folds_of(d.with_values(**{"lambda": lam}), "omega")
    assert len(crossing) == len(expected) >= 1, (crossing, expected)
    assert np.allclose(sorted(crossing), expected, rtol=1e-9, atol=0), f"λ = {lam}"
    if lam == 1.0:
        assert np.allclose(np.array(crossing) / RPM, [494.1, 550.1, 608.8], atol=0.05)


@pytest.mark.parametrize("k", [0.7, 1.5, 2.0, 3.0, 3.9])
def test_k_omega_fold_curves_cross_at_the_bifurcate_folds(k):
    d = table1(1.0, delta=1)
    folds = fold_curves(d, Axis("k", 0.5, 4.0), W_AXIS)
    crossing = sorted(w for _, w, _ in folds.crossings("x", k))
    expected = folds_of(d.with_values(k=k), "omega")
    assert len(crossing) == len(expected) > 0
    assert np.allclose(crossing, expected, rtol=1e-9, atol=0), f"k = {k}"


def test_k_omega_crossing_of_a_speed_line_gives_the_k_folds():
    """Crossings of a line of constant ω (the eliminated axis) against bifurcate in k."""
    d = table1(1.0, delta=1)
    folds = fold_curves(d, Axis("k", 0.5, 4.0), W_AXIS)
    w = 600 * RPM
    crossing = sorted(k for k, _, _ in folds.crossings("y", w))
    expected = folds_of(d, "k", (0.5, 4.0), omega=w)
    assert len(crossing) == len(expected) > 0
    assert np.allclose(crossing, expected, rtol=1e-9, atol=0)


def test_lambda_rho_map_at_a_fixed_speed_matches_both_one_parameter_sweeps():
    d = table1(1.0, delta=0)
    w = 1500 * RPM
    x, y = Axis("lambda", 0.3, 1.5), Axis("rho", 0.0, 3e-4)
    folds = fold_curves(d, x, y, omega=w)
    assert folds.curves
    for lam in (0.4, 0.55, 0.9):
        crossing = sorted(r for _, r, _ in folds.crossings("x", lam))
        expected = folds_of(d.with_values(**{"lambda": lam}), "rho", (0.0, 3e-4), omega=w)
        assert np.allclose(crossing, expected, rtol=1e-9, atol=0), f"λ = {lam}"
    for rho in (0.5e-4, 1.2e-4):
        crossing = sorted(lam for lam, _, _ in folds.crossings("y", rho))
        expected = folds_of(d.with_values(rho=rho), "lambda", (0.3, 1.5), omega=w)
        assert np.allclose(crossing, expected, rtol=1e-9, atol=0), f"ρ = {rho}"


FOLD_CASES = [
    ("lambda", "omega", table1(1.0, delta=1), None, (0.5, 1.5), (0.0, 1500 * RPM)),
    ("k", "omega", table1(1.0, delta=0), None, (0.5, 4.0), (0.0, 3000 * RPM)),
    ("omega", "theta_bar", table1(1.0, delta=0), None, (0.0, 3000 * RPM), (-0.5, 0.8)),
    ("lambda", "rho", table1(1.0, delta=0), 1500 * RPM, (0.3, 1.5), (0.0, 3e-4)),
    ("lambda", "r", table1(1.0, delta=1), 800 * RPM, (0.5, 1.5), (0.02, 0.05)),
    ("l", "r", table1(1.0, delta=1), 800 * RPM, (0.02, 0.05), (0.02, 0.05)),
    ("l", "r", followers_design(), 3000 * RPM, (0.02, 0.05), (0.02, 0.05)),  # quadratic in both
    ("mP", "lambda", followers_design(), 3000 * RPM, (0.0, 0.05), (0.5, 1.5)),
    ("theta_bar", "moment", table1(1.0, delta=1), 600 * RPM, (-0.5, 0.8), (-1.0, 1.0)),
    ("k", "omega", table1(1.0, delta=1, theta_bar=0.0), None, (0.5, 4.0), (0.0, 1500 * RPM)),  # symmetric
]


@pytest.mark.parametrize("x, y, d, w, xr, yr", FOLD_CASES, ids=[f"{c[0]}-{c[1]}-{i}" for i, c in enumerate(FOLD_CASES)])
def test_every_fold_curve_point_is_a_fold(x, y, d, w, xr, yr):
    folds = fold_curves(d, Axis(x, *xr), Axis(y, *yr), omega=w)
    assert folds.curves, "no fold curve in the window"
    for c in folds.curves:
        assert np.all((c.x >= xr[0] - 1e-12 * abs(xr[1])) & (c.x <= xr[1] * (1 + 1e-12) + 1e-300))
        assert np.all((c.y >= yr[0] - 1e-12 * abs(yr[1])) & (c.y <= yr[1] * (1 + 1e-12) + 1e-300))
        for xv, yv, th in zip(c.x, c.y, c.theta):
            dd, speed = design_at(d, x, xv, y, yv)
            f, f1, _, size = f_terms(dd, w if speed is None else speed, th)
            assert abs(f) <= 1e-12 * size[0], (xv, yv, th)
            assert abs(f1) <= 1e-10 * size[1], (xv, yv, th)


CUSP_CASES = [
    ("lambda", "omega", table1(1.0, delta=1), None, (0.5, 1.5), (0.0, 1500 * RPM), 1),
    ("theta_bar", "omega", table1(1.0, delta=1), None, (-1.0, 1.0), (0.0, 1500 * RPM), 2),
    ("moment", "omega", table1(1.0, delta=1), None, (-1.0, 1.0), (0.0, 1500 * RPM), 1),
    ("k", "lambda", table1(1.0, delta=1), 600 * RPM, (0.5, 4.0), (0.5, 1.5), 1),
]


@pytest.mark.parametrize("x, y, d, w, xr, yr, count", CUSP_CASES, ids=[f"{c[0]}-{c[1]}" for c in CUSP_CASES])
def test_cusps_satisfy_the_cusp_conditions(x, y, d, w, xr, yr, count):
    folds = fold_curves(d, Axis(x, *xr), Axis(y, *yr), omega=w)
    assert len(folds.cusps) == count
    for cusp in folds.cusps:
        assert cusp.type == "cusp"
        dd, speed = design_at(d, x, cusp.x, y, cusp.y)
        f, f1, f2, size = f_terms(dd, w if speed is None else speed, cusp.theta)
        assert abs(f) <= 1e-12 * size[0] and abs(f1) <= 1e-10 * size[1] and abs(f2) <= 1e-8 * size[2]


def test_theta_bar_cusps_are_mirror_images():
    """θ → −θ maps the design at θ̄ to the one at −θ̄ (k(θ − θ̄) odd, G odd)."""
    folds = fold_curves(table1(1.0, delta=1), Axis("theta_bar", -1.0, 1.0), W_AXIS)
    (a, b) = folds.cusps
    assert a.x == pytest.approx(-b.x, rel=1e-10) and a.y == pytest.approx(b.y, rel=1e-10)
    assert a.theta == pytest.approx(-b.theta, rel=1e-10)


def test_fold_curves_do_not_depend_on_the_grid():
    d = table1(1.0, delta=1)
    x = Axis("lambda", 0.5, 1.5)
    coarse = stability_map(d, x, W_AXIS, ENV, n=11)
    fine = stability_map(d, x, W_AXIS, ENV, n=301)
    assert len(coarse.folds.curves) == len(fine.folds.curves) > 0
    for a, b in zip(coarse.folds.curves, fine.folds.curves):
        assert np.array_equal(a.x, b.x) and np.array_equal(a.y, b.y) and np.array_equal(a.theta, b.theta)
    assert coarse.folds.cusps == fine.folds.cusps
    # and they are no contour of a grid: the curves pass between the grid lines
    xs = coarse.grid.x
    assert not np.all(np.isin(np.concatenate([c.x for c in coarse.folds.curves]), xs))


# --- the Λδ = 1 line ---------------------------------------------------------------------

def test_dal_one_lines_of_figs_3_and_4():
    """Λ0 = 1 at λ = 3/7 and 4/7 (Fig. 3), Λ1 = 1 at λ = 1.2035 (Fig. 4)."""
    x = Axis("lambda", 0.3, 1.5)
    lines0 = dal_one_curves(table1(1.0, delta=0), x, W_AXIS)
    assert sorted(float(np.mean(c.x)) for c in lines0) == pytest.approx([3 / 7, 4 / 7], abs=1e-10)
    (line1,) = dal_one_curves(table1(1.0, delta=1), x, W_AXIS)
    assert np.allclose(line1.x, 1.2034898, atol=1e-7)
    assert line1.y.min() == 0.0 and line1.y.max() == pytest.approx(1500 * RPM)


def test_dal_one_curve_in_a_lambda_rho_plane():
    d = table1(1.0, delta=0)
    (curve,) = dal_one_curves(d, Axis("lambda", 0.3, 1.5), Axis("rho", 0.0, 3e-4))
    for lam, rho in zip(curve.x, curve.y):
        assert dal_value(d.with_values(**{"lambda": lam, "rho": rho})) == pytest.approx(1.0, abs=1e-12)
    assert curve.y.max() == pytest.approx(d.mG * d.r**2 / 4, rel=1e-6)  # ρ = m_G l (r − l) peaks at l = r/2


def test_no_dal_line_when_no_axis_changes_it():
    assert dal_one_curves(table1(1.0, delta=1), Axis("k", 0.5, 4.0), W_AXIS) == ()


# --- the verdict grid against swash.check ---------------------------------------------

def assert_grid_matches_check(d, grid, x, y, env, points):
    for i, j in points:
        dd, speed = design_at(d, x.param, grid.x[i], y.param, grid.y[j])
        e = env if speed is None else Envelope(min(env.omega_min, speed), speed, env.theta_min, env.theta_max)
        (ref,) = check([dd], e)
        assert bool(grid.passed[j, i]) == ref.passed, (grid.x[i], grid.y[j], ref)
        assert grid.reason[j, i] == ref.reason, (grid.x[i], grid.y[j], ref)


def sample_points(grid, count=40, seed=3):
    """Random points, and points on both sides of every pass/fail edge of a few rows and columns."""
    rng = np.random.default_rng(seed)
    n = len(grid.x)
    pts = {(int(a), int(b)) for a, b in rng.integers(0, n, size=(count, 2))}
    for i in range(0, n, max(1, n // 5)):
        col = grid.passed[:, i].astype(int)
        for j in np.flatnonzero(np.diff(col)):
            pts |= {(i, int(j)), (i, int(j) + 1)}
        row = grid.passed[i, :].astype(int)
        for k in np.flatnonzero(np.diff(row)):
            pts |= {(int(k), i), (int(k) + 1, i)}
    return sorted(pts)


def test_speed_axis_grid_matches_check_on_omega_min_to_omega():
    d = table1(1.0, delta=1)
    x = Axis("lambda", 0.5, 1.5)
    grid = verdict_grid(d, x, W_AXIS, ENV, 41)
    assert 0.1 < grid.passed.mean() < 0.9
    assert {"leaves_window", "fold"} <= set(grid.reason[~grid.passed])
    assert_grid_matches_check(d, grid, x, W_AXIS, ENV, sample_points(grid))


def test_speed_axis_on_x_and_below_omega_min():
    """ω on the x axis, and an envelope that starts above the axis' lower end."""
    d = table1(1.0, delta=0)
    # the plate leans back from θ̄ = 20° as ω grows: below 300 rpm some points are already
    # inside this window, others not yet
    env = Envelope(300 * RPM, 1500 * RPM, math.radians(10.0), math.radians(19.5))
    x, y = Axis("omega", 0.0, 3000 * RPM), Axis("k", 0.5, 4.0)
    grid = verdict_grid(d, x, y, env, 31)
    low = grid.x < env.omega_min
    assert 0.05 < grid.passed[:, low].mean() < 0.95 and 0.05 < grid.passed[:, ~low].mean() < 0.95
    assert_grid_matches_check(d, grid, x, y, env, sample_points(grid))


def test_grid_without_a_speed_axis_matches_check():
    d = table1(1.0, delta=0)
    x, y = Axis("lambda", 0.3, 1.5), Axis("rho", 0.0, 3e-4)
    grid = verdict_grid(d, x, y, ENV, 25)
    assert 0.1 < grid.passed.mean() < 0.9
    assert_grid_matches_check(d, grid, x, y, ENV, sample_points(grid))


def test_grid_in_the_lambda_r_plane_matches_check():
    """λ is swept at the swept r: l = λ r at every point."""
    d = followers_design()
    x, y = Axis("lambda", 0.5, 1.5), Axis("r", 0.02, 0.05)
    grid = verdict_grid(d, x, y, ENV, 21)
    assert 0.05 < grid.passed.mean() < 0.95
    assert_grid_matches_check(d, grid, x, y, ENV, sample_points(grid))


def test_grid_with_followers_matches_check():
    d = followers_design()
    x, y = Axis("mP", 0.0, 0.05), Axis("omega", 0.0, 3000 * RPM)
    grid = verdict_grid(d, x, y, ENV, 21)
    assert_grid_matches_check(d, grid, x, y, ENV, sample_points(grid))


# --- library errors ----------------------------------------------------------------------

@pytest.mark.parametrize("x, y, d, match", [
    (Axis("lambda", 0.5, 1.5), Axis("lambda", 0.6, 1.2), table1(), "different parameters"),
    (Axis("lambda", 0.5, 1.5), Axis("l", 0.01, 0.05), table1(), "arm length"),
    (Axis("mP", 0.0, 0.05), W_AXIS, table1(), "followers"),
    (Axis("k", 0.0, 4.0), W_AXIS, table1(), "k must be > 0"),
    (Axis("lambda", 0.5, 1.5), W_AXIS, table1(k=0.0), "bias spring"),
])
def test_stability_map_rejects_bad_axes(x, y, d, match):
    with pytest.raises(InputError, match=match):
        api.stability_map(d, x, y, grid=5)


# --- command line ---------------------------------------------------------------------

def make_app() -> typer.Typer:
    app = typer.Typer(add_completion=False, pretty_exceptions_enable=False)
    app.command("map")(map_command)

    @app.command()
    def other() -> None:  # a second command, so that `map` is invoked by name as in swash
        """Unused."""

    return app


def run(*args: str):
    return CliRunner().invoke(make_app(), ["map", *args])


def read_csv(path):
    with open(path, newline="", encoding="utf-8") as fh:
        return list(csv.reader(fh))


def test_cli_writes_the_files_and_json(tmp_path):
    res = run(DELTA1, "--x", "lambda:0.5:1.5", "--y", "omega:0rpm:1500rpm", "--grid", "30",
              "--out", str(tmp_path), "--json")
    assert res.exit_code == 0, res.output
    (doc,) = json.loads(res.stdout)
    assert {"file", "name", "x", "y", "envelope", "grid", "folds", "cusps"} <= set(doc)
    assert doc["x"] == {"param": "lambda", "lo": 0.5, "hi": 1.5, "cut": None}
    assert doc["y"]["param"] == "omega" and doc["y"]["hi"] == pytest.approx(1500 * RPM)
    assert doc["envelope"]["theta_max"] == pytest.approx(math.radians(30))
    assert doc["grid"]["n"] == 30
    assert {"curve", "x", "y", "theta"} <= set(doc["folds"][0])
    assert [c["type"] for c in doc["cusps"]] == ["cusp"]
    assert doc["cusps"][0]["x"] == pytest.approx(0.74157, abs=1e-5)

    grid = read_csv(tmp_path / "grid.csv")
    assert grid[0] == ["lambda", "omega", "passed", "reason"]
    assert len(grid) == 1 + 30 * 30
    passed = [int(r[2]) for r in grid[1:]]
    assert np.mean(passed) == pytest.approx(doc["grid"]["passed_fraction"])
    assert all((r[3] == "") == (r[2] == "1") for r in grid[1:])
    assert {r[3] for r in grid[1:]} - {""} <= {"fold", "loses_stability", "leaves_window", "outside_window"}
    folds = read_csv(tmp_path / "folds.csv")
    assert folds[0] == ["curve", "lambda", "omega", "theta"]
    assert len(folds) - 1 == sum(len(c["x"]) for c in doc["folds"])
    cusps = read_csv(tmp_path / "cusps.csv")
    assert cusps[0] == ["type", "lambda", "omega", "theta"] and cusps[1][0] == "cusp"
    assert (tmp_path / "map.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert read_csv(tmp_path / "dal_one.csv")[0] == ["curve", "lambda", "omega"]


def test_cli_table_output_and_fixed_speed(tmp_path):
    res = run(DELTA0, "--x", "lambda:0.3:1.5", "--y", "rho:0:3e-4 kg*m^2", "--grid", "12",
              "--fold-speed", "1500rpm", "--out", str(tmp_path))
    assert res.exit_code == 0, res.output
    assert "fold curves" in res.stdout and "1500 rpm" in res.stdout and "wrote" in res.stdout


def test_cli_units_and_envelope_options(tmp_path):
    res = run(FOLLOWERS, "--x", "mP:0g:50g", "--y", "omega:0rpm:3000rpm", "--grid", "8", "--theta", "0deg:25deg",
              "--omega", "100rpm:2000rpm", "--out", str(tmp_path), "--json")
    assert res.exit_code == 0, res.output
    (doc,) = json.loads(res.stdout)
    assert doc["x"]["hi"] == pytest.approx(0.05)
    assert doc["envelope"]["omega_min"] == pytest.approx(100 * RPM)
    assert doc["envelope"]["theta_max"] == pytest.approx(math.radians(25))


@pytest.mark.parametrize("args, option", [
    (["--x", "foo:0:1", "--y", "omega:0rpm:100rpm"], "--x"),
    (["--x", "lambda", "--y", "omega:0rpm:100rpm"], "--x"),
    (["--x", "lambda:1.5:0.5", "--y", "omega:0rpm:100rpm"], "--x"),
    (["--x", "lambda:0:1.5", "--y", "omega:0rpm:100rpm"], "--x"),
    (["--x", "lambda:0.5:1.5", "--y", "omega:-10rpm:1500rpm"], "--y"),
    (["--x", "lambda:0.5:1.5", "--y", "omega:0kg:1kg"], "--y"),
    (["--x", "lambda:0.5:1.5", "--y", "lambda:0.6:0.9"], "--y"),
    (["--x", "mP:0:0.05", "--y", "omega:0rpm:100rpm"], "--x"),
    (["--x", "k:0:4", "--y", "omega:0rpm:100rpm"], "--x"),
    (["--x", "theta_bar:0deg:95deg", "--y", "omega:0rpm:100rpm"], "--x"),
    (["--x", "lambda:0.5:1.5", "--y", "omega:0rpm:100rpm", "--grid", "1"], "--grid"),
    (["--x", "lambda:0.5:1.5", "--y", "omega:0rpm:100rpm", "--fold-speed", "500rpm"], "--fold-speed"),
    (["--x", "lambda:0.5:1.5", "--y", "rho:0:1e-3", "--fold-speed", "-5rpm"], "--fold-speed"),
    (["--x", "lambda:0.5:1.5", "--y", "omega:0rpm:100rpm", "--theta", "0deg:100deg"], "--theta"),
    (["--x", "lambda:0.5:1.5", "--y", "omega:0rpm:100rpm", "--omega", "10rpm:5rpm"], "--omega"),
])
def test_cli_bad_input_exits_2_naming_the_option(tmp_path, args, option):
    res = run(DELTA1, *args, "--out", str(tmp_path))
    assert res.exit_code == 2, res.output
    lines = [line for line in res.stderr.splitlines() if line.strip()]
    assert len(lines) == 1 and lines[0].startswith("error:") and option in lines[0], res.stderr
    assert not list(tmp_path.iterdir()), "no file is written on bad input"


def test_cli_missing_axis_is_a_usage_error(tmp_path):
    res = run(DELTA1, "--x", "lambda:0.5:1.5", "--out", str(tmp_path))
    assert res.exit_code == 2 and "--y" in res.stderr


def test_library_does_not_import_the_cli_or_matplotlib():
    code = ("import sys, swash.analyses.stability_map; "
            "print(sorted(m for m in ('typer', 'rich', 'matplotlib') if m in sys.modules))")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout
    assert out.strip() == "[]"
