"""Periodic orbits of small periodically forced systems y' = f(t, y), f(t + T, y) = f(t, y).

One orbit by shooting, with its Floquet multipliers, is :mod:`.shooting` (its names are
importable from here too). Natural-parameter continuation follows an orbit along a parameter
and locates where a multiplier leaves the unit circle: through +1 (fold of orbits, where the
continuation stops), through -1 (period doubling) or as a complex pair (Neimark-Sacker).
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence

import numpy as np

from .branches import Branch, SpecialPoint, Unlocated, empty_branch
from .roots import RootError, illinois
from .shooting import (
    ATOL, CONSISTENT, MAXITER, RTOL, TOL, PeriodicOrbit, PeriodicProblem, inexact_rtol, multiplier_accuracy,
    orbit_from_flow, periodic_orbit, shoot, stability_verdict,
)
from .variational import integrate_variational

__all__ = ["ATOL", "MAXITER", "RTOL", "TOL", "PeriodicOrbit", "PeriodicProblem",
           "crossing_functions", "multiplier_accuracy", "periodic_orbit", "stability_verdict", "trace_orbits"]

DP_MAX_FRAC = 0.02  # default dp_max = DP_MAX_FRAC * |p_end - p_start|
DP_MIN_FRAC = 1e-9  # default dp_min
GROW, SHRINK = 1.5, 0.5  # step factors after an easy / a failed step
CONT_MAXITER = 6  # Newton iterations per continuation step (fails fast)
EASY, HARD = 2, 5  # grow dp after at most EASY iterations, shrink after HARD
JUMP = 1.0  # reject a point farther from its prediction than JUMP * the predicted or last step
LOCATE_TOL = 1e-12  # special points: relative change of the parameter
LOCATE_MAXIT = 40
FD_STEP = 1e-7  # relative step of the difference quotient in the parameter
IMAG_TOL = 1e-8  # a multiplier with |Im| below this is real
ORDER_MAX = 6  # the predictor: a polynomial in p through at most ORDER_MAX + 1 of the last points
SINGLE = 0.5  # a start at rtol when what Newton's ω says one iteration leaves, ω e^2 / 2, is below SINGLE * tol
DIRECT = 100.0  # and e is within DIRECT * CONSISTENT * tol: a looser iteration's noise may be its tolerance itself
SAFETY = 3.0  # on the last prediction's observed error, as an estimate of the next one's
OMEGA_SAFETY = 10.0  # Newton's ω along the branch: OMEGA_SAFETY times the least estimate so far

TYPES = ("fold", "period_doubling", "neimark_sacker")
_FOLD = ("fold of periodic orbits at p = {!r}: the branch turns back, "
         "natural-parameter continuation stops there")


def crossing_functions(M: np.ndarray) -> dict[str, float]:
    """The test functions, smooth in M: zero where a multiplier crosses +1, -1 or |mu| = 1.

    det(M - I), det(M + I) and, for a complex pair, the bialternate product
    prod_{i<j} (mu_i mu_j - 1).
    """
    mu = np.linalg.eigvals(M)
    d = len(mu)
    ns = np.prod([mu[i] * mu[j] - 1 for i in range(d) for j in range(i + 1, d)])
    return {"fold": float(np.linalg.det(M - np.eye(d))),
            "period_doubling": float(np.linalg.det(M + np.eye(d))),
            "neimark_sacker": float(np.real(ns))}


class _Sweep:
    """Settings and counters shared by the continuation helpers."""

    def __init__(self, build, span, rtol, atol, tol, scale):
        self.build, self.rtol, self.atol, self.tol = build, rtol, atol, tol
        self.scale, self.nfev, self.h = scale, 0, None
        self.p_scale = max(abs(span[1] - span[0]), abs(span[0]), abs(span[1]))
        self.omega = math.inf  # the least estimate of Newton's ω so far (solves of more than one iteration)
        self.crossings: dict[int, tuple[PeriodicOrbit, dict[str, float]]] = {}

    def crossing(self, o: PeriodicOrbit) -> dict[str, float]:
        """crossing_functions of an orbit's monodromy, computed once per orbit."""
        if id(o) not in self.crossings:
            self.crossings[id(o)] = (o, crossing_functions(o.monodromy))  # the orbit kept: its id is not reused
        return self.crossings[id(o)][1]

    def shoot(self, p, y, error=None, maxiter=CONT_MAXITER, fail_fast=True) -> PeriodicOrbit:
        """Orbit at p from y, about `error` off (None: unknown, so integrate at rtol).

        Starts with the last step of the last orbit: a guessed one grows for a few steps.
        With Newton's ω known (OMEGA_SAFETY times the least estimate so far; each is about ω, or
        above it where noise made the step it came from), a start so close that one iteration
        leaves below tol (ω e^2 / 2) is shot at rtol only: within CONSISTENT * tol that one
        iteration converges, and a looser one would leave noise as large as e (on some problems
        its tolerance itself, not NOISE times it).
        """
        omega = OMEGA_SAFETY * self.omega if math.isfinite(self.omega) else None
        direct = (error is not None and omega is not None and error <= DIRECT * CONSISTENT * self.tol
                  and 0.5 * omega * error**2 <= SINGLE * self.tol)
        start = (self.rtol, True) if error is None or direct else inexact_rtol(error, self.rtol, self.tol)
        o = shoot(self.build(p), y, self.rtol, self.atol, self.tol, self.scale, maxiter,
                  fail_fast, start, self.h, omega)
        self.nfev += o.nfev
        self.h = o.flow.last_step if o.converged else self.h
        if o.converged and math.isfinite(o.lipschitz):
            self.omega = min(self.omega, o.lipschitz)
        return o

    def dist(self, a, b) -> float:
        w = (1.0 if self.scale is None else np.asarray(self.scale)) + np.abs(b)
        return float(np.max(np.abs(np.asarray(a) - b) / w))


