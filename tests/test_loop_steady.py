"""Steady states of the crankcase loop against independent values.

Oracles: scipy's fsolve on the plate's averaged equilibrium (swash.model.equations.static_moment at the
crankcase pressure) and the mass balances written from the rate kernels, with no use of the loop's
search; the mass balance itself (the flows at a steady state balance to rounding, 1e-10 of the largest
flow); the control curve of swash.analyses.control, whose closed form Pc(θ) gives the valve area that
holds a chosen θ; the sign of the balance over the whole range for a loop that has no steady state.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.optimize import fsolve

from swash.analyses.loop.steady import steady_states
from swash.io.spec_files import load_spec
from swash.model.crankcase import blow_by, crankcase_rate, loop_of, orifice_flow, suction_rate
from swash.model.equations import static_moment
from swash.model.gas_load import cycle_of
from swash.model.loop import LoopSystem

from support import CONFIGS

RPM = math.pi / 30.0
WINDOW = (math.radians(3.0), math.radians(26.5))
ECV = load_spec(CONFIGS / "compressor_loop.toml").to_design()
SUCTION = load_spec(CONFIGS / "compressor_loop_suction.toml").to_design()
ORIFICE = load_spec(CONFIGS / "compressor_loop_orifice.toml").to_design()


def _fsolve_state(d, w, command, guess):
    """(θ, Pc[, Ps]) by fsolve: static moment = 0 and dPc/dt = 0 (and dPs/dt = 0) at θ' = 0."""
    lp, gas = loop_of(d), cycle_of(d)
    line = d.has_suction_line
    scale = np.array([1.0, 1e5] + ([1e5] if line else []))

    def residual(x):
        theta, pc = x[0], x[1] * 1e5
        ps = x[2] * 1e5 if line else d.suction
        dd = d.with_values(crankcase=pc, suction=ps)
        from dataclasses import replace

        g = replace(gas, suction=ps)
        out = [static_moment(theta, w, dd) / 10.0, crankcase_rate(theta, 0.0, pc, ps, command, g, lp)[0] / 1e5]
        if line:
            out.append(suction_rate(theta, pc, ps, w, d.inflow, g, lp)[0] / 1e5)
        return [float(v) for v in out]

    x, info, ok, msg = fsolve(residual, np.asarray(guess) / scale, xtol=1e-13, full_output=True)
    assert ok in (1, 3), msg  # 3: converged as far as the step can tell
    assert np.max(np.abs(residual(x))) <= 1e-9, residual(x)
    return x * scale


@pytest.mark.parametrize("design, command, guess", [
    (ECV, 0.8, (0.23, 6.8e5)), (ECV, 0.6, (0.05, 8.4e5)), (ECV, 1.0, (0.49, 4.9e5)), (ECV, 0.45, (0.03, 9.2e5)),
    (ORIFICE, 0.2e-6, (0.2, 7.1e5)),
    (SUCTION, 0.8, (0.3, 6.4e5, 3.1e5)), (SUCTION, 0.45, (0.26, 7.3e5, 3.6e5))],
    ids=["ecv-0.8A", "ecv-0.6A", "ecv-1A", "ecv-0.45A", "orifice", "suction-0.8A", "suction-0.45A"])
def test_steady_states_against_fsolve(design, command, guess):
    w = 3000 * RPM
    want = _fsolve_state(design, w, command, guess)
    states, message = steady_states(LoopSystem(design, w, command=command), WINDOW)
    got = min(states, key=lambda s: abs(s.theta - want[0]))
    assert got.theta == pytest.approx(want[0], rel=1e-9)
    assert got.crankcase == pytest.approx(want[1], rel=1e-9)
    if design.has_suction_line:
        assert got.suction == pytest.approx(want[2], rel=1e-9)
    assert got.y[1] == 0.0 or abs(got.y[1]) < 1e-12


@pytest.mark.parametrize("design", [ECV, SUCTION, ORIFICE], ids=["ecv", "suction", "orifice"])
def test_the_flows_balance_at_every_steady_state(design):
    states, _ = steady_states(LoopSystem(design, 3000 * RPM), WINDOW)
    assert states
    for s in states:
        f = s.flows
        biggest = max(abs(f[k]) for k in ("blow_by", "valve", "bleed"))
        assert abs(f["blow_by"] + f["valve"] - f["bleed"]) <= 1e-10 * biggest
        assert abs(f["residual"]) <= 1e-10 * biggest
        if design.has_suction_line:
            assert abs(f["inflow"] + f["bleed"] - f["draw"]) <= 1e-10 * f["draw"]


@pytest.mark.parametrize("degrees", [6.0, 15.0, 24.0])
def test_the_area_that_holds_a_chosen_pc_gives_the_control_curves_theta(degrees):
    from swash.analyses.control import Plant

    theta, w = math.radians(degrees), 3000 * RPM
    d = ORIFICE
    c, e = Plant.of(d.with_values(crankcase=None)).jets(theta, 0)
    pc = float(c[0] + w * w * e[0])  # the control curve's closed form
    lp, gas = loop_of(d), cycle_of(d)
    bleed = float(orifice_flow(pc, d.suction, lp.bleed_area, lp.discharge_coefficient, d.kappa, lp.gas_constant,
                               lp.temperature))
    leak = float(blow_by(theta, pc, gas, lp)["value"])
    per_area = float(orifice_flow(d.discharge, pc, 1.0, lp.discharge_coefficient, d.kappa, lp.gas_constant,
                                  lp.temperature))
    area = (bleed - leak) / per_area
    states, _ = steady_states(LoopSystem(d, w, command=area), WINDOW)
    got = min(states, key=lambda s: abs(s.theta - theta))
    assert got.theta == pytest.approx(theta, rel=1e-10)
    assert got.crankcase == pytest.approx(pc, rel=1e-10)


def test_a_state_outside_the_window_and_a_saddle_beyond_it():
    states, _ = steady_states(LoopSystem(ECV, 3000 * RPM, command=1.0), WINDOW)
    inside = [s for s in states if s.theta < math.radians(40.0)]
    assert len(inside) == 1 and inside[0].stable and not inside[0].in_window  # 28.3° > 26.5°
    saddle = [s for s in states if s.theta > math.radians(40.0)]
    assert saddle and not saddle[0].stable
    real = saddle[0].eigenvalues[np.abs(saddle[0].eigenvalues.imag) == 0.0].real
    assert np.any(real > 0.0)  # one real eigenvalue in the right half-plane: a saddle


def test_no_steady_state_says_why():
    drained = ORIFICE.with_values(valve_area=0.0, bleed_area=math.pi * 3e-3**2 / 4.0)  # a shut valve, a 3 mm bleed
    states, message = steady_states(LoopSystem(drained, 3000 * RPM), WINDOW)
    assert not states
    assert "the bleed drains the crankcase faster than the blow-by and the valve feed it at every stroke" in message
