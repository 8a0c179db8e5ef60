"""An independent sympy derivation of the reduced equation of motion (paper eqs. 1-10).

Nothing here is copied from ``swash.model``: the kinematics of the paper's section 2
(the rotation sequence ψ about z, θ about x, φ about z; the swing arm; the plate plane
that the cam followers ride on) are built with sympy, the kinetic energies T_S and T_P
follow from them, Lagrange's equation for θ under (H3) φ' = ω(t) and (H4) ψ' = −δ φ'
gives θ'', and that is compared with

* the printed forms of eqs. 1, 2, 3, 6 and 7 of the paper and the corrected eq. 10 of
  docs/model.md#eq-10-correction (symbolically: the difference is exactly 0);
* the code's ``inertia_M2``, ``follower_inertia``, ``centrifugal_H``, ``inertia_J3``,
  ``static_moment`` and ``acceleration`` (numerically, many random designs and states);
* the code's equilibrium polynomial form ``EquilibriumProblem`` and its derivatives in
  θ and in every sweepable parameter (numerically).

The symbolic work is done once per session (``derivation`` fixture, cached).
"""

from __future__ import annotations

import functools
import math

import numpy as np
import pytest
import sympy as sp

from swash.model.design import Design
from swash.model.equations import (
    acceleration,
    centrifugal_H,
    follower_inertia,
    inertia_J3,
    inertia_M2,
    static_moment,
)
from swash.model.equilibrium import EquilibriumProblem, parameter_value
from swash.model.parameters import PARAMETERS as REGISTRY
from swash.model.parameters import SWEEPABLE

PARAMETERS = tuple(name for name in SWEEPABLE if REGISTRY[name].needs != "gas")
"""The parameters of the plate's own equation (the gas cycle's have their oracles in test_gas_equilibria)."""

# Numbers of cam followers for which T_P is derived exactly (0: no followers).
FOLLOWER_COUNTS = (3, 4, 5, 6, 7)
ALL_COUNTS = (0,) + FOLLOWER_COUNTS

# ---------------------------------------------------------------------------------------
# Symbols
# ---------------------------------------------------------------------------------------
t = sp.Symbol("t", real=True)
mG, rho, r, l = sp.symbols("m_G rho r l", positive=True)
mP, c, k = sp.symbols("m_P c k", nonnegative=True)
delta, theta_bar, F, h, lam = sp.symbols("delta thetabar F_theta h lambda", real=True)
# state symbols used once the time functions are replaced
th, thd, thdd, w = sp.symbols("theta thetadot thetaddot omega", real=True)
Ms, Mk = sp.symbols("M_s M_k", nonnegative=True)  # dry friction: only M_s enters the band's edges
# plain-symbol stand-ins for the trigonometric functions of θ and φ (T_P reduction)
sT, cT, sP, cP, phd = sp.symbols("sT cT sP cP phidot", real=True)
alpha, ph_s = sp.symbols("alpha phi_s", real=True)

theta_t = sp.Function("theta", real=True)(t)
phi_t = sp.Function("phi", real=True)(t)
psi_t = sp.Function("psi", real=True)(t)
omega_t = sp.Function("omega", real=True)(t)

NUM_ARGS = (th, thd, w, mG, rho, r, l, delta, c, k, theta_bar, mP, F)
"""Argument order of every lambdified EOM expression."""


def Rx(a):
    return sp.Matrix([[1, 0, 0], [0, sp.cos(a), -sp.sin(a)], [0, sp.sin(a), sp.cos(a)]])


def Rz(a):
    return sp.Matrix([[sp.cos(a), -sp.sin(a), 0], [sp.sin(a), sp.cos(a), 0], [0, 0, 1]])


I_VEC = sp.Matrix([1, 0, 0])
J_VEC = sp.Matrix([0, 1, 0])
K_VEC = sp.Matrix([0, 0, 1])


# Every angle that appears inside sin/cos/tan/sec, and plain (sin, cos) symbol pairs.
ANGLES = (theta_t, phi_t, psi_t, th, ph_s, alpha)
PLAIN_PAIRS = ((sT, cT), (sP, cP))


