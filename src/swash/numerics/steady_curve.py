"""The continuation's curve of steady states in scaled coordinates, and what is located on it.

:class:`Curve` is f(y; u) of one row and one input in the coordinates z = (y / scale, u / span) of
:func:`swash.numerics.steady.trace_steady`: its residual and Jacobians (the last few kept), tangent,
Newton corrector and spectrum. Between two consecutive points of a branch, the special points (folds,
Hopf points) and the corners (the kinks of a piecewise-smooth system, where one of its ``switches``
changes sign) are located on the curve itself: Illinois regula falsi in the arclength from the
earlier point, each trial a corrected point on the hyperplane at that arclength.
"""

from __future__ import annotations

import numpy as np

from .branches import SpecialPoint, Unlocated
from .roots import RootError, illinois
from .system import derivative_in_inputs, evaluate, input_index

NEWTON_MAXIT = 30
"""Newton iterations for one steady state from a guess."""
CORRECTOR_MAXIT = 8
"""Corrector iterations of one continuation step (a step needing more is halved)."""
LOCATE_MAXIT = 60
LOCATE_TOL = 1e-14
"""Special points: the bracket in arclength (scaled units) shrinks to this."""
IMAG_TOL = 1e-9
"""A complex pair at a Hopf point has |Im λ| above this times the spectrum's scale."""
JUMP_TEST = 1e-3
"""A located special point whose test function is still above this fraction of its values at the
bracket's ends is a jump of the test function (at a kink), not a zero."""
TYPES = ("fold", "hopf")
KEPT = 8
"""Evaluations of f and its Jacobians the continuation keeps (the most recent points)."""


