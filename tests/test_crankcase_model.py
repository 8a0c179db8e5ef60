"""The crankcase loop's model (docs/model.md#the-crankcase-loop): orifice, blow-by, valves, rates.

Independent values: MODEL.md's sanity figures, the textbook nozzle formulas written out here,
⟨p²⟩ by adaptive quadrature of the cycle written out here, mass balances, and central
differences for every partial derivative.
"""

from __future__ import annotations

import itertools
import math
from dataclasses import replace

import numpy as np
import pytest
from scipy.integrate import quad

from swash.model import crankcase as cc
from swash.model.gas import GasCycle, cylinder_volume

def approx(expected, rel=0.0, abs=0.0):
    """pytest.approx without its default absolute tolerance of 1e-12 (flows here are ~1e-3 kg/s)."""
    return pytest.approx(expected, rel=rel, abs=abs)


R_YF, TC, MU, GAP, SEAL, BORE = 72.908, 320.0, 1.2e-5, 10e-6, 15e-3, 28e-3
GAS = GasCycle(n=7, bore=BORE, r=0.035, clearance=0.5e-6, kappa=1.13, suction=3e5, discharge=15e5)
MM = 1e-3
ECV = cc.CrankcaseLoop(volume=500e-6, temperature=TC, gas_constant=R_YF, viscosity=MU, gap=GAP, seal_length=SEAL,
                       bleed_area=math.pi * (1.4 * MM) ** 2 / 4, discharge_coefficient=0.7, valve="ecv",
                       set_point=5e5, set_point_per_ampere=2e5, band=1e5, max_area=1.2e-6,
                       suction_volume=1.5e-3, suction_temperature=280.0)
ORIFICE = replace(ECV, valve="orifice")


# -- textbook formulas, written independently of the module --------------------------------------

def nozzle(p_up, p_down, area, cd, kappa, R, T):
    """Isentropic nozzle flow from p_up to p_down (p_up ≥ p_down), textbook form."""
    r = p_down / p_up
    if kappa == 1.0:
        if r >= math.exp(-0.5):
            return cd * area * p_up * math.sqrt(-2.0 * r * r * math.log(r) / (R * T))
        return cd * area * p_up * math.exp(-0.5) / math.sqrt(R * T)
    r_star = (2.0 / (kappa + 1.0)) ** (kappa / (kappa - 1.0))
    if r >= r_star:
        return cd * area * p_up * math.sqrt(2.0 * kappa / ((kappa - 1.0) * R * T)
                                            * (r ** (2.0 / kappa) - r ** ((kappa + 1.0) / kappa)))
    choked = (2.0 / (kappa + 1.0)) ** ((kappa + 1.0) / (2.0 * (kappa - 1.0)))
    return cd * area * p_up * math.sqrt(kappa / (R * T)) * choked


def cycle_pressure_pieces(theta, gas):
    """p(x) of one cylinder, x = ψ + π/2 the angle past TDC, and the x of its valve events."""
    d, r, V0, kap, Ps, Pd = (gas.bore, gas.r, gas.clearance, gas.kappa, gas.suction, gas.discharge)
    a = math.pi * d * d / 4.0

    def V(x):
        return V0 + a * r * math.tan(theta) * (1.0 - math.cos(x))  # 1 + sin ψ = 1 − cos x
    V1 = V(math.pi)
    p_b = max(Ps, Pd * (V0 / V1) ** kap)

    def p(x):
        if x <= math.pi:
            return max(Ps, Pd * (V0 / V(x)) ** kap)
        return min(Pd, p_b * (V1 / V(x)) ** kap)

    V4 = V0 * (Pd / Ps) ** (1.0 / kap)
    V2 = V1 * (p_b / Pd) ** (1.0 / kap)
    events = []
    if V4 < V1 and theta > 0.0:
        c = (V4 - V0) / (a * r * math.tan(theta))  # 1 − cos x_s
        events = [math.acos(1.0 - c), 2.0 * math.pi - math.acos(1.0 - (V2 - V0) / (a * r * math.tan(theta)))]
    return p, events


def brute_mean_square(theta, gas):
    p, events = cycle_pressure_pieces(theta, gas)
    edges = sorted([0.0, math.pi, 2.0 * math.pi, *events])
    total = sum(quad(lambda x: p(x) ** 2, lo, hi, epsabs=0.0, epsrel=1e-13, limit=200)[0]
                for lo, hi in itertools.pairwise(edges))
    return total / (2.0 * math.pi)


