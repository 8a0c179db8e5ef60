"""The control characteristic of the loop: folds and Hopf points against root finders written here, the
corners of the valve law, the ends of the range, and a Hopf point's oscillation in a simulation.

Oracles: with Ps given the steady states are explicit in θ (Pc from the plate at rest, the valve area
from the crankcase balance, the current from the ECV's law), so a fold is a root of det ∂f/∂y along
that explicit branch (brentq); a Hopf point of the hunting config along ω is a root of the real part
of its complex pair at steady states found by scipy's fsolve (brentq); a corner of the ECV sits where
P0 − G I − Ps is 0 or ΔP, closed form.
"""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np
import pytest
from scipy.optimize import brentq, fsolve

from swash.analyses.loop.sweep import trace_speed
from swash.io.spec_files import load_spec
from swash.model.crankcase import crankcase_rate, loop_of, suction_rate
from swash.model.equations import static_moment
from swash.model.gas_load import cycle_of
from swash.model.loop import LoopSystem
from swash.numerics.integrate import integrate_batch

from support import CONFIGS, ecv_current

RPM = math.pi / 30.0
WINDOW = (math.radians(3.0), math.radians(26.5))
ECV = load_spec(CONFIGS / "compressor_loop.toml").to_design()
HUNTING = load_spec(CONFIGS / "compressor_loop_hunting.toml").to_design()


def _explicit_current(d, w, theta):
    """(I, Pc) of the steady state at θ with Ps given: the plate at rest sets Pc, the balance the valve area."""
    pc = float(LoopSystem(d, w).balance_crankcase(theta, d.suction))
    return ecv_current(d, theta, pc), pc


def test_a_fold_against_brentq_on_the_determinant():
    w = 6000 * RPM
    sweep = trace_speed(LoopSystem(ECV, w), "current", (0.9, 1.0), WINDOW)
    (fold,) = [s for s in sweep.specials if s.type == "fold"]

    def det(theta):
        current, pc = _explicit_current(ECV, w, theta)
        J = LoopSystem(ECV, w, command=current).jac(0.0, np.array([[theta, 0.0, pc]]), np.zeros(1, dtype=int))[0]
        return float(np.linalg.det(J))

    theta = brentq(det, math.radians(26.0), math.radians(33.0), xtol=1e-15, rtol=1e-15)
    current, pc = _explicit_current(ECV, w, theta)
    assert fold.param == pytest.approx(current, rel=1e-9)
    assert fold.y[0] == pytest.approx(theta, rel=1e-9)
    assert fold.y[2] == pytest.approx(pc, rel=1e-9)
    h = 1e-5
    slope = (_explicit_current(ECV, w, theta + h)[0] - _explicit_current(ECV, w, theta - h)[0]) / (2 * h)
    assert abs(slope) < 1e-6  # the current turns back there: two strokes for one current


def _fsolve_state(d, w, guess):
    lp, gas = loop_of(d), cycle_of(d)

    def residual(x):  # in ln Ps: fsolve's full steps keep Ps > 0 (outside the cycle the model is NaN)
        theta, pc, ps = x[0], x[1] * 1e5, math.exp(x[2]) * 1e5
        g = replace(gas, suction=ps)
        return [float(static_moment(theta, w, d.with_values(crankcase=pc, suction=ps))) / 10.0,
                float(crankcase_rate(theta, 0.0, pc, ps, d.current, g, lp)[0]) / 1e5,
                float(suction_rate(theta, pc, ps, w, d.inflow, g, lp)[0]) / 1e5]

    start = [guess[0], guess[1] / 1e5, math.log(guess[2] / 1e5)]
    x, _, ok, msg = fsolve(residual, np.asarray(start), xtol=1e-13, full_output=True)
    assert np.max(np.abs(residual(x))) <= 1e-10, msg  # (fsolve may call a root it started at "no progress")
    return np.array([x[0], x[1] * 1e5, math.exp(x[2]) * 1e5])


