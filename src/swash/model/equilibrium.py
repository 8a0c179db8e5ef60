"""Equilibria of eq. 10/11 as a function of one design parameter.

The static moment is f(θ, p) = Σ_j (a_j0 + a_j1 p + a_j2 p²) g_j(θ) on the basis of
:mod:`swash.model.basis`, with the coefficients of :func:`swash.model.polynomial.parameter_coefficients`.
This makes f and all its derivatives exact and cheap, and gives the closed forms for p
along an equilibrium curve that the tests use as an oracle.
"""

from __future__ import annotations

import math

import numpy as np

from .basis import basis
from .design import Design
from .gas_load import GasTerm
from .parameters import SWEEPABLE, unknown
from .polynomial import parameter_coefficients


def parameter_value(d: Design, omega: float, name: str) -> float:
    """The current value of a sweepable parameter."""
    if name == "omega":
        return omega
    if name == "lambda":
        return d.lam
    return float(getattr(d, name))


def coefficients(d: Design, omega: float, name: str, edge: int = 0) -> np.ndarray:
    """The (5, 3) array a_ji of f(θ, p) − σ M_s for the parameter ``name`` (see module doc; σ = ``edge``)."""
    if name not in SWEEPABLE:
        raise ValueError(unknown(name, SWEEPABLE))
    return parameter_coefficients(d, omega, (name,), edge)[:, :, 0]


class EquilibriumProblem:
    """f(θ, p) = 0 for one parameter, with exact derivatives (a continuation problem).

    Methods accept floats (fast path, plain math) or numpy arrays.
    """

    def __init__(self, a: np.ndarray, gas: GasTerm | None = None):
        self.a = np.asarray(a, dtype=float)
        self.gas = gas
        self._rows = [tuple(float(v) for v in row) for row in self.a]
        self.has_tan_terms = bool(np.any(self.a[2] != 0.0))

    @classmethod
    def for_design(cls, d: Design, omega: float, name: str, edge: int = 0) -> EquilibriumProblem:
        """f(θ, p) of the design; with a gas cycle f also holds −M_gas(θ; Pc) (:mod:`swash.model.gas_load`).
        ``edge`` σ = ±1 gives f − σ M_s instead: an edge of the friction band (docs/model.md#dry-friction)."""
        return cls(coefficients(d, omega, name, edge), GasTerm(d, name) if d.has_gas else None)

    def _g(self, x):
        return basis(x if isinstance(x, float) else np.asarray(x, dtype=float), 2)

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

    def _part(self, x, p, gi: int, order: int, slot: int):
        value = self._combine(x, p, gi, order)
        return value if self.gas is None else value + self.gas.jet(x, p)[slot]

    def f(self, x, p):
        return self._part(x, p, 0, 0, 0)

    def f_x(self, x, p):
        return self._part(x, p, 1, 0, 1)

    def f_xx(self, x, p):
        return self._part(x, p, 2, 0, 2)

    def f_p(self, x, p):
        return self._part(x, p, 0, 1, 3)

    def f_xp(self, x, p):
        return self._part(x, p, 1, 1, 4)

    def f_pp(self, x, p):
        return self._part(x, p, 0, 2, 5)

    def scale(self, x, p):
        """A magnitude of the terms of f at (x, p), for relative residual tests."""
        g = self._g(x)[0]
        c = self._poly(p, 0)
        size = sum(abs(ci * gj) for ci, gj in zip(c, g))
        return size if self.gas is None else size + abs(self.gas.jet(x, p)[0])

    def degenerate_parameters(self, rtol: float = 1e-12) -> list[float]:
        """The p at which f(θ, p) = 0 for every θ (all five coefficients vanish), e.g. ω = 0 without
        spring and moment: there every angle is an equilibrium. A gas moment rules this out."""
        if self.gas is not None:
            return []
        rows = [row for row in self._rows if any(row)]
        if not rows:
            return []
        a0, a1, a2 = rows[0]
        if a2:
            disc = a1 * a1 - 4.0 * a2 * a0
            candidates = [] if disc < 0 else [(-a1 + sgn * math.sqrt(disc)) / (2.0 * a2) for sgn in (1.0, -1.0)]
        else:
            candidates = [] if not a1 else [-a0 / a1]
        out = []
        for p in dict.fromkeys(candidates):
            sizes = [abs(c0) + abs(c1 * p) + abs(c2 * p * p) for c0, c1, c2 in rows]
            if all(abs(c0 + p * (c1 + p * c2)) <= rtol * max(size, 1e-300) for (c0, c1, c2), size in zip(rows, sizes)):
                out.append(p + 0.0)  # no negative zero
        return sorted(out)

    def parameter_roots(self, x) -> list[float]:
        """Real p with f(x, p) = 0 at fixed x: the closed form along an equilibrium curve (without gas)."""
        if self.gas is not None:
            raise ValueError("no closed form with a gas moment")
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

    def parameter_roots_on(self, theta) -> np.ndarray | None:
        """The real roots p of f(θ, p) = 0 at each θ of a grid, shape (2, len(θ)), the lower first (so
        each row is continuous in θ), NaN where there are fewer: f is quadratic in p (c0 + c1 p + c2 p², the gas moment adding to c0, and for the linear
        crankcase to c1), so every equilibrium curve is p(θ) in closed form. None where the parameter
        enters the gas moment nonlinearly (no closed form)."""
        theta = np.asarray(theta, dtype=float)
        g = basis(theta, 0)[0]
        c0, c1, c2 = (sum(self.a[j, i] * g[j] for j in range(5)) + 0.0 * theta for i in range(3))
        if self.gas is not None:
            if self.gas.kind == "nonlinear":
                return None
            D = self.gas.table(theta, 0.0, 0)
            c0, c1 = c0 + np.asarray(D[0][0]), c1 + np.asarray(D[1][0])
        with np.errstate(divide="ignore", invalid="ignore"):
            disc = c1 * c1 - 4.0 * c2 * c0
            root = np.sqrt(np.where(disc >= 0.0, disc, np.nan))
            big = -0.5 * (c1 + np.copysign(root, c1))
            quadratic = c2 != 0.0
            linear = ~quadratic & (c1 != 0.0)  # c1 = c2 = 0: f does not depend on p (no curve p(θ) here)
            first = np.where(quadratic, big / np.where(quadratic, c2, 1.0),
                             np.where(linear, -c0 / np.where(linear, c1, 1.0), np.nan))
            second = np.where(quadratic & (big != 0.0), c0 / np.where(big != 0.0, big, 1.0), np.nan)
        return np.stack([np.fmin(first, second), np.where(np.isnan(second), np.nan, np.fmax(first, second))])
