"""What analysis results share: where the design came from, the CSV tables, and the types of
the things several analyses report (a branch of equilibria, a special point, a harmonic).

An analysis result's ``as_dict()`` is exactly its `--json` document; ``tables()`` gives the
contents of its CSV files. Both are plain data: the writers of :mod:`swash.io.writers`
turn them into files. The continuation of :mod:`swash.numerics` traces curves f(x, p) = 0 in
its own neutral (x, p) objects; the analyses turn them into these, with θ for x.
"""

from __future__ import annotations

from collections.abc import Iterable, Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING

from ..numerics.branches import Branch

from .envelope import Envelope

if TYPE_CHECKING:
    import numpy as np


@dataclass(frozen=True)
class Source:
    """The spec file (``<stdin>`` for standard input) and the design's name, when known."""

    file: str | None = None
    name: str | None = None
    operating: Envelope | None = None
    """The spec's [operating] envelope (each bound falling back to the default), which the figures
    mark; None for a Design given without a spec. Not part of ``as_dict``."""

    def as_dict(self) -> dict:
        return {"file": self.file, "name": self.name}

    @property
    def title(self) -> str:
        """How outputs name the design: its name, else its file."""
        return self.name or self.file or "design"


@dataclass(frozen=True)
class Table:
    """One CSV file: its column names and rows of numbers and strings (flags as 0 or 1, a value
    that does not apply as "")."""

    columns: list[str]
    rows: Iterable[Sequence]


@dataclass(frozen=True)
class BandEdge:
    """One edge of the dry-friction band: the states where the plate's net moment is ``sign`` · M_s, the
    branches traced along the swept input (at speed ``omega``; None when the speed itself is swept). Along
    σ = +1 the plate follows while its stroke falls (``motion`` "destroke"), along σ = −1 while it rises."""

    sign: int
    omega: float | None
    branches: list[Branch]

    @property
    def motion(self) -> str:
        return "destroke" if self.sign > 0 else "upstroke"


@dataclass(frozen=True)
class Harmonic:
    """A cos(kφ + phase) of shaft order k, with φ = ω t (amplitude ≥ 0 in the quantity's unit, phase
    in rad; order 0 holds the signed mean, phase 0)."""

    order: int
    amplitude: float
    phase: float

    def as_dict(self) -> dict:
        return {"order": self.order, "amplitude": self.amplitude, "phase": self.phase}


def blank(value):
    """A value for a CSV cell: "" for None."""
    return "" if value is None else value