# -- sanity figures (MODEL.md) ---------------------------------------------------------------------

def test_one_piston_held_at_discharge_leaks_1_595_g_per_s():
    """The figure assumes one piston with p ≡ Pd = 15 bar all round: the zero-stroke cycle."""
    one = replace(GAS, n=1)
    loop = replace(ECV, gap=GAP)
    leak = cc.blow_by(0.0, 6.5e5, one, loop)["value"]
    assert abs(leak - 1.595e-3) < 0.0005e-3
    by_hand = math.pi * BORE * GAP**3 * (15e5**2 - 6.5e5**2) / (24.0 * MU * R_YF * TC * SEAL)
    assert leak == approx(by_hand, rel=1e-13)
    # over the real cycle the piston sits near Pd for part of a revolution only: far less
    assert cc.blow_by(math.radians(20.0), 6.5e5, one, loop)["value"] < 0.15 * leak


def test_cylinders_draw_about_73_g_per_s():
    """110 cm³/rev at 3,000 rpm, 3 bar and 280 K with η_v 0.9 (R = 72.908): 72.7 g/s."""
    by_hand = 0.9 * 110e-6 * 50.0 * 3e5 / (R_YF * 280.0)
    assert round(by_hand * 1e3) == 73
    nar = 7 * math.pi * BORE**2 / 4 * 0.035
    theta = math.atan(110e-6 / (2.0 * nar))  # 110 cm³/rev swept
    drawn = cc.suction_draw(theta, 3e5, 3000 * math.pi / 30, GAS, ECV)["value"]
    V4_minus_V0 = 0.5e-6 * ((15.0 / 3.0) ** (1.0 / 1.13) - 1.0)
    eta_v = 1.0 - 7 * V4_minus_V0 / 110e-6  # the ideal cycle's: 0.8996, close to the figure's 0.9
    assert eta_v == approx(0.8996, abs=1e-4)
    assert drawn == approx(eta_v * 110e-6 * 50.0 * 3e5 / (R_YF * 280.0), rel=1e-12)
    assert round(drawn * 1e3) == 73


def test_a_1_mm_bleed_from_6_5_to_3_bar_is_choked_at_1_485_g_per_s():
    assert 3.0 / 6.5 == approx(0.462, abs=5e-4)
    assert float(cc.critical_ratio(1.13)) == approx(0.578, abs=5e-4) and 3.0 / 6.5 < cc.critical_ratio(1.13)
    flow = cc.orifice_flow(6.5e5, 3e5, math.pi * MM**2 / 4, 0.7, 1.13, R_YF, TC)
    assert abs(flow - 1.485e-3) < 0.0005e-3
    assert flow == approx(nozzle(6.5e5, 3e5, math.pi * MM**2 / 4, 0.7, 1.13, R_YF, TC), rel=1e-13)


def test_a_gram_per_second_moves_pc_by_0_47_bar_per_second():
    """R Tc/Vc at 500 cm³ (zero stroke) is 4.67e7 Pa/kg: 1 g/s of imbalance is 0.47 bar/s."""
    assert float(cc.crankcase_volume(0.0, GAS, ECV)) == 500e-6
    shut = replace(ORIFICE, gap=0.0)  # no blow-by, valve shut: only the bleed drains
    rate, _ = cc.crankcase_rate(0.0, 0.0, 6.5e5, 3e5, 0.0, GAS, shut)
    bleed = cc.orifice_flow(6.5e5, 3e5, shut.bleed_area, 0.7, 1.13, R_YF, TC)
    assert -rate / bleed == approx(R_YF * TC / 500e-6, rel=1e-14)
    assert -rate / bleed == approx(4.67e7, rel=1e-3)
    assert -rate / bleed * 1e-3 / 1e5 == approx(0.47, abs=5e-3)


# -- orifice ---------------------------------------------------------------------------------------

@pytest.mark.parametrize("kappa", [1.0, 1.13, 1.4, 1.67])
@pytest.mark.parametrize("ratio", [0.05, 0.3, 0.5, 0.55, 0.6, 0.7, 0.9, 0.99, 0.9999])
def test_orifice_matches_the_textbook_in_both_regimes(kappa, ratio):
    args = (1e-6, 0.7, kappa, R_YF, TC)
    exact = nozzle(8e5, 8e5 * ratio, *args)
    rel = 1e-13 * (1.0 + 1.0 / (1.0 - ratio))  # the textbook's r^(2/κ) − r^((κ+1)/κ) cancels as r → 1
    assert cc.orifice_flow(8e5, 8e5 * ratio, *args) == approx(exact, rel=rel)
    assert cc.orifice_flow(8e5 * ratio, 8e5, *args) == approx(-exact, rel=rel)  # reversed