def _to_sin_cos(expr):
    expr = sp.sympify(expr)
    expr = expr.replace(sp.tan, lambda a: sp.sin(a) / sp.cos(a))
    expr = expr.replace(sp.sec, lambda a: 1 / sp.cos(a))
    return sp.expand_trig(expr)


def _pythagorean_reduce(poly_expr, pairs):
    """Normal form of a polynomial modulo s² + c² − 1 for each (s, c) pair: s-degree ≤ 1."""
    poly_expr = sp.expand(poly_expr)
    if poly_expr == 0:
        return poly_expr
    s_syms = [p[0] for p in pairs]
    P = sp.Poly(poly_expr, *s_syms)
    out = 0
    for monom, coeff in zip(P.monoms(), P.coeffs()):
        term = coeff
        for (s_, c_), e in zip(pairs, monom):
            term *= s_ ** (e % 2) * (1 - c_**2) ** (e // 2)
        out += term
    return sp.expand(out)


def trig_normal(expr):
    """A canonical form of a rational function of sines and cosines of the angles.

    sin/cos of each angle become symbols s, c; numerator and denominator are reduced
    modulo s² + c² − 1 (a Gröbner basis, so the normal form is unique) and mapped back.
    Returns (numerator, denominator) in the original functions, and whether any sin/cos
    of another argument was left (then the form is not known to be canonical).
    """
    expr = _to_sin_cos(expr)
    subs, back, pairs = {}, {}, list(PLAIN_PAIRS)
    for i, a in enumerate(ANGLES):
        s_, c_ = sp.symbols(f"_s{i} _c{i}", real=True)
        subs[sp.sin(a)], subs[sp.cos(a)] = s_, c_
        back[s_], back[c_] = sp.sin(a), sp.cos(a)
        pairs.append((s_, c_))
    e = expr.xreplace(subs)
    num, den = sp.fraction(sp.together(e))
    num = _pythagorean_reduce(num, pairs)
    den = _pythagorean_reduce(den, pairs)
    return num.xreplace(back), den.xreplace(back), e.has(sp.sin, sp.cos)


def trig_canonical(expr):
    num, den, _ = trig_normal(expr)
    return num / den


def _is_zero(expr) -> bool:
    """Exact test of expr == 0 (simplify(expr) == 0, but decided by a normal form)."""
    num, _, leftover = trig_normal(expr)
    if num == 0:
        return True
    if not leftover:
        return False  # the normal form is unique: a nonzero numerator means nonzero
    return sp.simplify(expr) == 0  # trigonometric functions of other arguments remain


def _exact_constant(value):
    """An algebraic constant (sums of cos/sin of rational multiples of π) made exact.

    If the minimal polynomial is linear the constant is rational and is returned as
    such; otherwise it is returned unchanged (it really is irrational).
    """
    value = sp.sympify(value)
    if value.is_Rational:
        return value
    x = sp.Dummy("x")
    poly = sp.Poly(sp.minimal_polynomial(value, x), x)
    if poly.degree() == 1:
        a1, a0 = poly.all_coeffs()
        return sp.Rational(-a0, a1)
    return value


# ---------------------------------------------------------------------------------------
# Kinematics (paper section 2)
# ---------------------------------------------------------------------------------------
def plate_rotation():
    """Spin ψ about z, then swing θ about x (by −θ, as in eq. 1), then φ about z."""
    return Rz(phi_t) * Rx(-theta_t) * Rz(psi_t)


def swing_centre_of_mass():
    """X_G: the pivot A = Rz(φ) r j; G sits at arm length l from A along −Rz(φ)Rx(−θ) j."""
    return Rz(phi_t) * (r * J_VEC - l * Rx(-theta_t) * J_VEC)


def angular_velocity(R):
    """ω from the skew matrix R' Rᵀ (spatial angular velocity)."""
    W = R.diff(t) * R.T
    return sp.Matrix([W[2, 1], W[0, 2], W[1, 0]]).applyfunc(trig_canonical), W


def follower_height_formula():
    """z(α) from the plate plane: the follower axis through (r cos α, r sin α) meets the
    plane through the pivot A = Rz(φ) r j with normal n = R k; h is the offset of the
    bottom dead centre. Returned in the instantaneous symbols (th, ph_s, α)."""
    R = plate_rotation().subs({theta_t: th, phi_t: ph_s, psi_t: 0})
    normal = (R * K_VEC).applyfunc(trig_canonical)
    A = Rz(ph_s) * (r * J_VEC)
    z = sp.Symbol("z", real=True)
    P = sp.Matrix([r * sp.cos(alpha), r * sp.sin(alpha), z])
    (z_plane,) = sp.solve(sp.Eq(normal.dot(P - A), 0), z)
    return normal, z_plane + h


def follower_kinetic_energy(n: int):
    """T_P = Σ m_P/2 z_i'² for n followers at α_i = 2π(i−1)/n, reduced exactly.

    Returns the reduced expression in (sT, cT, sP, cP, thd, phd) and the raw sum.
    """
    _, z = follower_height_formula()
    zdot = thd * sp.diff(z, th) + phd * sp.diff(z, ph_s)
    # polynomial form in sin/cos of θ, φ and α (sin(α − φ) = sin α cos φ − cos α sin φ)
    zdot = sp.expand_trig(zdot.subs({sp.tan(th): sp.sin(th) / sp.cos(th)}))
    to_plain = {sp.sin(th): sT, sp.cos(th): cT, sp.sin(ph_s): sP, sp.cos(ph_s): cP}
    total = 0
    for i in range(1, n + 1):
        zi = zdot.subs(alpha, 2 * sp.pi * (i - 1) / n)
        total += sp.expand(zi**2)
    raw = sp.together(total.subs(to_plain))
    num, den = sp.fraction(raw)
    gens = (sP, cP, sT, cT, thd, phd, r)
    poly = sp.Poly(sp.expand(num), *gens)
    exact = sum(
        _exact_constant(coeff) * sp.prod([g**e for g, e in zip(gens, monom)])
        for monom, coeff in zip(poly.monoms(), poly.coeffs())
    )
    reduced = mP / 2 * exact / den
    return reduced, mP / 2 * raw


def plain_to_time(expr):
    return expr.subs(
        {
            sT: sp.sin(theta_t),
            cT: sp.cos(theta_t),
            sP: sp.sin(phi_t),
            cP: sp.cos(phi_t),
            thd: theta_t.diff(t),
            phd: phi_t.diff(t),
        }
    )


# ---------------------------------------------------------------------------------------
# Lagrange's equation for θ (paper section 3)
# ---------------------------------------------------------------------------------------
def theta_equation(L):
    """Residual of d/dt ∂L/∂θ' − ∂L/∂θ − Q_θ under (H3), (H4), in plain symbols.

    ψ' = −δ φ' and φ' = ω(t) (so φ'' = ω'(t)); the generalised force is
    Q_θ = F_θ − c θ' − k(θ − θ̄).
    """
    thetadot = theta_t.diff(t)
    el = sp.diff(sp.diff(L, thetadot), t) - sp.diff(L, theta_t)
    Q = F - c * thetadot - k * (theta_t - theta_bar)
    res = el - Q
    res = res.subs(psi_t.diff(t, 2), -delta * phi_t.diff(t, 2))
    res = res.subs(psi_t.diff(t), -delta * phi_t.diff(t))
    res = res.subs(phi_t.diff(t, 2), omega_t.diff(t))
    res = res.subs(phi_t.diff(t), omega_t)
    res = sp.expand(res)
    has_omega_dot = res.has(sp.Derivative(omega_t, t))
    has_angles = res.has(phi_t) or res.has(psi_t)
    plain = res.subs(theta_t.diff(t, 2), thdd).subs(thetadot, thd).subs(omega_t, w)
    plain = plain.subs(theta_t, th)
    return sp.expand(plain), has_omega_dot, has_angles


def model_residual(n: int):
    """The corrected eq. 10 (docs/model.md#eq-10-correction) written with sympy, as residual (= 0)."""
    A = rho + mG * l**2
    B = mG * r * l
    J3 = 2 * rho
    MP = n * mP * r**2 / 2 * sp.sec(th) ** 4
    M2 = A + 3 * MP
    H = (A - MP) * sp.cos(th) - B
    lhs = M2 * thdd + 6 * MP * sp.tan(th) * thd**2 + w**2 * (H - delta * J3) * sp.sin(th)
    return lhs - (F - c * thd - k * (th - theta_bar))


def paper_printed_residual(n: int):
    """Eq. 10 exactly as the extracted text prints it (6θ'² tan θ, H = A − MP cos θ − B)."""
    A = rho + mG * l**2
    B = mG * r * l
    MP = n * mP * r**2 / 2 * sp.sec(th) ** 4
    H = A - MP * sp.cos(th) - B
    lhs = (A + 3 * MP) * thdd + 6 * thd**2 * sp.tan(th) + w**2 * (H - delta * 2 * rho) * sp.sin(th)
    return lhs - (F - c * thd - k * (th - theta_bar))


def _terms_function(expr, args):
    """A numeric function returning Σ|terms| of the expanded expression (a scale)."""
    terms = sp.Add.make_args(sp.expand(expr))
    fn = sp.lambdify(args, list(terms), "numpy")

    def scale(*values):
        vals = fn(*values)
        return sum(np.abs(np.asarray(v, dtype=float)) for v in vals)

    return scale


@functools.lru_cache(maxsize=None)
def derive():
    out = {}
    # --- swing component and plate (eqs. 1-3) ----------------------------------------
    R = plate_rotation()
    XG = swing_centre_of_mass()
    omega_vec, W = angular_velocity(R)
    J = rho * sp.diag(1, 1, 2)
    J_space = R * J * R.T
    XGd = XG.diff(t)
    TS = trig_canonical(mG / 2 * XGd.dot(XGd) + omega_vec.dot(J_space * omega_vec) / 2)
    out.update(R=R, XG=XG, omega_vec=omega_vec, W=W, TS=TS, J=J)
    # --- followers (eqs. 4-6) ----------------------------------------------------------
    normal, z_alpha = follower_height_formula()
    out.update(normal=normal, z_alpha=z_alpha)
    TP_plain = {n: follower_kinetic_energy(n) for n in FOLLOWER_COUNTS}
    out["TP_plain"] = TP_plain
    TP = {0: sp.Integer(0)}
    for n in FOLLOWER_COUNTS:
        TP[n] = trig_canonical(plain_to_time(TP_plain[n][0]))
    out["TP"] = TP
    # --- Lagrange's equation for θ --------------------------------------------------
    eom = {}
    for n in ALL_COUNTS:
        res, has_wdot, has_angles = theta_equation(TS + TP[n])
        M2 = sp.diff(res, thdd)
        rest = sp.expand(res - M2 * thdd)
        eom[n] = dict(
            residual=res,
            has_omega_dot=has_wdot,
            has_angles=has_angles,
            M2=M2,
            gyro=sp.diff(rest, thd, 2) / 2,
            centrifugal=sp.diff(rest.subs(thd, 0), w, 2) / 2,
            static=rest.subs(thd, 0),
            thdd=-rest / M2,
        )
        e = eom[n]
        e["f_thdd"] = sp.lambdify(NUM_ARGS, e["thdd"], "numpy")
        e["scale_thdd"] = _terms_function(rest, NUM_ARGS)
        e["f_M2"] = sp.lambdify(NUM_ARGS, M2, "numpy")
        e["f_gyro"] = sp.lambdify(NUM_ARGS, e["gyro"], "numpy")
        e["f_centrifugal"] = sp.lambdify(NUM_ARGS, e["centrifugal"], "numpy")
        e["f_static"] = sp.lambdify(NUM_ARGS, e["static"], "numpy")
        e["scale_static"] = _terms_function(e["static"], NUM_ARGS)
    out["eom"] = eom
    return out


@pytest.fixture(scope="module")
def derivation():
    return derive()


# ---------------------------------------------------------------------------------------
# Random designs and states
# ---------------------------------------------------------------------------------------
def random_design(rng, n=None, delta_value=None) -> Design:
    r_ = rng.uniform(0.01, 0.1)
    friction = 0.0 if rng.random() < 0.3 else rng.uniform(0.0, 1.0)
    return Design(
        mG=rng.uniform(0.05, 2.0),
        rho=0.0 if rng.random() < 0.15 else rng.uniform(1e-6, 1e-3),
        r=r_,
        l=rng.uniform(0.2, 2.0) * r_,
        delta=int(rng.integers(0, 2)) if delta_value is None else delta_value,
        c=rng.uniform(0.0, 1.0),
        k=rng.uniform(0.0, 5.0),
        theta_bar=rng.uniform(-0.6, 0.6),
        n=int(rng.choice(ALL_COUNTS)) if n is None else n,
        mP=0.0 if rng.random() < 0.15 else rng.uniform(0.005, 0.3),
        moment=rng.uniform(-2.0, 2.0),
        friction_static=friction,
        friction_kinetic=friction * rng.uniform(0.0, 1.0),
    )


def design_values(d: Design):
    return (d.mG, d.rho, d.r, d.l, d.delta, d.c, d.k, d.theta_bar, d.mP, d.moment)


def random_states(rng, size=40):
    theta = rng.uniform(-1.2, 1.2, size)
    theta_dot = rng.uniform(-30.0, 30.0, size)
    omega = rng.uniform(-400.0, 400.0, size)
    return theta, theta_dot, omega


def assert_close(code, sym, scale, rel, what):
    code = np.asarray(code, dtype=float)
    sym = np.broadcast_to(np.asarray(sym, dtype=float), code.shape)
    scale = np.broadcast_to(np.asarray(scale, dtype=float), code.shape)
    err = np.abs(code - sym)
    tol = rel * np.maximum(np.abs(sym), scale)
    bad = ~(err <= tol)
    assert not bad.any(), (
        f"{what}: {bad.sum()} of {bad.size} points disagree; worst "
        f"|code - sympy| = {err[bad].max():.3e} vs tol {tol[bad].min():.3e}; "
        f"code={code[bad][:3]}, sympy={sym[bad][:3]}"
    )


# ---------------------------------------------------------------------------------------
# 1. Kinematics and kinetic energies
# ---------------------------------------------------------------------------------------
@pytest.mark.slow
def test_centre_of_mass_matches_eq1(derivation):
    printed = sp.Matrix(
        [
            (l * sp.cos(theta_t) - r) * sp.sin(phi_t),
            -(l * sp.cos(theta_t) - r) * sp.cos(phi_t),
            l * sp.sin(theta_t),
        ]
    )
    assert all(_is_zero(e) for e in derivation["XG"] - printed)
    # it does sit at arm length l from the pivot A = Rz(φ) r j
    A = Rz(phi_t) * (r * J_VEC)
    d = derivation["XG"] - A
    assert _is_zero(d.dot(d) - l**2)


def test_angular_velocity_matches_eq2(derivation):
    W = derivation["W"]
    assert all(_is_zero(e) for e in W + W.T), "R' R^T must be skew"
    thd_, phd_, psd_ = theta_t.diff(t), phi_t.diff(t), psi_t.diff(t)
    printed = sp.Matrix(
        [
            -thd_ * sp.cos(phi_t) - psd_ * sp.sin(phi_t) * sp.sin(theta_t),
            -thd_ * sp.sin(phi_t) + psd_ * sp.cos(phi_t) * sp.sin(theta_t),
            phd_ + psd_ * sp.cos(theta_t),
        ]
    )
    assert all(_is_zero(e) for e in derivation["omega_vec"] - printed)
    # and the paper's composition -θ' Rz(φ) i + φ' k + ψ' Rz(φ) Rx(−θ) k
    composed = -thd_ * Rz(phi_t) * I_VEC + phd_ * K_VEC + psd_ * Rz(phi_t) * Rx(-theta_t) * K_VEC
    assert all(_is_zero(e) for e in derivation["omega_vec"] - composed)


def test_plate_kinetic_energy_matches_eq3(derivation):
    thd_, phd_, psd_ = theta_t.diff(t), phi_t.diff(t), psi_t.diff(t)
    J1, J3 = rho, 2 * rho
    printed = (
        J1 / 2 * (phd_**2 * sp.sin(theta_t) ** 2 + thd_**2)
        + J3 / 2 * (phd_ * sp.cos(theta_t) + psd_) ** 2
        + mG / 2 * (phd_**2 * (l * sp.cos(theta_t) - r) ** 2 + l**2 * thd_**2)
    )
    assert _is_zero(derivation["TS"] - printed)
    # J is the inertia in the initial configuration: ω·Jω needs J carried along by R.
    # Using the unrotated J does NOT give eq. 3 (this shows the comparison can fail).
    om = derivation["omega_vec"]
    XGd = derivation["XG"].diff(t)
    naive = mG / 2 * XGd.dot(XGd) + om.dot(derivation["J"] * om) / 2
    assert not _is_zero(naive - printed)


def test_follower_height_from_plane_matches_eq4(derivation):
    normal = derivation["normal"]
    printed_normal = sp.Matrix(
        [-sp.sin(ph_s) * sp.sin(th), sp.cos(ph_s) * sp.sin(th), sp.cos(th)]
    )
    assert all(_is_zero(e) for e in normal - printed_normal)
    z = derivation["z_alpha"]
    assert _is_zero(z - (r * sp.tan(th) * (1 + sp.sin(ph_s - alpha)) + h))
    # (H2): bottom dead centre (z = h) where the follower axis passes the pivot
    assert _is_zero(z.subs(alpha, ph_s + sp.pi / 2) - h)
    # stroke 2 r tan θ (docs/model.md#displacement)
    assert _is_zero(z.subs(alpha, ph_s - sp.pi / 2) - z.subs(alpha, ph_s + sp.pi / 2) - 2 * r * sp.tan(th))


def test_generalised_forces_match_eq7(derivation):
    """Virtual work of forces F_i along z on follower i: F_q = Σ F_i ∂z_i/∂q."""
    z = derivation["z_alpha"]
    Fi = sp.Symbol("F_i", real=True)
    F_theta = Fi * sp.diff(z, th)
    F_phi = Fi * sp.diff(z, ph_s)
    assert _is_zero(F_theta - r * Fi * (1 + sp.sin(ph_s - alpha)) * sp.sec(th) ** 2)
    assert _is_zero(F_phi - r * Fi * sp.cos(ph_s - alpha) * sp.tan(th))


@pytest.mark.parametrize("n", FOLLOWER_COUNTS)
def test_follower_kinetic_energy_matches_eq6(derivation, n):
    reduced, raw = derivation["TP_plain"][n]
    printed = n * mP * r**2 / 4 * (3 * thd**2 / cT**4 + phd**2 * sT**2 / cT**2)
    # the cross terms and the φ dependence cancel for uniform spacing
    assert _is_zero(reduced - printed)
    # in time functions: the T_P used in the Lagrangian is free of φ
    TP = derivation["TP"][n]
    assert not TP.subs(phi_t.diff(t), phd).has(phi_t)
    printed_t = (
        n * mP * r**2 / 4
        * (3 * theta_t.diff(t) ** 2 * sp.sec(theta_t) ** 4
           + phi_t.diff(t) ** 2 * sp.tan(theta_t) ** 2)
    )
    assert _is_zero(TP - printed_t)
    # the exact reduction agrees with the raw (unreduced) sum at a numeric point
    pt = {r: 0.037, mP: 0.11, thd: 1.3, phd: -2.1}
    thv, phv = 0.41, 1.9
    pt.update({sT: math.sin(thv), cT: math.cos(thv), sP: math.sin(phv), cP: math.cos(phv)})
    assert float(raw.subs(pt).evalf(30)) == pytest.approx(float(printed.subs(pt)), rel=1e-12)


@pytest.mark.parametrize("n", (1, 2))
def test_eq6_needs_at_least_three_followers(derivation, n):
    """For n = 1, 2 the cross terms do not cancel: eq. 6 (and MP(θ)) is exact for n ≥ 3 only."""
    reduced, _ = follower_kinetic_energy(n)
    printed = n * mP * r**2 / 4 * (3 * thd**2 / cT**4 + phd**2 * sT**2 / cT**2)
    assert not _is_zero(reduced - printed)


# ---------------------------------------------------------------------------------------
# 2. Lagrange's equation for θ
# ---------------------------------------------------------------------------------------
@pytest.mark.parametrize("n", ALL_COUNTS)
def test_phi_double_dot_drops_out(derivation, n):
    e = derivation["eom"][n]
    assert not e["has_omega_dot"], "ω'(t) = φ'' must not appear in the θ equation"
    assert not e["has_angles"], "the θ equation must not depend on φ or ψ themselves"
    assert not e["residual"].has(theta_t)


@pytest.mark.parametrize("n", ALL_COUNTS)
@pytest.mark.parametrize("delta_value", (0, 1))
def test_eom_equals_model_md_eq10(derivation, n, delta_value):
    res = derivation["eom"][n]["residual"].subs(delta, delta_value)
    model = model_residual(n).subs(delta, delta_value)
    assert _is_zero(res - model)


@pytest.mark.parametrize("n", (3, 5))
def test_printed_eq10_differs_from_derivation(derivation, n):
    """The extracted text's eq. 10 lost factors; the derivation must tell it apart."""
    res = derivation["eom"][n]["residual"].subs(delta, 1)
    assert not _is_zero(res - paper_printed_residual(n).subs(delta, 1))


def test_free_motion_eq11(derivation):
    """Without followers: A θ'' + ω²(A cos θ − B − δJ3) sin θ + c θ' + k(θ − θ̄) = F_θ."""
    A, B, J3 = rho + mG * l**2, mG * r * l, 2 * rho
    eq11 = A * thdd + w**2 * (A * sp.cos(th) - B - delta * J3) * sp.sin(th) + c * thd
    eq11 += k * (th - theta_bar) - F
    assert _is_zero(derivation["eom"][0]["residual"] - eq11)


# ---------------------------------------------------------------------------------------
# 3. The code's equation of motion
# ---------------------------------------------------------------------------------------
def test_code_terms_match_derivation(derivation):
    rng = np.random.default_rng(20240611)
    for _ in range(60):
        d = random_design(rng)
        theta, theta_dot, omega = random_states(rng)
        e = derivation["eom"][d.n]
        args = (theta, theta_dot, omega) + design_values(d)
        assert_close(inertia_M2(theta, d), e["f_M2"](*args), 0.0, 1e-12, f"M2 {d}")
        assert_close(
            6.0 * follower_inertia(theta, d) * np.tan(theta), e["f_gyro"](*args), 0.0, 1e-12,
            f"gyroscopic coefficient {d}",
        )
        code_centrifugal = (centrifugal_H(theta, d) - d.delta * inertia_J3(d)) * np.sin(theta)
        sym_centrifugal = np.broadcast_to(e["f_centrifugal"](*args), theta.shape)
        # (A − MP) cos θ − B − δJ3 cancels at the pitchfork: compare on the term scale
        A, B, J3 = d.rho + d.mG * d.l**2, d.mG * d.r * d.l, 2 * d.rho
        MP = (d.n * d.mP * d.r**2 / 2 if d.has_followers else 0.0) / np.cos(theta) ** 4
        scale = (A + MP + B + J3) * np.abs(np.sin(theta))
        assert_close(code_centrifugal, sym_centrifugal, scale, 1e-12, f"ω² coefficient {d}")


def test_code_acceleration_matches_derivation(derivation):
    rng = np.random.default_rng(7)
    checked = set()
    for _ in range(300):
        d = random_design(rng)
        theta, theta_dot, omega = random_states(rng)
        n_eff = d.n  # with m_P = 0 the symbolic follower terms vanish by themselves
        e = derivation["eom"][n_eff]
        args = (theta, theta_dot, omega) + design_values(d)
        sym = e["f_thdd"](*args)
        scale = e["scale_thdd"](*args) / np.abs(e["f_M2"](*args))
        assert_close(acceleration(theta, theta_dot, omega, d), sym, scale, 1e-10, f"θ'' {d}")
        assert_close(
            static_moment(theta, omega, d), e["f_static"](*args), e["scale_static"](*args),
            1e-10, f"static moment {d}",
        )
        # scalar (float) inputs too
        a0 = acceleration(float(theta[0]), float(theta_dot[0]), float(omega[0]), d)
        assert_close(a0, sym[0], scale[0], 1e-10, f"θ'' scalar {d}")
        checked.add((n_eff, d.delta))
    assert {(n, dl) for n in ALL_COUNTS for dl in (0, 1)} <= checked


# ---------------------------------------------------------------------------------------
# 4. The equilibrium polynomial form
# ---------------------------------------------------------------------------------------
PARAM_SYMBOLS = {
    "omega": w,
    "lambda": lam,
    "l": l,
    "k": k,
    "theta_bar": theta_bar,
    "rho": rho,
    "mG": mG,
    "r": r,  # at fixed l
    "moment": F,
    "mP": mP,
    "friction_static": Ms,
    "friction_kinetic": Mk,
}
EQ_ARGS = (th, w, mG, rho, r, l, lam, delta, k, theta_bar, mP, F, Ms, Mk)
DERIVATIVES = ("f", "f_x", "f_xx", "f_p", "f_xp", "f_pp")


@functools.lru_cache(maxsize=None)
def equilibrium_functions(n: int, name: str, edge: int = 0):
    """The derivatives of f − σ M_s: an edge of the friction band (M_k plays no part at rest)."""
    static = derive()["eom"][n]["static"] - edge * Ms
    p = PARAM_SYMBOLS[name]
    if name == "lambda":
        static = static.subs(l, lam * r)  # l = λ r, r held fixed
    exprs = {
        "f": static,
        "f_x": sp.diff(static, th),
        "f_xx": sp.diff(static, th, 2),
        "f_p": sp.diff(static, p),
        "f_xp": sp.diff(static, th, p),
        "f_pp": sp.diff(static, p, 2),
    }
    return {
        key: (sp.lambdify(EQ_ARGS, ex, "numpy"), _terms_function(ex, EQ_ARGS))
        for key, ex in exprs.items()
    }


def test_parameter_list_is_covered():
    assert set(PARAMETERS) <= set(PARAM_SYMBOLS), set(PARAMETERS) - set(PARAM_SYMBOLS)


@pytest.mark.parametrize("name", PARAMETERS)
def test_equilibrium_form_matches_derivation(derivation, name):
    rng = np.random.default_rng(1000 + PARAMETERS.index(name))
    seen_n = set()
    for i in range(24):
        n = ALL_COUNTS[i % len(ALL_COUNTS)]
        d = random_design(rng, n=n)
        # eom[n] with m_P = 0 has no follower terms; f_p in m_P stays n r²/2 ... there
        n_eff = d.n
        seen_n.add(n_eff)
        omega = float(rng.uniform(-400.0, 400.0))
        edge = (0, 1, -1)[i % 3]
        problem = EquilibriumProblem.for_design(d, omega, name, edge)
        p = parameter_value(d, omega, name)
        expected_p = {"omega": omega, "lambda": d.l / d.r}.get(name, getattr(d, name, None))
        assert p == pytest.approx(expected_p, rel=1e-15)
        theta = rng.uniform(-1.2, 1.2, 30)
        vals = (omega, d.mG, d.rho, d.r, d.l, d.l / d.r, d.delta, d.k, d.theta_bar, d.mP,
                d.moment, d.friction_static, d.friction_kinetic)
        funcs = equilibrium_functions(n_eff, name, edge)
        for key in DERIVATIVES:
            fn, scale_fn = funcs[key]
            sym = np.broadcast_to(np.asarray(fn(theta, *vals), dtype=float), theta.shape)
            scale = np.broadcast_to(scale_fn(theta, *vals), theta.shape)
            code = getattr(problem, key)(theta, p)
            assert_close(code, sym, scale, 1e-9, f"{key} for {name}, {d}, omega={omega}")
            code_scalar = getattr(problem, key)(float(theta[0]), float(p))
            assert_close(code_scalar, sym[0], scale[0], 1e-9, f"{key} scalar, {name}, {d}")
        # f is the code's static moment as well
        assert_close(
            problem.f(theta, p), static_moment(theta, omega, d) - edge * d.friction_static,
            problem.scale(theta, p) + d.friction_static, 1e-12,
            f"f vs static_moment, {name}, {d}",
        )
    assert len(seen_n) >= 3