def test_a_hopf_point_against_brentq_on_the_real_part():
    lo, hi = 2000 * RPM, 3000 * RPM
    sweep = trace_speed(LoopSystem(HUNTING, lo), "omega", (lo, hi), WINDOW)
    (hopf,) = [s for s in sweep.specials if s.type == "hopf"]
    guess = [hopf.y[0], hopf.y[2], hopf.y[3]]

    def real_part(w):
        y = _fsolve_state(HUNTING, w, guess)
        J = LoopSystem(HUNTING, w).jac(0.0, np.array([[y[0], 0.0, y[1], y[2]]]), np.zeros(1, dtype=int))[0]
        lam = np.linalg.eigvals(J)
        pair = lam[np.abs(lam.imag) > 1.0]
        return float(np.max(pair.real[np.abs(pair) < 200.0]))  # the loop's pair, not the plate's

    w = brentq(real_part, lo, hi, xtol=1e-12, rtol=1e-15)
    assert hopf.param == pytest.approx(w, rel=1e-9)
    assert hopf.values["frequency"] == pytest.approx(71.58, rel=1e-3)


@pytest.mark.slow
def test_beyond_the_hopf_point_the_loop_hunts():
    w = 6000 * RPM
    s = LoopSystem(HUNTING, w)
    y = _fsolve_state(HUNTING, w, [0.12, 4.6e5, 3.4e5])
    y0 = np.array([[y[0], 0.0, y[1], y[2] + 20.0]])  # 20 Pa off the steady suction pressure
    t = np.linspace(0.0, 2.5, 2501)
    scale = np.array([1e-2, 1.0, 1e4, 1e4])  # an oscillation of the loop, not its digits: rtol 1e-5 shows it
    run = integrate_batch(s, (0.0, 2.5), y0, t, rtol=1e-5, atol=1e-5 * scale, method="rodas")
    ps = run.y[0, 3]

    def amplitude(a, b):
        part = ps[(t >= a) & (t <= b)]
        return 0.5 * (part.max() - part.min())

    assert amplitude(0.0, 0.2) < 30.0
    assert amplitude(2.0, 2.5) > 5.0 * 20.0  # grown fivefold: hunting
    assert amplitude(2.0, 2.5) > 0.9 * amplitude(1.5, 2.0)  # and not dying out (growing or a limit cycle)


def test_the_ecv_corners_and_the_no_flow_angle_are_points_of_the_branch():
    w = 3000 * RPM
    sweep = trace_speed(LoopSystem(ECV, w), "current", (0.4, 1.1), WINDOW)
    (branch,) = [b for b in sweep.branches if b.param[0] == 0.4]  # (another, unstable, beyond 60°)
    for corner in ((ECV.set_point - ECV.suction) / ECV.set_point_per_ampere,
                   (ECV.set_point - ECV.suction - ECV.band) / ECV.set_point_per_ampere):
        assert np.min(np.abs(branch.param - corner)) <= 1e-12 * corner
    nf = LoopSystem(ECV, w).no_flow_angle(ECV.suction)
    assert np.min(np.abs(branch.y[:, 0] - nf)) <= 1e-12 * nf
    assert branch.param[0] == 0.4 and branch.param[-1] == pytest.approx(1.1, rel=1e-14)
    assert not [x for x in sweep.specials if x.y[0] < math.radians(40.0)]


def test_an_end_without_a_steady_state_is_said_and_the_branch_seeded_from_the_other():
    sweep = trace_speed(LoopSystem(ECV, 6000 * RPM), "current", (0.9, 1.0), WINDOW)
    assert any("no steady state at 1 A" in n for n in sweep.notes)
    assert sweep.branches and sweep.branches[0].param[0] == 0.9


def test_a_hopf_point_that_is_not_refined_is_a_note_in_people_s_units(monkeypatch):
    import swash.numerics.steady_curve as steady_curve
    from swash.numerics.roots import RootError

    def refuse(*_args, **_kwargs):
        raise RootError("refused by the test")

    lo, hi = 2000 * RPM, 3000 * RPM
    located = [s for s in trace_speed(LoopSystem(HUNTING, lo), "omega", (lo, hi), WINDOW).specials if s.type == "hopf"]
    monkeypatch.setattr(steady_curve, "illinois", refuse)
    sweep = trace_speed(LoopSystem(HUNTING, lo), "omega", (lo, hi), WINDOW)
    assert not [s for s in sweep.specials if s.type == "hopf"]
    (said,) = [n for n in sweep.notes if n.startswith("at ") and "hopf near" in n]
    assert said.endswith("not refined: refused by the test") and " rpm" in said.split("hopf near")[1]
    assert len(located) == 1