def test_orifice_is_continuous_in_kappa_at_one():
    """κ = 1 is handled in closed form; κ → 1 approaches it without cancellation."""
    for ratio in (0.3, 0.7, 0.95):
        at_one = cc.orifice_flow(8e5, 8e5 * ratio, 1e-6, 0.7, 1.0, R_YF, TC)
        near = cc.orifice_flow(8e5, 8e5 * ratio, 1e-6, 0.7, 1.0 + 1e-9, R_YF, TC)
        assert near == approx(at_one, rel=1e-8)
    assert float(cc.critical_ratio(1.0)) == approx(math.exp(-0.5), rel=1e-15)


@pytest.mark.parametrize("kappa", [1.0, 1.13, 1.4])
def test_orifice_is_c1_at_the_critical_ratio(kappa):
    r_star = float(cc.critical_ratio(kappa))
    args = (1e-6, 0.7, kappa, R_YF, TC)
    below, above = 8e5 * r_star * (1.0 - 1e-9), 8e5 * r_star * (1.0 + 1e-9)
    m_below, _, d_below = cc.orifice_flow_derivatives(8e5, below, *args)
    m_above, _, d_above = cc.orifice_flow_derivatives(8e5, above, *args)
    assert m_below == approx(m_above, rel=1e-12)
    assert d_below == 0.0 and abs(d_above) < 1e-8 * m_above / 8e5  # the subcritical slope vanishes at r*


def test_orifice_laminar_region_is_linear_and_c1():
    """Below x0 = 1e-6 the flow is Cd A p_up √H(x) (x/(4√x0))(5 − x²/x0²), H → 2: finite slope at Δp = 0."""
    x0, p, args = cc.LAMINAR, 6.5e5, (1e-6, 0.7, 1.13, R_YF, TC)
    _, d_from, d_to = cc.orifice_flow_derivatives(p, p, *args)
    slope = 0.7 * 1e-6 * math.sqrt(2.0 / (R_YF * TC)) * 5.0 / (4.0 * math.sqrt(x0))
    assert d_from == approx(slope, rel=1e-12) and d_to == approx(-slope, rel=1e-12)
    edge = p * (1.0 - x0)
    inside = cc.orifice_flow_derivatives(p, edge * (1.0 + 1e-12), *args)
    outside = cc.orifice_flow_derivatives(p, edge * (1.0 - 1e-12), *args)
    for a, b in zip(inside, outside):
        assert a == approx(b, rel=1e-5)  # value and both slopes meet at the edge
    assert outside[0] == approx(nozzle(p, edge * (1.0 - 1e-12), *args), rel=1e-9)  # the textbook loses 6 digits
    # well inside, the flow is linear in Δp to (x/x0)²
    dp = 1e-3 * x0 * p
    assert cc.orifice_flow(p + dp, p, *args) == approx(slope * dp, rel=1e-5)
    assert cc.orifice_flow(p, p + dp, *args) == approx(-slope * dp, rel=1e-5)


def _central(f, x, h):
    return (f(x + h) - f(x - h)) / (2.0 * h)


@pytest.mark.parametrize("kappa", [1.0, 1.13, 1.4])
@pytest.mark.parametrize("p_to", [2e5, 4.5e5, 6e5, 7.9e5, 8e5 * (1 - 3e-7), 8e5, 9e5, 15e5])
def test_orifice_derivatives_match_central_differences(kappa, p_to):
    p_from, args = 8e5, (1e-6, 0.7, kappa, R_YF, TC)
    _, d_from, d_to = cc.orifice_flow_derivatives(p_from, p_to, *args)
    h = 1e-4 if abs(p_to - p_from) < 1.0 else 1.0  # well inside the laminar region, or 1 Pa
    num_from = _central(lambda x: cc.orifice_flow(x, p_to, *args), p_from, h)
    num_to = _central(lambda x: cc.orifice_flow(p_from, x, *args), p_to, h)
    scale = max(abs(d_from), abs(d_to))
    assert abs(num_from - d_from) < 1e-6 * scale and abs(num_to - d_to) < 1e-6 * scale


