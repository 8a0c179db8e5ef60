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
from .results import Source, Table


@dataclass(frozen=True)
class Branch:
    """One equilibrium curve: parameter values, angles (rad) and stability, in order."""

    param: np.ndarray
    theta: np.ndarray
    stable: np.ndarray


@dataclass(frozen=True)
class SpecialPoint:
    """A fold (saddle-node) or branch point (pitchfork) located on the diagram."""

    type: str
    param: float
    theta: float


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
            "special_points": [{"type": s.type, "param": s.param, "theta": s.theta} for s in self.special_points],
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


def trace_equilibria(d: Design, param: str, p_range: tuple[float, float], theta_range: tuple[float, float],
                     omega: float | None) -> BifurcationDiagram:
    """All equilibrium branches of eq. 10/11 in the window, by pseudo-arclength continuation.

    ``omega`` is the fixed shaft speed of a non-ω sweep (rad/s). Stability comes from the
    linearisation M2 ξ'' + c ξ' + f_θ ξ = 0: stable where f_θ > 0.
    """
    problem = EquilibriumProblem.for_design(d, 0.0 if omega is None else omega, param)
    result = trace_all(problem, Window(theta_range[0], theta_range[1], p_range[0], p_range[1]))
    branches = []
    for b in result.branches:
        slope = np.asarray(problem.f_x(b.x, b.p), dtype=float)
        branches.append(Branch(param=np.asarray(b.p, float), theta=np.asarray(b.x, float), stable=slope > 0.0))
    specials = sorted(
        (SpecialPoint(s.type, float(s.p), float(s.x)) for s in result.special_points),
        key=lambda s: (s.param, s.theta),
    )
    return BifurcationDiagram(
        param=param,
        design=d,
        omega=None if param == "omega" else omega,
        param_range=(float(p_range[0]), float(p_range[1])),
        theta_range=(float(theta_range[0]), float(theta_range[1])),
        branches=tuple(branches),
        special_points=tuple(specials),
    )
