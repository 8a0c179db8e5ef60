"""Two-parameter stability maps: the envelope verdict on a grid, and the exact fold curves.

A map spans two sweepable parameters P (the x axis) and Q (the y axis) of the parameter
registry. It holds three things, all in SI units:

1. **The verdict grid** (:mod:`.grid`): the envelope check of :mod:`swash.analyses.check`
   at every grid point, vectorised over the designs. With an ``omega`` axis the point
   (x, ω) is judged on the speed range [omega_min, ω] ("does the design with this x pass
   when run up to ω"); below omega_min, on the single speed ω. Without one, each point is
   the design with those two values checked over the envelope's full speed range.
2. **The fold curves** (:mod:`.folds`): the bifurcation set f = f_θ = 0 of the equilibria in
   the (P, Q) plane, traced by continuation, not read off the grid, and their cusps.
3. **The Λδ = 1 line** (:mod:`.dal_one`) where an axis changes Λδ.

The cost of the fold curves grows with their length, not with the grid. Numpy only.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ...model import Design
from ..envelope import Envelope
from ..results import Source, Table
from .dal_one import Curve, dal_one_curves
from .edge import Edge, edge_points
from .folds import Cusp, FoldCurve, FoldSet, fold_curves
from ..reasons import NON_PHYSICAL_CELL
from .grid import DEFAULT_GRID, MAX_GRID, Axis, VerdictGrid, design_at, verdict_grid

__all__ = [
    "DEFAULT_GRID", "MAX_GRID", "Axis", "Curve", "Cusp", "Edge", "FoldCurve", "FoldSet", "StabilityMap",
    "VerdictGrid", "dal_one_curves", "design_at", "edge_points", "fold_curves", "stability_map", "verdict_grid",
]


@dataclass(frozen=True)
class StabilityMap:
    """A two-parameter map of one design (SI units): verdict grid, fold curves, cusps, Λδ = 1."""

    design: Design
    x: Axis
    y: Axis
    envelope: Envelope
    grid: VerdictGrid
    folds: FoldSet
    dal_one: tuple[Curve, ...]
    source: Source = field(default_factory=Source)
    cuts: tuple[dict | None, dict | None] = (None, None)
    """Where each axis asked for left the physical domain (requested, reason), None where it did not."""
    notes: tuple[str, ...] = ()

    def as_dict(self) -> dict:
        non_physical = float(np.mean(self.grid.reason == NON_PHYSICAL_CELL))
        return self.source.as_dict() | {
            "x": self.x.as_dict() | {"cut": self.cuts[0]},
            "y": self.y.as_dict() | {"cut": self.cuts[1]},
            "envelope": self.envelope.as_dict(),
            "omega": self.folds.omega,
            "grid": {"n": len(self.grid.x), "passed_fraction": self.grid.passed_fraction,
                     "non_physical_fraction": non_physical},
            "folds": [
                {"curve": i, "x": c.x.tolist(), "y": c.y.tolist(), "theta": c.theta.tolist()}
                for i, c in enumerate(self.folds.curves)
            ],
            "cusps": [{"type": c.type, "x": c.x, "y": c.y, "theta": c.theta} for c in self.folds.cusps],
            "dal_one": [{"x": c.x.tolist(), "y": c.y.tolist()} for c in self.dal_one],
            "edge": dict(zip(("x", "y", "kind"), (a.tolist() for a in self._edge_columns()))),
            "notes": list(self.notes),
        }

    def edge(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """The points of the pass/fail edge (x, y, and whether each is the physical domain's edge): with an ω
        axis each design's first failure speed inside the axis above omega_min, else the crossings of the grid
        lines (:mod:`.edge`)."""
        g, edge = self.grid, self.grid.edge
        if g.boundary is not None or edge is None:
            return edge_points(g.x, g.y, g.boundary) if g.boundary is not None else (np.empty(0),) * 3
        on_x = self.x.param == "omega"
        other, speeds = (g.y, g.x) if on_x else (g.x, g.y)
        keep = np.isfinite(edge) & (edge >= max(self.envelope.omega_min, speeds[0])) & (edge <= speeds[-1])
        xy = (edge[keep], other[keep]) if on_x else (other[keep], edge[keep])
        return xy[0], xy[1], np.zeros(int(keep.sum()), dtype=bool)

    def _edge_columns(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        x, y, domain = self.edge()
        return x, y, np.where(domain, "domain", "check")

    def tables(self) -> dict[str, Table]:
        """grid.csv, edge.csv, folds.csv, cusps.csv and dal_one.csv (SI; columns named after the axes)."""
        px, py, g = self.x.param, self.y.param, self.grid
        return {
            "grid.csv": Table([px, py, "passed", "reason"], (
                (xv, yv, int(g.passed[j, i]), g.reason[j, i] or "")
                for j, yv in enumerate(g.y.tolist()) for i, xv in enumerate(g.x.tolist()))),
            "edge.csv": Table([px, py, "kind"], zip(*(a.tolist() for a in self._edge_columns()))),
            "folds.csv": Table(["curve", px, py, "theta"], (
                (i, float(a), float(b), float(t))
                for i, c in enumerate(self.folds.curves) for a, b, t in zip(c.x, c.y, c.theta))),
            "cusps.csv": Table(["type", px, py, "theta"], [(c.type, c.x, c.y, c.theta) for c in self.folds.cusps]),
            "dal_one.csv": Table(["curve", px, py], (
                (i, float(a), float(b)) for i, c in enumerate(self.dal_one) for a, b in zip(c.x, c.y))),
        }


def stability_map(d: Design, x: Axis, y: Axis, envelope: Envelope, *, n: int = DEFAULT_GRID,
                  omega: float | None = None) -> StabilityMap:
    """The map of design ``d`` over axes x, y (module doc); inputs checked by :func:`swash.api.stability_map`.

    ``omega`` is the shaft speed of the fold curves when neither axis is ω; ``n`` the grid
    points per axis.
    """
    folds = fold_curves(d, x, y, omega)  # first: it refuses axes it cannot trace before the grid is computed
    return StabilityMap(
        design=d,
        x=x,
        y=y,
        envelope=envelope,
        grid=verdict_grid(d, x, y, envelope, n),
        folds=folds,
        dal_one=dal_one_curves(d, x, y),
    )
