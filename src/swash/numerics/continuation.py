"""Pseudo-arclength continuation of plane curves f(x, p) = 0.

Traces the zero set of a scalar function of a scalar state ``x`` and a scalar
parameter ``p`` inside a rectangular window, detects and locates folds
(f = f_x = 0) and simple branch points (f = f_x = f_p = 0), and switches
branches at branch points. Nothing here knows the swash plate: the problem is any
object with f and its first and second derivatives (:class:`ScalarProblem`).

The pieces: :mod:`.plane_curves` (the objects), :mod:`.special_points` (locating
folds and branch points, the seed scan), :mod:`.tracing` (the tracer of one branch).
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from .plane_curves import Branch, ContinuationError, Diagram, ScalarProblem, SpecialPoint, Unlocated, Window
from .special_points import SCAN_N, branch_tangents, locate_branch_point, locate_fold, scaled_tangents, scan_seeds
from .tracing import MAX_STEPS, Context, correct, start_point, trace_from

COVER_FRAC = 0.1          # seed covered if within COVER_FRAC * ds_max ...
COVER_SIN = 0.3           # ... of a traced segment with |sin(angle)| below this
SWITCH_STEP_FRAC = 0.5    # probe step along a branch tangent, * ds_max
SPECIAL_DUP_TOL = 1e-7    # special points closer than this are the same
MAX_BRANCHES = 100

__all__ = [
    "Branch", "ContinuationError", "Diagram", "ScalarProblem", "SpecialPoint", "Unlocated", "Window", "branch_tangents",
    "locate_branch_point", "locate_fold", "scan_seeds", "trace_all", "trace_branch",
]


def trace_branch(problem: ScalarProblem, x0: float, p0: float, window: Window, *,
                 tangent: tuple[float, float] | None = None, ds: float | None = None,
                 ds_min: float | None = None, ds_max: float | None = None,
                 tol: float = 1e-12, max_steps: int = MAX_STEPS,
                 callback: Callable[[int, float, float], None] | None = None,
                 branch_index: int = 0) -> tuple[Branch, list[SpecialPoint]]:
    """Trace the curve f = 0 through (x0, p0) inside `window`.

    Both directions are traced (points returned in curve order) unless a
    physical tangent (dx, dp) is given, then only that direction.  Step sizes
    ds, ds_min, ds_max are in window-normalised units; max_steps is per
    direction.  Returns (Branch, special points found on it).
    """
    c = Context(problem, window, ds, ds_min, ds_max, tol, max_steps, callback, branch_index)
    x0, p0, tu, tv, singular = start_point(c, x0, p0, tangent)
    return trace_from(c, x0, p0, tu, tv, singular, two_way=tangent is None)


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


class _Atlas:
    """The branches traced so far, the seeds they cover, and the branch points still to switch at."""

    def __init__(self, c: Context, seeds, max_branches: int):
        self.c, self.max_branches = c, max_branches
        problem, sx, sp = c.problem, c.sx, c.sp
        S = np.asarray(seeds, dtype=float).reshape(-1, 2)
        with np.errstate(all="ignore"):
            gu = np.broadcast_to(np.asarray(problem.f_x(S[:, 0], S[:, 1]), float), S[:, 0].shape) * sx
            gv = np.broadcast_to(np.asarray(problem.f_p(S[:, 0], S[:, 1]), float), S[:, 0].shape) * sp
            T = np.stack([-gv, gu], axis=1) / np.hypot(gu, gv)[:, None]
        T[~np.isfinite(T).all(axis=1)] = 0.0
        self.S, self.T, self.U = S, T, S / np.array([sx, sp])
        self.alive = np.ones(len(S), dtype=bool)
        self.cover_tol = COVER_FRAC * c.ds_max
        self.branches: list[Branch] = []
        self.specials: list[SpecialPoint] = []
        self.polys: list[np.ndarray] = []
        self.queue: list[SpecialPoint] = []

    @property
    def full(self) -> bool:
        return len(self.branches) >= self.max_branches

    def add(self, branch, sps) -> None:
        c = self.c
        poly = np.stack([branch.y[:, 0] / c.sx, branch.param / c.sp], axis=1)
        self.branches.append(branch)
        self.polys.append(poly)
        for s in sps:
            if all(o.type != s.type or c.dist(o.y[0], o.param, s.y[0], s.param) > SPECIAL_DUP_TOL for o in self.specials):
                self.specials.append(s)
                if s.type == "branch_point":
                    self.queue.append(s)
        lo, hi = poly.min(axis=0) - self.cover_tol, poly.max(axis=0) + self.cover_tol
        idx = np.nonzero(self.alive & (self.U >= lo).all(axis=1) & (self.U <= hi).all(axis=1))[0]
        if idx.size:
            self.alive[idx[_covered(self.U[idx], self.T[idx], poly, self.cover_tol)]] = False

    def on_traced(self, x, p, tu, tv) -> bool:
        q, tq = np.array([[x / self.c.sx, p / self.c.sp]]), np.array([[tu, tv]])
        return any(_covered(q, tq, poly, self.cover_tol)[0] for poly in self.polys)

    def switch(self, bp) -> None:
        """Trace every untraced branch through the branch point bp."""
        c = self.c
        h = SWITCH_STEP_FRAC * c.ds_max
        x, p = float(bp.y[0]), bp.param
        for tu, tv in scaled_tangents(c.problem, x, p, c.sx, c.sp):
            free = []
            for sgn in (1.0, -1.0):
                du, dv = sgn * tu, sgn * tv
                r = correct(c, x + h * du * c.sx, p + h * dv * c.sp, du, dv)
                if r is not None and c.window.contains(r[0], r[1]) and not self.on_traced(r[0], r[1], du, dv):
                    free.append(sgn)
            if free and not self.full:
                c.index = len(self.branches)
                sgn = free[0]
                self.add(*trace_from(c, x, p, sgn * tu, sgn * tv, True, len(free) == 2))

    def seed(self, i: int) -> None:
        """Trace the branch through seed i unless it lies on one already traced."""
        c = self.c
        self.alive[i] = False
        c.index = len(self.branches)
        try:
            x0, p0, tu, tv, singular = start_point(c, self.S[i, 0], self.S[i, 1], None)
            if self.on_traced(x0, p0, tu, tv):
                return
            self.add(*trace_from(c, x0, p0, tu, tv, singular, True))
        except (ContinuationError, ValueError):
            return
        while self.queue:
            self.switch(self.queue.pop(0))


def trace_all(problem: ScalarProblem, window: Window, *,
              seeds: list[tuple[float, float]] | None = None, nx: int = SCAN_N,
              np_: int = SCAN_N, ds: float | None = None, ds_min: float | None = None,
              ds_max: float | None = None, tol: float = 1e-12, max_steps: int = MAX_STEPS,
              max_branches: int = MAX_BRANCHES,
              callback: Callable[[int, float, float], None] | None = None,
              ds_cap: Callable[[float, float], float] | None = None) -> Diagram:
    """Trace every branch of f = 0 in the window, switching at branch points.

    Seeds default to `scan_seeds(problem, window, nx, np_)`; a seed lying on an
    already traced branch is skipped.  callback(branch_index, x, p) is called
    for each accepted point; ``ds_cap(x, p)``, if given, bounds the step from (x, p) (normalised units).
    """
    c = Context(problem, window, ds, ds_min, ds_max, tol, max_steps, callback, ds_cap=ds_cap)
    atlas = _Atlas(c, scan_seeds(problem, window, nx, np_) if seeds is None else seeds, max_branches)
    for i in range(len(atlas.S)):
        if atlas.full:
            break
        if atlas.alive[i]:
            atlas.seed(i)
    return Diagram(atlas.branches, atlas.specials, [Unlocated(t, float(p), np.array([float(x)]), why)
                                                     for t, x, p, why in dict.fromkeys(c.unlocated)])
