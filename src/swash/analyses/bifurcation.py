"""Bifurcation diagrams of the equilibria of eq. 10/11 in one design parameter.

The swash plate layer over :mod:`swash.numerics.continuation`: it builds the
equilibrium problem f(θ, p) = 0 of :mod:`swash.model.equilibrium`, traces every
branch in the (θ, p) window, and labels each point stable (f_θ > 0) or unstable.
Inputs are resolved and checked by :func:`swash.api.bifurcate`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace

import numpy as np

from ..model import Design, EquilibriumProblem
from ..numerics.branches import Branch, SpecialPoint, Unlocated
from ..numerics.continuation import Window, locate_fold, trace_all
from ..numerics.roots import RootError
from .records import BandEdge
from .results import Source, Table


@dataclass(frozen=True)
class BifurcationDiagram:
    """The equilibria of one design over a parameter range (SI units): branches and special points
    with the state y = (θ,), each branch's points labelled stable where f_θ > 0."""

    param: str
    design: Design
    omega: float | None
    param_range: tuple[float, float]
    theta_range: tuple[float, float]
    branches: tuple[Branch, ...]
    special_points: tuple[SpecialPoint, ...]
    source: Source = field(default_factory=Source)
    degenerate: tuple[float, ...] = ()
    """Parameter values at which every θ is an equilibrium (f ≡ 0), drawn as one line."""
    unlocated: tuple[Unlocated, ...] = ()
    """Special points seen but not located (or missed by the continuation): each says why."""
    range_cut: dict | None = None
    """Where the range asked for left the physical domain (:func:`swash.model.domain.cut`): requested, reason."""
    notes: tuple[str, ...] = ()
    band_edges: tuple[BandEdge, ...] = ()
    """With dry friction: the curves f = ±M_s bounding where the plate can rest."""

    def as_dict(self) -> dict:
        return self.source.as_dict() | {
            "param": self.param,
            "omega": self.omega,
            "param_range": list(self.param_range),
            "theta_range": list(self.theta_range),
            "branches": [
                {"param": b.param.tolist(), "theta": b.y[:, 0].tolist(), "stable": b.stable.tolist()}
                for b in self.branches
            ],
            "special_points": [{"type": s.type, "param": s.param, "theta": float(s.y[0])} for s in self.special_points],
            "degenerate": list(self.degenerate),
            "unlocated": [{"type": u.type, "param": u.param, "theta": float(u.y[0]), "reason": u.reason}
                          for u in self.unlocated],
            "range_cut": self.range_cut,
            "notes": list(self.notes),
            "band_edges": [{"sign": e.sign, "param": b.param.tolist(), "theta": b.y[:, 0].tolist()}
                           for e in self.band_edges for b in e.branches],
        }

    def tables(self) -> dict[str, Table]:
        """branches.csv (branch, the parameter, theta, stable) and special_points.csv (type, the parameter, theta)."""
        rows = [[i, p, t, int(s)] for i, b in enumerate(self.branches)
                for p, t, s in zip(b.param.tolist(), b.y[:, 0].tolist(), b.stable.tolist())]
        return {
            "branches.csv": Table(["branch", self.param, "theta", "stable"], rows),
            "special_points.csv": Table(["type", self.param, "theta"],
                                        [(s.type, s.param, float(s.y[0])) for s in self.special_points]),
        }


GAP = 1e-6
"""A degenerate parameter value is cut out of the window by this fraction of its width each side."""
CHECK_POINTS = 20001
"""Angles of the closed-form cross-check of the folds: every extremum of p(θ) wider than about two
grid steps (0.006° over a 60° window) is seen."""
MATCH = 1e-6
"""A traced fold within this (window-normalised) distance of a closed-form fold is the same fold."""


def closed_form_folds(problem: EquilibriumProblem, window: Window) -> list[tuple[float, float]] | None:
    """The folds of every curve p(θ) in the window from the closed form (the extrema of each root of
    f(θ, p) = 0 over a grid of CHECK_POINTS angles, refined by Newton on f = f_θ = 0); None where the
    parameter has no closed form (it enters the gas moment nonlinearly)."""
    theta = np.linspace(window.x_lo, window.x_hi, CHECK_POINTS)
    roots = problem.parameter_roots_on(theta)
    if roots is None:
        return None
    out = []
    for p in roots:
        slope = np.diff(p)
        turn = np.flatnonzero(np.isfinite(slope[1:]) & np.isfinite(slope[:-1]) & (np.sign(slope[1:]) * np.sign(slope[:-1]) < 0))
        for i in turn:
            try:
                x, q = locate_fold(problem, float(theta[i + 1]), float(p[i + 1]), x_scale=window.sx, p_scale=window.sp)
            except RootError:
                continue
            if window.contains(x, q, 0.0):
                out.append((x, q))
    return out


