"""The basis g_j(θ) of the static moment and its θ-derivatives (docs/model.md#equilibria).

f(θ) = Σ_j a_j g_j(θ) with g = (sin θ cos θ, sin θ, tan θ + tan³θ, θ, 1): eq. 10's static
part, with sec⁴θ cos θ sin θ = tan θ + tan³θ so that every term is finite wherever tan θ
is. One implementation, for plain floats (the continuation's hot loop uses ``math``) and
for numpy arrays, with derivatives up to the third.
"""

from __future__ import annotations

import math

import numpy as np

ORDER_MAX = 3


def _trig(theta):
    if isinstance(theta, float):
        return theta, math.sin(theta), math.cos(theta)
    theta = np.asarray(theta, dtype=float)
    return theta, np.sin(theta), np.cos(theta)


def basis(theta, order: int = 2, tan: bool = True) -> tuple[tuple, ...]:
    """(g, g', …, g^(order)) at θ, each a tuple of the five basis values (floats or arrays).

    Constant entries are plain floats (they broadcast); ``tan=False`` skips the follower
    column g_2 = tan θ + tan³θ (0.0 in its place) where its coefficient is zero.
    """
    if not 0 <= order <= ORDER_MAX:
        raise ValueError(f"order must be from 0 to {ORDER_MAX}")
    theta, s, c = _trig(theta)
    t = s / c if tan else 0.0
    sc = s * c
    rows = [(sc, s, t + t * t * t if tan else 0.0, theta, 1.0)]
    if order >= 1:
        sec2 = 1.0 + t * t
        c2 = c * c - s * s
        rows.append((c2, c, sec2 * (1.0 + 3.0 * t * t) if tan else 0.0, 1.0, 0.0))
    if order >= 2:
        rows.append((-4.0 * sc, -s, 4.0 * t * sec2 * (2.0 + 3.0 * t * t) if tan else 0.0, 0.0, 0.0))
    if order >= 3:
        rows.append((-4.0 * c2, -c, 4.0 * sec2 * (2.0 + t * t * (15.0 + 15.0 * t * t)) if tan else 0.0, 0.0, 0.0))
    return tuple(rows)


def leibniz(u, v):
    """The product of two θ-jets (value and three derivatives), by Leibniz's rule."""
    return (
        u[0] * v[0],
        u[1] * v[0] + u[0] * v[1],
        u[2] * v[0] + 2.0 * u[1] * v[1] + u[0] * v[2],
        u[3] * v[0] + 3.0 * (u[2] * v[1] + u[1] * v[2]) + u[0] * v[3],
    )


def cos3_jet(theta) -> tuple:
    """cos³θ and its first three θ-derivatives (the scale factor of :func:`scaled_basis`)."""
    theta, s, c = _trig(theta)
    C = (c, -s, -c, s)
    return leibniz(leibniz(C, C), C)


def scaled_basis(theta, order: int = 3) -> tuple[tuple, ...]:
    """cos³θ·g_j = (sin θ cos⁴θ, sin θ cos³θ, sin θ, θ cos³θ, cos³θ) and its derivatives.

    Multiplying f by cos³θ > 0 (inside ±90°) keeps its zeros and folds (where f = 0,
    (cos³θ f)_θ = cos³θ f_θ, and likewise f_θθ) but not the growth of tan³θ, which would
    swamp a seed scan of the equilibria with followers.
    """
    theta, s, c = _trig(theta)
    one, zero = (1.0, 0.0) if isinstance(theta, float) else (np.ones_like(theta), np.zeros_like(theta))
    S, C = (s, c, -s, -c), (c, -s, -c, s)
    C3 = leibniz(leibniz(C, C), C)
    cols = (leibniz(leibniz(S, C), C3), leibniz(S, C3), S, leibniz((theta * one, one, zero, zero), C3), C3)
    return tuple(tuple(col[a] for col in cols) for a in range(order + 1))


def combine(coeffs, g) -> float | np.ndarray:
    """Σ_j a_j g_j for five coefficients and five basis values."""
    if isinstance(g[0], float) and all(isinstance(a, float) for a in coeffs):
        return coeffs[0] * g[0] + coeffs[1] * g[1] + coeffs[2] * g[2] + coeffs[3] * g[3] + coeffs[4] * g[4]
    return sum(np.asarray(a) * np.asarray(b) for a, b in zip(coeffs, g))
