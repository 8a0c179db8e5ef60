"""The cycle kernel's float path against its array path, and the small closed forms beside it
(model/gas_cycle.py): the loop's one-state path takes the same formulas as the arrays."""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np
import pytest

from swash.model.gas_cycle import (
    GasCycle, constants, displacement, displacement_slope, no_flow_angle, scalar_constants, stroke, valve_pieces,
    volume_per_tan,
)
from swash.model.loop_cycle import cycle_means

GAS = GasCycle(7, 0.028, 0.035, 5e-7, 1.13, 3e5, 1.5e6)


@pytest.mark.parametrize("theta", [0.0, 0.003, 0.05, 0.2, 0.45, 1.2])
def test_the_float_stroke_is_the_array_stroke(theta):
    """Each field of :func:`stroke` in floats equals the array path's to rounding (both are one formula)."""
    fs, arr = stroke(theta, scalar_constants(GAS)), stroke(np.array([theta]), constants(GAS))
    for name, a, b in zip(fs._fields, fs, arr):
        assert type(a) in (float, bool), name
        assert a == pytest.approx(float(np.ravel(b)[0]), rel=1e-15, abs=1e-300), name


def test_the_float_stroke_flows_on_either_side_of_the_no_flow_angle():
    nf = no_flow_angle(scalar_constants(GAS))
    assert isinstance(nf, float)
    assert nf == pytest.approx(float(no_flow_angle(constants(GAS))), rel=1e-15)
    assert not stroke(nf * (1 - 1e-9), scalar_constants(GAS)).flows
    assert stroke(nf * (1 + 1e-9), scalar_constants(GAS)).flows


def test_valve_pieces_are_the_means_of_the_travel_over_suction_and_discharge():
    """(1/2π) ∫ (1 − cos x) dx over [x_s, π] and [x_d, 2π], against Gauss-Legendre (exact to rounding here)."""
    t, w = np.polynomial.legendre.leggauss(30)
    for x_s, x_d in ((0.3, 4.0), (math.pi, 2 * math.pi), (1e-3, 3.2)):
        def mean(lo, hi):
            x = lo + (hi - lo) * (t + 1) / 2
            return (hi - lo) / 2 * np.sum(w * (1 - np.cos(x))) / (2 * math.pi)
        got = valve_pieces(x_s, x_d, math.sin)
        assert got[0] == pytest.approx(mean(x_s, math.pi), rel=1e-13, abs=1e-16)
        assert got[1] == pytest.approx(mean(x_d, 2 * math.pi), rel=1e-13, abs=1e-16)


def test_the_displacement_slope_is_the_derivative_of_the_displacement():
    """2 n a r sec²θ against a central difference of n a 2 r tanθ (error ~h² d³/dθ³ ≈ 1e-12 relative at h = 1e-5)."""
    theta, h = np.array([0.05, 0.3, 0.6]), 1e-5
    fd = (displacement(theta + h, 7, 0.028, 0.035) - displacement(theta - h, 7, 0.028, 0.035)) / (2 * h)
    np.testing.assert_allclose(displacement_slope(theta, 7, 0.028, 0.035), fd, rtol=1e-9)
    assert volume_per_tan(7, 0.028, 0.035) == pytest.approx(7 * math.pi * 0.028**2 / 4 * 0.035, rel=1e-15)


@pytest.mark.parametrize("theta, suction", [(0.2, -1e5), (0.2, 0.0), (0.2, 2e6), (math.radians(95), 3e5),
                                            (math.nan, 3e5)])
def test_a_state_outside_the_cycle_gives_nan_in_floats_and_arrays(theta, suction):
    """θ past 90°, Ps ≤ 0 or Ps > Pd (a trial step of the loop's stepper): NaN, never an exception or a complex."""
    gas = replace(GAS, suction=suction)
    with np.errstate(all="ignore"):
        one = cycle_means(theta, gas)
        arrays = cycle_means(np.array([theta]), replace(gas, suction=np.array([suction])))
    assert isinstance(one.balance, float) and math.isnan(one.balance) and math.isnan(one.square_theta)
    if suction != 0.0:  # (arrays at Ps = 0: numpy takes Pd/0 as inf, a cycle without flow)
        assert np.isnan(arrays.balance).all() and np.isnan(arrays.square).all()