def _predict(sw, ps, orbits, p_new) -> tuple[np.ndarray, float, int]:
    """(prediction at p_new, its estimated error, degree): the polynomial through the last points.

    Newton's divided differences, the newest point first, up to degree ORDER_MAX; the degree kept is
    the one whose correction is the smallest, and that correction estimates its error (an
    overestimate while the corrections shrink).
    """
    n = min(len(ps), ORDER_MAX + 1)
    xs, dd = ps[:-n - 1:-1], [orbits[-1 - i].y0 for i in range(n)]
    pred, best, err, order, w = dd[0], dd[0], math.inf, 0, 1.0
    for k in range(1, n):
        for i in range(n - 1, k - 1, -1):
            dd[i] = (dd[i] - dd[i - 1]) / (xs[i] - xs[i - k])
        w *= p_new - xs[k - 1]
        pred = pred + dd[k] * w
        delta = sw.dist(pred, pred - dd[k] * w)
        if delta < err:
            best, err, order = pred, delta, k
    return best, err, order


def _locate_crossing(sw, kind, a, b) -> SpecialPoint | str | None:
    """Illinois regula falsi (:func:`~swash.numerics.roots.illinois`) in p on the test function `kind`
    between bracketing points; each orbit is shot from the interpolation of the two nearest tried.
    Returns the point, None (not a point of this kind), or why it failed."""
    (pa, oa, ga), (pb, ob, gb) = a, b
    tried = {pa: oa, pb: ob}
    last, converged = [pb], [False]

    def test(p):
        below = max((q for q in tried if q <= p), default=min(tried))
        above = min((q for q in tried if q >= p), default=max(tried))
        ya, yb = tried[below].y0, tried[above].y0
        guess = ya if above == below else ya + (yb - ya) * (p - below) / (above - below)
        o = sw.shoot(p, guess)
        if not o.converged:
            raise RootError(o.message)
        tried[p] = o
        return crossing_functions(o.monodromy)[kind]

    def settled(_a, _b, p):
        converged[0] = abs(p - last[0]) <= LOCATE_TOL * sw.p_scale
        last[0] = p
        return converged[0]

    try:
        *_, p = illinois(test, pa, pb, ga, gb, done=settled, maxit=LOCATE_MAXIT)
    except RootError as exc:
        return f"an orbit on the way did not converge ({exc})"
    o = tried[p]
    if not (converged[0] or crossing_functions(o.monodromy)[kind] == 0):
        return f"the parameter did not settle in {LOCATE_MAXIT} steps"
    if kind == "neimark_sacker" and not _complex_pair(o):
        return None  # two real multipliers with product 1: no bifurcation
    return SpecialPoint(kind, float(p), o.y0, o.multipliers)


def _complex_pair(o: PeriodicOrbit) -> bool:
    """The orbit has a complex pair of multipliers: where none has, a product of two through 1 is no
    Neimark-Sacker point."""
    return bool(np.any(np.abs(o.multipliers.imag) > IMAG_TOL))


