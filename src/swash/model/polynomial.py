"""Eq. 10's coefficients as polynomials in one or two design parameters.

Every coefficient a_j of the static moment f(θ) = Σ_j a_j g_j(θ) is a polynomial of degree
at most 2 in any sweepable parameter (ω enters as ω², λ and l as A = ρ + m_G l², the others
linearly). :func:`parameter_coefficients` builds them by running the one assembly of
:mod:`swash.model.coefficients` on polynomial arithmetic, which gives the exact
derivatives of f in the parameters that continuation needs, and the closed forms of the
parameter along an equilibrium curve that the tests use as an oracle.
"""

from __future__ import annotations

import numpy as np

from .coefficients import inertia_terms, moment_rows
from .design import Design

_ROOM = 5
"""Powers kept during the assembly (products of up to four factors), before the check that
the result is at most quadratic."""


class Poly:
    """A polynomial in (x, y): ``c[i, m]`` is the coefficient of x^i y^m."""

    def __init__(self, c: np.ndarray):
        self.c = c

    @classmethod
    def const(cls, v: float) -> Poly:
        c = np.zeros((_ROOM, _ROOM))
        c[0, 0] = v
        return cls(c)

    @classmethod
    def var(cls, axis: int) -> Poly:
        c = np.zeros((_ROOM, _ROOM))
        c[(1, 0) if axis == 0 else (0, 1)] = 1.0
        return cls(c)

    @staticmethod
    def of(v) -> Poly:
        return v if isinstance(v, Poly) else Poly.const(float(v))

    def __add__(self, o):
        return Poly(self.c + Poly.of(o).c)

    __radd__ = __add__

    def __neg__(self):
        return Poly(-self.c)

    def __sub__(self, o):
        return self + (-Poly.of(o))

    def __rsub__(self, o):
        return Poly.of(o) - self

    def __mul__(self, o):
        b = Poly.of(o).c
        out = np.zeros((_ROOM, _ROOM))
        for i, m in zip(*np.nonzero(self.c)):
            if np.any(b[_ROOM - i:, :]) or np.any(b[:, _ROOM - m:]):
                raise AssertionError("polynomial degree overflow")
            out[i:, m:] += self.c[i, m] * b[: _ROOM - i, : _ROOM - m]
        return Poly(out)

    __rmul__ = __mul__

    def quadratic(self) -> np.ndarray:
        """The (3, 3) coefficients, checking that no power above 2 occurs."""
        if np.any(self.c[3:, :]) or np.any(self.c[:, 3:]):
            raise AssertionError("a coefficient of f is more than quadratic in a parameter")
        return self.c[:3, :3].copy()


def _symbols(d: Design, omega: float | None, axes: tuple[str, ...], edge: int = 0) -> dict[str, Poly]:
    """Each design quantity as a polynomial in the axes (a λ axis sweeps l = λ r). ``edge`` σ = ±1 adds
    σ M_s to the moment: the edges of the friction band, where f = σ M_s (docs/model.md#dry-friction)."""
    var = {name: Poly.var(i) for i, name in enumerate(axes)}
    names = ("mG", "rho", "r", "k", "theta_bar", "moment", "mP", "friction_static")
    s = {name: var.get(name, Poly.const(getattr(d, name))) for name in names}
    if edge:
        s["moment"] = s["moment"] + float(edge) * s["friction_static"]
    s["l"] = var["lambda"] * s["r"] if "lambda" in var else var.get("l", Poly.const(d.l))
    s["w"] = var["omega"] * var["omega"] if "omega" in var else Poly.const((omega or 0.0) ** 2)
    return s


def parameter_coefficients(d: Design, omega: float | None, axes: tuple[str, ...], edge: int = 0) -> np.ndarray:
    """The (5, 3, 3) array a[j, i, m]: f(θ; x, y) − σ M_s = Σ_j Σ_im a[j, i, m] x^i y^m g_j(θ) (eq. 10).

    ``axes`` names one or two parameters (x, then y; with one, only m = 0 is used);
    ``omega`` is the fixed speed when no axis is ω; ``edge`` σ is 0 for the equilibria themselves
    and ±1 for the edges of the friction band (the kinetic moment enters no static moment).
    """
    s = _symbols(d, omega, axes, edge)
    A, Bd, P0 = inertia_terms(s["mG"], s["rho"], s["r"], s["l"], d.delta, d.n, s["mP"])
    rows = moment_rows(s["w"], A, Bd, P0, s["k"], s["theta_bar"], s["moment"])
    return np.array([Poly.of(row).quadratic() for row in rows])


def dal_one_polynomial(d: Design, axes: tuple[str, str]) -> np.ndarray:
    """(3, 3) coefficients of A − (B + δJ3) = ρ(1 − 2δ) + m_G l (l − r): zero where Λδ = 1 (eq. 12)."""
    s = _symbols(d, None, axes)
    A, Bd, _ = inertia_terms(s["mG"], s["rho"], s["r"], s["l"], d.delta, d.n, s["mP"])
    return (A - Bd).quadratic()
