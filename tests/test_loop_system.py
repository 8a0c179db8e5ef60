"""The crankcase loop as a system (swash.model.loop): its Jacobians against central differences, its
plain-float row against the array kernels, its outputs, its switches, and the limit of a huge crankcase.

Oracles: central differences of the right-hand side and of the outputs (truncation ~h², so 1e-6
relative with h = 1e-6 relative); the array kernels of swash.model.crankcase and swash.model.gas
(the row must equal them to rounding, 1e-13 relative); the plate system of swash.model.plate at a
constant Pc (a crankcase of 1e6 m³ holds Pc within ~1e-12 over a second); the ECV's corners in closed
form, P0 − G I − Ps ∈ {0, ΔP}.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from swash.io.spec_files import load_spec
from swash.model.gas import mean_torque, no_flow_angle
from swash.model.loop import LoopSystem, mean_torque_partials
from swash.model.plate import ConstantSpeed, PlateSystem
from swash.numerics.integrate import integrate_batch

from support import CONFIGS

RPM = math.pi / 30.0
CONFIG_NAMES = ("compressor_loop.toml", "compressor_loop_suction.toml", "compressor_loop_orifice.toml")
DESIGNS = {name: load_spec(CONFIGS / name).to_design() for name in CONFIG_NAMES}
# states: mid stroke, below the no-flow angle, near full stroke, a reversed bleed (Pc < Ps), Pc near Ps;
# none on a corner of the ECV (P0 − G I − Ps = 0 or ΔP), where f has a kink
STATES = [(13.0, 0.3, 6.8e5, 3.13e5), (1.0, -0.2, 9.0e5, 3.0e5), (27.0, 0.0, 5.0e5, 2.7e5), (8.0, 1.0, 2.9e5, 3.05e5),
          (16.0, 0.0, 3.0e5 * (1 + 1e-5), 3.0e5)]
GIVEN = [0.0]
COMMANDS = {"ecv": (0.45, 0.8, 1.05), "orifice": (0.0, 0.2e-6, 1e-6)}


def _cases():
    for name in CONFIG_NAMES:
        d = DESIGNS[name]
        for u in COMMANDS[d.valve]:
            for state in STATES:
                yield pytest.param(name, u, state, id=f"{name[:-5]}-{u:g}-{state[0]:g}deg-{state[2] / 1e5:.4g}bar")


def _system(name, u, state):
    d = DESIGNS[name]
    theta, theta_dot, pc, ps = state
    s = LoopSystem(d, 3000 * RPM, command=u, **({} if d.has_suction_line else {"suction": ps}))
    y = np.array([[math.radians(theta), theta_dot, pc] + ([ps] if d.has_suction_line else [])])
    return s, y


def _relative(a, b, floor):
    return np.max(np.abs(a - b) / np.maximum(np.abs(b), floor))


def _step(y, k):
    """The central difference's step in state k: 1e-6 relative, and in a pressure at most 1e-3 of Pc − Ps
    (where the orifice's √Δp bends fastest)."""
    h = 1e-6 * max(abs(y[0, k]), 1e-3 if k == 0 else 1.0 if k == 1 else 1e5)
    if k >= 2:
        ps = y[0, 3] if y.shape[1] > 3 else None
        gap = abs(y[0, 2] - (ps if ps is not None else GIVEN[0]))
        h = min(h, 1e-3 * gap)
    return h


def _central(fun, x, k, h):
    up, down = x.copy(), x.copy()
    up[0, k] += h
    down[0, k] -= h
    return (fun(up) - fun(down)) / (2.0 * h)


@pytest.mark.parametrize("name, u, state", list(_cases()))
def test_jacobians_match_central_differences(name, u, state):
    s, y = _system(name, u, state)
    one = np.zeros(1, dtype=int)
    J, B = s.jac(0.0, y, one)[0], s.dfdu(0.0, y, one)[0]
    scale = np.abs(J).max(axis=1, keepdims=True) + 1e-300
    GIVEN[0] = s.values.get("suction", 0.0)
    for k in range(y.shape[1]):
        column = _central(lambda yy: s.rhs(0.0, yy, one)[0], y, k, _step(y, k))
        assert np.all(np.abs(J[:, k] - column) <= 1e-6 * scale[:, 0]), (k, J[:, k], column)
    for i, input_name in enumerate(s.inputs):
        v = s.values[input_name]
        h = 1e-6 * max(abs(v), 1e-6)
        if input_name == "suction":
            h = min(h, 1e-3 * abs(y[0, 2] - v))
        column = (s.with_inputs(**{input_name: v + h}).rhs(0.0, y, one)[0]
                  - s.with_inputs(**{input_name: v - h}).rhs(0.0, y, one)[0]) / (2.0 * h)
        floor = np.abs(B).max(axis=1) + 1e-300
        assert np.all(np.abs(B[:, i] - column) <= 1e-6 * np.maximum(floor, np.abs(column))), (input_name, B[:, i], column)


@pytest.mark.parametrize("name, u, state", list(_cases()))
def test_the_float_row_is_the_array_kernels(name, u, state):
    s, y = _system(name, u, state)
    row, batch = s._compute(y, True), s._compute_batch(y, True)
    for got, want in ((row.f, batch.f), (row.jac, batch.jac), (row.dfdu, batch.dfdu)):
        assert _relative(got, want, 1e-300 + 1e-13 * np.abs(want).max()) <= 1e-12
    one, two = s.flows(y), s.flows(np.vstack([y, y]))  # one row: the float path; two: the kernels
    for key, value in two.items():
        if value is not None:
            assert abs(one[key][0] - value[0]) <= 1e-13 * max(abs(two[k][0]) for k in ("blow_by", "valve", "bleed"))


@pytest.mark.parametrize("name", CONFIG_NAMES)
def test_outputs_and_their_partials(name):
    s, y = _system(name, COMMANDS[DESIGNS[name].valve][1], STATES[0])
    out, C, D = s.output(0.0, y, None)[0], s.output_jac(0.0, y, None)[0], s.output_dfdu(0.0, y, None)[0]
    d = DESIGNS[name]
    nar = d.n * math.pi * d.bore**2 / 4.0 * d.r
    assert out[3] == pytest.approx(2.0 * nar * math.tan(y[0, 0]), rel=1e-14)  # n a 2 r tanθ
    for k in range(y.shape[1]):
        h = 1e-6 * max(abs(y[0, k]), 1e-3 if k == 0 else 1.0 if k == 1 else 1e5)
        column = _central(lambda yy: s.output(0.0, yy, None)[0], y, k, h)
        assert np.all(np.abs(C[:, k] - column) <= 1e-6 * (np.abs(column) + 1e-9 * np.abs(C).max())), (k, C[:, k], column)
    for i, input_name in enumerate(s.inputs):
        v = s.values[input_name]
        h = 1e-6 * max(abs(v), 1e-6)
        column = (s.with_inputs(**{input_name: v + h}).output(0.0, y, None)[0]
                  - s.with_inputs(**{input_name: v - h}).output(0.0, y, None)[0]) / (2.0 * h)
        assert np.all(np.abs(D[:, i] - column) <= 1e-6 * (np.abs(column) + 1e-12)), (input_name, D[:, i], column)


@pytest.mark.parametrize("kappa", [1.0, 1.13, 1.4])
@pytest.mark.parametrize("degrees", [0.5, 5.0, 25.0])
def test_mean_torque_partials_match_central_differences(kappa, degrees):
    from swash.model.gas import GasCycle

    gas = GasCycle(7, 0.028, 0.035, 0.5e-6, kappa, 3e5, 15e5)
    theta = math.radians(degrees)
    d_theta, d_ps = mean_torque_partials(theta, gas)
    h = 1e-6 * theta
    want_theta = (mean_torque(theta + h, gas) - mean_torque(theta - h, gas)) / (2 * h)
    from dataclasses import replace

    want_ps = (mean_torque(theta, replace(gas, suction=3e5 + 0.3)) - mean_torque(theta, replace(gas, suction=3e5 - 0.3))) / 0.6
    assert float(d_theta) == pytest.approx(float(want_theta), rel=1e-7, abs=1e-12)
    assert float(d_ps) == pytest.approx(float(want_ps), rel=1e-7, abs=1e-16)


def test_switches_change_sign_at_the_ecv_corners_and_the_no_flow_angle():
    d = DESIGNS["compressor_loop.toml"]
    ps = d.suction
    for current, column in (((d.set_point - ps) / d.set_point_per_ampere, 1),
                            ((d.set_point - ps - d.band) / d.set_point_per_ampere, 2)):
        below = LoopSystem(d, 3000 * RPM, command=current * (1 - 1e-9)).switches(0.0, np.array([[0.2, 0, 7e5]]), None)
        above = LoopSystem(d, 3000 * RPM, command=current * (1 + 1e-9)).switches(0.0, np.array([[0.2, 0, 7e5]]), None)
        assert below[0, column] * above[0, column] < 0.0
    s = LoopSystem(d, 3000 * RPM)
    nf = float(no_flow_angle(s.cycle_at(ps)))
    rows = np.array([[nf * (1 - 1e-9), 0, 7e5], [nf * (1 + 1e-9), 0, 7e5]])
    assert s.switches(0.0, rows, None)[0, 0] < 0.0 < s.switches(0.0, rows, None)[1, 0]


def test_the_plate_rests_on_the_control_curve():
    d = DESIGNS["compressor_loop.toml"]
    s = LoopSystem(d, 3000 * RPM)
    theta = np.radians(np.linspace(2.0, 40.0, 9))
    pc = s.balance_crankcase(theta, d.suction)
    y = np.stack([theta, 0 * theta, pc], axis=1)
    acc = s.rhs(0.0, y, np.zeros(len(y), dtype=int))[:, 1]
    from swash.analyses.control import Plant

    c, e = Plant.of(d.with_values(crankcase=None)).jets(theta, 0)
    assert np.all(np.abs(pc - (c[0] + (3000 * RPM) ** 2 * e[0])) <= 1e-10 * pc)  # the control curve's closed form
    assert np.all(np.abs(acc) <= 1e-9 * 400.0**2 * np.abs(theta))  # at rest, to rounding of ω_n² θ


def test_a_huge_crankcase_holds_pc_and_the_plate_runs_as_at_constant_pc():
    d = DESIGNS["compressor_loop.toml"].with_values(crankcase_volume=1e6)
    w, pc0, t_end = 3000 * RPM, 6.5e5, 0.05
    loop = LoopSystem(d, w)
    y0 = np.array([[math.radians(8.0), 0.0, pc0]])
    t = np.linspace(0.0, t_end, 26)
    got = integrate_batch(loop, (0.0, t_end), y0, t, rtol=1e-11, atol=np.array([1e-14, 1e-12, 1e-6]))
    plate = PlateSystem([d.with_values(crankcase=pc0)], speed=ConstantSpeed(w))
    want = integrate_batch(plate, (0.0, t_end), y0[:, :2], t, rtol=1e-11, atol=np.array([1e-14, 1e-12]))
    assert np.max(np.abs(got.y[0, 2] - pc0)) <= 1e-9 * pc0
    assert np.max(np.abs(np.degrees(got.y[0, 0] - want.y[0, 0]))) <= 1e-8
    assert np.ptp(got.y[0, 0]) > math.radians(1.0)  # the plate moved: from 8° toward its equilibrium
