"""The pseudo-arclength tracer of plane curves f(x, p) = 0 (used by :mod:`.continuation`).

A predictor along the unit tangent, a Newton corrector on [f; t·(z − z_pred)] = 0, step
control by Newton iterations and the turning angle, closure of loops, clipping onto the
window's edges, and the detection of folds (the tangent's p-component changes sign) and
branch points (the orientation of the gradient flips) between consecutive points.
All lengths are window-normalised (see :mod:`.plane_curves`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .plane_curves import EDGE_TOL, Branch, ContinuationError, SpecialPoint, curve_branch, curve_point
from .special_points import BP_F_TOL, DUP_TOL, locate_between, locate_branch_point, locate_fold, scaled_tangents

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
CLOSE_FRAC = 0.25         # closure: start within CLOSE_FRAC * step of segment
COS_CLOSE = math.cos(2.0 * ANGLE_MAX)  # ... and tangent nearly the start tangent
GRAD_TINY = 1e-10         # |grad| below GRAD_TINY * max|grad| is degenerate
SINGULAR_REL = 1e-9       # start is singular if |grad| < this * Hessian scale
TV_TINY = 1e-10           # |dp/ds| below this has no sign (roundoff on p = const)


def _sign(v, tiny=0.0):
    return (v > tiny) - (v < -tiny)


class Context:
    """Problem, window and step parameters shared by the tracing helpers."""

    def __init__(self, problem, window, ds, ds_min, ds_max, tol, max_steps,
                 callback, index=0, ds_cap=None):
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
        self.ds_cap = ds_cap
        """None, or (x, p) -> the longest step from there (normalised units): shorter steps near points
        the caller knows of (folds of a closed form, which a step must not pass two at a time)."""
        self.unlocated: list[tuple[str, float, float, str]] = []
        """Special points seen but not refined: (type, x, p estimated, why)."""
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


def correct(c, xq, pq, tu, tv):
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


@dataclass(slots=True)
class _Half:
    """Result of a one-way march."""

    xs: list[float]
    ps: list[float]
    end: str
    specials: list[tuple[str, float, float]]
    first_fold: int
    first_det: int


class _March:
    """One-way trace from (x0, p0) along the unit normalised tangent (tu, tv)."""

    def __init__(self, c, x0, p0, tu, tv, singular):
        self.c = c
        self.x0, self.p0, self.t0u, self.t0v = x0, p0, tu, tv
        self.x, self.p, self.tu, self.tv = x0, p0, tu, tv
        self.ds = c.ds
        self.xs, self.ps, self.specials = [x0], [p0], []
        gu, gv = c.grad(x0, p0)
        gn0 = self.gmax = math.hypot(gu, gv)
        self.s_fold = _sign(tv, TV_TINY)
        self.s_det = 0 if (singular or gn0 == 0.0) else _sign(gu * tv - gv * tu)
        self.first_fold, self.first_det = self.s_fold, self.s_det
        self.det_prev = self.s_det * gn0
        self.tv_start, self.det_start = tv, self.det_prev
        self.far = 0.0
        self.end = "max_steps"

    def _tangent(self, gu, gv):
        """The unit tangent at a point with gradient (gu, gv), oriented along the march."""
        gn = math.hypot(gu, gv)
        if gn > GRAD_TINY * self.gmax:
            nu, nv, orient = -gv / gn, gu / gn, 1
            if nu * self.tu + nv * self.tv < 0.0:
                nu, nv, orient = -nu, -nv, -1
            return nu, nv, orient, gn
        return self.tu, self.tv, 0, gn

    def _attempt(self):
        """Predict and correct one step, shrinking it until accepted; None when it stalls."""
        c, x, p, tu, tv = self.c, self.x, self.p, self.tu, self.tv
        if c.ds_cap is not None:
            self.ds = max(min(self.ds, c.ds_cap(x, p)), c.ds_min)
        while True:
            ds = self.ds
            r = correct(c, x + ds * tu * c.sx, p + ds * tv * c.sp, tu, tv)
            if r is not None:
                xn, pn, gu, gv, nit = r
                seg = c.dist(x, p, xn, pn)
                if seg <= JUMP_FACTOR * ds:
                    nu, nv, orient, gn = self._tangent(gu, gv)
                    cosang = nu * tu + nv * tv
                    if cosang >= COS_ANGLE_MAX or ds <= c.ds_min:
                        return xn, pn, seg, nit, cosang, (nu, nv, orient, gn)
            if ds <= c.ds_min:
                self.end = "stalled"
                return None
            self.ds = max(ds * SHRINK, c.ds_min)

    def _closes(self, xn, pn, nu, nv, seg) -> bool:
        """True when the step from (x, p) to (xn, pn) passes by the start with its tangent: a loop."""
        c = self.c
        if not (self.far > 2.0 * seg and nu * self.t0u + nv * self.t0v >= COS_CLOSE):
            return False
        au, av = (self.x - self.x0) / c.sx, (self.p - self.p0) / c.sp
        du, dv = (xn - self.x) / c.sx, (pn - self.p) / c.sp
        d2 = du * du + dv * dv
        s = -(au * du + av * dv) / d2
        return -0.01 <= s <= 1.01 and math.hypot(au + s * du, av + s * dv) <= CLOSE_FRAC * math.sqrt(d2)

    def _specials(self, xn, pn, nv, orient, det_new, closing):
        """Locate folds and branch points between (x, p) and (xn, pn); returns (xn, pn) (maybe moved onto one)."""
        c = self.c
        nf = _sign(nv, TV_TINY) if not closing else (self.first_fold or _sign(nv, TV_TINY))
        is_fold = nf != 0 and self.s_fold != 0 and nf != self.s_fold
        is_bp = orient != 0 and self.s_det != 0 and orient != self.s_det
        if is_fold or is_bp:
            for typ, xsp, psp in locate_between(c, self.x, self.p, xn, pn, is_fold, is_bp,
                                            self.tv, nv, self.det_prev, det_new, self.gmax):
                self.specials.append((typ, xsp, psp))
                if c.dist(self.xs[-1], self.ps[-1], xsp, psp) < DUP_TOL:
                    self.xs[-1], self.ps[-1] = xsp, psp
                elif c.dist(xn, pn, xsp, psp) < DUP_TOL:
                    xn, pn = xsp, psp
                else:
                    self.xs.append(xsp)
                    self.ps.append(psp)
                    c.emit(xsp, psp)
        if nf:
            self.s_fold = nf
            self.first_fold = self.first_fold or nf
        if orient:
            self.s_det = orient
            self.first_det = self.first_det or orient
            self.det_prev = det_new
        return xn, pn

    def _grow(self, nit, cosang):
        if nit <= NEWTON_FAST and cosang >= COS_GROW:
            self.ds = min(self.ds * GROW, self.c.ds_max)
        elif nit >= NEWTON_SLOW:
            self.ds = max(self.ds * SHRINK, self.c.ds_min)

    def run(self) -> _Half:
        c = self.c
        xl, xh, pl, ph = c.box
        c.emit(self.x0, self.p0)
        steps = 0
        while steps < c.max_steps:
            step = self._attempt()
            if step is None:
                break
            xn, pn, seg, nit, cosang, (nu, nv, orient, gn) = step
            steps += 1
            self.gmax = max(self.gmax, gn)
            closing = self._closes(xn, pn, nu, nv, seg)
            leaving = False
            if closing:
                xn, pn, nv, orient = self.x0, self.p0, self.tv_start, self.first_det
                det_new = self.det_start
            else:
                if not (xl <= xn <= xh and pl <= pn <= ph):
                    e = _clip(c, self.x, self.p, xn, pn)
                    if e is None or c.dist(self.x, self.p, e[0], e[1]) < DUP_TOL:
                        self.end = "edge"
                        break
                    xn, pn, gu, gv = e
                    nu, nv, orient, gn = self._tangent(gu, gv)
                    leaving = True
                det_new = orient * gn
            xn, pn = self._specials(xn, pn, nv, orient, det_new, closing)
            self.xs.append(xn)
            self.ps.append(pn)
            if closing:
                self.end = "closed"
                break
            c.emit(xn, pn)
            if leaving:
                self.end = "edge"
                break
            self._grow(nit, cosang)
            self.x, self.p, self.tu, self.tv = xn, pn, nu, nv
            self.far = max(self.far, c.dist(self.x0, self.p0, xn, pn))
        return _Half(self.xs, self.ps, self.end, self.specials, self.first_fold, self.first_det)


def trace_from(c, x0, p0, tu, tv, singular, two_way) -> tuple[Branch, list[SpecialPoint]]:
    """Trace from a point on the curve; returns (Branch, [SpecialPoint])."""
    fwd = _March(c, x0, p0, tu, tv, singular).run()
    start_specials = []
    if singular:
        start_specials.append(("branch_point", x0, p0))
    if not two_way:
        xs, ps, ends = fwd.xs, fwd.ps, ("start", fwd.end)
        specials = start_specials + fwd.specials
    elif fwd.end == "closed":
        xs, ps, ends = fwd.xs, fwd.ps, ("closed", "closed")
        specials = start_specials + fwd.specials
    else:
        bwd = _March(c, x0, p0, -tu, -tv, singular).run()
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
            except ContinuationError as exc:
                c.unlocated.append((typ, x0, p0, str(exc)))
        xs = bwd.xs[::-1] + fwd.xs[1:]
        ps = bwd.ps[::-1] + fwd.ps[1:]
        ends = (bwd.end, fwd.end)
        specials = bwd.specials[::-1] + start_specials + fwd.specials
    return curve_branch(xs, ps, ends), [curve_point(t, xx, pp, c.index) for t, xx, pp in specials]


def start_point(c, x0, p0, tangent):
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
        tl = scaled_tangents(c.problem, x0, p0, c.sx, c.sp)
        if not tl:
            raise ContinuationError(f"isolated singular point ({x0}, {p0})")
        tu, tv = tl[0]
    else:
        tu, tv = -gv, gu
    n = math.hypot(tu, tv)
    if n == 0.0 or not math.isfinite(n):
        raise ValueError("zero tangent")
    return x0, p0, tu / n, tv / n, singular


