"""Dry friction on θ (docs/model.md#dry-friction) against independent values: the band edges where the
static moment is ±M_s by brentq on f(θ) written here (eq. 11 with a moment), and M_s → 0 giving the smooth
results.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.optimize import brentq
from support import table1

from swash.api import bifurcate

RPM = math.pi / 30


def static_moment(d, theta, omega):
    """f(θ) = ω² (A cos θ − B − δJ3) sin θ + k (θ − θ̄) − M, eq. 11 written out."""
    A, Bd = d.rho + d.mG * d.l**2, d.mG * d.r * d.l + 2 * d.delta * d.rho
    return omega**2 * (A * np.cos(theta) - Bd) * np.sin(theta) + d.k * (theta - d.theta_bar) - d.moment


@pytest.mark.parametrize("delta", [0, 1])
def test_band_edges_against_brentq(delta):
    d = table1(1.0, delta, friction_static=0.3, friction_kinetic=0.2)
    diagram = bifurcate(d, "omega", (0.0, 1500 * RPM), (math.radians(-10), math.radians(60)))
    assert {e.sign for e in diagram.band_edges} == {-1, 1}
    for e in diagram.band_edges:
        inside = (e.param > 1.0) & (e.theta > math.radians(-9.9)) & (e.theta < math.radians(59.9))
        for w, th in zip(e.param[inside][::7], e.theta[inside][::7]):
            def g(t):
                return static_moment(d, t, w) - e.sign * d.friction_static
            root = brentq(g, th - 0.02, th + 0.02, xtol=1e-15) if g(th - 0.02) * g(th + 0.02) < 0 else None
            if root is not None:
                assert th == pytest.approx(root, abs=1e-10)
            assert abs(g(th)) <= 1e-10 * (1.0 + abs(d.k))
    # the smooth curve lies between the edges: at 300 rpm, θ(−M_s) < θ* < θ(+M_s)
    w = 300 * RPM
    star = brentq(lambda t: static_moment(d, t, w), 0.0, 1.0)
    lo = brentq(lambda t: static_moment(d, t, w) + d.friction_static, -0.5, star)
    hi = brentq(lambda t: static_moment(d, t, w) - d.friction_static, star, 1.0)
    assert lo < star < hi


def test_without_friction_no_band_and_the_same_diagram():
    plain = bifurcate(table1(1.0, 1), "omega", (0.0, 1500 * RPM), (math.radians(-10), math.radians(60)))
    zero = bifurcate(table1(1.0, 1, friction_static=0.0, friction_kinetic=0.0), "omega", (0.0, 1500 * RPM),
                     (math.radians(-10), math.radians(60)))
    assert plain.band_edges == () and zero.band_edges == ()
    assert plain.as_dict() == zero.as_dict()


def test_a_tiny_static_moment_gives_edges_on_the_smooth_curve():
    """M_s → 0: every point of both edges is an equilibrium of the smooth f to M_s plus the corrector's
    tolerance (1e-12 of the window's scale of f)."""
    d = table1(1.0, 0, friction_static=1e-12, friction_kinetic=0.0)
    diagram = bifurcate(d, "omega", (0.0, 1000 * RPM), (math.radians(0), math.radians(40)))
    assert len(diagram.band_edges) == 2
    for e in diagram.band_edges:
        assert np.max(np.abs(static_moment(d, e.theta, e.param))) < 1e-11


def test_sweeping_the_static_moment():
    """In M_s the equilibrium does not move, the edges open as f(θ) = ±M_s: M_s = ±f(θ) on each edge."""
    d = table1(1.0, 0, friction_static=0.2, friction_kinetic=0.1)
    w = 500 * RPM
    diagram = bifurcate(d, "friction_static", (0.0, 1.0), (math.radians(-10), math.radians(60)), w)
    for b in diagram.branches:
        assert np.ptp(b.theta) < 1e-12
    for e in diagram.band_edges:
        np.testing.assert_allclose(e.param, e.sign * static_moment(d, e.theta, w), rtol=0, atol=1e-10)