def _missing(folds, found, window: Window) -> list[tuple[float, float]]:
    """The closed-form folds no traced fold matches."""
    return [f for f in folds if all(_dist(f, (float(s.y[0]), s.param), window) > MATCH for s in found if s.type == "fold")]


def _dist(a, b, window: Window) -> float:
    return math.hypot((a[0] - b[0]) / window.sx, (a[1] - b[1]) / window.sp)


def _step_cap(folds, window: Window):
    """(x, p) -> the longest step: half the distance to the nearest closed-form fold, but never below a
    quarter of that fold's distance to its nearest neighbour (so a fold pair gets at least four steps)."""
    pts = np.array([(x / window.sx, p / window.sp) for x, p in folds])
    others = [min((_dist(f, g, window) for g in folds if g is not f), default=math.inf) for f in folds]
    floor = np.minimum(0.25 * np.array(others), 1.0)

    def cap(x, p):
        d = np.hypot(pts[:, 0] - x / window.sx, pts[:, 1] - p / window.sp)
        return float(np.min(np.maximum(0.5 * d, floor)))

    return cap


def _trace_checked(problem: EquilibriumProblem, window: Window):
    """trace_all with the closed-form folds known (:func:`closed_form_folds`): the steps near each are
    short enough that no step passes a pair of them (a pair inside one step leaves no sign change of
    the tangent behind), and a closed-form fold that the trace still does not meet is reported as
    unlocated, with the closed form's point."""
    folds = closed_form_folds(problem, window)
    result = trace_all(problem, window, ds_cap=_step_cap(folds, window) if folds else None)
    missed = _missing(folds or [], result.special_points, window)
    return result, [Unlocated("fold", q, np.array([x]), "the continuation did not trace it (found in the closed form p(θ))")
                    for x, q in missed]


def _windows(p_range, degenerate) -> list[tuple[float, float]]:
    """The parameter range without a small gap around each degenerate value."""
    lo, hi = p_range
    gap = GAP * (hi - lo)
    pieces, start = [], lo
    for p in degenerate:
        if p - gap > start:
            pieces.append((start, p - gap))
        start = max(start, p + gap)
    if hi > start:
        pieces.append((start, hi))
    return pieces


def _trace_curves(problem: EquilibriumProblem, p_range, theta_range, degenerate):
    """Every curve of one problem in the window (around its degenerate values), with its special points."""
    branches, specials, unlocated = [], [], []
    for lo, hi in _windows(p_range, degenerate):
        result, missed = _trace_checked(problem, Window(theta_range[0], theta_range[1], lo, hi))
        for b in result.branches:
            slope = np.asarray(problem.f_x(b.y[:, 0], b.param), dtype=float)
            branches.append(replace(b, stable=slope > 0.0))
        specials += result.special_points
        unlocated += result.unlocated + missed
    return branches, specials, unlocated


def trace_equilibria(d: Design, param: str, p_range: tuple[float, float], theta_range: tuple[float, float],
                     omega: float | None) -> BifurcationDiagram:
    """All equilibrium branches of eq. 10/11 in the window, by pseudo-arclength continuation.

    ``omega`` is the fixed shaft speed of a non-ω sweep (rad/s). Stability comes from the
    linearisation M2 ξ'' + c ξ' + f_θ ξ = 0: stable where f_θ > 0. Where every θ is an
    equilibrium (ω = 0 without spring and moment) the line is reported once (``degenerate``)
    and traced around, instead of as a scan's worth of branch points. With dry friction (or
    when M_s itself is swept) the edges of the band where the plate can rest, f = ±M_s, are
    traced too (``band_edges``).
    """
    w = 0.0 if omega is None else omega
    problem = EquilibriumProblem.for_design(d, w, param)
    degenerate = tuple(p for p in problem.degenerate_parameters() if p_range[0] <= p <= p_range[1])
    branches, specials, unlocated = _trace_curves(problem, p_range, theta_range, degenerate)
    edges = []
    if d.has_friction or param == "friction_static":
        for sign in (-1, 1):
            edge = EquilibriumProblem.for_design(d, w, param, sign)
            traced, _, missed = _trace_curves(edge, p_range, theta_range, ())
            if traced:
                edges.append(BandEdge(sign, None if param == "omega" else w, traced))
            unlocated += missed
    return BifurcationDiagram(
        param=param,
        design=d,
        omega=None if param == "omega" else omega,
        param_range=(float(p_range[0]), float(p_range[1])),
        theta_range=(float(theta_range[0]), float(theta_range[1])),
        branches=tuple(branches),
        special_points=tuple(sorted(specials, key=lambda s: (s.param, float(s.y[0])))),
        degenerate=degenerate,
        unlocated=tuple(unlocated),
        band_edges=tuple(edges),
    )
