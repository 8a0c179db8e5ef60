"""Pseudo-arclength continuation of plane curves f(x, p) = 0.

Traces the zero set of a scalar function of a scalar state ``x`` and a scalar
parameter ``p`` inside a rectangular window, detects and locates folds
(f = f_x = 0) and simple branch points (f = f_x = f_p = 0), and switches
branches at branch points.

All step lengths and distances are measured in window-normalised coordinates
``u = x / (x_hi - x_lo)``, ``v = p / (p_hi - p_lo)`` (the window is a unit
square), so ``x`` and ``p`` may have very different magnitudes.

Only numpy and the standard library are used; the per-step loop works on
plain Python floats, numpy is used for the vectorised seed scan.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Callable, Optional, Protocol

import numpy as np

# --- step control (lengths in window-normalised units) -----------------------
DS_MAX_FRAC = 0.01        # default ds_max = DS_MAX_FRAC * window diagonal
DS_INIT_FRAC = 0.5        # default ds = DS_INIT_FRAC * ds_max
DS_MIN_FRAC = 1e-5        # default ds_min = DS_MIN_FRAC * ds_max
GROW = 1.5                # step growth factor after an easy step
SHRINK = 0.5              # step reduction factor after a failed step
ANGLE_MAX = 0.1           # max angle [rad] between successive tangents
COS_ANGLE_MAX = math.cos(ANGLE_MAX)
COS_GROW = math.cos(0.5 * ANGLE_MAX)
JUMP_FACTOR = 2.0         # reject a corrected point farther than this * ds
MAX_STEPS = 5000          # default max accepted steps per direction
# --- Newton corrector --------------------------------------------------------
NEWTON_MAXIT = 10
NEWTON_FAST = 3           # grow ds when converged within this many iterations
NEWTON_SLOW = 6           # shrink ds when this many iterations were needed
ROUNDOFF = 8.0 * 2.220446049250313e-16
# --- geometry tolerances (normalised units) ----------------------------------
EDGE_TOL = 1e-9           # points this far outside the window count as inside
CLOSE_FRAC = 0.25         # closure: start within CLOSE_FRAC * step of segment
COS_CLOSE = math.cos(2.0 * ANGLE_MAX)  # ... and tangent nearly the start tangent
DUP_TOL = 1e-10           # located point this close to a vertex replaces it
GRAD_TINY = 1e-10         # |grad| below GRAD_TINY * max|grad| is degenerate
SINGULAR_REL = 1e-9       # start is singular if |grad| < this * Hessian scale
# --- special points ----------------------------------------------------------
LOCATE_TOL = 1e-14        # relative Newton step for fold / branch point
LOCATE_MAXIT = 50
BP_F_TOL = 1e-10          # |f| at a branch point relative to Hessian scale
FOLD_GRAD_TOL = 1e-8      # a "fold" with |f_p| (or |f_xx|) this small is degenerate
TV_TINY = 1e-10           # |dp/ds| below this has no sign (roundoff on p = const)
SPECIAL_DUP_TOL = 1e-7    # special points closer than this are the same
# --- trace_all -----------------------------------------------------------------
SCAN_N = 41               # default grid lines per direction of the seed scan
SCAN_BISECT = 14          # bisection steps refining each sign change
SCAN_ZERO_REL = 1e-12     # |f| below this * max|f| on the grid is a zero
COVER_FRAC = 0.1          # seed covered if within COVER_FRAC * ds_max ...
COVER_SIN = 0.3           # ... of a traced segment with |sin(angle)| below this
SWITCH_STEP_FRAC = 0.5    # probe step along a branch tangent, * ds_max
MAX_BRANCHES = 100


class ScalarProblem(Protocol):
    """f(x, p) and its derivatives; elementwise on floats or numpy arrays."""

    def f(self, x, p): ...
    def f_x(self, x, p): ...
    def f_p(self, x, p): ...
    def f_xx(self, x, p): ...
    def f_xp(self, x, p): ...
    def f_pp(self, x, p): ...


class ContinuationError(RuntimeError):
    """A Newton iteration failed (singular Jacobian or no convergence)."""


@dataclass(frozen=True)
class Window:
    """Rectangle x_lo <= x <= x_hi, p_lo <= p <= p_hi."""

    x_lo: float
    x_hi: float
    p_lo: float
    p_hi: float

    def __post_init__(self):
        if not (self.x_hi > self.x_lo and self.p_hi > self.p_lo):
            raise ValueError(f"empty window {self}")

    @property
    def sx(self) -> float:
        return float(self.x_hi - self.x_lo)

    @property
    def sp(self) -> float:
        return float(self.p_hi - self.p_lo)

    def contains(self, x: float, p: float, tol: float = EDGE_TOL) -> bool:
        """True if (x, p) is inside, up to `tol` in normalised units."""
        tx, tp = tol * self.sx, tol * self.sp
        return (self.x_lo - tx <= x <= self.x_hi + tx
                and self.p_lo - tp <= p <= self.p_hi + tp)


@dataclass(frozen=True)
class SpecialPoint:
    type: str      # "fold" or "branch_point"
    x: float
    p: float
    branch: int    # index of the branch it was found on


@dataclass
class Branch:
    """A traced curve; points in order from one end to the other.

    ``ends`` gives the reason the curve stops at its first and last point:
    "edge" (clipped onto the window edge), "closed" (closed loop; the last
    point repeats the first), "start" (one-way trace: the start point),
    "max_steps", or "stalled" (step size fell below ds_min).
    """

    x: np.ndarray
    p: np.ndarray
    ends: tuple[str, str] = ("", "")
    closed: bool = False


@dataclass
class Diagram:
    branches: list[Branch]
    special_points: list[SpecialPoint]   # deduplicated


# ----------------------------------------------------------------------------
# locating special points
# ----------------------------------------------------------------------------

def _newton2(F, x, p, tol, x_scale, p_scale, what):
    """Newton on a 2x2 system F(x, p) -> (r1, r2, a, b, c, d), J = [[a, b], [c, d]]."""
    prev = math.inf
    for _ in range(LOCATE_MAXIT):
        r1, r2, a, b, c, d = F(x, p)
        det = a * d - b * c
        if det == 0.0 or not math.isfinite(det):
            raise ContinuationError(f"{what}: singular Jacobian at ({x}, {p})")
        dx = (-r1 * d + b * r2) / det
        dp = (-a * r2 + c * r1) / det
        if not (math.isfinite(dx) and math.isfinite(dp)):
            raise ContinuationError(f"{what}: diverged at ({x}, {p})")
        x += dx
        p += dp
        rx = abs(dx) / max(abs(x) + x_scale, abs(dx)) if dx else 0.0
        rp = abs(dp) / max(abs(p) + p_scale, abs(dp)) if dp else 0.0
        r = max(rx, rp)
        if r <= tol:
            return x, p
        if r >= prev and prev < 1e-10:     # stagnating at roundoff level
            return x, p
        prev = r
    raise ContinuationError(f"{what}: no convergence from ({x}, {p})")


def locate_fold(problem: ScalarProblem, x: float, p: float, tol: float = LOCATE_TOL, *,
                x_scale: float = 0.0, p_scale: float = 0.0) -> tuple[float, float]:
    """Newton on f = f_x = 0 in (x, p); returns the fold (x, p).

    Stops when the step is below ``tol * (|x| + x_scale)`` (and likewise in p).
    """
    def F(x, p):
        fx = float(problem.f_x(x, p))
        return (float(problem.f(x, p)), fx, fx, float(problem.f_p(x, p)),
                float(problem.f_xx(x, p)), float(problem.f_xp(x, p)))
    return _newton2(F, float(x), float(p), tol, abs(x_scale), abs(p_scale), "fold")


def locate_branch_point(problem: ScalarProblem, x: float, p: float, tol: float = LOCATE_TOL, *,
                        x_scale: float = 0.0, p_scale: float = 0.0) -> tuple[float, float]:
    """Newton on f_x = f_p = 0 in (x, p); returns the critical point (x, p).

    The caller should check f = 0 there (it is a branch point only then).
    """
    def F(x, p):
        fxp = float(problem.f_xp(x, p))
        return (float(problem.f_x(x, p)), float(problem.f_p(x, p)),
                float(problem.f_xx(x, p)), fxp, fxp, float(problem.f_pp(x, p)))
    return _newton2(F, float(x), float(p), tol, abs(x_scale), abs(p_scale),
                    "branch point")


def _tangents_scaled(problem, x, p, sx, sp):
    """Unit tangents (normalised coords) of the lines through a branch point."""
    a = float(problem.f_xx(x, p)) * sx * sx
    b = float(problem.f_xp(x, p)) * sx * sp
    c = float(problem.f_pp(x, p)) * sp * sp
    disc = b * b - a * c
    if not math.isfinite(disc) or disc < 0.0:
        return []
    q = -(b + math.copysign(math.sqrt(disc), b))
    out = []
    for du, dv in ((q, a), (c, q)):          # both solve a du^2+2b du dv+c dv^2=0
        n = math.hypot(du, dv)
        if n == 0.0:
            continue
        du, dv = du / n, dv / n
        if all(abs(du * ev - dv * eu) > 1e-9 for eu, ev in out):
            out.append((du, dv))
    return out


def branch_tangents(problem: ScalarProblem, x: float, p: float) -> list[tuple[float, float]]:
    """Unit tangent directions (dx, dp) through a branch point, one per line.

    Roots of f_xx dx^2 + 2 f_xp dx dp + f_pp dp^2 = 0; [] if there are none.
    """
    return _tangents_scaled(problem, float(x), float(p), 1.0, 1.0)


# ----------------------------------------------------------------------------
# seed scan
# ----------------------------------------------------------------------------

def scan_seeds(problem: ScalarProblem, window: Window, nx: int = SCAN_N,
               np_: int = SCAN_N) -> list[tuple[float, float]]:
    """Points on f = 0 found on a grid of nx x np_ lines over the window.

    Sign changes of f along grid rows and columns are refined by vectorised
    bisection; grid points where f vanishes (to roundoff) are seeds too.
    """
    xs = np.linspace(window.x_lo, window.x_hi, int(nx))
    ps = np.linspace(window.p_lo, window.p_hi, int(np_))
    X, P = np.meshgrid(xs, ps, indexing="ij")
    with np.errstate(all="ignore"):
        F = np.broadcast_to(np.asarray(problem.f(X, P), dtype=float), X.shape)
        fin = np.isfinite(F)
        if not fin.any():
            return []
        scale = float(np.max(np.abs(F[fin]))) or 1.0
        zero = fin & (np.abs(F) <= SCAN_ZERO_REL * scale)
        # brackets along x (rows of constant p) and along p (columns)
        bx = (F[:-1, :] * F[1:, :] < 0.0) & fin[:-1, :] & fin[1:, :]
        bp = (F[:, :-1] * F[:, 1:] < 0.0) & fin[:, :-1] & fin[:, 1:]
        i, j = np.nonzero(bx)
        k, m = np.nonzero(bp)
        xa = np.concatenate([X[i, j], X[k, m]])
        pa = np.concatenate([P[i, j], P[k, m]])
        dx = np.concatenate([X[i + 1, j] - X[i, j], np.zeros(k.size)])
        dp = np.concatenate([np.zeros(i.size), P[k, m + 1] - P[k, m]])
        fa = np.concatenate([F[i, j], F[k, m]])
        fmax = np.maximum(np.abs(fa), np.abs(np.concatenate([F[i + 1, j], F[k, m + 1]])))
        lo = np.zeros(fa.size)
        hi = np.ones(fa.size)
        for _ in range(SCAN_BISECT):
            mid = 0.5 * (lo + hi)
            fm = np.asarray(problem.f(xa + mid * dx, pa + mid * dp), dtype=float)
            same = np.sign(fm) == np.sign(fa)
            lo = np.where(same, mid, lo)
            hi = np.where(same, hi, mid)
        s = 0.5 * (lo + hi)
        xr, pr = xa + s * dx, pa + s * dp
        fr = np.broadcast_to(np.asarray(problem.f(xr, pr), dtype=float), xr.shape)
        good = np.abs(fr) <= fmax            # drops poles (sign change via inf)
    sx = np.concatenate([X[zero], xr[good]])
    sp = np.concatenate([P[zero], pr[good]])
    return [(float(a), float(b)) for a, b in zip(sx, sp)]


# ----------------------------------------------------------------------------
# tracer
# ----------------------------------------------------------------------------

def _sign(v, tiny=0.0):
    return (v > tiny) - (v < -tiny)


class _Ctx:
    """Problem, window and step parameters shared by the tracing helpers."""

    def __init__(self, problem, window, ds, ds_min, ds_max, tol, max_steps,
                 callback, index=0):
        self.problem = problem
        self.f, self.fx, self.fp = problem.f, problem.f_x, problem.f_p
        self.window = window
        self.sx, self.sp = window.sx, window.sp
        self.ds_max = float(ds_max) if ds_max else DS_MAX_FRAC * math.sqrt(2.0)
        self.ds = float(ds) if ds else DS_INIT_FRAC * self.ds_max
        self.ds_min = float(ds_min) if ds_min else DS_MIN_FRAC * self.ds_max
        self.ds = min(max(self.ds, self.ds_min), self.ds_max)
        self.tol = float(tol)
        self.max_steps = int(max_steps)
        self.callback = callback
        self.index = index
        tx, tp = EDGE_TOL * self.sx, EDGE_TOL * self.sp
        self.box = (window.x_lo - tx, window.x_hi + tx, window.p_lo - tp, window.p_hi + tp)

    def emit(self, x, p):
        if self.callback is not None:
            self.callback(self.index, x, p)

    def grad(self, x, p):
        """Gradient of f in normalised coordinates."""
        return float(self.fx(x, p)) * self.sx, float(self.fp(x, p)) * self.sp

    def hess_scale(self, x, p):
        pr, sx, sp = self.problem, self.sx, self.sp
        return (abs(float(pr.f_xx(x, p))) * sx * sx + 2.0 * abs(float(pr.f_xp(x, p))) * sx * sp
                + abs(float(pr.f_pp(x, p))) * sp * sp)

    def dist(self, x1, p1, x2, p2):
        return math.hypot((x2 - x1) / self.sx, (p2 - p1) / self.sp)


def _correct(c, xq, pq, tu, tv):
    """Newton on [f; t.(z - z_pred)] = 0 from the predicted point.

    Returns (x, p, g_u, g_v, iterations) or None on failure.
    """
    f, fx, fp, sx, sp, tol = c.f, c.fx, c.fp, c.sx, c.sp, c.tol
    x, p = xq, pq
    for it in range(1, NEWTON_MAXIT + 1):
        g = float(f(x, p))
        gu = float(fx(x, p)) * sx
        gv = float(fp(x, p)) * sp
        r2 = tu * (x - xq) / sx + tv * (p - pq) / sp
        det = gu * tv - gv * tu
        if det == 0.0 or not math.isfinite(det) or not math.isfinite(g):
            return None
        du = (gv * r2 - g * tv) / det
        dv = (tu * g - gu * r2) / det
        x += du * sx
        p += dv * sp
        step = abs(du) + abs(dv)
        if step <= tol + ROUNDOFF * (abs(x) / sx + abs(p) / sp):
            return x, p, gu, gv, it
        if not step < 1.0:
            return None
    return None


def _correct_start(c, x, p):
    """Minimal-norm Newton onto f = 0 from a rough start point."""
    for _ in range(4 * NEWTON_MAXIT):
        g = float(c.f(x, p))
        gu, gv = c.grad(x, p)
        n2 = gu * gu + gv * gv
        if g == 0.0:
            return x, p
        if n2 == 0.0 or not math.isfinite(n2 * g):
            raise ContinuationError(f"start: cannot correct ({x}, {p})")
        du, dv = -g * gu / n2, -g * gv / n2
        x += du * c.sx
        p += dv * c.sp
        if abs(du) + abs(dv) <= c.tol + ROUNDOFF * (abs(x) / c.sx + abs(p) / c.sp):
            return x, p
    raise ContinuationError(f"start: no convergence near ({x}, {p})")


def _clip(c, x, p, xn, pn):
    """Point of f = 0 on the window edge crossed by segment (x,p)->(xn,pn)."""
    w, (xl, xh, pl, ph) = c.window, c.box
    cands = []
    if xn > xh:
        cands.append(((w.x_hi - x) / (xn - x), 0, w.x_hi))
    if xn < xl:
        cands.append(((w.x_lo - x) / (xn - x), 0, w.x_lo))
    if pn > ph:
        cands.append(((w.p_hi - p) / (pn - p), 1, w.p_hi))
    if pn < pl:
        cands.append(((w.p_lo - p) / (pn - p), 1, w.p_lo))
    seg = c.dist(x, p, xn, pn)
    for lam, axis, edge in sorted(cands):
        if axis == 0:
            xe, pe, d, s = edge, p + lam * (pn - p), c.fp, c.sp
        else:
            xe, pe, d, s = x + lam * (xn - x), edge, c.fx, c.sx
        converged = False
        for _ in range(2 * NEWTON_MAXIT):
            g = float(c.f(xe, pe))
            dg = float(d(xe, pe))
            if g == 0.0:
                converged = True
                break
            step = -g / dg if dg != 0.0 else math.inf
            if not math.isfinite(step):
                break
            if axis == 0:
                pe += step
            else:
                xe += step
            if abs(step) / s <= c.tol + ROUNDOFF * (abs(xe) / c.sx + abs(pe) / c.sp):
                converged = True
                break
        if (converged and c.window.contains(xe, pe)
                and c.dist(x, p, xe, pe) <= JUMP_FACTOR * seg):
            return (xe, pe) + c.grad(xe, pe)
    return None


def _locate_in(c, x, p, xn, pn, fold, bp, tv0, tv1, det0, det1, gmax):
    """Locate the fold / branch point detected between two points."""
    seg = c.dist(x, p, xn, pn)
    radius = 2.0 * seg + DUP_TOL
    out = []

    def near(xs, ps):
        return (c.window.contains(xs, ps)
                and c.dist(0.5 * (x + xn), 0.5 * (p + pn), xs, ps) <= radius)

    if bp:
        lam = det0 / (det0 - det1) if det0 != det1 else 0.5
        try:
            xb, pb = locate_branch_point(c.problem, x + lam * (xn - x), p + lam * (pn - p),
                                         x_scale=c.sx, p_scale=c.sp)
            if near(xb, pb) and abs(float(c.f(xb, pb))) <= BP_F_TOL * c.hess_scale(xb, pb):
                out.append(("branch_point", xb, pb))
        except ContinuationError:
            pass
    if fold and not out:
        lam = tv0 / (tv0 - tv1) if tv0 != tv1 else 0.5
        try:
            xf, pf = locate_fold(c.problem, x + lam * (xn - x), p + lam * (pn - p),
                                 x_scale=c.sx, p_scale=c.sp)
            if (near(xf, pf) and abs(float(c.fp(xf, pf))) * c.sp > FOLD_GRAD_TOL * gmax
                    and abs(float(c.problem.f_xx(xf, pf))) * c.sx * c.sx
                    > FOLD_GRAD_TOL * c.hess_scale(xf, pf)):
                out.append(("fold", xf, pf))
        except ContinuationError:
            pass
    # order along the segment
    du, dv = (xn - x) / c.sx, (pn - p) / c.sp
    out.sort(key=lambda s: du * (s[1] - x) / c.sx + dv * (s[2] - p) / c.sp)
    return out


class _Half:
    """Result of a one-way march."""

    __slots__ = ("xs", "ps", "end", "specials", "first_fold", "first_det")


def _march(c, x0, p0, tu, tv, singular):
    """Trace one way from (x0, p0) along unit normalised tangent (tu, tv)."""
    sx, sp = c.sx, c.sp
    xl, xh, pl, ph = c.box
    ds, ds_min, ds_max = c.ds, c.ds_min, c.ds_max
    xs, ps, specials = [x0], [p0], []
    gu, gv = c.grad(x0, p0)
    gn0 = gmax = math.hypot(gu, gv)
    s_fold = _sign(tv, TV_TINY)
    s_det = 0 if (singular or gn0 == 0.0) else _sign(gu * tv - gv * tu)
    first_fold, first_det = s_fold, s_det
    det_prev = s_det * gn0
    tv_start, det_start = tv, det_prev
    t0u, t0v = tu, tv
    x, p = x0, p0
    far = 0.0
    end = "max_steps"
    steps = 0
    c.emit(x0, p0)

    def tangent(gu, gv, tu, tv):
        gn = math.hypot(gu, gv)
        if gn > GRAD_TINY * gmax:
            nu, nv, orient = -gv / gn, gu / gn, 1
            if nu * tu + nv * tv < 0.0:
                nu, nv, orient = -nu, -nv, -1
            return nu, nv, orient, gn
        return tu, tv, 0, gn

    while steps < c.max_steps:
        r = _correct(c, x + ds * tu * sx, p + ds * tv * sp, tu, tv)
        ok = r is not None
        if ok:
            xn, pn, gu, gv, nit = r
            seg = c.dist(x, p, xn, pn)
            ok = seg <= JUMP_FACTOR * ds
        if ok:
            nu, nv, orient, gn = tangent(gu, gv, tu, tv)
            cosang = nu * tu + nv * tv
            ok = cosang >= COS_ANGLE_MAX or ds <= ds_min
        if not ok:
            if ds <= ds_min:
                end = "stalled"
                break
            ds = max(ds * SHRINK, ds_min)
            continue
        steps += 1
        gmax = max(gmax, gn)

        closing = False
        if far > 2.0 * seg and nu * t0u + nv * t0v >= COS_CLOSE:
            au, av = (x - x0) / sx, (p - p0) / sp
            du, dv = (xn - x) / sx, (pn - p) / sp
            d2 = du * du + dv * dv
            s = -(au * du + av * dv) / d2
            if -0.01 <= s <= 1.01 and math.hypot(au + s * du, av + s * dv) <= CLOSE_FRAC * math.sqrt(d2):
                closing = True
                xn, pn, nv, orient = x0, p0, tv_start, first_det
                det_new = det_start
        leaving = False
        if not closing and not (xl <= xn <= xh and pl <= pn <= ph):
            e = _clip(c, x, p, xn, pn)
            if e is None or c.dist(x, p, e[0], e[1]) < DUP_TOL:
                end = "edge"
                break
            xn, pn, gu, gv = e
            nu, nv, orient, gn = tangent(gu, gv, tu, tv)
            leaving = True
        if not closing:
            det_new = orient * gn

        # special points between (x, p) and (xn, pn)
        nf = _sign(nv, TV_TINY) if not closing else (first_fold or _sign(nv, TV_TINY))
        is_fold = nf != 0 and s_fold != 0 and nf != s_fold
        is_bp = orient != 0 and s_det != 0 and orient != s_det
        if is_fold or is_bp:
            for typ, xsp, psp in _locate_in(c, x, p, xn, pn, is_fold, is_bp,
                                            tv, nv, det_prev, det_new, gmax):
                specials.append((typ, xsp, psp))
                if c.dist(xs[-1], ps[-1], xsp, psp) < DUP_TOL:
                    xs[-1], ps[-1] = xsp, psp
                elif c.dist(xn, pn, xsp, psp) < DUP_TOL:
                    xn, pn = xsp, psp
                else:
                    xs.append(xsp)
                    ps.append(psp)
                    c.emit(xsp, psp)
        if nf:
            s_fold = nf
            first_fold = first_fold or nf
        if orient:
            s_det = orient
            first_det = first_det or orient
            det_prev = det_new

        xs.append(xn)
        ps.append(pn)
        if closing:
            end = "closed"
            break
        c.emit(xn, pn)
        if leaving:
            end = "edge"
            break
        if nit <= NEWTON_FAST and cosang >= COS_GROW:
            ds = min(ds * GROW, ds_max)
        elif nit >= NEWTON_SLOW:
            ds = max(ds * SHRINK, ds_min)
        x, p, tu, tv = xn, pn, nu, nv
        far = max(far, c.dist(x0, p0, x, p))

    h = _Half()
    h.xs, h.ps, h.end, h.specials = xs, ps, end, specials
    h.first_fold, h.first_det = first_fold, first_det
    return h


def _trace(c, x0, p0, tu, tv, singular, two_way):
    """Trace from a point on the curve; returns (Branch, [SpecialPoint])."""
    fwd = _march(c, x0, p0, tu, tv, singular)
    start_specials = []
    if singular:
        start_specials.append(("branch_point", x0, p0))
    if not two_way:
        xs, ps, ends, closed = fwd.xs, fwd.ps, ("start", fwd.end), False
        specials = start_specials + fwd.specials
    elif fwd.end == "closed":
        xs, ps, ends, closed = fwd.xs, fwd.ps, ("closed", "closed"), True
        specials = start_specials + fwd.specials
    else:
        bwd = _march(c, x0, p0, -tu, -tv, singular)
        # a sign that agrees in both (opposite) directions flips at the start
        typ = None
        if not singular and fwd.first_det and fwd.first_det == bwd.first_det:
            typ, locate = "branch_point", locate_branch_point
        elif not singular and fwd.first_fold and fwd.first_fold == bwd.first_fold:
            typ, locate = "fold", locate_fold
        if typ is not None:
            try:
                xs_, ps_ = locate(c.problem, x0, p0, x_scale=c.sx, p_scale=c.sp)
                d = c.dist(x0, p0, xs_, ps_)
                if d <= 2.0 * c.ds_max and c.window.contains(xs_, ps_):
                    start_specials.append((typ, xs_, ps_))
                    if d < DUP_TOL:
                        fwd.xs[0] = bwd.xs[0] = xs_
                        fwd.ps[0] = bwd.ps[0] = ps_
                    else:
                        half = fwd if tu * (xs_ - x0) / c.sx + tv * (ps_ - p0) / c.sp > 0 else bwd
                        half.xs.insert(1, xs_)
                        half.ps.insert(1, ps_)
            except ContinuationError:
                pass
        xs = bwd.xs[::-1] + fwd.xs[1:]
        ps = bwd.ps[::-1] + fwd.ps[1:]
        ends, closed = (bwd.end, fwd.end), False
        specials = bwd.specials[::-1] + start_specials + fwd.specials
    branch = Branch(np.array(xs, dtype=float), np.array(ps, dtype=float), ends, closed)
    sps = [SpecialPoint(t, float(xx), float(pp), c.index) for t, xx, pp in specials]
    return branch, sps


def _start(c, x0, p0, tangent):
    """Correct the start point; returns (x, p, tu, tv, singular)."""
    x0, p0 = float(x0), float(p0)
    gu, gv = c.grad(x0, p0)
    gn = math.hypot(gu, gv)
    hs = c.hess_scale(x0, p0)
    # singular start: a branch point on the curve (not a saddle of f off it)
    singular = gn <= SINGULAR_REL * hs and abs(float(c.f(x0, p0))) <= BP_F_TOL * hs
    if singular:
        try:
            xb, pb = locate_branch_point(c.problem, x0, p0, x_scale=c.sx, p_scale=c.sp)
            if c.dist(x0, p0, xb, pb) <= c.ds_max:
                x0, p0 = xb, pb
        except ContinuationError:
            pass
    else:
        x0, p0 = _correct_start(c, x0, p0)
        gu, gv = c.grad(x0, p0)
        gn = math.hypot(gu, gv)
    if not c.window.contains(x0, p0):
        raise ValueError(f"start point ({x0}, {p0}) outside {c.window}")
    if tangent is not None:
        tu, tv = float(tangent[0]) / c.sx, float(tangent[1]) / c.sp
    elif singular:
        tl = _tangents_scaled(c.problem, x0, p0, c.sx, c.sp)
        if not tl:
            raise ContinuationError(f"isolated singular point ({x0}, {p0})")
        tu, tv = tl[0]
    else:
        tu, tv = -gv, gu
    n = math.hypot(tu, tv)
    if n == 0.0 or not math.isfinite(n):
        raise ValueError("zero tangent")
    return x0, p0, tu / n, tv / n, singular


def trace_branch(problem: ScalarProblem, x0: float, p0: float, window: Window, *,
                 tangent: Optional[tuple[float, float]] = None, ds: Optional[float] = None,
                 ds_min: Optional[float] = None, ds_max: Optional[float] = None,
                 tol: float = 1e-12, max_steps: int = MAX_STEPS,
                 callback: Optional[Callable[[int, float, float], None]] = None,
                 branch_index: int = 0) -> tuple[Branch, list[SpecialPoint]]:
    """Trace the curve f = 0 through (x0, p0) inside `window`.

    Both directions are traced (points returned in curve order) unless a
    physical tangent (dx, dp) is given, then only that direction.  Step sizes
    ds, ds_min, ds_max are in window-normalised units; max_steps is per
    direction.  Returns (Branch, special points found on it).
    """
    c = _Ctx(problem, window, ds, ds_min, ds_max, tol, max_steps, callback, branch_index)
    x0, p0, tu, tv, singular = _start(c, x0, p0, tangent)
    return _trace(c, x0, p0, tu, tv, singular, two_way=tangent is None)


# ----------------------------------------------------------------------------
# whole diagram
# ----------------------------------------------------------------------------

def _covered(q, tq, poly, tol):
    """Mask of query points q (n,2) lying on polyline poly (m,2) with tangent tq.

    A point is covered if within `tol` of a segment whose direction makes
    |sin(angle)| <= COVER_SIN with its tangent (zero tangent: distance only).
    """
    n = q.shape[0]
    if poly.shape[0] < 2 or n == 0:
        return np.zeros(n, dtype=bool)
    a, d = poly[:-1], np.diff(poly, axis=0)
    l2 = np.maximum(np.einsum("ij,ij->i", d, d), 1e-300)
    rel = q[:, None, :] - a[None, :, :]
    s = np.clip(np.einsum("nmk,mk->nm", rel, d) / l2, 0.0, 1.0)
    diff = rel - s[:, :, None] * d[None, :, :]
    dist2 = np.einsum("nmk,nmk->nm", diff, diff)
    sin = np.abs(tq[:, 0:1] * d[None, :, 1] - tq[:, 1:2] * d[None, :, 0]) / np.sqrt(l2)
    return ((dist2 <= tol * tol) & (sin <= COVER_SIN)).any(axis=1)


def trace_all(problem: ScalarProblem, window: Window, *,
              seeds: Optional[list[tuple[float, float]]] = None, nx: int = SCAN_N,
              np_: int = SCAN_N, ds: Optional[float] = None, ds_min: Optional[float] = None,
              ds_max: Optional[float] = None, tol: float = 1e-12, max_steps: int = MAX_STEPS,
              max_branches: int = MAX_BRANCHES,
              callback: Optional[Callable[[int, float, float], None]] = None) -> Diagram:
    """Trace every branch of f = 0 in the window, switching at branch points.

    Seeds default to `scan_seeds(problem, window, nx, np_)`; a seed lying on an
    already traced branch is skipped.  callback(branch_index, x, p) is called
    for each accepted point.
    """
    c = _Ctx(problem, window, ds, ds_min, ds_max, tol, max_steps, callback)
    sx, sp = c.sx, c.sp
    if seeds is None:
        seeds = scan_seeds(problem, window, nx, np_)
    S = np.asarray(seeds, dtype=float).reshape(-1, 2)
    with np.errstate(all="ignore"):
        gu = np.broadcast_to(np.asarray(problem.f_x(S[:, 0], S[:, 1]), float), S[:, 0].shape) * sx
        gv = np.broadcast_to(np.asarray(problem.f_p(S[:, 0], S[:, 1]), float), S[:, 0].shape) * sp
        gn = np.hypot(gu, gv)
        T = np.stack([-gv, gu], axis=1) / gn[:, None]
    T[~np.isfinite(T).all(axis=1)] = 0.0
    U = S / np.array([sx, sp])
    alive = np.ones(len(S), dtype=bool)
    cover_tol = COVER_FRAC * c.ds_max
    branches, specials, polys, queue = [], [], [], []

    def add(branch, sps):
        poly = np.stack([branch.x / sx, branch.p / sp], axis=1)
        branches.append(branch)
        polys.append(poly)
        for s in sps:
            if all(o.type != s.type or c.dist(o.x, o.p, s.x, s.p) > SPECIAL_DUP_TOL
                   for o in specials):
                specials.append(s)
                if s.type == "branch_point":
                    queue.append(s)
        lo, hi = poly.min(axis=0) - cover_tol, poly.max(axis=0) + cover_tol
        idx = np.nonzero(alive & (U >= lo).all(axis=1) & (U <= hi).all(axis=1))[0]
        if idx.size:
            alive[idx[_covered(U[idx], T[idx], poly, cover_tol)]] = False

    def on_traced(x, p, tu, tv):
        q, tq = np.array([[x / sx, p / sp]]), np.array([[tu, tv]])
        return any(_covered(q, tq, poly, cover_tol)[0] for poly in polys)

    def switch(bp):
        h = SWITCH_STEP_FRAC * c.ds_max
        for tu, tv in _tangents_scaled(problem, bp.x, bp.p, sx, sp):
            free = []
            for sgn in (1.0, -1.0):
                du, dv = sgn * tu, sgn * tv
                r = _correct(c, bp.x + h * du * sx, bp.p + h * dv * sp, du, dv)
                if r is not None and window.contains(r[0], r[1]) and not on_traced(r[0], r[1], du, dv):
                    free.append(sgn)
            if free and len(branches) < max_branches:
                c.index = len(branches)
                sgn = free[0]
                add(*_trace(c, bp.x, bp.p, sgn * tu, sgn * tv, True, len(free) == 2))

    for i in range(len(S)):
        if len(branches) >= max_branches:
            break
        if not alive[i]:
            continue
        alive[i] = False
        c.index = len(branches)
        try:
            x0, p0, tu, tv, singular = _start(c, S[i, 0], S[i, 1], None)
            if on_traced(x0, p0, tu, tv):
                continue
            add(*_trace(c, x0, p0, tu, tv, singular, True))
        except (ContinuationError, ValueError):
            continue
        while queue:
            switch(queue.pop(0))
    return Diagram(branches, specials)