@pytest.mark.parametrize("kappa", [1.0, 1.13, 1.67])
@pytest.mark.parametrize("x", [1e-5, 2e-4, 6e-4, 9.9e-4])
def test_orifice_derivatives_inside_the_widest_laminar_region(kappa, x):
    """With x0 = 1e-3 the slope of H enters ∂ṁ/∂p at ~x relative. Steps of 0.05 Pa at 8 bar: truncation
    ≲ 2e-9 (the cubic's third derivative), rounding ~1e-12; so checked to 1e-8."""
    args, p_from = (1e-6, 0.7, kappa, R_YF, TC), 8e5
    p_to = p_from * (1.0 - x)
    _, d_from, d_to = cc.orifice_flow_derivatives(p_from, p_to, *args, laminar=1e-3)
    num_from = _central(lambda v: cc.orifice_flow(v, p_to, *args, laminar=1e-3), p_from, 0.05)
    num_to = _central(lambda v: cc.orifice_flow(p_from, v, *args, laminar=1e-3), p_to, 0.05)
    assert num_from == approx(d_from, rel=1e-8) and num_to == approx(d_to, rel=1e-8)


def test_orifice_flow_is_antisymmetric_and_vectorised():
    rng = np.random.default_rng(1)
    pa, pb = rng.uniform(1e5, 20e5, 50), rng.uniform(1e5, 20e5, 50)
    kap = rng.uniform(1.0, 1.67, 50)
    fwd = cc.orifice_flow_derivatives(pa, pb, 1e-6, 0.7, kap, R_YF, TC)
    back = cc.orifice_flow_derivatives(pb, pa, 1e-6, 0.7, kap, R_YF, TC)
    assert np.array_equal(fwd[0], -back[0]) and np.array_equal(fwd[1], -back[2])
    one = [cc.orifice_flow(a, b, 1e-6, 0.7, k, R_YF, TC) for a, b, k in zip(pa, pb, kap)]
    assert np.allclose(fwd[0], one, rtol=1e-15, atol=0.0)


# -- blow-by -----------------------------------------------------------------------------------------

ANGLES = [0.0, 0.5, 1.5, 2.5, 3.0, 10.0, 20.0, 26.5, 45.0]


@pytest.mark.parametrize("kappa, suction", [(1.13, 3e5), (1.0, 3e5), (1.4, 1e5), (1.13, 14e5)])
@pytest.mark.parametrize("degrees", ANGLES)
def test_mean_square_pressure_matches_brute_force_quadrature(kappa, suction, degrees):
    gas = replace(GAS, kappa=kappa, suction=suction)
    theta = math.radians(degrees)
    value = cc.mean_square_pressure(theta, gas)["value"]
    assert value == approx(brute_mean_square(theta, gas), rel=1e-10)


def test_mean_square_pressure_at_zero_stroke_is_discharge_squared():
    sq = cc.mean_square_pressure(0.0, GAS)
    assert sq["value"] == approx(15e5**2, rel=1e-15)
    assert sq["suction"] == 0.0 and sq["discharge"] == approx(2 * 15e5, rel=1e-15)


@pytest.mark.parametrize("degrees", [0.5, 1.5, 3.0, 10.0, 20.0, 40.0])
def test_mean_square_pressure_partials_match_central_differences(degrees):
    """Away from the no-flow corner (2.096°): steps 1e-6 rad and 1e-5 relative, error ≲ 1e-8."""
    theta = math.radians(degrees)
    sq = cc.mean_square_pressure(theta, GAS)
    num = {
        "theta": _central(lambda t: cc.mean_square_pressure(t, GAS)["value"], theta, 1e-6),
        "suction": _central(lambda p: cc.mean_square_pressure(theta, replace(GAS, suction=p))["value"], 3e5, 3.0),
        "discharge": _central(lambda p: cc.mean_square_pressure(theta, replace(GAS, discharge=p))["value"], 15e5, 15.0),
    }
    for key, value in num.items():
        assert value == approx(sq[key], rel=1e-7, abs=1e-9 * sq["value"]), key


def test_blow_by_partials():
    theta, pc = math.radians(12.0), 6.5e5
    bb = cc.blow_by(theta, pc, GAS, ECV)
    beta = 7 * math.pi * BORE * GAP**3 / (24.0 * MU * R_YF * TC * SEAL)
    assert bb["crankcase"] == approx(-2.0 * beta * pc, rel=1e-14)
    assert bb["value"] == approx(beta * (brute_mean_square(theta, GAS) - pc**2), rel=1e-9)
    num = _central(lambda p: cc.blow_by(theta, p, GAS, ECV)["value"], pc, 10.0)
    assert num == approx(bb["crankcase"], rel=1e-9)