class Curve:
    """f(y; u) in scaled coordinates z = (y / scale, u / span) for one row and one input."""

    def __init__(self, system, name: str, row: int, scale, span: float, box):
        self.system, self.name, self.row = system, name, row
        self.k = input_index(system, name)
        self.scale = np.asarray(scale, dtype=float)
        self.span = float(span)
        self.box = box
        self.d = len(self.scale)
        self._seen: dict[bytes, tuple] = {}
        self._spectra: dict[bytes, np.ndarray] = {}
        self._switches: dict[bytes, np.ndarray] = {}
        self._hopf: dict[bytes, float] = {}
        self._last_unit = np.append(np.zeros(self.d), 1.0)

    @staticmethod
    def _kept(table: dict, z: np.ndarray, make):
        """table[z], made by make() when not kept (the last KEPT points are)."""
        key = z.tobytes()
        got = table.get(key)
        if got is None:
            got = make()
            if len(table) >= KEPT:
                del table[next(iter(table))]
            table[key] = got
        return got

    def at(self, z: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(f, [∂f/∂u_scaled | ∂f/∂p_scaled] (d, d + 1), the unscaled ∂f/∂y) at z (the last few kept:
        a point is asked for again by its tangent, its tests and the next step's special-point search)."""
        return self._kept(self._seen, z, lambda: self._evaluate(z))

    def _evaluate(self, z: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        y, p = z[:-1] * self.scale, z[-1] * self.span
        sys_p = self.system.with_inputs(**{self.name: p})
        f, J = evaluate(sys_p, y, self.row)
        fu = derivative_in_inputs(sys_p, y, self.row)[:, self.k]
        return f, np.column_stack([J * self.scale, fu * self.span]), J

    def tangent(self, z: np.ndarray, prev: np.ndarray) -> np.ndarray:
        """The unit null vector of the scaled [∂f/∂y | ∂f/∂u], oriented along ``prev``."""
        _, G, _ = self.at(z)
        t = np.linalg.solve(np.vstack([G, prev]), self._last_unit)
        t /= np.linalg.norm(t)
        return t if float(t @ prev) >= 0.0 else -t

    def correct(self, z_pred: np.ndarray, normal: np.ndarray, offset: float, tol: float,
                maxit: int = CORRECTOR_MAXIT) -> tuple[np.ndarray, int] | None:
        """Newton on [f(z); normal·z − offset] = 0 from z_pred: (z, iterations), or None. The converged point
        keeps the Jacobians of its last iterate (a step below ``tol`` away) for its tangent and spectrum."""
        z = z_pred.copy()
        for it in range(1, maxit + 1):
            got = self.at(z)
            f, G, _ = got
            if not np.isfinite(f).all():
                return None
            try:
                dz = np.linalg.solve(np.vstack([G, normal]), -np.append(f, normal @ z - offset))
            except np.linalg.LinAlgError:
                return None
            if not np.isfinite(dz).all():
                return None
            z = z + dz
            if float(np.abs(dz).max()) <= tol:
                self._seen.setdefault(z.tobytes(), got)
                return z, it
        return None

    def eigenvalues(self, z: np.ndarray) -> np.ndarray:
        return self._kept(self._spectra, z, lambda: np.linalg.eigvals(self.at(z)[2]).astype(complex))

    def hopf(self, z: np.ndarray) -> float:
        """The Hopf test function of the spectrum at z (:func:`hopf_test`)."""
        return self._kept(self._hopf, z, lambda: hopf_test(self.eigenvalues(z)))

    def switches(self, z: np.ndarray) -> np.ndarray:
        """The system's switch values at z (none without ``switches``)."""
        if not hasattr(self.system, "switches"):
            return np.zeros(0)

        def make():
            sys_p = self.system.with_inputs(**{self.name: z[-1] * self.span})
            y = (z[:-1] * self.scale)[None, :]
            return np.asarray(sys_p.switches(np.zeros(1), y, np.array([self.row])), dtype=float)[0]

        return self._kept(self._switches, z, make)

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


def indicators(curve: Curve, z: np.ndarray, tangent: np.ndarray) -> dict[str, float]:
    return {"fold": float(tangent[-1]), "hopf": curve.hopf(z)}



def left_box(curve: Curve, z: np.ndarray) -> str:
    y = z[:-1] * curve.scale
    lo, hi = curve.box
    names = tuple(curve.system.states)
    for k in range(curve.d):
        if y[k] <= lo[k] * (1 + 1e-12) or y[k] >= hi[k] * (1 - 1e-12):
            return (f"the branch leaves the states' range at {names[k]} = {float(y[k])!r} "
                    f"({curve.name} = {float(z[-1] * curve.span)!r})")
    return f"the branch leaves the states' range ({curve.name} = {float(z[-1] * curve.span)!r})"


def unit(d: int, k: int) -> np.ndarray:
    e = np.zeros(d + 1)
    e[k] = 1.0
    return e


def switched(curve: Curve, za: np.ndarray, zb: np.ndarray) -> bool:
    """Whether some switch of the system changes sign between a and b (a kink of f between them)."""
    sa, sb = curve.switches(za), curve.switches(zb)
    return bool(np.any((sa > 0.0) != (sb > 0.0)))


def corner(curve: Curve, za: np.ndarray, ta: np.ndarray, zb: np.ndarray, tol: float) -> np.ndarray | None:
    """The point of the curve between a and b where the first switch that changes sign is zero (Illinois
    in the arclength from a, as :func:`_locate`); None when it cannot be refined."""
    sa, sb = curve.switches(za), curve.switches(zb)
    k = int(np.flatnonzero((sa > 0.0) != (sb > 0.0))[0])
    found: dict[float, np.ndarray] = {}

    def test(s):
        got = curve.correct(za + s * ta, ta, float(ta @ za) + s, min(tol, 1e-13), NEWTON_MAXIT)
        if got is None:
            raise RootError("the corrector failed on the way")
        found[s] = got[0]
        return float(curve.switches(got[0])[k])

    try:
        *_, s = illinois(test, 0.0, float(ta @ (zb - za)), float(sa[k]), float(sb[k]),
                         done=lambda a, b, _x: abs(b - a) <= LOCATE_TOL, maxit=LOCATE_MAXIT, inside=1e-3)
    except RootError:
        return None
    z = found[s]
    return z if 0.0 < float(ta @ (z - za)) < float(ta @ (zb - za)) else None


def hopf_pair(eigenvalues: np.ndarray) -> np.ndarray:
    """The two eigenvalues nearest the imaginary axis: the pair that crosses it at a Hopf point."""
    return eigenvalues[np.argsort(np.abs(eigenvalues.real))[:2]]


def locate_all(curve, za, ta, zb, tb, tol, specials, unlocated) -> None:
    """Locate each special point whose test function changes sign between consecutive points a and b."""
    ga, gb = indicators(curve, za, ta), indicators(curve, zb, tb)
    for kind in TYPES:
        if (ga[kind] > 0) == (gb[kind] > 0) or ga[kind] == 0.0:
            continue
        found = locate(curve, kind, za, ta, zb, ga[kind], gb[kind], tol)
        if isinstance(found, str):
            a, b = ((z[-1] * curve.span, z[:-1] * curve.scale, g[kind]) for z, g in ((za, ga), (zb, gb)))
            unlocated.append(Unlocated.between(kind, a, b, found))
        elif found is not None:
            specials.append(found)


def locate(curve: Curve, kind: str, za, ta, zb, ga: float, gb: float, tol: float) -> SpecialPoint | str | None:
    """Illinois regula falsi (:func:`~swash.numerics.roots.illinois`) in the arclength σ from a: each
    trial is the corrected point on the hyperplane ta·(z − za) = σ. Returns the point, None (not a
    point of this kind), or why it failed."""
    found: dict[float, np.ndarray] = {}

    def test(s):
        got = curve.correct(za + s * ta, ta, float(ta @ za) + s, min(tol, 1e-13), NEWTON_MAXIT)
        if got is None:
            raise RootError("the corrector failed on the way")
        found[s] = got[0]
        return indicators(curve, got[0], curve.tangent(got[0], ta))[kind]

    try:
        *_, s = illinois(test, 0.0, float(ta @ (zb - za)), ga, gb, done=lambda a, b, _x: abs(b - a) <= LOCATE_TOL,
                         maxit=LOCATE_MAXIT, inside=1e-3)
    except RootError as exc:
        return str(exc)
    z = found[s]
    eig = curve.eigenvalues(z)
    if abs(indicators(curve, z, curve.tangent(z, ta))[kind]) > JUMP_TEST * max(abs(ga), abs(gb)):
        return "the test function jumps there (a kink of the system), it does not cross zero"
    if kind == "hopf":
        spread = float(np.max(np.abs(eig))) or 1.0
        if not np.all(np.abs(hopf_pair(eig).imag) > IMAG_TOL * spread):
            return None  # a neutral saddle (λ, −λ real): no Hopf point
    return SpecialPoint(kind, float(z[-1] * curve.span), z[:-1] * curve.scale, eig)
