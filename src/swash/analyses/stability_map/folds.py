"""The fold curves of a stability map: f = f_θ = 0 in the plane of two parameters, and their cusps.

f(θ; x, y) = Σ_j a_j(x, y) g_j(θ) with coefficients of degree ≤ 2 in each axis
(:func:`swash.model.polynomial.parameter_coefficients`). When f is linear in a variable v
of one axis q (v = q, or v = q² for ω), f = α(θ, p) + v β(θ, p) with p the other axis,
and f = f_θ = 0 eliminate v: v = −α/β = −α_θ/β_θ, h(θ, p) = α_θ β − α β_θ = 0, a plane
curve that :func:`swash.numerics.continuation.trace_all` traces with exact derivatives
(jets). Where f is quadratic in both axes, v is eliminated by the resultant of f and f_θ.
A fold of the h-curve in p is a cusp (f = f_θ = f_θθ = 0). See docs/model.md#stability-maps.

With a gas cycle f also holds −M_gas(θ; Pc) (:class:`swash.model.gas_load.GasTerm`), added to
α_0; when Pc is the eliminated axis it enters linearly, α_1 = n a r sec²θ. The other cycle
parameters enter nonlinearly and are never eliminated.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from ...errors import InputError
from ...model import Design
from ...model.basis import basis, cos3_jet, leibniz, scaled_basis
from ...model.gas_load import NONLINEAR, GasTerm
from ...model.polynomial import parameter_coefficients
from ...numerics.continuation import Window, trace_all
from ...numerics.jets import Jet
from ...numerics.roots import RootError, newton_2x2
from .grid import Axis

FOLD_SCAN = (121, 61)
"""Seed-scan lines of the fold-curve continuation in θ (3° apart over a turn) and in p."""
FOLD_DS_MAX = 0.004
"""Largest continuation step (window-normalised) along the fold curves: smooth to draw."""
NEWTON_TOL = 1e-14
NEWTON_MAXIT = 40
"""Newton on a fold curve (edge points, crossings): relative step and iterations."""
CUSP_RTOL = 1e-6
"""|f_θθ| below this times the size of its terms at a fold of h in p: a cusp."""


def _basis(theta, tan_terms: bool):
    """g_j(θ) and three derivatives; scaled by cos³θ with followers (see :func:`swash.model.scaled_basis`)."""
    return scaled_basis(theta, 3) if tan_terms else basis(theta, 3)


def _elimination(coeffs: np.ndarray, names: tuple[str, str], gas: bool = False) -> tuple[int, str, np.ndarray]:
    """Which axis to eliminate (0 x, 1 y), how, and the coefficients T[j, p power, v power].

    A linear axis first, then one that enters as q² only, else the resultant (quadratic).
    ω is always the one eliminated: β = ∂f/∂ω² = G(θ) then has no factor ω² that would make
    h vanish on the whole line ω = 0. With a gas cycle the crankcase pressure comes next (it
    enters linearly, through the gas moment alone); the other cycle parameters never are.
    """
    if gas and "omega" not in names and "crankcase" in names:
        qi = names.index("crankcase")
        T = coeffs if qi == 1 else coeffs.transpose(0, 2, 1)
        return qi, "linear", T[:, :, :2]
    order = [names.index("omega")] if "omega" in names else [1, 0]
    if gas:
        order = [qi for qi in order if names[qi] not in NONLINEAR]
        if not order:
            raise InputError(f"with [gas] a map of {names[0]} and {names[1]} has no fold curves to trace: both enter "
                             "the gas moment nonlinearly; pair one of them with omega, k, theta_bar, moment or crankcase")
    for form in ("linear", "square"):
        for qi in order:
            T = coeffs if qi == 1 else coeffs.transpose(0, 2, 1)
            if form == "linear" and not np.any(T[:, :, 2]) and np.any(T[:, :, 1]):
                return qi, form, T[:, :, :2]
            if form == "square" and not np.any(T[:, :, 1]) and np.any(T[:, :, 2]):
                return qi, form, T[:, :, [0, 2]]
    qi = order[0]
    T = coeffs if qi == 1 else coeffs.transpose(0, 2, 1)
    if not np.any(T[:, :, 1:]):
        raise InputError(f"the equilibria do not depend on {names[qi]} with this design")
    return qi, "quadratic", T


class FoldSystem:
    """The fold curves of f(θ; x, y) as the plane curve h(θ, p) = 0 and v(θ, p) (module doc).

    ``p`` is one axis; the other axis q is eliminated through v (v = q, or v = q² when only
    even powers of q occur, as for ω). A ScalarProblem for the continuation: ``f`` is h.
    """

    def __init__(self, coeffs: np.ndarray, x: Axis, y: Axis, design: Design | None = None):
        self.x, self.y = x, y
        gas = design is not None and design.has_gas
        qi, self.form, T = _elimination(coeffs, (x.param, y.param), gas)
        self.q_is_y = qi == 1
        self.p_axis, self.q_axis = (x, y) if self.q_is_y else (y, x)
        self.tan_terms = bool(np.any(coeffs[2]))
        self._gas: list[tuple[int, GasTerm]] = []  # (power of v, GasTerm): the gas moment's parts of α_m
        if gas and design is not None:
            p_name, q_name = self.p_axis.param, self.q_axis.param
            if q_name == "crankcase":
                self._gas = [(0, GasTerm(design, p_name, crankcase=0.0)), (1, GasTerm(design, p_name, part="slope"))]
            else:
                self._gas = [(0, GasTerm(design, p_name))]
        self._rows = [
            [(j, float(T[j, 0, m]), float(T[j, 1, m]), float(T[j, 2, m])) for j in range(5) if np.any(T[j, :, m])]
            for m in range(T.shape[2])
        ]
        lo, hi = self.q_axis.lo, self.q_axis.hi
        self.v_window = (lo * lo, hi * hi) if self.form == "square" else (lo, hi)
        self._key: tuple[float, float] | None = None
        self._val: tuple | None = None

    # -- jets of the coefficient functions ---------------------------------
    def _parts(self, th, p):
        """Jets of α_m(θ, p) = Σ_j c_jm(p) g_j(θ) and of ∂α_m/∂θ, for each power m of v."""
        G = _basis(th, self.tan_terms)
        gas = {m: self._gas_table(term, th, p) for m, term in self._gas}
        out = []
        for m, rows in enumerate(self._rows):
            d = [[0.0] * 3 for _ in range(4)]
            if m in gas:
                d = [[gas[m][b][a] for b in range(3)] for a in range(4)]
            for j, c0, c1, c2 in rows:
                cp = (c0 + p * (c1 + p * c2), c1 + 2.0 * p * c2, 2.0 * c2)
                for a in range(4):
                    g = G[a][j]
                    row = d[a]
                    row[0] = row[0] + cp[0] * g
                    row[1] = row[1] + cp[1] * g
                    row[2] = row[2] + cp[2] * g
            out.append((
                Jet(d[0][0], d[1][0], d[0][1], d[2][0], d[1][1], d[0][2]),
                Jet(d[1][0], d[2][0], d[1][1], d[3][0], d[2][1], d[1][2]),
            ))
        return out

    def _gas_table(self, term: GasTerm, th, p):
        """The gas part's derivatives D[b][a] (p-order b ≤ 2, θ-order a ≤ 3), scaled by cos³θ
        as the basis is with followers."""
        D = term.table(th, p, 3)
        if self.tan_terms:
            c3 = cos3_jet(th)
            D = [list(leibniz(c3, tuple(row))) for row in D]
        if isinstance(th, float) and isinstance(p, float):
            D = [[float(v) for v in row] for row in D]
        return D

    def _jets(self, th, p):
        """The jet of h at (θ, p) and the parts it was made of.

        Cached for the last float point: the tracer asks f, f_x and f_p there in turn.
        """
        scalar = isinstance(th, float) and isinstance(p, float)
        if scalar and self._key == (th, p):
            return self._val
        if not scalar:
            th, p = np.broadcast_arrays(np.asarray(th, dtype=float), np.asarray(p, dtype=float))
        parts = self._parts(th, p)
        with np.errstate(all="ignore"):
            if self.form == "quadratic":
                (A0, B0), (A1, B1), (A2, B2) = parts
                # the resultant of f and f_θ in q: zero where they share a root
                h = (A0 * B2 - A2 * B0) * (A0 * B2 - A2 * B0) + (A1 * B2 - A2 * B1) * (A1 * B0 - A0 * B1)
            else:
                (a, a_t), (b, b_t) = parts
                h = a_t * b - a * b_t
        if scalar:
            self._key, self._val = (th, p), (h, parts)
        return h, parts

    def _v_jet(self, th, p) -> Jet:
        """The jet of v at (θ, p): v = −α/β or, where β is the smaller, −α_θ/β_θ (equal on h = 0;
        β vanishes at θ = 0 when θ̄ = 0 and M = 0, where the folds become pitchforks)."""
        parts = self._jets(th, p)[1]
        if self.form == "quadratic":
            (A0, B0), (A1, B1), (A2, B2) = parts
            num, den = A0 * B2 - A2 * B0, A1 * B2 - A2 * B1
        else:
            (a, a_t), (b, b_t) = parts
            use = np.abs(b.v) >= np.abs(b_t.v)
            if np.ndim(use) == 0:
                num, den = (a, b) if use else (a_t, b_t)
            else:
                num, den = Jet.where(use, a, a_t), Jet.where(use, b, b_t)
        if np.ndim(den.v) == 0 and den.v == 0.0:
            nan = math.nan
            return Jet(nan, nan, nan, nan, nan, nan)
        with np.errstate(all="ignore"):
            return -num / den

    # -- ScalarProblem ----------------------------------------------------------
    def f(self, x, p):
        return self._jets(x, p)[0].v

    def f_x(self, x, p):
        return self._jets(x, p)[0].x

    def f_p(self, x, p):
        return self._jets(x, p)[0].p

    def f_xx(self, x, p):
        return self._jets(x, p)[0].xx

    def f_xp(self, x, p):
        return self._jets(x, p)[0].xp

    def f_pp(self, x, p):
        return self._jets(x, p)[0].pp

    # -- from (θ, p) to the map plane ---------------------------------------------
    def v(self, th, p):
        return self._v_jet(th, p).v

    def q_of_v(self, v):
        return np.sqrt(v) if self.form == "square" else v

    def v_of_q(self, q: float) -> float:
        return q * q if self.form == "square" else q

    def to_xy(self, p, q):
        return (p, q) if self.q_is_y else (q, p)

    def inside(self, v) -> np.ndarray:
        lo, hi = self.v_window
        v = np.asarray(v, dtype=float)
        return np.isfinite(v) & (v >= lo) & (v <= hi)

    def f_thetatheta(self, th: float, p: float) -> tuple[float, float]:
        """f_θθ at (θ, p) with v = v(θ, p), and the sum of the sizes of its terms."""
        g2 = _basis(float(th), self.tan_terms)[2]
        v = float(self.v(th, p))
        terms = [(c0 + p * (c1 + p * c2)) * v**m * g2[j]
                 for m, rows in enumerate(self._rows) for j, c0, c1, c2 in rows]
        terms += [self._gas_table(term, float(th), float(p))[0][2] * v**m for m, term in self._gas]
        return float(sum(terms)), float(sum(abs(t) for t in terms))

    def is_cusp(self, th: float, p: float) -> bool:
        value, size = self.f_thetatheta(th, p)
        return math.isfinite(value) and abs(value) <= CUSP_RTOL * size

    def solve(self, th: float, p: float, target: str, value: float) -> tuple[float, float] | None:
        """Newton on h = 0 with p = value (target "p") or v = value (target "v"), from (θ, p)."""

        def F(th, p):
            h, v = self._jets(float(th), float(p))[0], self._v_jet(float(th), float(p))
            g = (p - value, 0.0, 1.0) if target == "p" else (v.v - value, v.x, v.p)
            return h.v, g[0], h.x, h.p, g[1], g[2]

        sp = (self.p_axis.hi - self.p_axis.lo) or 1.0
        try:
            th, p = newton_2x2(F, float(th), float(p), NEWTON_TOL, 1.0, sp, "fold curve", NEWTON_MAXIT)
        except RootError:
            return None
        return float(th), float(p)


@dataclass(frozen=True)
class FoldCurve:
    """Points of one fold curve (f = f_θ = 0) in order: x, y (SI) and the fold angle θ (rad)."""

    x: np.ndarray
    y: np.ndarray
    theta: np.ndarray


@dataclass(frozen=True)
class Cusp:
    """A cusp of the fold curves (f = f_θ = f_θθ = 0)."""

    x: float
    y: float
    theta: float
    type: str = "cusp"


@dataclass(frozen=True)
class FoldSet:
    """The fold curves and cusps in the map window, with the system that traced them."""

    curves: tuple[FoldCurve, ...]
    cusps: tuple[Cusp, ...]
    omega: float | None
    theta_range: tuple[float, float]
    system: FoldSystem = field(repr=False, compare=False)

    def crossings(self, axis: str, value: float) -> list[tuple[float, float, float]]:
        """Exact points (x, y, θ) where the fold curves cross the line ``axis`` = value.

        ``axis`` is "x" or "y". For a λ-ω map, ``crossings("x", 1.1)`` gives the fold speeds
        of the design at λ = 1.1, as :func:`swash.bifurcation.bifurcate` would.
        """
        s = self.system
        on_p = (axis == "x") == s.q_is_y  # the line is p = value
        target, tv = ("p", value) if on_p else ("v", s.v_of_q(value))
        sp = (s.p_axis.hi - s.p_axis.lo) or 1.0
        out: list[tuple[float, float, float]] = []
        seen: list[tuple[float, float]] = []
        for c in self.curves:
            coord = c.x if axis == "x" else c.y
            r = coord - value
            p = c.x if s.q_is_y else c.y
            for k in np.flatnonzero(np.sign(r[:-1]) * np.sign(r[1:]) <= 0):
                lam = 0.0 if r[k] == r[k + 1] else r[k] / (r[k] - r[k + 1])
                th0 = c.theta[k] + lam * (c.theta[k + 1] - c.theta[k])
                p0 = p[k] + lam * (p[k + 1] - p[k])
                sol = s.solve(float(th0), float(p0), target, tv)
                if sol is None:
                    continue
                th, pp = sol
                if any(abs(th - t0) <= 1e-9 and abs(pp - q0) <= 1e-9 * sp for t0, q0 in seen):
                    continue  # the same crossing from a shared end point
                seen.append((th, pp))
                xy = s.to_xy(pp, float(s.q_of_v(s.v(th, pp))))
                out.append((float(xy[0]), float(xy[1]), th))
        return sorted(out, key=lambda o: (o[1], o[0]) if axis == "x" else (o[0], o[1]))


def fold_theta_range(d: Design) -> tuple[float, float]:
    """The design's range of θ (a whole turn, ±89.9° with followers, 0-89.9° with gas), as for bifurcate."""
    return d.theta_range