# -- valves, volumes and the suction draw ------------------------------------------------------------

def test_valve_laws():
    area, d_u, d_ps = cc.valve_area(0.3e-6, 3e5, ORIFICE)
    assert (area, d_u, d_ps) == (0.3e-6, 1.0, 0.0)
    # ECV: set point 5 bar − 2 bar/A · I, open over 1 bar below it
    for current, ps, opening in [(0.8, 3e5, 0.4), (0.5, 3e5, 1.0), (0.4, 3e5, 1.0), (1.0, 3e5, 0.0), (0.8, 2.5e5, 0.9)]:
        assert cc.valve_area(current, ps, ECV)[0] == approx(1.2e-6 * opening, rel=1e-13, abs=1e-22)
    area, d_i, d_ps = cc.valve_area(0.8, 3e5, ECV)
    assert d_i == approx(_central(lambda i: cc.valve_area(i, 3e5, ECV)[0], 0.8, 1e-4), rel=1e-9)
    assert d_ps == approx(_central(lambda p: cc.valve_area(0.8, p, ECV)[0], 3e5, 10.0), rel=1e-9)
    assert cc.valve_area(1.2, 3e5, ECV)[1:] == (0.0, 0.0)  # shut: no slope
    with pytest.raises(ValueError, match="unknown valve"):
        cc.valve_area(1.0, 3e5, replace(ECV, valve="bellows"))


def test_crankcase_volume_is_what_the_cylinders_leave():
    """Vc + Σ_i (V_i − V0) = Vc0 at every shaft angle: Σ_i (1 + sin ψ_i) = n."""
    theta = math.radians(17.0)
    for phi in np.linspace(0.0, 2.0 * math.pi, 11):
        psi = phi - 2.0 * math.pi * np.arange(7) / 7
        taken = np.sum(cylinder_volume(psi, theta, GAS) - GAS.clearance)
        assert cc.crankcase_volume(theta, GAS, ECV) + taken == approx(500e-6, rel=1e-14)


def test_suction_draw_is_the_ideal_cycles_intake():
    """Per revolution each cylinder takes in (V1 − V4) at Ps, Ts; nothing below the no-flow angle."""
    omega = 2000 * math.pi / 30
    a = math.pi * BORE**2 / 4
    for degrees, ps in [(5.0, 3e5), (20.0, 2.2e5), (26.5, 4e5)]:
        theta = math.radians(degrees)
        V1 = 0.5e-6 + 2 * a * 0.035 * math.tan(theta)
        V4 = 0.5e-6 * (15e5 / ps) ** (1 / 1.13)
        drawn = cc.suction_draw(theta, ps, omega, GAS, ECV)
        assert drawn["value"] == approx(omega / (2 * math.pi) * 7 * (V1 - V4) * ps / (R_YF * 280.0), rel=1e-12)
        assert drawn["omega"] * omega == approx(drawn["value"], rel=1e-15)
        by_theta = _central(lambda t, ps=ps: cc.suction_draw(t, ps, omega, GAS, ECV)["value"], theta, 1e-6)
        by_suction = _central(lambda p, t=theta: cc.suction_draw(t, p, omega, GAS, ECV)["value"], ps, 1.0)
        assert by_theta == approx(drawn["theta"], rel=1e-8)
        assert by_suction == approx(drawn["suction"], rel=1e-8)
    assert cc.suction_draw(math.radians(1.0), 3e5, omega, GAS, ECV)["value"] == 0.0


# -- the rates ------------------------------------------------------------------------------------------

STATES = [  # θ [deg], θ', Pc, Ps, command, loop: in the open band, subcritical, reverse bleed, no flow
    (15.0, 0.3, 6.5e5, 3e5, 0.8, ECV),
    (22.0, -1.0, 10e5, 6e5, 0.7, ECV),
    (8.0, 2.0, 3.5e5, 3.8e5, 0.2e-6, ORIFICE),
    (1.0, 0.5, 9e5, 3e5, 0.5e-6, ORIFICE),
    (12.0, 0.0, 13e5, 3e5, 1.5e-6, ORIFICE),
]
STEPS = {"theta": 1e-6, "theta_dot": 1e-3, "crankcase": 1.0, "suction": 1.0, "omega": 1e-2, "inflow": 1e-5}


