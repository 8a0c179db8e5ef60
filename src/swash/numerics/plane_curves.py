"""The objects of plane-curve continuation: problems f(x, p) = 0, windows, diagrams (their branches and
special points are :mod:`.branches`' with the state y = (x,)).

All step lengths and distances of the continuation are measured in window-normalised
coordinates u = x / (x_hi − x_lo), v = p / (p_hi − p_lo) (the window is a unit square),
so x and p may have very different magnitudes.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Protocol

import numpy as np

from .branches import Branch, SpecialPoint, Unlocated
from .roots import RootError

EDGE_TOL = 1e-9
"""Points this far outside the window (normalised units) count as inside."""

ContinuationError = RootError
"""A Newton iteration of the continuation failed (singular Jacobian or no convergence)."""


class ScalarProblem(Protocol):
    """f(x, p) and its derivatives; elementwise on floats or numpy arrays."""

    def f(self, x, p): ...
    def f_x(self, x, p): ...
    def f_p(self, x, p): ...
    def f_xx(self, x, p): ...
    def f_xp(self, x, p): ...
    def f_pp(self, x, p): ...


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


@dataclass
class Diagram:
    branches: list[Branch]
    special_points: list[SpecialPoint]   # deduplicated
    unlocated: list[Unlocated] = field(default_factory=list)


def curve_branch(x, p, ends: tuple[str, str]) -> Branch:
    """A traced plane curve as a :class:`.Branch`: state y = (x,), no spectrum, stability left to the analysis."""
    x = np.asarray(x, dtype=float)
    return Branch(np.asarray(p, dtype=float), x[:, None], np.empty((len(x), 0), dtype=complex), ends=ends)


def curve_point(kind: str, x: float, p: float, branch: int = 0) -> SpecialPoint:
    """A special point of a plane curve at (x, p) as a :class:`.SpecialPoint`."""
    return SpecialPoint(kind, float(p), np.array([float(x)]), branch=branch)
