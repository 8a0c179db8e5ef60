"""What the loop added to the numerics: continuation through the kinks of a piecewise-smooth system.

The toy: x' = v, v' = −k (x − g(u)) − c v with g(u) = clamp(u, 0, 1) (a valve against its stops), so its
steady states are (g(u), 0): a branch with corners at u = 0 and u = 1, where ∂f/∂u jumps. With its
switches (u, 1 − u) the continuation turns both corners, puts a point on each, and reaches the end;
without them the turn at a corner is taken for a jump to another branch and the trace stalls there.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np
import pytest

from swash.numerics.steady import trace_steady


@dataclass(frozen=True)
class Clamped:
    u: float = -0.5
    k: float = 4.0
    c: float = 0.7
    kinked: bool = True

    states = ("x", "v")
    inputs = ("u",)

    def with_inputs(self, **values):
        return replace(self, **values)

    def _g(self):
        return min(max(self.u, 0.0), 1.0), (1.0 if 0.0 < self.u < 1.0 else 0.0)

    def rhs(self, t, y, idx):
        g, _ = self._g()
        return np.stack([y[:, 1], -self.k * (y[:, 0] - g) - self.c * y[:, 1]], axis=1)

    def jac(self, t, y, idx):
        J = np.zeros((len(y), 2, 2))
        J[:, 0, 1], J[:, 1, 0], J[:, 1, 1] = 1.0, -self.k, -self.c
        return J

    def dfdu(self, t, y, idx):
        out = np.zeros((len(y), 2, 1))
        out[:, 1, 0] = self.k * self._g()[1]
        return out

    def switches_(self, t, y, idx):
        return np.tile([self.u, 1.0 - self.u], (len(y), 1))

    def __getattr__(self, name):
        if name == "switches" and self.kinked:
            return self.switches_
        raise AttributeError(name)


def test_the_branch_turns_both_corners_with_a_point_on_each():
    got = trace_steady(Clamped(), "u", [0.0, 0.0], (-0.5, 1.5), scale=[1.0, 1.0], ds_max=0.05)
    assert got.status == 0 and got.param[-1] == pytest.approx(1.5, rel=1e-14)
    for corner in (0.0, 1.0):
        assert np.min(np.abs(got.param - corner)) <= 1e-12
    assert np.allclose(got.y[:, 0], np.clip(got.param, 0.0, 1.0), rtol=0.0, atol=1e-11)
    assert not got.special_points and not got.unlocated


def test_without_switches_the_trace_stalls_at_the_first_corner():
    got = trace_steady(Clamped(kinked=False), "u", [0.0, 0.0], (-0.5, 1.5), scale=[1.0, 1.0], ds_max=0.05)
    assert got.status == -1 and "stalled" in got.message
    assert got.param[-1] == pytest.approx(0.0, abs=1e-6)


def test_the_longest_step_in_the_input_alone():
    got = trace_steady(Clamped(k=4.0), "u", [0.0, 0.0], (-0.5, 1.5), scale=[0.1, 1.0], ds_max=0.5, du_max=0.01)
    steps = np.diff(got.param) / 2.0  # in fractions of the span
    off_corner = np.min(np.abs(got.param[:-1, None] - [0.0, 1.0]), axis=1) > 1e-9  # leaving a corner, the
    assert got.status == 0 and np.all(steps[off_corner] <= 0.01 * (1 + 1e-9))  # step follows the old tangent
    # on the slope (x = u, steep in the scaled x) a step is longer in arclength than in u alone
    arc = np.hypot(np.diff(got.y[:, 0]) / 0.1, np.diff(got.param) / 2.0)
    inside = (got.param[:-1] > 0.05) & (got.param[1:] < 0.95)
    assert np.max(arc[inside]) > 5 * 0.01
