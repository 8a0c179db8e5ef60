"""Records that several analyses report: a harmonic of a periodic quantity (the cycle, a periodic orbit)
and an edge of the dry-friction band (the equilibria, the crankcase loop's characteristic)."""

from __future__ import annotations

from dataclasses import dataclass

from ..numerics.branches import Branch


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