def fold_curves(d: Design, x: Axis, y: Axis, omega: float | None = None,
                theta_range: tuple[float, float] | None = None) -> FoldSet:
    """Every fold curve f = f_θ = 0 of the equilibria in the window, and its cusps (module doc).

    ``omega`` is the shaft speed when neither axis is ω (rad/s, > 0).
    """
    has_omega = "omega" in (x.param, y.param)
    coeffs = parameter_coefficients(d, None if has_omega else omega, (x.param, y.param))
    system = FoldSystem(coeffs, x, y, d)
    t_range = theta_range or fold_theta_range(d)
    pa = system.p_axis
    diagram = trace_all(system, Window(t_range[0], t_range[1], pa.lo, pa.hi),
                        nx=FOLD_SCAN[0], np_=FOLD_SCAN[1], ds_max=FOLD_DS_MAX)
    curves = []
    for b in diagram.branches:
        for th, p in _inside_runs(system, b.y[:, 0], b.param):
            q = system.q_of_v(system.v(th, p))
            cx, cy = system.to_xy(p, q)
            curves.append(FoldCurve(np.asarray(cx, float), np.asarray(cy, float), th))
    cusps = []
    for sp in diagram.special_points:
        # a fold of h in p where f_θθ ≠ 0 is no cusp: there f_q = 0 (a transcritical point, as
        # where G(θ̄) = 0 makes θ̄ an equilibrium at every speed) and the fold curve is smooth
        theta = float(sp.y[0])
        if sp.type != "fold" or not system.is_cusp(theta, sp.param):
            continue
        v = float(system.v(theta, sp.param))
        if system.inside(v):
            cx, cy = system.to_xy(sp.param, float(system.q_of_v(v)))
            cusps.append(Cusp(float(cx), float(cy), theta))
    cusps.sort(key=lambda c: (c.x, c.y))
    return FoldSet(tuple(curves), tuple(cusps), None if has_omega else omega, t_range, system)


