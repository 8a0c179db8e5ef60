"""Steady states of a system (:mod:`.system`) and their continuation in one input: f(y; u) = 0, y in R^d.

Newton on f(y) = 0 with the system's Jacobian finds one steady state. Pseudo-arclength continuation
follows a branch of them through an input u (a valve command, a speed): in coordinates scaled by
the caller's state scale and the input's span, a predictor along the unit tangent of
[∂f/∂y | ∂f/∂u] (its null vector), a Newton corrector on [f; τ·(z − z_pred)] = 0, and a step bounded
by the corrector's iterations and by the turning of the tangent (ANGLE_MAX a step), so that a
narrow S-bend — two folds close together — is never stepped over. Every accepted point carries the
eigenvalues of ∂f/∂y: stable when all have negative real parts.

Special points between consecutive points, located on the curve itself (Illinois regula falsi in
the arclength from the earlier point, each trial a corrected point on the hyperplane at that
arclength, so the located point is a steady state to the corrector's tolerance):

- ``fold``: the tangent's u-component changes sign (det ∂f/∂y = 0: a real eigenvalue crosses 0);
- ``hopf``: a complex pair crosses the imaginary axis: the test function Π_{i<j} (λ_i + λ_j)
  (the bialternate product's determinant, smooth in u) changes sign with a pair of non-zero
  imaginary part there (a sign change with real λ_i = −λ_j is a neutral saddle, not reported).

Kinks: a system whose f is only piecewise smooth in y (a valve against its stop) names them by its
optional ``switches(t, y, idx)`` → (j, s), values whose sign changes where f has a kink. The branch
turns a corner there: a step across a switch is exempt from the turning test, and the corner itself
(the switch's zero on the curve) is located like a special point and inserted as a point of the
branch. A test function that jumps at a corner instead of crossing zero is reported in ``unlocated``.

Nothing here knows the swash plate.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import ArrayLike

from .branches import Branch, SpecialPoint, Unlocated, empty_branch
from .steady_curve import (  # noqa: F401 - hopf_test is part of this module's API
    NEWTON_MAXIT, Curve, corner, hopf_test, left_box, locate_all, switched, unit,
)
from .system import evaluate

EASY = 3
"""Grow the step after a corrector that needed at most this many iterations."""
ANGLE_MAX = 0.1
"""The largest angle [rad] between the tangents of consecutive points."""
JUMP = 2.0
"""A corrected point farther than JUMP · ds from its prediction belongs to another branch."""
GROW, SHRINK = 1.5, 0.5
DS_MAX_FRAC = 0.02
"""Default longest step: this fraction of the unit diagonal of the scaled (state, input) box."""
DS_MIN_FRAC = 1e-9
MAX_POINTS = 20_000


@dataclass(frozen=True)
class SteadyState:
    """One steady state of a row: ``y`` with f(y) ≈ 0, the eigenvalues of ∂f/∂y there, and how Newton did."""

    y: np.ndarray
    eigenvalues: np.ndarray
    converged: bool
    iterations: int
    residual: float
    message: str

    @property
    def stable(self) -> bool:
        return bool(self.converged and np.all(self.eigenvalues.real < 0.0))


def steady_state(system: Any, y0: ArrayLike, *, row: int = 0, scale: ArrayLike | None = None,
                 tol: float = 1e-12, maxit: int = NEWTON_MAXIT, box: tuple | None = None) -> SteadyState:
    """A steady state of one row by Newton from ``y0``: converged when the scaled step is below ``tol``.

    ``box`` = (lo, hi) arrays: the states Newton may visit (a step that leaves it is halved toward it).
    """
    y = np.array(y0, dtype=float)
    w = np.ones_like(y) if scale is None else np.asarray(scale, dtype=float)
    f, J = evaluate(system, y, row)
    for it in range(1, maxit + 1):
        try:
            dy = np.linalg.solve(J, -f)
        except np.linalg.LinAlgError:
            return _state(system, y, row, False, it, f, "singular Jacobian: no isolated steady state here")
        if not np.all(np.isfinite(dy)):
            return _state(system, y, row, False, it, f, "Newton diverged")
        lam = 1.0
        if box is not None:
            lam = _into_box(y, dy, box)
        y = y + lam * dy
        f, J = evaluate(system, y, row)
        if not np.all(np.isfinite(f)):
            return _state(system, y, row, False, it, f, "the right-hand side is not finite at the Newton iterate")
        if lam == 1.0 and float(np.max(np.abs(dy) / w)) <= tol:
            return _state(system, y, row, True, it, f, "converged")
    return _state(system, y, row, False, maxit, f, f"no convergence in {maxit} Newton iterations")


def _into_box(y, dy, box) -> float:
    """The largest λ ≤ 1 keeping y + λ dy inside the box (a step stays at least 1 % inside its edge)."""
    lo, hi = (np.asarray(b, dtype=float) for b in box)
    lam = 1.0
    for k in range(len(y)):
        if dy[k] > 0 and y[k] + dy[k] > hi[k]:
            lam = min(lam, 0.99 * (hi[k] - y[k]) / dy[k])
        elif dy[k] < 0 and y[k] + dy[k] < lo[k]:
            lam = min(lam, 0.99 * (lo[k] - y[k]) / dy[k])
    return max(lam, 0.0)


def _state(system, y, row, ok, it, f, message) -> SteadyState:
    _, J = evaluate(system, y, row)
    eig = np.linalg.eigvals(J) if np.all(np.isfinite(J)) else np.full(len(y), np.nan + 0j)
    return SteadyState(y, eig.astype(complex), ok, it, float(np.max(np.abs(f))) if len(f) else 0.0, message)


# -- continuation ---------------------------------------------------------------------------------

def trace_steady(system: Any, name: str, y0: ArrayLike, span: tuple[float, float], *,
                 scale: ArrayLike, row: int = 0, tol: float = 1e-11, ds_max: float | None = None,
                 du_max: float | None = None, box: tuple | None = None, max_points: int = MAX_POINTS,
                 callback: Callable[[float, np.ndarray], object] | None = None) -> Branch:
    """Follow the steady states of one row through input ``name`` from span[0] (start guess ``y0``)
    until the branch leaves [min(span), max(span)] or the state ``box``; folds (where it turns
    back) and Hopf points on the way are located (module doc). ``scale`` (d,) sets the size of each
    state for steps and tolerances; ``tol`` is the corrector's tolerance in those units. ``ds_max``
    is the longest step in the scaled arclength; ``du_max`` (optional) the longest step in the input
    alone, as a fraction of the span: where the branch is steep in the input a step may then be longer
    in arclength (up to ``ds_max``) while the input still moves by at most ``du_max`` (as predicted:
    the step that leaves a corner follows the tangent before it).

    Returns a :class:`.Branch` whose spectrum is the eigenvalues of ∂f/∂y at each point (stable: all
    real parts negative); status 0 reached the end of the span, 1 left the state box (``message`` says
    where), −1 failed."""
    p0, p1 = (float(v) for v in span)
    if not (math.isfinite(p0) and math.isfinite(p1) and p0 != p1):
        raise ValueError(f"the span must be two different finite values; got {span}")
    width = abs(p1 - p0)
    curve = Curve(system, name, row, scale, width, box)
    first = steady_state(system.with_inputs(**{name: p0}), y0, row=row, scale=scale, tol=tol, box=box)
    if not first.converged:
        return empty_branch(f"no steady state at the start ({name} = {p0!r}): {first.message}")
    lo_p, hi_p = min(p0, p1) / width, max(p0, p1) / width
    z = np.r_[first.y / curve.scale, p0 / width]
    prev = np.zeros(curve.d + 1)
    prev[-1] = math.copysign(1.0, p1 - p0)
    t = curve.tangent(z, prev)
    ds_max = DS_MAX_FRAC * math.sqrt(curve.d + 1) if ds_max is None else float(ds_max)
    ds, ds_min = 0.5 * ds_max, DS_MIN_FRAC * ds_max
    trace = _Trace(curve, z, t)
    status, message = -1, f"stopped after {max_points} points"
    if callback:
        callback(p0, first.y)
    while len(trace.points) < max_points:
        if du_max is not None:  # the input moves at most du_max a step
            ds = min(ds, du_max / max(abs(float(t[-1])), 1e-300))
        got = _trial_step(curve, z, t, ds, tol, lo_p, hi_p)
        if got is not None and not curve.inside(got[0]):
            if ds > 1e-3 * ds_max:  # approach the edge of the states' range with shorter steps
                ds *= SHRINK
                continue
            status, message = 1, left_box(curve, got[0])
            break
        if got is None:
            ds *= SHRINK
            if ds < ds_min:
                status, message = -1, f"stalled at {name} = {float(z[-1] * width)!r} (the step fell below its minimum)"
                break
            continue
        z_new, t_new, its, ended = got
        kink = corner(curve, z, t, z_new, tol) if switched(curve, z, z_new) else None
        if kink is not None:  # the kink on the way: a point of its own, the tests on either side
            t_corner = curve.tangent(kink, t)
            trace.add(z, t, kink, t_corner, tol)
            z, t = kink, t_new
        trace.add(z, t, z_new, t_new, tol)
        if callback:
            callback(float(z_new[-1] * width), z_new[:-1] * curve.scale)
        if ended:
            status, message = 0, f"reached {name} = {float((hi_p if z_new[-1] >= hi_p else lo_p) * width)!r}"
            break
        z, t = z_new, t_new
        ds = min(ds * GROW, ds_max) if its <= EASY else ds
    zs = np.array(trace.points)
    eigs = np.array(trace.eigs)
    return Branch(zs[:, -1] * width, zs[:, :-1] * curve.scale, eigs, np.all(eigs.real < 0.0, axis=1),
                  trace.specials, status, message, unlocated=trace.unlocated)


def _trial_step(curve, z, t, ds: float, tol: float, lo_p: float, hi_p: float):
    """The corrected point one step ``ds`` along ``t``: (z, t, Newton iterations, ended), or None
    when the corrector fails, jumps or turns too far; a step past an end of the input's range
    lands on that end (ended)."""
    got = curve.correct(z + ds * t, t, float(t @ (z + ds * t)), tol)
    if got is None:
        return None
    z_new, its = got
    t_new = curve.tangent(z_new, t)
    turned = float(t_new @ t) < math.cos(ANGLE_MAX) and not switched(curve, z, z_new)
    if float(np.linalg.norm(z_new - (z + ds * t))) > JUMP * ds or turned:
        return None
    ended = not (lo_p <= z_new[-1] <= hi_p)
    if ended:  # the step passes an end of the input's range: the point on that end
        edge = hi_p if z_new[-1] > hi_p else lo_p
        end = curve.correct(z + (edge - z[-1]) / (z_new[-1] - z[-1]) * (z_new - z), unit(curve.d, -1), edge,
                            tol, NEWTON_MAXIT)
        if end is None:
            return None
        z_new, t_new = end[0], curve.tangent(end[0], t)
    return z_new, t_new, its, ended


class _Trace:
    """The points of a branch as it is traced: states, tangents, eigenvalues, and the special points
    located (or not) on each step."""

    def __init__(self, curve, z, t) -> None:
        self.curve = curve
        self.points, self.tangents, self.eigs = [z], [t], [curve.eigenvalues(z)]
        self.specials: list[SpecialPoint] = []
        self.unlocated: list[Unlocated] = []

    def add(self, z, t, z_new, t_new, tol: float) -> None:
        """The step z → z_new: its special points located, then the new point."""
        locate_all(self.curve, z, t, z_new, t_new, tol, self.specials, self.unlocated)
        self.points.append(z_new)
        self.tangents.append(t_new)
        self.eigs.append(self.curve.eigenvalues(z_new))
