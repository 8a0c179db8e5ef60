"""Root finders shared by the numerics and the analyses: one of each kind.

* :func:`newton_2x2`: Newton on a 2 × 2 system (special points of curves, fold curves);
* :func:`newton_bracketed`: scalar Newton kept inside a bracket by bisection;
* :func:`bisect`: vectorised bisection, one root per element, for many problems at once.
"""

from __future__ import annotations

import math
from collections.abc import Callable

import numpy as np

NEWTON_MAXIT = 50
STAGNATION = 1e-10
"""A relative step that stops shrinking below this is at roundoff level: converged."""
BISECT_STEPS = 52
"""Halvings of a bracket: 2⁻⁵² of its width, the resolution of a float."""


class RootError(RuntimeError):
    """A Newton iteration failed (singular Jacobian, divergence or no convergence)."""


def newton_2x2(F: Callable, x: float, p: float, tol: float, x_scale: float = 0.0, p_scale: float = 0.0,
               what: str = "Newton", maxit: int = NEWTON_MAXIT) -> tuple[float, float]:
    """Solve r(x, p) = 0 for F(x, p) → (r1, r2, a, b, c, d), Jacobian [[a, b], [c, d]].

    Converged when the relative step max(|dx|/(|x| + x_scale), |dp|/(|p| + p_scale)) is at
    most ``tol``, or stops shrinking at roundoff level. Raises RootError otherwise.
    """
    prev = math.inf
    for _ in range(maxit):
        r1, r2, a, b, c, d = F(x, p)
        det = a * d - b * c
        if det == 0.0 or not math.isfinite(det):
            raise RootError(f"{what}: singular Jacobian at ({x}, {p})")
        dx = (-r1 * d + b * r2) / det
        dp = (-a * r2 + c * r1) / det
        if not (math.isfinite(dx) and math.isfinite(dp)):
            raise RootError(f"{what}: diverged at ({x}, {p})")
        x += dx
        p += dp
        rx = abs(dx) / max(abs(x) + x_scale, abs(dx)) if dx else 0.0
        rp = abs(dp) / max(abs(p) + p_scale, abs(dp)) if dp else 0.0
        r = max(rx, rp)
        if r <= tol:
            return x, p
        if r >= prev and prev < STAGNATION:
            return x, p
        prev = r
    raise RootError(f"{what}: no convergence from ({x}, {p})")


def newton_bracketed(f: Callable[[float], float], df: Callable[[float], float], x: float,
                     lo: float = -math.inf, hi: float = math.inf, maxit: int = 30, xtol: float = 1e-15,
                     ftol: float = 0.0) -> float | None:
    """A root of f near x, by Newton steps kept inside [lo, hi] by bisection when the bracket is finite.

    Returns None when the derivative vanishes or no root is found (|f| > ftol after maxit).
    """
    for _ in range(maxit):
        fx, slope = f(x), df(x)
        if slope == 0.0:
            return None
        x_new = x - fx / slope
        if not lo <= x_new <= hi:  # a safeguard inside a bracket
            x_new = 0.5 * (lo + hi) if math.isfinite(lo) else x_new
            if f(x_new) * f(lo) > 0:
                lo = x_new
            else:
                hi = x_new
        if abs(x_new - x) <= xtol * max(1.0, abs(x)):
            return float(x_new)
        x = x_new
    return float(x) if abs(f(x)) < ftol else None


def bisect(fn: Callable[[np.ndarray], np.ndarray], lo: np.ndarray, hi: np.ndarray,
           steps: int = BISECT_STEPS) -> np.ndarray:
    """Elementwise roots of fn in brackets [lo, hi] with fn(lo), fn(hi) of opposite signs.

    Rows without a sign change (or with NaN values) converge to an end; callers mask them.
    """
    f_lo = fn(lo)
    for _ in range(steps):
        mid = 0.5 * (lo + hi)
        f_mid = fn(mid)
        left = np.sign(f_mid) == np.sign(f_lo)
        lo = np.where(left, mid, lo)
        f_lo = np.where(left, f_mid, f_lo)
        hi = np.where(left, hi, mid)
    return 0.5 * (lo + hi)
