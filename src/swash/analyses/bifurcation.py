"""Bifurcation diagrams of the equilibria of eq. 10/11 in one design parameter.

The swash plate layer over :mod:`swash.numerics.continuation`: it builds the
equilibrium problem f(θ, p) = 0 of :mod:`swash.model.equilibrium`, traces every
branch in the (θ, p) window, and labels each point stable (f_θ > 0) or unstable.
Inputs are resolved and checked by :func:`swash.api.bifurcate`.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ..model import Design, EquilibriumProblem
from ..numerics.continuation import Window, trace_all
from .results import Branch, Source, SpecialPoint, Table


@dataclass(frozen=True)
class BifurcationDiagram:
    """The equilibria of one design over a parameter range (SI units)."""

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

    def as_dict(self) -> dict:
        return self.source.as_dict() | {
            "param": self.param,
            "omega": self.omega,
            "param_range": list(self.param_range),
            "theta_range": list(self.theta_range),
            "branches": [
                {"param": b.param.tolist(), "theta": b.theta.tolist(), "stable": b.stable.tolist()}
                for b in self.branches
            ],
            "special_points": [s.as_dict() for s in self.special_points],
            "degenerate": list(self.degenerate),
        }

    def tables(self) -> dict[str, Table]:
        """branches.csv (branch, the parameter, theta, stable) and special_points.csv (type, the parameter, theta)."""
        rows = [[i, p, t, int(s)] for i, b in enumerate(self.branches)
                for p, t, s in zip(b.param.tolist(), b.theta.tolist(), b.stable.tolist())]
        return {
            "branches.csv": Table(["branch", self.param, "theta", "stable"], rows),
            "special_points.csv": Table(["type", self.param, "theta"],
                                        [(s.type, s.param, s.theta) for s in self.special_points]),
        }


GAP = 1e-6
"""A degenerate parameter value is cut out of the window by this fraction of its width each side."""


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


def trace_equilibria(d: Design, param: str, p_range: tuple[float, float], theta_range: tuple[float, float],
                     omega: float | None) -> BifurcationDiagram:
    """All equilibrium branches of eq. 10/11 in the window, by pseudo-arclength continuation.

    ``omega`` is the fixed shaft speed of a non-ω sweep (rad/s). Stability comes from the
    linearisation M2 ξ'' + c ξ' + f_θ ξ = 0: stable where f_θ > 0. Where every θ is an
    equilibrium (ω = 0 without spring and moment) the line is reported once (``degenerate``)
    and traced around, instead of as a scan's worth of branch points.
    """
    problem = EquilibriumProblem.for_design(d, 0.0 if omega is None else omega, param)
    degenerate = tuple(p for p in problem.degenerate_parameters() if p_range[0] <= p <= p_range[1])
    branches, specials = [], []
    for lo, hi in _windows(p_range, degenerate):
        result = trace_all(problem, Window(theta_range[0], theta_range[1], lo, hi))
        for b in result.branches:
            slope = np.asarray(problem.f_x(b.x, b.p), dtype=float)
            branches.append(Branch(param=np.asarray(b.p, float), theta=np.asarray(b.x, float), stable=slope > 0.0))
        specials += [SpecialPoint(s.type, float(s.p), float(s.x)) for s in result.special_points]
    return BifurcationDiagram(
        param=param,
        design=d,
        omega=None if param == "omega" else omega,
        param_range=(float(p_range[0]), float(p_range[1])),
        theta_range=(float(theta_range[0]), float(theta_range[1])),
        branches=tuple(branches),
        special_points=tuple(sorted(specials, key=lambda s: (s.param, s.theta))),
        degenerate=degenerate,
    )
