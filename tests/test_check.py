"""The envelope check against hand-worked cases and against the continuation of `bifurcate`."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest
from typer.testing import CliRunner

from swash.api import bifurcate
from swash import api
from swash.analyses.check import check
from swash.analyses.envelope import Envelope
from swash.analyses.suggest import suggest
from swash.errors import InputError
from swash.cli import app
from swash.model import convert, inertia_A
from swash.io.spec_files import load_spec

from support import CONFIGS, table1

RPM = math.pi / 30
WINDOW_30 = Envelope(0.0, 1500 * RPM, 0.0, math.radians(30))
WINDOW_60 = Envelope(0.0, 1500 * RPM, 0.0, math.radians(60))


def omega_at(d, theta):
    """Hand-worked: ω² = −k(θ − θ̄)/[(A cos θ − B − δJ3) sin θ] on the equilibrium curve."""
    a = d.rho + d.mG * d.l**2
    bd = d.mG * d.r * d.l + 2 * d.delta * d.rho
    return math.sqrt(-d.k * (theta - d.theta_bar) / ((a * math.cos(theta) - bd) * math.sin(theta)))


def test_delta1_leaves_the_30_degree_window_at_the_hand_worked_speed():
    (r,) = check([table1(1.0, 1)], WINDOW_30)
    assert not r.passed and r.reason == "leaves_window"
    assert r.fail_speed == pytest.approx(omega_at(table1(1.0, 1), math.radians(30)), rel=1e-12)
    assert r.fail_theta == pytest.approx(math.radians(30), abs=1e-15)


def test_delta1_with_a_60_degree_window_fails_at_the_bifurcate_fold():
    (r,) = check([table1(1.0, 1)], WINDOW_60)
    folds = [s for s in bifurcate(table1(1.0, 1), "omega").special_points if s.type == "fold"]
    operating = min(folds, key=lambda s: abs(s.y[0] - math.radians(42)))
    assert not r.passed and r.reason == "fold"
    assert r.fail_speed == pytest.approx(operating.param, rel=1e-10)
    assert r.fail_theta == pytest.approx(operating.y[0], abs=1e-8)
    assert r.margin == pytest.approx(operating.param - 1500 * RPM, rel=1e-10)
    # a run back down returns where the upper branch folds (Fig. 7: 494.1 rpm)
    upper = min(folds, key=lambda s: abs(s.y[0] - math.radians(91)))
    assert r.return_speed == pytest.approx(upper.param, rel=1e-9)


def test_delta0_design_and_its_delta1_twin_pass():
    d = table1(1.0, 0)
    twin = convert(d, 1).design
    a, b = check([d, twin], WINDOW_30)
    assert a.passed and b.passed
    assert a.theta_at_max == pytest.approx(b.theta_at_max, abs=1e-10)
    assert a.min_stiffness / inertia_A(d) == pytest.approx(b.min_stiffness / inertia_A(twin), rel=1e-9)
    assert not convert(table1(1.0, 1), 0).success  # Λ1 = 0.836 is below the δ = 0 minimum 0.98974


def test_theta_bar_zero_loses_stability_at_the_branch_point():
    """θ̄ = 0: θ ≡ 0 is the operating branch; under δ = 1 (Λ1 < 1) it loses stability where
    ω² (A − B − J3) + k = 0."""
    d = table1(1.0, 1, theta_bar=0.0)
    (r,) = check([d], Envelope(0, 1500 * RPM, -0.1, 0.5))
    a, bd = d.rho + d.mG * d.l**2, d.mG * d.r * d.l + 2 * d.rho
    assert not r.passed and r.reason == "loses_stability" and r.critical_type == "branch_point"
    assert r.fail_speed == pytest.approx(math.sqrt(d.k / (bd - a)), rel=1e-12)


def test_stiffer_spring_from_suggest_passes_and_a_softer_one_fails():
    d = table1(1.0, 1)
    k = suggest(d, WINDOW_30)["k"]
    assert k is not None and k.result.passed
    soft = check([d.with_values(k=k.value * (1 - 1e-6))], WINDOW_30)[0]
    assert not soft.passed
    lam = suggest(d, WINDOW_60)["lambda"]
    assert lam.result.passed
    assert not check([d.with_values(**{"lambda": lam.value * (1 - 1e-6)})], WINDOW_60)[0].passed


def test_check_agrees_with_continuation_on_random_designs():
    """The closed form of ω² along the branch and `bifurcate` find the same operating fold."""
    rng = np.random.default_rng(7)
    compared = 0
    for _ in range(25):
        d = table1(rng.uniform(0.6, 1.4), int(rng.integers(0, 2)), k=rng.uniform(0.5, 4.0),
                   theta_bar=rng.uniform(0.05, 0.6))
        env = Envelope(0.0, 1500 * RPM, -1.5, 1.5)
        (r,) = check([d], env)
        diagram = bifurcate(d, "omega", (0.0, 1500 * RPM))
        # the branch through the rest state (θ̄, ω = 0)
        start = [b for b in diagram.branches if np.any((np.abs(b.param) < 1e-12) & (np.abs(b.y[:, 0] - d.theta_bar) < 1e-9))]
        assert len(start) == 1
        folds = [s for s in diagram.special_points if s.type == "fold"
                 and np.any((start[0].param == s.param) & (start[0].y[:, 0] == s.y[0]))]
        if r.reason == "fold":
            assert any(math.isclose(r.fail_speed, s.param, rel_tol=1e-10) for s in folds)
            compared += 1
        elif r.passed:
            reached = [s for s in folds if s.param <= 1500 * RPM]
            assert not reached
    assert compared >= 3


def test_vectorised_check_equals_one_by_one():
    rng = np.random.default_rng(3)
    designs = [table1(rng.uniform(0.7, 1.3), int(rng.integers(0, 2)), k=rng.uniform(0.5, 4.0)) for _ in range(60)]
    together = check(designs, WINDOW_30)
    alone = [check([d], WINDOW_30)[0] for d in designs]
    assert together == alone


def test_envelope_comes_from_options_then_spec_then_defaults():
    spec = load_spec(CONFIGS / "table1_delta0.toml")
    assert api.envelope(spec).source == "omega: spec, theta: spec"
    env = api.envelope(spec, (0.0, 100.0), None)
    assert env.omega_max == 100.0 and env.source.startswith("omega: options")
    env = api.envelope(table1())
    assert (env.omega_max, env.theta_max) == pytest.approx((1500 * RPM, math.radians(30))) and env.source == "omega: default, theta: default"
    with pytest.raises(InputError, match="--omega"):
        api.envelope(table1(), (10.0, 5.0), None)


def test_no_spring_is_an_input_error():
    with pytest.raises(InputError, match="`k` must be positive for check"):
        api.check([table1(1.0, 0, k=0.0)])


def run(*args):
    return CliRunner().invoke(app, list(args))


def test_cli_exit_codes_gate_ci(tmp_path):
    good = run("check", str(CONFIGS / "table1_delta0.toml"), str(CONFIGS / "table1_followers.toml"))
    assert good.exit_code == 0, good.output
    bad = run("check", str(CONFIGS / "table1_delta0.toml"), str(CONFIGS / "table1_delta1.yaml"), "--json")
    assert bad.exit_code == 1
    rows = json.loads(bad.stdout)
    assert [r["passed"] for r in rows] == [True, False]
    assert rows[1]["reason"] == "leaves_window" and rows[1]["envelope"]["source"] == "omega: spec, theta: spec"
    usage = run("check", str(CONFIGS / "table1_delta0.toml"), "--omega", "1kg:2kg")
    assert usage.exit_code == 2 and "--omega" in usage.stderr
    nospring = run("check", str(CONFIGS / "paper" / "fig2.toml"))
    assert nospring.exit_code == 2 and "`k`" in nospring.stderr


def test_cli_suggest_writes_ready_specs(tmp_path):
    result = run("check", str(CONFIGS / "table1_delta1.yaml"), "--suggest", "--out", str(tmp_path), "--json")
    assert result.exit_code == 1
    (row,) = json.loads(result.stdout)
    k = row["suggestions"]["k"]
    assert k["passes"] and (tmp_path / "table1_delta1_k.toml").exists()
    again = run("check", k["spec"], "--json")
    assert again.exit_code == 0 and json.loads(again.stdout)[0]["passed"]


def test_operating_branch_near_its_pole_at_high_speed():
    """δ = 0 (Λ0 > 1): θ falls towards 0 as ω → ∞ (a pole of ω²(θ) at θ = 0). The speed where
    θ crosses a window edge just above 0 is the hand-worked closed form."""
    from scipy.optimize import brentq

    d = table1(1.0, 0)
    edge = math.radians(0.3)
    (r,) = check([d], Envelope(0.0, 10000 * RPM, edge, math.radians(30)))
    assert not r.passed and r.reason == "leaves_window"
    assert r.fail_speed == pytest.approx(omega_at(d, edge), rel=1e-10)
    (r8,) = check([d], Envelope(0.0, 8000 * RPM, edge, math.radians(30)))
    w = 8000 * RPM
    a, bd = d.rho + d.mG * d.l**2, d.mG * d.r * d.l
    theta = brentq(lambda t: w * w * (a * math.cos(t) - bd) * math.sin(t) + d.k * (t - d.theta_bar), 1e-6, 0.3, xtol=1e-16)
    assert r8.passed and r8.theta_at_max == pytest.approx(theta, rel=1e-10)