def _solve_fixed(sw, k, s, y, p) -> tuple[float, PeriodicOrbit] | None:
    """Orbit with y0[k] = s fixed and p free: regular at a fold (d/dp by a difference)."""
    y = np.array(y, dtype=float)
    y[k], step_prev = s, 0.0
    for it in range(1, CONT_MAXITER + 3):
        flows = []
        for q, variational in ((p, True), (p + FD_STEP * sw.p_scale, False)):
            prob = sw.build(q)
            flows.append(integrate_variational(
                prob.fun, prob.jac, (0.0, prob.period), y, breakpoints=prob.breakpoints,
                rtol=sw.rtol, atol=sw.atol, first_step=sw.h, variational=variational,
                switches=prob.switches))
            sw.nfev += flows[-1].nfev
        if not (flows[0].success and flows[1].success):
            return None
        assert flows[0].monodromy is not None
        A = flows[0].monodromy - np.eye(len(y))
        A[:, k] = (flows[1].y - flows[0].y) / (FD_STEP * sw.p_scale)
        dz = np.linalg.solve(A, y - flows[0].y)
        dp, dz[k] = dz[k], 0.0
        step = max(sw.dist(y + dz, y), abs(dp) / sw.p_scale)
        y, p, theta = y + dz, p + dp, step / step_prev if step_prev else 0.0
        if step <= sw.tol or (0 < theta < 1 and theta / (1 - theta) * step <= sw.tol):
            return p, orbit_from_flow(sw.build(p), True, it, math.nan, "converged", y, flows[0], 0, sw.rtol)
        if not np.isfinite(step) or theta >= 1:
            return None
        step_prev = step
    return None


def _locate_fold(sw, ps, orbits, p_end) -> SpecialPoint | None:
    """Secant on det(M - I) along the branch, parametrised by its fastest-moving component.

    Returns the fold if it lies between the last point and p_end.
    """
    (pa, oa), (pb, ob) = zip(ps[-2:], orbits[-2:])
    w = (1.0 if sw.scale is None else np.asarray(sw.scale)) + np.abs(ob.y0)
    k = int(np.argmax(np.abs(ob.y0 - oa.y0) / w))
    pts = [(o.y0[k], o.y0, p, crossing_functions(o.monodromy)["fold"])
           for p, o in ((pa, oa), (pb, ob))]
    for _ in range(LOCATE_MAXIT):
        (s0, y0, q0, g0), (s1, y1, q1, g1) = pts[-2:]
        if g1 == g0 or s1 == s0:
            return None
        lam = max(-4.0, min(4.0, -g1 / (g1 - g0)))  # secant step, at most 4 last steps
        got = _solve_fixed(sw, k, s1 + lam * (s1 - s0), y1 + lam * (y1 - y0), q1 + lam * (q1 - q0))
        if got is None:
            return None
        p, o = got
        pts.append((o.y0[k], o.y0, p, crossing_functions(o.monodromy)["fold"]))
        if abs(lam * (s1 - s0)) <= LOCATE_TOL * w[k]:
            ahead = 0 <= (p - pb) * (p_end - pb) <= (p_end - pb) ** 2
            return SpecialPoint("fold", float(p), o.y0, o.multipliers) if ahead else None
    return None


def _fold_before(sw, ps, orbits, p_new) -> bool:
    """True if det(M - I), squared and extrapolated linearly in p, vanishes before p_new."""
    if len(ps) < 2:
        return False
    ga, gb = (sw.crossing(o)["fold"] ** 2 for o in orbits[-2:])
    if not gb < ga:
        return False
    p_fold = ps[-1] + gb * (ps[-1] - ps[-2]) / (ga - gb)
    return 0 < (p_fold - ps[-1]) * (p_new - ps[-1]) <= (p_new - ps[-1]) ** 2


