"""A special point a continuation sees but cannot refine is listed with its estimate and why, never dropped:
the orbit sweep (a period doubling of the Mathieu equation, whose exact place is Hill's) and the steady
branch (the toy's Hopf point, exact by Routh-Hurwitz)."""

from __future__ import annotations

import numpy as np
import pytest

import swash.numerics.periodic as periodic
import swash.numerics.steady_curve as steady_curve
from swash.numerics.branches import Unlocated
from swash.numerics.roots import RootError
from swash.numerics.steady import steady_state, trace_steady

from test_periodic_numerics import hill_pd_boundaries, mathieu
from test_system_protocol import SCALE, Toy


def refuse(*_args, **_kwargs):
    raise RootError("refused by the test")


def test_an_orbit_crossing_that_is_not_refined_is_listed_between_its_orbits(monkeypatch):
    q, c = 0.3, 0.1
    monkeypatch.setattr(periodic, "illinois", refuse)
    branch = periodic.trace_orbits(lambda a: mathieu(a, q, c), (0.5, 1.6), [0.0, 0.0])
    assert branch.status == 0, branch.message
    assert not [s for s in branch.special_points if s.type == "period_doubling"]
    exact = hill_pd_boundaries(q, c)
    assert [u.type for u in branch.unlocated] == ["period_doubling"] * len(exact)
    for u, a in zip(sorted(branch.unlocated, key=lambda u: u.param), exact):
        assert isinstance(u, Unlocated) and "refused by the test" in u.reason
        k = np.searchsorted(branch.param, u.param)  # the estimate lies between the two orbits that bracket it ...
        lo, hi = branch.param[k - 1], branch.param[k]
        assert lo <= a <= hi  # ... and so does the exact doubling
        assert u.y.shape == (2,)


def test_a_hopf_point_that_is_not_refined_is_listed_with_its_bracket(monkeypatch):
    toy = Toy()
    exact = (toy.J + toy.c * toy.tau) * (toy.c + toy.k * toy.tau) / (toy.J * toy.tau) - toy.k
    start = steady_state(toy.with_inputs(gain=0.1), [0.3, 0.0, 0.0], scale=SCALE)
    monkeypatch.setattr(steady_curve, "illinois", refuse)
    branch = trace_steady(toy, "gain", start.y, (0.1, 3 * exact), scale=SCALE)
    assert branch.status == 0 and not [s for s in branch.special_points if s.type == "hopf"]
    (u,) = [u for u in branch.unlocated if u.type == "hopf"]
    k = np.searchsorted(branch.param, u.param)
    assert branch.param[k - 1] <= exact <= branch.param[k]
    assert u.y.shape == (3,)
    assert u.words(lambda g: f"gain {g:.4g}") == f"hopf near gain {u.param:.4g} not refined: refused by the test"


def test_a_crossing_of_real_multipliers_is_no_neimark_sacker_point_even_when_not_refined(monkeypatch):
    """x'' + c x' − 2 x = F cos(w t): the multipliers e^{λ T} are real (a saddle) and their product e^{−c T}
    passes 1 at c = 0, where the Neimark-Sacker test function changes sign without a complex pair crossing."""
    from test_periodic_numerics import oscillator

    located = periodic.trace_orbits(lambda c: oscillator(c, -2.0, 0.5, 1.3), (0.1, -0.1), [0.0, 0.0])
    assert located.status == 0 and located.special_points == [] and located.unlocated == []
    assert np.all(np.abs(located.spectrum.imag) == 0.0)
    monkeypatch.setattr(periodic, "illinois", refuse)
    refused = periodic.trace_orbits(lambda c: oscillator(c, -2.0, 0.5, 1.3), (0.1, -0.1), [0.0, 0.0])
    assert refused.status == 0 and refused.special_points == [] and refused.unlocated == []
