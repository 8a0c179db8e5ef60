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

Nothing here knows the swash plate.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from .roots import RootError, illinois
from .system import derivative_in_inputs, evaluate, input_index

NEWTON_MAXIT = 30
"""Newton iterations for one steady state from a guess."""
CORRECTOR_MAXIT = 8
"""Corrector iterations of one continuation step (a step needing more is halved)."""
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
LOCATE_MAXIT = 60
LOCATE_TOL = 1e-14
"""Special points: the bracket in arclength (scaled units) shrinks to this."""
IMAG_TOL = 1e-9
"""A complex pair at a Hopf point has |Im λ| above this times the spectrum's scale."""
TYPES = ("fold", "hopf")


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


@dataclass(frozen=True)
class SpecialPoint:
    """Where the stability of a branch changes: ``type`` fold or hopf, at input ``param``, state ``y``,
    with the spectrum there (eigenvalues of ∂f/∂y)."""

    type: str
    param: float
    y: np.ndarray
    eigenvalues: np.ndarray


@dataclass
class SteadyBranch:
    """Steady states along the input, in curve order: ``param`` (k,), ``y`` (k, d), ``eigenvalues`` (k, d).

    ``status`` 0 reached the end of the span, 1 left the state box (``message`` says where), -1 failed;
    ``unlocated`` lists special points that were bracketed but could not be refined (with why).
    """

    param: np.ndarray
    y: np.ndarray
    eigenvalues: np.ndarray
    special_points: list[SpecialPoint]
    status: int
    message: str
    unlocated: list[str] = field(default_factory=list)

    @property
    def stable(self) -> np.ndarray:
        return np.all(self.eigenvalues.real < 0.0, axis=1) if len(self.param) else np.zeros(0, dtype=bool)


