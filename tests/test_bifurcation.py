"""Bifurcation diagrams against the paper's figures and independent closed forms."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.optimize import brentq

from swash.api import bifurcate
from swash.errors import InputError
from swash.model import EquilibriumProblem, convert, inertia_A, static_moment
from swash.io.spec_files import load_spec

from support import CONFIGS, TABLE1, table1

RPM = math.pi / 30


def paper(fig: int):
    spec = load_spec(CONFIGS / "paper" / f"fig{fig}.toml")
    s = spec.sweep
    return bifurcate(spec.to_design(), s.param, s.range, s.theta, s.omega)


def of_type(diagram, kind):
    return [s for s in diagram.special_points if s.type == kind]


def omega_folds_closed_form(d) -> list[tuple[float, float]]:
    """Folds in ω of eq. 11 without the model code: ω²(θ) = −k(θ − θ̄)/D(θ),
    D = (A cos θ − B − δJ3) sin θ, is stationary at a fold: N'D − N D' = 0."""
    a = d.rho + d.mG * d.l**2
    bd = d.mG * d.r * d.l + 2 * d.delta * d.rho
    N = lambda t: -d.k * (t - d.theta_bar)
    D = lambda t: (a * math.cos(t) - bd) * math.sin(t)
    dD = lambda t: a * math.cos(2 * t) - bd * math.cos(t)
    g = lambda t: -d.k * D(t) - N(t) * dD(t)
    grid = np.linspace(-math.pi + 1e-6, math.pi - 1e-6, 20001)
    vals = np.array([g(t) for t in grid])
    folds = []
    for i in np.flatnonzero(np.sign(vals[1:]) != np.sign(vals[:-1])):
        t = brentq(g, grid[i], grid[i + 1], xtol=1e-15, rtol=1e-15)
        w2 = N(t) / D(t)
        if w2 > 0 and math.sqrt(w2) <= 1500 * RPM:
            folds.append((math.sqrt(w2), t))
    return sorted(folds)


def test_fig2_pitchfork_at_lambda_one():
    """Fig. 2 (ρ = 0, k = 0): a subcritical pitchfork at λ = 1, θ = 0."""
    diagram = paper(2)
    (bp,) = of_type(diagram, "branch_point")
    assert bp.param == pytest.approx(1.0, rel=1e-12) and abs(bp.y[0]) < 1e-12
    assert not of_type(diagram, "fold")
    # subcritical: the side branches cos θ = 1/λ exist for λ > 1 and are unstable
    side = [b for b in diagram.branches if np.ptp(b.y[:, 0]) > 0.1 and np.all(np.abs(b.y[:, 0]) < 3)]
    assert side and all(not b.stable[np.abs(b.y[:, 0]) > 0.05].any() for b in side)
    for b in side:
        mask = np.abs(b.y[:, 0]) > 1e-3
        np.testing.assert_allclose(np.cos(b.y[:, 0][mask]), 1 / b.param[mask], rtol=1e-10)


def test_fig3_two_pitchforks_at_closed_form():
    """Fig. 3 (ρ = 1.5e-4, δ = 0, k = 0): pitchforks where Λ0 = 1, λ = (1 ± √(1 − 4ρ/(m_G r²)))/2."""
    root = math.sqrt(1 - 4 * TABLE1["rho"] / (TABLE1["mG"] * TABLE1["r"] ** 2))
    bps = sorted(s.param for s in of_type(paper(3), "branch_point"))
    assert bps == pytest.approx([(1 - root) / 2, (1 + root) / 2], rel=1e-12)
    assert bps == pytest.approx([0.429, 0.572], abs=1e-3), "paper sec. 4.3"


def test_fig4_pitchfork_shifts_right():
    """Fig. 4 (δ = 1): the pitchfork moves right of λ = 1, to Λ1 = 1: λ = (1 + √(1 + 4ρ/(m_G r²)))/2."""
    (bp,) = of_type(paper(4), "branch_point")
    closed = (1 + math.sqrt(1 + 4 * TABLE1["rho"] / (TABLE1["mG"] * TABLE1["r"] ** 2))) / 2
    assert bp.param == pytest.approx(closed, rel=1e-12) and bp.param > 1.0
    assert max(s.param for s in of_type(paper(3), "branch_point")) < 1.0


def test_fig5_spring_unfolds_pitchfork_into_saddle_nodes():
    """Fig. 5 (ρ = 0, k = 2, θ̄ = π/9): no branch point is left; saddle-nodes solve f = f_θ = 0."""
    from scipy.optimize import fsolve

    diagram = paper(5)
    assert not of_type(diagram, "branch_point")
    folds = of_type(diagram, "fold")
    assert folds
    d, w = diagram.design, diagram.omega
    r, mG = d.r, d.mG

    def system(v):
        t, lam = v
        l = lam * r
        return [
            w**2 * mG * (l * l * math.cos(t) - r * l) * math.sin(t) + d.k * (t - d.theta_bar),
            w**2 * mG * (l * l * math.cos(2 * t) - r * l * math.cos(t)) + d.k,
        ]

    for s in folds:
        t, lam = fsolve(system, [s.y[0], s.param], xtol=1e-14)
        assert s.param == pytest.approx(lam, rel=1e-10) and s.y[0] == pytest.approx(t, abs=1e-9)


@pytest.mark.parametrize("fig, count", [(6, 2), (7, 3)])
def test_fig6_fig7_folds_against_closed_form(fig, count):
    """Figs. 6-7: every fold in 0..1500 rpm, located to 1e-12 relative in ω."""
    diagram = paper(fig)
    found = sorted((s.param, s.y[0]) for s in of_type(diagram, "fold"))
    expected = omega_folds_closed_form(diagram.design)
    assert len(found) == len(expected) == count
    for (w, t), (we, te) in zip(found, expected):
        assert w == pytest.approx(we, rel=1e-12)
        assert t == pytest.approx(te, abs=1e-7)


def test_fig7_changes_above_609_rpm():
    """Fig. 7: the δ = 1 diagram changes qualitatively above about 609 rpm: a fold there, and
    two more equilibria beyond it."""
    diagram = paper(7)
    change = [s for s in of_type(diagram, "fold") if abs(s.param / RPM - 609) < 1.0]
    assert len(change) == 1
    f = EquilibriumProblem.for_design(diagram.design, 0.0, "omega")
    th = np.linspace(-math.pi, math.pi, 200001)

    def count(rpm):
        v = f.f(th, np.full_like(th, rpm * RPM))
        return int(np.sum(np.sign(v[1:]) != np.sign(v[:-1])))

    assert count(620) == count(600) + 2


def test_fig7_loses_the_stable_branch_near_zero():
    """Fig. 7: the stable branch from θ̄ folds (550 rpm) and is gone at high speed; in Fig. 6 it persists."""
    for fig, survives in ((6, True), (7, False)):
        diagram = paper(fig)
        top = diagram.param_range[1]
        near_zero = [
            b for b in diagram.branches if np.any((np.abs(b.param - top) < 1e-9) & b.stable & (np.abs(b.y[:, 0]) < math.pi / 6))
        ]
        assert bool(near_zero) is survives


@pytest.mark.parametrize("fig", [2, 3, 4, 5, 6, 7])
def test_every_point_is_an_equilibrium_with_consistent_stability(fig):
    """Checked with the model's own f of eq. 11 (not the continuation's problem): |f| at
    roundoff on every point, and the stability labels agree with a finite-difference slope."""
    diagram = paper(fig)
    d, w = diagram.design, diagram.omega

    def moment(theta, p):
        if diagram.param == "omega":
            return static_moment(theta, p, d)
        return static_moment(theta, w, d.with_values(**{diagram.param: float(p)}))

    for b in diagram.branches:
        for t, p, st in zip(b.y[:, 0], b.param, b.stable):
            dd = d if diagram.param == "omega" else d.with_values(**{diagram.param: float(p)})
            ww = p if diagram.param == "omega" else w
            a = dd.rho + dd.mG * dd.l**2
            scale = ww**2 * (a + dd.mG * dd.r * dd.l + 2 * dd.rho) + dd.k * (abs(t) + abs(dd.theta_bar))
            assert abs(moment(t, p)) <= 1e-12 * max(scale, 1e-3)
            h = 1e-6
            slope = (moment(t + h, p) - moment(t - h, p)) / (2 * h)
            if abs(slope) > 1e-5 * max(scale, 1e-3):
                assert bool(st) == (slope > 0)
    for s in of_type(diagram, "fold"):
        h = 1e-7
        assert abs(moment(s.y[0], s.param)) < 1e-10
        assert abs(moment(s.y[0] + h, s.param) - moment(s.y[0] - h, s.param)) / (2 * h) < 1e-6


def test_edge_branches_when_k_is_zero():
    """θ = ±180° is an equilibrium for every λ when k = 0: both window edges are branches."""
    diagram = paper(3)
    edges = [b for b in diagram.branches if np.allclose(np.abs(b.y[:, 0]), math.pi, atol=1e-12)]
    assert len(edges) == 2


def test_converted_twin_has_the_same_omega_diagram():
    d = table1(1.0, 0)
    twin = convert(d, 1).design
    a, b = bifurcate(d, "omega"), bifurcate(twin, "omega")
    fa = sorted((s.type, s.param, s.y[0]) for s in a.special_points)
    fb = sorted((s.type, s.param, s.y[0]) for s in b.special_points)
    assert [t for t, *_ in fa] == [t for t, *_ in fb]
    for (_, pa, ta), (_, pb, tb) in zip(fa, fb):
        assert pb == pytest.approx(pa, rel=1e-10) and tb == pytest.approx(ta, abs=1e-9)
    assert inertia_A(twin) != pytest.approx(inertia_A(d))


@pytest.mark.parametrize("param", ["omega", "lambda", "k", "theta_bar", "rho", "mG", "l", "r", "moment", "mP"])
def test_parameters_follow_closed_form(param):
    """ω², k, θ̄, m_G and ρ enter f linearly and λ quadratically: p along the curve is a
    closed form of θ (a root of a quadratic at most)."""
    d = table1(1.0, 1, moment=0.05, n=7, mP=0.02)
    diagram = bifurcate(d, param, omega=None if param == "omega" else 400 * RPM)
    f = EquilibriumProblem.for_design(d, 400 * RPM, param)
    checked = 0
    for b in diagram.branches:
        for t, p in zip(b.y[:, 0][::7], b.param[::7]):
            roots = f.parameter_roots(float(t))
            assert any(math.isclose(p, r, rel_tol=1e-9, abs_tol=1e-12) for r in roots)
            checked += 1
    assert checked > 10


@pytest.mark.parametrize(
    "kwargs, needle",
    [
        (dict(param="omega", range=(-1.0, 10.0)), "omega must be >= 0"),
        (dict(param="lambda"), "--omega is needed"),
        (dict(param="mP", omega=10.0), "followers"),
        (dict(param="omega", theta=(-4.0, 0.0)), "--theta must lie within -180 deg..180 deg"),
        (dict(param="theta_bar", omega=10.0, range=(-2.0, 0.0)), "90 deg"),
        (dict(param="lambda", omega=10.0, range=(0.5, 1e300)), "lambda must be from 1e-06 to 1e"),
        (dict(param="stiffness", omega=10.0), "--param must be one of"),
    ],
)
def test_bad_sweeps_are_rejected(kwargs, needle):
    with pytest.raises(InputError, match=needle):
        bifurcate(table1(), **kwargs)


# -- close fold pairs: the tracer must not step over them --------------------------------------------

def _nine_piston(k: float, lam: float):
    """A 9-piston compressor whose control curve at 6,000 rpm has an S-bend near the cusp where two folds
    are born: two folds 0.3°-0.6° apart and less than 1 Pa apart in Pc (found by a scan of k and λ)."""
    d = load_spec(CONFIGS / "compressor.toml").to_design()
    return d.with_values(n=9, mP=0.0, bore=0.023, kappa=1.0, k=k, theta_bar=math.radians(35), l=lam * d.r)


def _notes_control_curve(d, omega):
    """Pc(θ) = P*(θ) − cos²θ f_mech(θ)/(n a r) with P* = ⟨p (1 + sin ψ)⟩ by scipy quad on the ideal cycle
    written out here (the model notes, gas section), split at its valve events."""
    from scipy.integrate import quad

    a = math.pi * d.bore**2 / 4
    A, B = d.rho + d.mG * d.l**2, d.mG * d.r * d.l
    V0, Ps, Pd = d.clearance, d.suction, d.discharge  # κ = 1

    def balance(th):
        s = a * d.r * math.tan(th)
        V1 = V0 + 2 * s
        V4 = V0 * Pd / Ps
        x_s = math.acos(1 - (V4 - V0) / s) if V4 < V1 else math.pi
        V2 = V1 * Ps / Pd if V4 < V1 else V0
        x_d = 2 * math.pi - math.acos(1 - (V2 - V0) / s) if V4 < V1 else 2 * math.pi

        def p(x):
            V = V0 + s * (1 - math.cos(x))
            return max(Ps, Pd * V0 / V) if x <= math.pi else min(Pd, (Ps if V4 < V1 else Pd * V0 / V1) * V1 / V)

        total = sum(quad(lambda x: p(x) * (1 - math.cos(x)), lo, hi, epsabs=0, epsrel=1e-13, limit=200)[0]
                    for lo, hi in ((0, x_s), (x_s, math.pi), (math.pi, x_d), (x_d, 2 * math.pi)) if hi > lo)
        return total / (2 * math.pi)

    def pc(th):
        mech = omega**2 * (A * math.cos(th) - B) * math.sin(th) + d.k * (th - d.theta_bar)
        return balance(th) - math.cos(th) ** 2 * mech / (d.n * a * d.r)

    return pc


@pytest.mark.parametrize("k, lam", [(60.0, 0.541), (63.5, 0.562)])
@pytest.mark.parametrize("theta, pc_range", [("1deg:60deg", (2e5, 1.5e6)), ("3deg:60deg", (3e5, 1e6))])
def test_a_close_fold_pair_is_found_in_every_window(k, lam, theta, pc_range):
    """Both folds of the S-bend, whatever the window (a step used to pass both, leaving no sign change),
    against a brentq on dPc/dθ of the control curve written out here."""
    d, w = _nine_piston(k, lam), 6000 * RPM
    diagram = bifurcate(d, "crankcase", pc_range, theta, w)
    found = sorted(of_type(diagram, "fold"), key=lambda s: s.y[0])
    assert diagram.unlocated == ()
    pc = _notes_control_curve(d, w)

    def slope(t, h=1e-5):
        return (pc(t + h) - pc(t - h)) / (2 * h)

    grid = np.linspace(math.radians(46), math.radians(49), 61)
    values = [slope(t) for t in grid]
    exact = [brentq(slope, grid[i], grid[i + 1], xtol=1e-12) for i in range(60) if values[i] * values[i + 1] < 0]
    assert len(exact) == 2 and len(found) == 2
    for sp, th in zip(found, exact):
        # the central difference of the oracle's slope leaves ~1e-8 rad at a fold (h² times a third derivative)
        assert sp.y[0] == pytest.approx(th, abs=1e-7)
        assert sp.param == pytest.approx(pc(th), rel=1e-11)


def test_a_fold_that_cannot_be_refined_is_reported(monkeypatch):
    """A fold seen between two traced points whose Newton fails is listed as unlocated, with why."""
    from swash.numerics import special_points
    from swash.numerics.roots import RootError

    def failing(*args, **kwargs):
        raise RootError("fold: no convergence (forced)")

    monkeypatch.setattr(special_points, "locate_fold", failing)
    spec = load_spec(CONFIGS / "paper" / "fig7.toml")
    s = spec.sweep
    diagram = bifurcate(spec.to_design(), s.param, s.range, s.theta, s.omega)
    assert of_type(diagram, "fold") == [] and diagram.unlocated
    assert {u.type for u in diagram.unlocated} == {"fold"}
    assert all("forced" in u.reason or "closed form" in u.reason for u in diagram.unlocated)
    doc = diagram.as_dict()
    assert doc["unlocated"][0].keys() == {"type", "param", "theta", "reason"}