def _inside_runs(system: FoldSystem, th: np.ndarray, p: np.ndarray):
    """The pieces of a traced h-curve whose q lies in the window, ended exactly on its edges."""
    v = np.asarray(system.v(th, p), dtype=float)
    ok = system.inside(v)
    lo, hi = system.v_window
    idx = np.flatnonzero(ok)
    if not idx.size:
        return
    breaks = np.flatnonzero(np.diff(idx) > 1)
    for run in np.split(idx, breaks + 1):
        i0, i1 = int(run[0]), int(run[-1])
        t_run, p_run = list(th[i0:i1 + 1]), list(p[i0:i1 + 1])
        for inner, outer, at_start in ((i0, i0 - 1, True), (i1, i1 + 1, False)):
            if not 0 <= outer < len(th) or not np.isfinite(v[outer]):
                continue
            edge = hi if v[outer] > hi else lo
            lam = (edge - v[inner]) / (v[outer] - v[inner])
            sol = system.solve(float(th[inner] + lam * (th[outer] - th[inner])),
                               float(p[inner] + lam * (p[outer] - p[inner])), "v", edge)
            if sol is None or not _between(sol, (th[inner], p[inner]), (th[outer], p[outer]), system):
                continue
            if at_start:
                t_run.insert(0, sol[0])
                p_run.insert(0, sol[1])
            else:
                t_run.append(sol[0])
                p_run.append(sol[1])
        if len(t_run) >= 2:
            yield np.array(t_run), np.array(p_run)


def _between(sol, a, b, system: FoldSystem) -> bool:
    """True if the refined edge point lies near the segment a-b (the Newton did not wander)."""
    sp = (system.p_axis.hi - system.p_axis.lo) or 1.0
    d_ab = math.hypot(b[0] - a[0], (b[1] - a[1]) / sp)
    d = math.hypot(sol[0] - a[0], (sol[1] - a[1]) / sp) + math.hypot(sol[0] - b[0], (sol[1] - b[1]) / sp)
    return d <= 1.5 * d_ab + 1e-12
