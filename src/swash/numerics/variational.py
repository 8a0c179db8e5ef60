"""DOP853 for a small system y' = f(t, y) together with its variational equations.

Integrates Phi' = J(t, y) Phi (Phi(t0) = I) and the integrals of tr J, y and Phi,
landing exactly on given breakpoints, where f may have kinks in t. The stepping is
plain Python float arithmetic, unrolled: for d = 2 it costs about 2.5 µs per call
of f and J, half of what scipy's ``solve_ivp`` spends on the same system.
The coefficients are scipy's (Hairer's DOP853 with its 7th-order dense output).
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from functools import lru_cache
from operator import mul

import numpy as np

SAFETY = 0.9  # step size control, as scipy's DOP853
MIN_FACTOR = 0.2
MAX_FACTOR = 10.0
ERROR_EXPONENT = -1.0 / 8.0
MIN_RTOL = 100 * 2.220446049250313e-16  # scipy's floor on rtol
MAX_STEPS = 100_000
SAMPLES = 8  # dense-output samples per step when bracketing extrema


@lru_cache(maxsize=1)
def _tableau():
    """DOP853 coefficients as sparse (index, value) rows of Python floats."""
    from .dop853 import scipy_tableau

    c = scipy_tableau()

    def sparse(row):
        return [(j, float(v)) for j, v in enumerate(row) if v != 0.0]

    a = [sparse(c.A[s, :s]) for s in range(c.N_STAGES_EXTENDED)]
    return {"n": c.N_STAGES, "c": [float(v) for v in c.C], "a": a, "b": sparse(c.B),
            "e3": sparse(c.E3), "e5": sparse(c.E5), "d": [sparse(r) for r in c.D]}


def _combine(terms, K, h, z):
    """z + h * sum(a * K[j]) over the (j, a) terms, on the first len(z) components."""
    for j, a in terms:
        ha = h * a
        z = [u + ha * v for u, v in zip(z, K[j])]
    return z


@lru_cache(maxsize=1)
def _stepper():
    """One DOP853 step as straight-line Python (built once from the tableau).

    ``step(rhs, t, h, z, zm, k0, t_new)`` returns the 13 stages, z_new and the
    5th- and 3rd-order error vectors on zm = z[:m]. Unrolled, the stage sums cost
    less than half of what loops over the coefficients do, and for d = 2 they
    are what a step costs besides the calls of f and J.
    """
    tab = _tableau()

    def comb(terms, first):
        ks = ", ".join(f"k{j}" for j, _ in terms)
        expr = " + ".join(f"{a!r} * k{j}" for j, a in terms)
        return f"[{first}({expr}) for u, {ks} in zip(zm, {ks.replace('k', 'K')})]"

    src = ["def step(rhs, t, h, z, zm, k0, t_new):", "    K0 = k0"]
    for s in range(1, tab["n"]):
        src.append(f"    K{s} = rhs(t + {tab['c'][s]!r} * h, {comb(tab['a'][s], 'u + h * ')})")
    src.append(f"    z_new = {comb(tab['b'], 'u + h * ').replace('zm', 'z')}")
    src.append(f"    K{tab['n']} = rhs(t_new, z_new[:len(zm)])")
    src.append(f"    e5 = {comb(tab['e5'], '')}")
    src.append(f"    e3 = {comb(tab['e3'], '')}")
    src.append(f"    return [{', '.join(f'K{s}' for s in range(tab['n'] + 1))}], z_new, e5, e3")
    namespace: dict = {}
    exec("\n".join(src), namespace)  # noqa: S102 - generated from the tableau only
    return namespace["step"]


@dataclass
class Flow:
    """The result of :func:`integrate_variational` over ``t_span``, from ``y0``.

    At t_end: ``y``, ``monodromy`` (Phi; None without variational equations) and
    the integrals of tr J, y and Phi. ``t`` holds the ends of the accepted steps
    (the breakpoints among them); ``sol`` and ``extrema`` use the dense output.
    """

    t: np.ndarray
    y0: np.ndarray
    y: np.ndarray
    monodromy: np.ndarray | None
    trace_integral: float
    y_integral: np.ndarray
    phi_integral: np.ndarray | None
    success: bool
    message: str
    nfev: int
    njev: int
    nrejected: int
    first_step: float | None
    last_step: float | None  # the step proposed at t_end (at most the largest one taken)
    _steps: list = field(default_factory=list, repr=False)
    _rhs: Callable | None = field(default=None, repr=False)
    _dense: tuple | None = field(default=None, repr=False)

    def sol(self, t, shift=None) -> np.ndarray:
        """y(t), shape (d,) or (d, len(t)), for t in t_span; with a shift s, y(t) + Phi(t) s.

        The shifted output (variational flows only) is that of the start y0 + s,
        to first order in s.
        """
        return np.array([self._value(*self._scalar(c, shift), t) for c in range(len(self.y))])

    def extrema(self, component: int, shift=None) -> tuple[float, float, float, float]:
        """(t_min, y_min, t_max, y_max) of one component of ``sol`` (same shift)."""
        Z, F = self._scalar(component, shift)
        t0, h = self._coefficients()[:2]
        grid = (t0[:, None] + h[:, None] * (np.arange(SAMPLES + 1) / SAMPLES)).ravel()
        v = self._value(Z, F, grid)
        out = []
        for sign in (1.0, -1.0):
            k = int(np.argmin(sign * v))
            cands = [(sign * v[k], grid[k])]
            for s in range(max(k // (SAMPLES + 1) - 1, 0), min(k // (SAMPLES + 1) + 2, len(h))):
                for tc in _critical_points(F[:, s]):
                    tc = t0[s] + h[s] * tc
                    cands.append((sign * self._value(Z, F, tc), tc))
            best, tb = min(cands)
            out += [float(tb), float(sign * best)]
        return out[0], out[1], out[2], out[3]

    def _value(self, Z: np.ndarray, F: np.ndarray, t) -> np.ndarray:
        """The dense polynomial (Z, F) of one component at times t."""
        t0, h = self._coefficients()[:2]
        tt = np.asarray(t, dtype=float)
        i = np.clip(np.searchsorted(self.t, tt, side="right") - 1, 0, len(h) - 1)
        x = (tt - t0[i]) / h[i]
        v = np.zeros_like(x)
        for k, Fk in enumerate(F[::-1]):  # scipy's nested form in x and 1 - x
            v = (v + Fk[i]) * (x if k % 2 == 0 else 1.0 - x)
        return v + Z[i]

    def _scalar(self, c: int, shift) -> tuple[np.ndarray, np.ndarray]:
        """(start values, F) per step of component c of y + Phi shift."""
        _, _, Z, F = self._coefficients()
        d = len(self.y)
        if shift is None:
            return Z[:, c], F[:, :, c]
        w = np.zeros(Z.shape[1])
        w[c], w[d + c * d:d + c * d + d] = 1.0, shift
        return Z @ w, F @ w

    def _coefficients(self) -> tuple:
        """Arrays (t_old, h, z_old, F) of all steps, for y and Phi; 3 more calls per step, once."""
        if self._dense is None:
            if not (self.success and self._rhs):
                raise ValueError(f"no dense output: the integration failed ({self.message})")
            tab, rhs = _tableau(), self._rhs
            n, m = tab["n"], len(self._steps[0][2])
            F = []
            for t, h, z, z_new, K in self._steps:
                K = [k[:m] for k in K]
                for s in range(n + 1, len(tab["a"])):
                    K.append(rhs(t + tab["c"][s] * h, _combine(tab["a"][s], K, h, z))[:m])
                dz = [b - a for a, b in zip(z, z_new)]
                rows = [dz, [h * f - u for f, u in zip(K[0], dz)],
                        [2 * u - h * (f + g) for u, f, g in zip(dz, K[0], K[n])]]
                F.append(rows + [_combine(r, K, h, [0.0] * m) for r in tab["d"]])
            t_old, hs, z_old = (np.array(v) for v in list(zip(*self._steps))[:3])
            self._dense = (t_old, hs, z_old, np.transpose(np.array(F), (1, 0, 2)))
        return self._dense


def _critical_points(F):
    """x in [0, 1] where the derivative of the dense polynomial with coefficients F vanishes."""
    P = np.polynomial.polynomial
    p = np.zeros(1)
    for k, Fk in enumerate(F[::-1]):  # to the power basis in x
        p = P.polymul(P.polyadd(p, [Fk]), [0.0, 1.0] if k % 2 == 0 else [1.0, -1.0])
    roots = P.polyroots(P.polyder(p))  # nearly real ones too: an extra candidate is harmless
    return roots.real[(np.abs(roots.imag) < 1e-6) & (roots.real >= 0) & (roots.real <= 1)]


def _augmented(fun, jac, d, variational):
    """Derivative of z = (y, Phi row-major) with the quadrature terms (tr J, y, Phi) appended."""
    idx = range(d)

    def rhs(t, z):
        y = z[:d]
        f = list(map(float, fun(t, y)))
        if not variational:
            return f + y
        J = [list(map(float, row)) for row in jac(t, y)]
        cols = [z[d + j:d + d * d:d] for j in idx]
        return (f + [sum(map(mul, row, col)) for row in J for col in cols]
                + [sum(J[i][i] for i in idx)] + y + z[d:d + d * d])

    def rhs2(t, z):  # the same for d = 2, unrolled: this runs 12 times a step
        y = z[:2]
        f0, f1 = fun(t, y)
        (a, b), (c, e) = jac(t, y)
        a, b, c, e = float(a), float(b), float(c), float(e)
        p, q, r, s = z[2:6]
        return [float(f0), float(f1), a * p + b * r, a * q + b * s, c * p + e * r, c * q + e * s,
                a + e, y[0], y[1], p, q, r, s]

    return rhs2 if variational and d == 2 else rhs


def _initial_step(rhs, t0, z0, k0, d, interval, rtol, atol):
    """scipy's select_initial_step on the state components."""
    sc = [a + rtol * abs(y) for a, y in zip(atol, z0[:d])]
    d0 = math.sqrt(sum((y / s) ** 2 for y, s in zip(z0, sc)) / d)
    d1 = math.sqrt(sum((f / s) ** 2 for f, s in zip(k0, sc)) / d)
    h0 = 1e-6 if d0 < 1e-5 or d1 < 1e-5 else 0.01 * d0 / d1
    h0 = min(h0, interval)
    k1 = rhs(t0 + h0, _combine([(0, 1.0)], [k0], h0, z0))
    d2 = math.sqrt(sum(((b - a) / s) ** 2 for a, b, s in zip(k0, k1, sc)) / d) / h0
    if d1 <= 1e-15 and d2 <= 1e-15:
        h1 = max(1e-6, h0 * 1e-3)
    else:
        h1 = (0.01 / max(d1, d2)) ** (-ERROR_EXPONENT)
    return min(100 * h0, h1, interval)


