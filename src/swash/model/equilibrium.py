"""Equilibria of eq. 10/11 as a function of one design parameter.

The static moment is a sum of fixed functions of θ with coefficients that are
quadratic polynomials in any one sweepable parameter p (ω enters as ω², λ and l as
A = ρ + m_G l², the others linearly):

    f(θ, p) = Σ_j (a_j0 + a_j1 p + a_j2 p²) g_j(θ),
    g = (sin θ cos θ, sin θ, tan θ + tan³θ, θ, 1).

This makes f and all its derivatives exact and cheap, and gives the closed forms
for p along an equilibrium curve that the tests use as an oracle.
"""

from __future__ import annotations

import math

import numpy as np

from .design import Design
from .equations import follower_inertia_0

PARAMETER_DIMENSIONS = {
    "omega": "angular_speed",
    "lambda": "dimensionless",
    "l": "length",
    "k": "stiffness",
    "theta_bar": "angle",
    "rho": "inertia",
    "mG": "mass",
    "r": "length",
    "moment": "moment",
    "mP": "mass",
}
"""Sweepable parameters and their physical dimensions.

``r`` is swept at fixed arm length l; ``lambda`` at fixed r."""
PARAMETERS = tuple(PARAMETER_DIMENSIONS)


def parameter_value(d: Design, omega: float, name: str) -> float:
    """The current value of a sweepable parameter."""
    if name == "omega":
        return omega
    if name == "lambda":
        return d.lam
    return float(getattr(d, name))


def coefficients(d: Design, omega: float, name: str) -> np.ndarray:
    """The (5, 3) array a_ji of f(θ, p) for the parameter ``name`` (see module doc)."""
    if name not in PARAMETERS:
        raise ValueError(f"unknown parameter {name!r}; allowed: {', '.join(PARAMETERS)}")
    w, mG, rho, r, l, dl = omega**2, d.mG, d.rho, d.r, d.l, d.delta
    nP = follower_inertia_0(d) * 2.0 / r**2 if r else 0.0  # n m_P
    a = np.zeros((5, 3))
    # constant parts: A, B + δJ3, MP0 at the design's own values
    a[0, 0] = w * (rho + mG * l * l)
    a[1, 0] = -w * (mG * r * l + 2.0 * dl * rho)
    a[2, 0] = -w * nP * r * r / 2.0
    a[3, 0] = d.k
    a[4, 0] = -d.k * d.theta_bar - d.moment
    if name == "omega":
        a[:3, 2] = _coefficients_at_unit_speed(d)
        a[:3, 0] = 0.0
    elif name in ("lambda", "l"):
        s = r if name == "lambda" else 1.0  # l = s p
        a[0] = [w * rho, 0.0, w * mG * s * s]
        a[1] = [-w * 2.0 * dl * rho, -w * mG * r * s, 0.0]
    elif name == "k":
        a[3] = [0.0, 1.0, 0.0]
        a[4] = [-d.moment, -d.theta_bar, 0.0]
    elif name == "theta_bar":
        a[4] = [-d.moment, -d.k, 0.0]
    elif name == "rho":
        a[0] = [w * mG * l * l, w, 0.0]
        a[1] = [-w * mG * r * l, -w * 2.0 * dl, 0.0]
    elif name == "mG":
        a[0] = [w * rho, w * l * l, 0.0]
        a[1] = [-w * 2.0 * dl * rho, -w * r * l, 0.0]
    elif name == "r":
        a[1] = [-w * 2.0 * dl * rho, -w * mG * l, 0.0]
        a[2] = [0.0, 0.0, -w * nP / 2.0]
    elif name == "moment":
        a[4] = [-d.k * d.theta_bar, -1.0, 0.0]
    elif name == "mP":
        a[2] = [0.0, -w * d.n * r * r / 2.0, 0.0]
    return a


def _coefficients_at_unit_speed(d: Design) -> np.ndarray:
    nP = d.n * d.mP if d.has_followers else 0.0
    return np.array(
        [d.rho + d.mG * d.l**2, -(d.mG * d.r * d.l + 2.0 * d.delta * d.rho), -nP * d.r**2 / 2.0]
    )


