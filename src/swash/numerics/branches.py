"""What every continuation in swash returns: branches of solutions along one input, the special points
on them, and the special points it saw but could not refine.

One type each, whatever was traced: the equilibria of the plate (a plane curve f(θ, p) = 0, state θ),
the steady states of a vector-state system (state y, eigenvalues of ∂f/∂y) and its periodic orbits
(state: the orbit's start, spectrum: the Floquet multipliers).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Mapping

import numpy as np

TYPES = ("fold", "branch_point", "hopf", "period_doubling", "neimark_sacker")
"""Special points: a fold (saddle-node, or of orbits μ = +1), a branch point (pitchfork), a Hopf point
(a complex pair crosses the imaginary axis), a period doubling (μ = −1), a Neimark-Sacker point (a complex
pair of multipliers crosses the unit circle)."""


def _no_spectrum() -> np.ndarray:
    return np.empty(0, dtype=complex)


@dataclass(frozen=True)
class SpecialPoint:
    """Where a branch changes, at input ``param``: ``type`` one of :data:`TYPES`, state ``y`` there (an
    orbit's start), ``spectrum`` the eigenvalues of ∂f/∂y of a steady state or the multipliers of an
    orbit (empty on a plane curve), ``branch`` the index of the branch it lies on, and ``values`` the
    quantities an analysis names there (SI; None where one does not apply)."""

    type: str
    param: float
    y: np.ndarray
    spectrum: np.ndarray = field(default_factory=_no_spectrum)
    branch: int = 0
    values: Mapping[str, float | None] = field(default_factory=dict)


@dataclass(frozen=True)
class Unlocated:
    """A special point seen between two traced points but not refined: its type, the estimate
    (``param``, ``y``) where it was seen, and why."""

    type: str
    param: float
    y: np.ndarray
    reason: str

    @classmethod
    def between(cls, kind: str, a: tuple, b: tuple, reason: str) -> Unlocated:
        """The estimate between two traced points a and b, each (param, y, g) with g the test function of
        ``kind``: where g's line through them crosses zero."""
        (pa, ya, ga), (pb, yb, gb) = a, b
        w = ga / (ga - gb)
        return cls(kind, float(pa + w * (pb - pa)), ya + w * (yb - ya), reason)

    def words(self, shown) -> str:
        """The entry a result lists, with the input shown by ``shown(value)`` in people's units."""
        return f"{self.type.replace('_', ' ')} near {shown(self.param)} not refined: {self.reason}"


@dataclass(frozen=True)
class Branch:
    """Solutions along an input in curve order: ``param`` (k,), states ``y`` (k, d), ``spectrum`` (k, d)
    (eigenvalues, multipliers, or (k, 0) on a plane curve), ``stable`` (k,) once the tracer or the
    analysis has judged it (empty until then: a plane curve f(x, p) = 0 has no dynamics of its own), the
    special points on it.

    ``status`` 0 reached the end of the range, 1 stopped early (at a fold of orbits, at the edge of the
    states), −1 failed, with ``message``; ``ends`` why a plane curve stops at its first and last point
    ("edge", "closed", "start", "max_steps", "stalled"); ``orbits`` the periodic orbits of an orbit
    branch; ``outputs`` (k, m) an analysis's outputs along it; ``nfev`` the right-hand side's calls.
    """

    param: np.ndarray
    y: np.ndarray
    spectrum: np.ndarray
    stable: np.ndarray = field(default_factory=lambda: np.zeros(0, dtype=bool))
    special_points: list[SpecialPoint] = field(default_factory=list)
    status: int = 0
    message: str = ""
    ends: tuple[str, str] = ("", "")
    unlocated: list[Unlocated] = field(default_factory=list)
    orbits: list = field(default_factory=list)
    outputs: np.ndarray | None = None
    nfev: int = 0

    @property
    def closed(self) -> bool:
        """A closed curve (an isola): its last point repeats the first."""
        return self.ends == ("closed", "closed")


def empty_branch(message: str, d: int = 0, nfev: int = 0) -> Branch:
    """A branch with no point (status −1) and why."""
    return Branch(np.empty(0), np.empty((0, d)), np.empty((0, d), dtype=complex), np.zeros(0, dtype=bool),
                  status=-1, message=message, nfev=nfev)