def trace_orbits(build: Callable[[float], PeriodicProblem], p_span: tuple[float, float],
                 y0: Sequence[float], *, dp: float | None = None, dp_min: float | None = None,
                 dp_max: float | None = None, rtol: float = RTOL,
                 atol: float | Sequence[float] = ATOL, tol: float = TOL,
                 scale: Sequence[float] | None = None,
                 callback: Callable[[float, PeriodicOrbit], object] | None = None) -> Branch:
    """Follow the periodic orbit of build(p) from p_span[0] (start guess y0) to p_span[1].

    Natural-parameter continuation with a polynomial predictor (:func:`_predict`) and step control;
    period doubling and Neimark-Sacker points are located on the way, and a fold
    of orbits (the branch turns back) is located and ends the branch (status 1).

    Returns a :class:`.Branch` whose states are the orbits' starts, spectrum their multipliers and
    ``orbits`` the orbits; status 0 reached the end, 1 stopped at a fold, −1 failed; a crossing seen
    between two orbits but not located is listed in ``unlocated``.
    """
    p0, p1 = float(p_span[0]), float(p_span[1])
    span = abs(p1 - p0)
    if not (math.isfinite(span) and span > 0):
        raise ValueError(f"p_span must be two different finite values; got {p_span}")
    sgn = math.copysign(1.0, p1 - p0)
    dp_max = DP_MAX_FRAC * span if dp_max is None else float(dp_max)
    dp = dp_max if dp is None else float(dp)
    dp_min = DP_MIN_FRAC * span if dp_min is None else float(dp_min)
    sw = _Sweep(build, (p0, p1), rtol, atol, tol, scale)
    first = sw.shoot(p0, y0, math.inf, MAXITER, fail_fast=False)
    if not first.converged:
        return empty_branch(f"no periodic orbit at p = {p0!r}: {first.message}", len(y0), sw.nfev)
    ps, orbits, special, tried, seen = [p0], [first], [], 0, None
    unlocated: list[Unlocated] = []
    status, message, sp = 0, f"reached p = {p1!r}", None
    if callback:
        callback(p0, first)
    while ps[-1] != p1:
        p, o = ps[-1], orbits[-1]
        p_new = p1 if abs(p1 - p) <= 1.01 * dp else p + sgn * dp
        if len(ps) > tried and _fold_before(sw, ps, orbits, p_new):
            tried = len(ps)  # the fold looks nearer than the next point: locate it now
            if (sp := _locate_fold(sw, ps, orbits, p1)) is not None:
                break
        pred, error, order = (o.y0, None, 0) if len(ps) < 2 else _predict(sw, ps, orbits, p_new)
        if seen is not None and error is not None and seen[2] == order:  # the last one's, as far ahead
            error = min(error, SAFETY * seen[0] * abs((p_new - p) / seen[1]) ** (order + 1))
        new = sw.shoot(p_new, pred, error)
        g = sw.crossing(o)
        g_new = new.converged and sw.crossing(new)
        # another orbit: farther from its prediction than the predicted or the last step is long (the
        # last step too, since near an extremum of a component the predicted step there is mostly error)
        jump = len(ps) > 1 and sw.dist(new.y0, pred) > JUMP * max(
            sw.dist(pred, o.y0), sw.dist(o.y0, orbits[-2].y0)) + tol
        if not (g_new and not jump and (g_new["fold"] > 0) == (g["fold"] > 0)):
            dp *= SHRINK
            if dp >= dp_min:
                continue
            if (sp := _locate_fold(sw, ps, orbits, p1) if len(ps) > 1 else None) is None:
                status, message = -1, f"stalled at p = {p!r} (step below dp_min): {new.message}"
            break
        for kind in TYPES[1:]:
            if (g[kind] > 0) != (g_new[kind] > 0):
                found = _locate_crossing(sw, kind, (p, o, g[kind]), (p_new, new, g_new[kind]))
                if isinstance(found, SpecialPoint):
                    special.append(found)
                elif found is not None and (kind != "neimark_sacker" or _complex_pair(o) or _complex_pair(new)):
                    unlocated.append(Unlocated.between(kind, (p, o.y0, g[kind]), (p_new, new.y0, g_new[kind]), found))
        seen = (sw.dist(new.y0, pred), p_new - p, order) if len(ps) > 1 else None
        ps.append(p_new)
        orbits.append(new)
        if callback:
            callback(p_new, new)
        dp = min(dp * GROW, dp_max) if new.iterations <= EASY else dp * (
            SHRINK if new.iterations >= HARD else 1.0)
    if sp is not None:
        special.append(sp)
        status, message = 1, _FOLD.format(sp.param)
    mu = np.array([q.multipliers for q in orbits])
    return Branch(np.array(ps), np.array([q.y0 for q in orbits]), mu, np.array([q.stable for q in orbits]), special,
                  status, message, unlocated=unlocated, orbits=orbits, nfev=sw.nfev)
