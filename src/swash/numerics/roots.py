"""Root finders shared by the numerics and the analyses: one of each kind.

* :func:`newton_2x2`: Newton on a 2 × 2 system (special points of curves, fold curves);
* :func:`newton_bracketed`: scalar Newton kept inside a bracket by bisection;
* :func:`bracketed_roots`: vectorised bracketing (Illinois, or Newton given slopes, with bisection), one root
  per element, for many problems at once;
* :func:`illinois`: scalar Illinois regula falsi on a bracket whose every value is costly (a corrected
  point on a curve, a shot orbit, a trial step), ended by the caller's own test.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import Any

import numpy as np

NEWTON_MAXIT = 50
STAGNATION = 1e-10
"""A relative step that stops shrinking below this is at roundoff level: converged."""
BRACKET_STEPS = 120
"""Most steps of :func:`bracketed_roots` (bisection alone needs about 60 to reach a few ulps)."""
EPS = np.finfo(float).eps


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
        if not math.isfinite(x_new):  # f or its slope overflowed: no root this way
            return None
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


def _bracket_evaluator(fn: Callable[..., Any], with_slope: bool, by_rows: bool):
    """evaluate(x, active=None) → (value, slope or None) of :func:`bracketed_roots`' fn as float arrays shaped
    like x; with ``by_rows`` fn sees only the active rows (NaN elsewhere)."""

    def called(x, active):
        if not by_rows:
            return fn(x)
        rows = np.arange(len(x)) if active is None else np.flatnonzero(active)
        part = fn(x[rows], rows)
        wholes = [np.full(len(x), np.nan) for _ in range(2 if with_slope else 1)]
        for whole, piece in zip(wholes, part if with_slope else (part,)):
            whole[rows] = piece
        return tuple(wholes) if with_slope else wholes[0]

    def evaluate(x, active=None):
        out = called(x, active)
        value, slope = out if with_slope else (out, None)
        value = np.asarray(value, dtype=float) + 0.0 * x
        return value, None if slope is None else np.asarray(slope, dtype=float) + 0.0 * x

    return evaluate


def bracketed_roots(fn: Callable[..., Any], lo: np.ndarray, hi: np.ndarray,
                    max_steps: int = BRACKET_STEPS, with_slope: bool = False, by_rows: bool = False,
                    xtol: float | np.ndarray = 0.0) -> np.ndarray:
    """Elementwise roots of fn in brackets [lo, hi] with fn(lo), fn(hi) of opposite signs, vectorised.

    The Illinois variant of regula falsi (superlinear where fn is smooth), with a bisection
    step wherever the bracket has not halved over the last two steps, so it is never much
    slower than bisection and converges onto a jump of fn as onto a root. Each row stops
    when its bracket is down to a few ulps, or to ``xtol`` (one for all rows or one per row;
    the midpoint returned is then within xtol / 2 of the root). Rows without a sign change (or
    with NaN values) stay where they are (the midpoint is returned); callers mask them.
    ``with_slope``: fn returns (value, derivative), and the trial point is the Newton step from
    the end where |fn| is smaller (quadratic at a simple root, where regula falsi may crawl),
    under the same safeguard. ``by_rows`` (1-D brackets): fn is called as fn(x, rows) with only
    the rows still searching (x[rows] and their indices), for an fn whose cost grows with the
    rows it is given.
    """
    lo, hi = np.broadcast_arrays(np.asarray(lo, dtype=float), np.asarray(hi, dtype=float))
    lo, hi = lo.copy(), hi.copy()

    evaluate = _bracket_evaluator(fn, with_slope, by_rows)

    with np.errstate(all="ignore"):
        (f_lo, s_lo), (f_hi, s_hi) = evaluate(lo), evaluate(hi)
        before = np.abs(hi - lo) * 4.0  # the width two steps ago (none yet: no bisection forced)
        last = np.abs(hi - lo) * 4.0
        side = np.zeros(lo.shape)  # +1 when lo moved last, -1 when hi did
        bracketed = np.sign(f_lo) * np.sign(f_hi) < 0.0  # False also for NaN: those rows stay put
        newton = np.full(lo.shape, np.nan)  # with slopes: the root where the Newton step fell below a few ulps
        for _ in range(max_steps):
            width = np.abs(hi - lo)
            ulps = 4.0 * EPS * np.maximum(np.abs(lo), np.abs(hi))
            active = bracketed & (width > np.maximum(ulps, xtol)) & (f_hi != 0.0) & (f_lo != 0.0)
            if with_slope:
                from_lo = np.abs(f_lo) < np.abs(f_hi)
                end = np.where(from_lo, lo, hi)
                trial = end - np.where(from_lo, f_lo / s_lo, f_hi / s_hi)
                small = active & np.isnan(newton) & (np.abs(trial - end) <= 4.0 * EPS * np.abs(end))
                newton = np.where(small, trial, newton)
                active &= np.isnan(newton)
            if not active.any():
                break
            if not with_slope:
                trial = hi - f_hi * (hi - lo) / (f_hi - f_lo)
            mid = 0.5 * (lo + hi)
            a, b = np.minimum(lo, hi), np.maximum(lo, hi)
            inside = np.isfinite(trial) & (trial >= a) & (trial <= b)
            # at least a few ulps inside: a trial on an end (where a root already is, to rounding)
            # would leave the other end to creep in by bisection
            margin = 2.0 * EPS * np.maximum(np.abs(lo), np.abs(hi))
            trial = np.clip(trial, a + margin, b - margin)
            x = np.where(inside & (width <= 0.5 * before), trial, mid)
            fx, sx = evaluate(x, active)
            keep_hi = np.sign(fx) == np.sign(f_lo)  # the root lies in [x, hi]: lo moves
            moved = np.where(keep_hi, 1.0, -1.0)
            if not with_slope:  # Illinois: the same end stuck twice
                f_hi = np.where(keep_hi & (side == 1.0), 0.5 * f_hi, f_hi)
                f_lo = np.where(~keep_hi & (side == -1.0), 0.5 * f_lo, f_lo)
            else:
                s_lo, s_hi = np.where(active & keep_hi, sx, s_lo), np.where(active & ~keep_hi, sx, s_hi)
            lo, f_lo = np.where(active & keep_hi, x, lo), np.where(active & keep_hi, fx, f_lo)
            hi, f_hi = np.where(active & ~keep_hi, x, hi), np.where(active & ~keep_hi, fx, f_hi)
            side = np.where(active, moved, side)
            before, last = np.where(active, last, before), np.where(active, width, last)
    found = np.where(f_lo == 0.0, lo, np.where(f_hi == 0.0, hi, 0.5 * (lo + hi)))
    return np.where(np.isnan(newton), found, newton)


def illinois(fn: Callable[[float], float], a: float, b: float, fa: float, fb: float, *,
             done: Callable[[float, float, float], bool], maxit: int, inside: float = 0.0) -> tuple[float, float, float]:
    """Illinois regula falsi on the bracket between a and b, where fa = fn(a) and fb = fn(b) have
    opposite signs (sign: ``> 0`` or not). Each step evaluates fn at the secant point (kept at least
    ``inside`` of the bracket away from its ends) and replaces the end of the same sign, halving the
    other end's value when the same end moved twice running. Stops when ``done(a, b, x)`` holds for
    the bracket and the last point x, when fn(x) is exactly 0 (a = b = x), or after ``maxit`` steps.
    Returns (a, b, x). fn may raise :class:`RootError` to give up; it propagates.
    """
    side, x = 0, b
    for _ in range(maxit):
        x = (a * fb - b * fa) / (fb - fa) if fb != fa else 0.5 * (a + b)
        if inside:
            lo, hi = min(a, b), max(a, b)
            x = min(max(x, lo + inside * (hi - lo)), hi - inside * (hi - lo))
        fx = fn(x)
        if fx == 0.0:
            return x, x, x
        if (fx > 0) == (fa > 0):
            a, fa = x, fx
            fb, side = (0.5 * fb if side == -1 else fb), -1
        else:
            b, fb = x, fx
            fa, side = (0.5 * fa if side == 1 else fa), 1
        if done(a, b, x):
            break
    return a, b, x