def _rates(values, loop):
    th, td, pc, ps, u, w, me = (values[k] for k in cc.STATE_KEYS)
    dpc = cc.crankcase_rate(th, td, pc, ps, u, GAS, loop)
    dps = cc.suction_rate(th, pc, ps, w, me, GAS, loop)
    return dpc, dps


@pytest.mark.parametrize("state", STATES)
def test_rate_partials_match_central_differences(state):
    degrees, td, pc, ps, u, loop = state
    values = {"theta": math.radians(degrees), "theta_dot": td, "crankcase": pc, "suction": ps, "command": u,
              "omega": 3000 * math.pi / 30, "inflow": 0.06}
    steps = dict(STEPS, command=1e-4 if loop.valve == "ecv" else 1e-9)
    (_, d_pc), (_, d_ps) = _rates(values, loop)
    for key in cc.STATE_KEYS:
        def at(x, key=key):
            return _rates(dict(values, **{key: x}), loop)
        plus, minus = at(values[key] + steps[key]), at(values[key] - steps[key])
        for which, exact in ((0, d_pc[key]), (1, d_ps[key])):
            num = (plus[which][0] - minus[which][0]) / (2.0 * steps[key])
            scale = abs(exact) + 1e-6 * abs(plus[which][0]) / max(abs(values[key]), steps[key])
            assert abs(num - exact) <= 1e-6 * scale, (key, which, num, exact)


@pytest.mark.parametrize("state", STATES)
def test_crankcase_and_suction_masses_balance(state):
    """d(Pc Vc/(R Tc))/dt = ṁ_bb + ṁ_v − ṁ_b, and the bleed cancels from crankcase plus suction line."""
    degrees, td, pc, ps, u, loop = state
    theta, omega, inflow = math.radians(degrees), 3000 * math.pi / 30, 0.06
    gas = replace(GAS, suction=ps)
    dpc, _ = cc.crankcase_rate(theta, td, pc, ps, u, GAS, loop)
    dps, _ = cc.suction_rate(theta, pc, ps, omega, inflow, GAS, loop)
    nar = 7 * math.pi * BORE**2 / 4 * 0.035
    vc = 500e-6 - nar * math.tan(theta)
    dvc = -nar / math.cos(theta) ** 2 * td
    crankcase_mass_rate = (vc * dpc + pc * dvc) / (R_YF * TC)
    blow_by = cc.blow_by(theta, pc, gas, loop)["value"]
    valve = cc.orifice_flow(15e5, pc, cc.valve_area(u, ps, loop)[0], 0.7, 1.13, R_YF, TC)
    bleed = cc.orifice_flow(pc, ps, loop.bleed_area, 0.7, 1.13, R_YF, TC)
    scale = abs(blow_by) + abs(valve) + abs(bleed)
    assert abs(crankcase_mass_rate - (blow_by + valve - bleed)) < 1e-13 * scale
    suction_mass_rate = 1.5e-3 * dps / (R_YF * 280.0)
    drawn = cc.suction_draw(theta, ps, omega, GAS, loop)["value"]
    total = crankcase_mass_rate + suction_mass_rate
    assert abs(total - (blow_by + valve + inflow - drawn)) < 1e-13 * (scale + inflow + drawn)


def test_rates_broadcast_over_states_and_designs():
    rng = np.random.default_rng(7)
    th, pc, ps = rng.uniform(0.0, 0.5, 20), rng.uniform(3e5, 14e5, 20), rng.uniform(1.5e5, 4e5, 20)
    bores = rng.uniform(20e-3, 29e-3, 20)
    gas = replace(GAS, bore=bores)
    rate, partials = cc.crankcase_rate(th, 0.1, pc, ps, 0.8, gas, ECV)
    assert rate.shape == (20,) and all(v.shape == (20,) for v in partials.values())
    for i in range(20):
        one, one_partials = cc.crankcase_rate(th[i], 0.1, pc[i], ps[i], 0.8, replace(GAS, bore=bores[i]), ECV)
        assert rate[i] == approx(float(one), rel=1e-13)
        for key in cc.STATE_KEYS:
            assert partials[key][i] == approx(float(one_partials[key]), rel=1e-12, abs=1e-300), key
    grid_rate, _ = cc.suction_rate(th[:, None], pc[None, :], 3e5, 314.0, 0.05, GAS, ECV)
    assert grid_rate.shape == (20, 20)


def test_suction_rate_needs_a_suction_line():
    with pytest.raises(ValueError, match="no suction line"):
        cc.suction_rate(0.2, 6e5, 3e5, 314.0, 0.05, GAS, replace(ECV, suction_volume=None))