def basis(theta):
    """g_j(θ) and its first two derivatives, each of shape (5,) + shape(θ)."""
    s, c, t = np.sin(theta), np.cos(theta), np.tan(theta)
    sec2 = 1.0 + t * t
    one, zero = np.ones_like(s), np.zeros_like(s)
    g = np.array([s * c, s, t + t**3, theta * one, one])
    g1 = np.array([c * c - s * s, c, sec2 * (1.0 + 3.0 * t * t), one, zero])
    g2 = np.array([-4.0 * s * c, -s, 2.0 * sec2 * t * (1.0 + 3.0 * sec2 + 3.0 * t * t), zero, zero])
    return g, g1, g2


class EquilibriumProblem:
    """f(θ, p) = 0 for one parameter, with exact derivatives (a ScalarProblem).

    Methods accept floats (fast path, plain math) or numpy arrays.
    """

    def __init__(self, a: np.ndarray):
        self.a = np.asarray(a, dtype=float)
        self._rows = [tuple(float(v) for v in row) for row in self.a]
        self.has_tan_terms = bool(np.any(self.a[2] != 0.0))

    @classmethod
    def for_design(cls, d: Design, omega: float, name: str) -> EquilibriumProblem:
        return cls(coefficients(d, omega, name))

    def _g(self, x):
        if isinstance(x, float):
            s, c, t = math.sin(x), math.cos(x), math.tan(x)
            sec2 = 1.0 + t * t
            return (
                (s * c, s, t + t**3, x, 1.0),
                (c * c - s * s, c, sec2 * (1.0 + 3.0 * t * t), 1.0, 0.0),
                (-4.0 * s * c, -s, 2.0 * sec2 * t * (1.0 + 3.0 * sec2 + 3.0 * t * t), 0.0, 0.0),
            )
        return basis(np.asarray(x, dtype=float))

    def _poly(self, p, order: int):
        if isinstance(p, float):
            if order == 0:
                return [a0 + p * (a1 + p * a2) for a0, a1, a2 in self._rows]
            if order == 1:
                return [a1 + 2.0 * p * a2 for _, a1, a2 in self._rows]
            return [2.0 * a2 for _, _, a2 in self._rows]
        p = np.asarray(p, dtype=float)
        a = self.a.reshape((5, 3) + (1,) * p.ndim)
        if order == 0:
            return a[:, 0] + p * (a[:, 1] + p * a[:, 2])
        if order == 1:
            return a[:, 1] + 2.0 * p * a[:, 2]
        return 2.0 * a[:, 2] * np.ones_like(p)

    def _combine(self, x, p, gi: int, order: int):
        g = self._g(x)[gi]
        c = self._poly(p, order)
        if isinstance(x, float) and isinstance(p, float):
            return sum(ci * gj for ci, gj in zip(c, g))
        return sum(np.asarray(c[j]) * np.asarray(g[j]) for j in range(5))

    def f(self, x, p):
        return self._combine(x, p, 0, 0)

    def f_x(self, x, p):
        return self._combine(x, p, 1, 0)

    def f_xx(self, x, p):
        return self._combine(x, p, 2, 0)

    def f_p(self, x, p):
        return self._combine(x, p, 0, 1)

    def f_xp(self, x, p):
        return self._combine(x, p, 1, 1)

    def f_pp(self, x, p):
        return self._combine(x, p, 0, 2)

    def scale(self, x, p):
        """A magnitude of the terms of f at (x, p), for relative residual tests."""
        g = self._g(x)[0]
        c = self._poly(p, 0)
        return sum(abs(ci * gj) for ci, gj in zip(c, g))

    def parameter_roots(self, x) -> list[float]:
        """Real p with f(x, p) = 0 at fixed x: the closed form along an equilibrium curve."""
        g = self._g(float(x))[0]
        c0, c1, c2 = (sum(row[i] * gj for row, gj in zip(self._rows, g)) for i in range(3))
        if c2 == 0.0:
            return [] if c1 == 0.0 else [-c0 / c1]
        disc = c1 * c1 - 4.0 * c2 * c0
        if disc < 0.0:
            return []
        big = -0.5 * (c1 + math.copysign(math.sqrt(disc), c1))
        roots = [big / c2] + ([c0 / big] if big != 0.0 else [])
        return sorted(set(roots))