def _error_norm(e5, e3, h, z, z_new, d, rtol, atol):
    """scipy's DOP853 error norm; Phi[i, j] is scaled by rtol (atol_i / atol_j + |Phi_ij|)."""
    sc = [a + rtol * max(abs(u), abs(v)) for a, u, v in zip(atol, z, z_new)]
    sc += [rtol * (atol[k // d] / atol[k % d] + max(abs(u), abs(v)))
           for k, u, v in zip(range(len(e5) - d), z[d:], z_new[d:])]
    n5 = sum((u / s) ** 2 for u, s in zip(e5, sc))
    n3 = sum((u / s) ** 2 for u, s in zip(e3, sc))
    if n5 == 0.0:
        return 0.0
    return abs(h) * n5 / math.sqrt((n5 + 0.01 * n3) * len(e5))


def integrate_variational(fun: Callable, jac: Callable | None, t_span: tuple[float, float],
                          y0: Sequence[float] | np.ndarray, *, breakpoints: Sequence[float] = (),
                          rtol: float = 1e-12, atol: float | Sequence[float] = 1e-12,
                          first_step: float | None = None, variational: bool = True) -> Flow:
    """Integrate y' = fun(t, y) and Phi' = jac(t, y) Phi over t_span with DOP853.

    ``fun(t, y)`` gets y as a list of d floats and returns d numbers, ``jac(t, y)``
    a d x d nested sequence or array (always right after fun, at the same t and y).
    No step crosses a breakpoint. The error control covers y (rtol, atol) and Phi;
    ``variational=False`` skips J and Phi.
    """
    t0, t_end = float(t_span[0]), float(t_span[1])
    if not t_end > t0:
        raise ValueError(f"t_span must be increasing; got {t_span}")
    if any(not t0 <= b < t_end for b in breakpoints):
        raise ValueError(f"breakpoints must lie in [{t0}, {t_end}); got {list(breakpoints)}")
    z0 = [float(v) for v in y0]
    d = len(z0)
    if d == 0 or not all(map(math.isfinite, z0)):
        raise ValueError(f"y0 must be a finite, non-empty vector; got {y0}")
    tols = [float(a) for a in np.broadcast_to(np.asarray(atol, dtype=float), (d,))]
    if not rtol > 0 or min(tols) <= 0:
        raise ValueError(f"rtol and atol must be positive; got {rtol}, {atol}")
    rtol = max(float(rtol), MIN_RTOL)
    m = d + d * d if variational else d  # integrated components; the rest are quadratures
    eye = [float(i == j) for i in range(d) for j in range(d)] if variational else []
    z = z0 + eye + [0.0] * (1 + d + d * d if variational else d)
    rhs = _augmented(fun, jac, d, variational)
    shapes = f"fun must return {d} values and jac a {d} x {d} matrix, as y0 has {d}"
    try:
        k0 = rhs(t0, z[:m])
    except (TypeError, ValueError) as exc:  # unpacking a wrong shape, for d = 2
        raise ValueError(f"{shapes} ({exc})") from exc
    if len(k0) != len(z):
        raise ValueError(shapes)
    nfev = 1
    stops = sorted({float(b) for b in breakpoints if b > t0} | {t_end})
    if first_step is None:
        first_step, nfev = _initial_step(rhs, t0, z, k0, d, stops[0] - t0, rtol, tols), 2
    step, n_stages = _stepper(), _tableau()["n"]
    steps: list[tuple] = []
    t, h, ts, nrej = t0, first_step, [t0], 0
    for stop in stops:
        while t < stop:
            h = min(h, stop - t)
            if stop - t < 2 * h:  # split the remainder evenly: no sliver steps
                h = stop - t if stop - t <= h * 1.0001 else 0.5 * (stop - t)
            rejected = False
            while True:
                if h < 10 * math.ulp(max(abs(t), abs(stop))) or len(steps) >= MAX_STEPS:
                    why = "step size too small" if len(steps) < MAX_STEPS else "too many steps"
                    return _flow(ts, z0, z, d, m, False, f"{why} at t = {t!r}", nfev, nrej,
                                 (first_step, h), steps, rhs)
                t_new = stop if h == stop - t else t + h
                K, z_new, e5, e3 = step(rhs, t, h, z, z[:m], k0, t_new)
                nfev += n_stages
                err = _error_norm(e5, e3, h, z, z_new, d, rtol, tols)
                if err < 1.0:
                    break
                finite = math.isfinite(err)
                h *= max(MIN_FACTOR, SAFETY * err**ERROR_EXPONENT) if finite else MIN_FACTOR
                rejected, nrej = True, nrej + 1
            steps.append((t, t_new - t, z[:m], z_new[:m], K))
            factor = MAX_FACTOR if err == 0 else min(MAX_FACTOR, SAFETY * err**ERROR_EXPONENT)
            h = (t_new - t) * (min(1.0, factor) if rejected else factor)
            t, z, k0 = t_new, z_new, K[-1]
            ts.append(t)
    hints = (steps[0][1], min(h, max(s[1] for s in steps))) if steps else (first_step, h)
    return _flow(ts, z0, z, d, m, True, "reached the end of t_span", nfev, nrej, hints, steps, rhs)


def _flow(ts, z0, z, d, m, success, message, nfev, nrej, hints, steps, rhs) -> Flow:
    """The Flow of a run that ended with the state z (the last accepted one)."""
    if not success:
        return Flow(np.array(ts), np.array(z0), np.array(z[:d]), None, math.nan,
                    np.full(d, math.nan), None, False, message, nfev, 0, nrej, hints[0], hints[1])
    variational = m > d
    return Flow(np.array(ts), np.array(z0), np.array(z[:d]),
                np.array(z[d:m]).reshape(d, d) if variational else None,
                z[m] if variational else math.nan,
                np.array(z[m + 1:m + 1 + d] if variational else z[d:]),
                np.array(z[m + 1 + d:]).reshape(d, d) if variational else None,
                True, message, nfev, nfev if variational else 0, nrej, hints[0], hints[1],
                steps, rhs)