def steady_state(system: Any, y0: Sequence[float], *, row: int = 0, scale: Sequence[float] | None = None,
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

class _Curve:
    """f(y; u) in scaled coordinates z = (y / scale, u / span) for one row and one input."""

    def __init__(self, system, name: str, row: int, scale, span: float, box):
        self.system, self.name, self.row = system, name, row
        self.k = input_index(system, name)
        self.scale = np.asarray(scale, dtype=float)
        self.span = float(span)
        self.box = box
        self.d = len(self.scale)
        self._key: tuple | None = None
        self._val: tuple | None = None

    def at(self, z: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(f, [∂f/∂u_scaled | ∂f/∂p_scaled] (d, d + 1), the unscaled ∂f/∂y) at z."""
        key = tuple(z.tolist())
        if key != self._key:
            y, p = z[:-1] * self.scale, z[-1] * self.span
            sys_p = self.system.with_inputs(**{self.name: p})
            f, J = evaluate(sys_p, y, self.row)
            fu = derivative_in_inputs(sys_p, y, self.row)[:, self.k]
            self._key, self._val = key, (f, np.column_stack([J * self.scale, fu * self.span]), J)
        assert self._val is not None
        return self._val

    def tangent(self, z: np.ndarray, prev: np.ndarray) -> np.ndarray:
        """The unit null vector of the scaled [∂f/∂y | ∂f/∂u], oriented along ``prev``."""
        _, G, _ = self.at(z)
        t = np.linalg.solve(np.vstack([G, prev]), np.r_[np.zeros(self.d), 1.0])
        t /= np.linalg.norm(t)
        return t if float(t @ prev) >= 0.0 else -t

    def correct(self, z_pred: np.ndarray, normal: np.ndarray, offset: float, tol: float,
                maxit: int = CORRECTOR_MAXIT) -> tuple[np.ndarray, int] | None:
        """Newton on [f(z); normal·z − offset] = 0 from z_pred: (z, iterations), or None."""
        z = z_pred.copy()
        for it in range(1, maxit + 1):
            f, G, _ = self.at(z)
            if not np.all(np.isfinite(f)):
                return None
            try:
                dz = np.linalg.solve(np.vstack([G, normal]), -np.r_[f, normal @ z - offset])
            except np.linalg.LinAlgError:
                return None
            if not np.all(np.isfinite(dz)):
                return None
            z = z + dz
            if float(np.max(np.abs(dz))) <= tol:
                return z, it
        return None

    def eigenvalues(self, z: np.ndarray) -> np.ndarray:
        return np.linalg.eigvals(self.at(z)[2]).astype(complex)

    def inside(self, z: np.ndarray) -> bool:
        if self.box is None:
            return True
        y = z[:-1] * self.scale
        lo, hi = self.box
        return bool(np.all(y >= lo) and np.all(y <= hi))


def hopf_test(eigenvalues: np.ndarray) -> float:
    """Π_{i<j} (λ_i + λ_j), real: zero where a complex pair is purely imaginary (module doc)."""
    lam = np.asarray(eigenvalues)
    d = len(lam)
    return float(np.real(np.prod([lam[i] + lam[j] for i in range(d) for j in range(i + 1, d)] or [1.0])))


def _tests(curve: _Curve, z: np.ndarray, tangent: np.ndarray) -> dict[str, float]:
    return {"fold": float(tangent[-1]), "hopf": hopf_test(curve.eigenvalues(z))}


def trace_steady(system: Any, name: str, y0: Sequence[float], span: tuple[float, float], *,
                 scale: Sequence[float], row: int = 0, tol: float = 1e-11, ds_max: float | None = None,
                 box: tuple | None = None, max_points: int = MAX_POINTS,
                 callback: Callable[[float, np.ndarray], object] | None = None) -> SteadyBranch:
    """Follow the steady states of one row through input ``name`` from span[0] (start guess ``y0``)
    until the branch leaves [min(span), max(span)] or the state ``box``; folds (where it turns
    back) and Hopf points on the way are located (module doc). ``scale`` (d,) sets the size of each
    state for steps and tolerances; ``tol`` is the corrector's tolerance in those units."""
    p0, p1 = (float(v) for v in span)
    if not (math.isfinite(p0) and math.isfinite(p1) and p0 != p1):
        raise ValueError(f"the span must be two different finite values; got {span}")
    width = abs(p1 - p0)
    curve = _Curve(system, name, row, scale, width, box)
    first = steady_state(system.with_inputs(**{name: p0}), y0, row=row, scale=scale, tol=tol, box=box)
    if not first.converged:
        return _empty(f"no steady state at the start ({name} = {p0!r}): {first.message}")
    lo_p, hi_p = min(p0, p1) / width, max(p0, p1) / width
    z = np.r_[first.y / curve.scale, p0 / width]
    prev = np.zeros(curve.d + 1)
    prev[-1] = math.copysign(1.0, p1 - p0)
    t = curve.tangent(z, prev)
    ds_max = DS_MAX_FRAC * math.sqrt(curve.d + 1) if ds_max is None else float(ds_max)
    ds, ds_min = 0.5 * ds_max, DS_MIN_FRAC * ds_max
    points, tangents, specials, unlocated = [z], [t], [], []
    status, message = -1, f"stopped after {max_points} points"
    if callback:
        callback(p0, first.y)
    while len(points) < max_points:
        got = curve.correct(z + ds * t, t, float(t @ (z + ds * t)), tol)
        if got is not None:
            z_new, its = got
            t_new = curve.tangent(z_new, t)
            if (float(np.linalg.norm(z_new - (z + ds * t))) > JUMP * ds
                    or float(t_new @ t) < math.cos(ANGLE_MAX)):
                got = None
        ended = got is not None and not (lo_p <= z_new[-1] <= hi_p)
        if ended:  # the step passes an end of the input's range: the point on that end
            edge = hi_p if z_new[-1] > hi_p else lo_p
            end = curve.correct(z + (edge - z[-1]) / (z_new[-1] - z[-1]) * (z_new - z), _unit(curve.d, -1), edge,
                                tol, NEWTON_MAXIT)
            got = None if end is None else (end[0], its)
            if got is not None:
                z_new, t_new = got[0], curve.tangent(got[0], t)
        if got is not None and not curve.inside(z_new):
            if ds > 1e-3 * ds_max:  # approach the edge of the states' range with shorter steps
                ds *= SHRINK
                continue
            status, message = 1, _left_box(curve, z_new)
            break
        if got is None:
            ds *= SHRINK
            if ds < ds_min:
                status, message = -1, f"stalled at {name} = {float(z[-1] * width)!r} (the step fell below its minimum)"
                break
            continue
        _locate_all(curve, z, t, z_new, t_new, tol, specials, unlocated)
        points.append(z_new)
        tangents.append(t_new)
        if callback:
            callback(float(z_new[-1] * width), z_new[:-1] * curve.scale)
        if ended:
            status, message = 0, f"reached {name} = {float((hi_p if z_new[-1] >= hi_p else lo_p) * width)!r}"
            break
        z, t = z_new, t_new
        ds = min(ds * GROW, ds_max) if its <= EASY else ds
    zs = np.array(points)
    eig = np.array([curve.eigenvalues(q) for q in zs])
    return SteadyBranch(zs[:, -1] * width, zs[:, :-1] * curve.scale, eig, specials, status, message, unlocated)


def _empty(message: str) -> SteadyBranch:
    return SteadyBranch(np.empty(0), np.empty((0, 0)), np.empty((0, 0), dtype=complex), [], -1, message)


def _left_box(curve: _Curve, z: np.ndarray) -> str:
    y = z[:-1] * curve.scale
    lo, hi = curve.box
    names = tuple(curve.system.states)
    for k in range(curve.d):
        if y[k] <= lo[k] * (1 + 1e-12) or y[k] >= hi[k] * (1 - 1e-12):
            return (f"the branch leaves the states' range at {names[k]} = {float(y[k])!r} "
                    f"({curve.name} = {float(z[-1] * curve.span)!r})")
    return f"the branch leaves the states' range ({curve.name} = {float(z[-1] * curve.span)!r})"


def _unit(d: int, k: int) -> np.ndarray:
    e = np.zeros(d + 1)
    e[k] = 1.0
    return e


def _locate_all(curve, za, ta, zb, tb, tol, specials, unlocated) -> None:
    """Locate each special point whose test function changes sign between consecutive points a and b."""
    ga, gb = _tests(curve, za, ta), _tests(curve, zb, tb)
    for kind in TYPES:
        if (ga[kind] > 0) == (gb[kind] > 0) or ga[kind] == 0.0:
            continue
        found = _locate(curve, kind, za, ta, zb, ga[kind], gb[kind], tol)
        if isinstance(found, str):
            unlocated.append(f"{kind} between {curve.name} = {za[-1] * curve.span:.9g} and "
                             f"{zb[-1] * curve.span:.9g} not refined: {found}")
        elif found is not None:
            specials.append(found)


def _locate(curve: _Curve, kind: str, za, ta, zb, ga: float, gb: float, tol: float) -> SpecialPoint | str | None:
    """Illinois regula falsi (:func:`~swash.numerics.roots.illinois`) in the arclength σ from a: each
    trial is the corrected point on the hyperplane ta·(z − za) = σ. Returns the point, None (not a
    point of this kind), or why it failed."""
    found: dict[float, np.ndarray] = {}

    def test(s):
        got = curve.correct(za + s * ta, ta, float(ta @ za) + s, min(tol, 1e-13), NEWTON_MAXIT)
        if got is None:
            raise RootError("the corrector failed on the way")
        found[s] = got[0]
        return _tests(curve, got[0], curve.tangent(got[0], ta))[kind]

    try:
        *_, s = illinois(test, 0.0, float(ta @ (zb - za)), ga, gb, done=lambda a, b, _x: abs(b - a) <= LOCATE_TOL,
                         maxit=LOCATE_MAXIT, inside=1e-3)
    except RootError as exc:
        return str(exc)
    z = found[s]
    eig = curve.eigenvalues(z)
    if kind == "hopf":
        spread = float(np.max(np.abs(eig))) or 1.0
        near = np.argsort(np.abs(eig.real))[:2]
        if not np.all(np.abs(eig[near].imag) > IMAG_TOL * spread):
            return None  # a neutral saddle (λ, −λ real): no Hopf point
    return SpecialPoint(kind, float(z[-1] * curve.span), z[:-1] * curve.scale, eig)
