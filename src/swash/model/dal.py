"""The dimensionless arm length and the dimensionless form of eq. 11 (paper eqs. 12-13)."""

from __future__ import annotations

import math
from dataclasses import dataclass

from .coefficients import inertia_terms
from .design import Design
from .equations import centrifugal_B, inertia_A

NEUTRAL_RTOL = 1e-12
"""|Λδ − 1| below this (relative) counts as Λδ = 1, the neutral case of the proposition."""


def dal_of(mG, rho, r, l, delta):
    """Λδ = A / (B + δJ3) = (ρ + m_G l²) / (2δρ + m_G r l) (eq. 12), for floats or arrays."""
    A, Bd, _ = inertia_terms(mG, rho, r, l, delta, 0, 0.0)
    return A / Bd


def dal_value(d: Design, delta: int | None = None) -> float:
    """Λδ (eq. 12) of a design, for its own δ unless given."""
    return dal_of(d.mG, d.rho, d.r, d.l, d.delta if delta is None else delta)


@dataclass(frozen=True)
class DimensionlessForm:
    """Λδ, ν, Cδ, Kδ of eqs. 12-13 and the proposition's verdict on θ = 0."""

    dal: float
    dal0: float
    dal1: float
    nu: float
    C: float
    K: float
    trivial_stable: bool | None

    @property
    def verdict(self) -> str:
        return {True: "stable", False: "unstable", None: "neutral"}[self.trivial_stable]


def trivial_stability(dal: float) -> bool | None:
    """Proposition (sec. 4.1, c = k = 0): θ = 0 is stable if Λδ > 1, unstable if Λδ < 1."""
    if abs(dal - 1.0) <= NEUTRAL_RTOL:
        return None
    return dal > 1.0


def dimensionless_form(d: Design) -> DimensionlessForm:
    """Eq. 12: ν² = (B + δ J3)/A = 1/Λδ, Cδ = c/(A ν), Kδ = k/(A ν²)."""
    A = inertia_A(d)
    nu = math.sqrt(centrifugal_B(d) / A)
    dal = dal_value(d)
    return DimensionlessForm(
        dal=dal,
        dal0=dal_value(d, 0),
        dal1=dal_value(d, 1),
        nu=nu,
        C=d.c / (A * nu),
        K=d.k / (A * nu**2),
        trivial_stable=trivial_stability(dal),
    )
