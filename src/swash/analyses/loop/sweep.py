"""The control characteristic: the loop's steady states along one input, by continuation
(docs/model.md#the-control-characteristic).

At each speed the steady states of :class:`~swash.model.loop.LoopSystem` are followed through the
swept input (the valve command, the speed, the suction pressure or the evaporator's inflow) by
pseudo-arclength continuation (:func:`swash.numerics.steady.trace_steady`), seeded at whichever end
of the range has a steady state (:func:`.steady.steady_states` at each end; each steady state found
there that no branch has reached is a seed of its own). On the way the folds (the branch turns back:
two strokes for one command, the loop's hysteresis) and Hopf points (a complex pair crosses the
imaginary axis: the loop starts to hunt) are located on the curve itself, and the corners where the
valve shuts or opens fully, or the stroke crosses the no-flow angle, are points of the branch.

With dry friction ([friction]) the plate rests wherever its net moment stays within ±M_s, so a command
holds a band of strokes (docs/model.md#dry-friction). Its edges are the steady states of the loop whose
plate carries a moment M + σ M_s, i.e. f = σ M_s: the plate slides down (destrokes) along σ = +1 and up
(upstrokes) along σ = −1. A slow sweep of the command therefore traces one edge going up and the other
coming down, whichever its stroke does: the loop's hysteresis band (:func:`band_edges`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace

import numpy as np

from ...model.loop import LoopSystem
from ...numerics.branches import Branch, SpecialPoint
from ...numerics.steady import trace_steady
from ...numerics.steady_curve import hopf_pair
from ..records import BandEdge
from .steady import shown, state_box, state_scale, steady_states

SWEEP_POINTS = 200
"""A point at least every 1/(SWEEP_POINTS − 1) of the input's range along a branch ..."""
DS_MAX = 0.05
"""... and at most this far apart in the scaled arclength where the branch is steep in the input (the
turning of its tangent, 0.1 rad a step, bounds the steps where it bends)."""
SWEEP_TOL = 1e-9
"""The corrector's last step in the units of :func:`.steady.state_scale` and the input's range: Newton converges
quadratically, so a point is far closer than that (special points are located at 1e-13)."""
SAME_END = 1e-6
"""A steady state at an end of the range lies on a traced branch when their θ differ by less [rad]."""


@dataclass(frozen=True)
class SpeedSweep:
    """The characteristic at one speed: its branches, special points, the friction band's edges (none without
    [friction]) and what could not be done."""

    omega: float
    branches: list[Branch]
    specials: list[SpecialPoint]
    notes: list[str] = field(default_factory=list)
    edges: list[BandEdge] = field(default_factory=list)


@dataclass(frozen=True)
class LoopSweep:
    """The characteristic along ``param`` over ``span`` at each of the speeds."""

    param: str
    span: tuple[float, float]
    speeds: list[SpeedSweep]

    @property
    def folds(self) -> list[SpecialPoint]:
        return [s for sp in self.speeds for s in sp.specials if s.type == "fold"]

    @property
    def hopf(self) -> list[SpecialPoint]:
        return [s for sp in self.speeds for s in sp.specials if s.type == "hopf"]

    @property
    def found(self) -> bool:
        return any(sp.branches for sp in self.speeds)

    @property
    def stable(self) -> bool:
        """Every steady state on every branch stable."""
        return self.found and all(bool(np.all(b.stable)) for sp in self.speeds for b in sp.branches)


def _branch(system: LoopSystem, name: str, got: Branch) -> Branch:
    """The traced branch with the system's outputs at each point."""
    if name == "suction":  # the outputs depend on a given Ps: point by point
        outputs = np.array([system.with_inputs(suction=p).output(0.0, y[None, :], None)[0]
                            for p, y in zip(got.param, got.y)])
    else:  # on the states alone
        outputs = system.output(0.0, got.y, None)
    return replace(got, special_points=[], unlocated=[], outputs=outputs)


def _covered(branches: list[Branch], p: float, theta: float) -> bool:
    """Whether a traced branch passes through (p, θ): one of its points at that input value."""
    for b in branches:
        at = np.flatnonzero(np.abs(b.param - p) <= 1e-12 * max(1.0, abs(p)))
        if np.any(np.abs(b.y[at, 0] - theta) < SAME_END):
            return True
    return False


def trace_speed(system: LoopSystem, name: str, span: tuple[float, float], window: tuple[float, float]) -> SpeedSweep:
    """The branches of steady states along input ``name`` over ``span`` at the system's speed (module doc)."""
    lo, hi = span
    seeds = {end: steady_states(system.with_inputs(**{name: end}), window) for end in (lo, hi)}
    notes = [f"no steady state at {shown(name, end)} ({message})" for end, (found, message) in seeds.items()
             if not found]
    box, scale = state_box(system), state_scale(system)
    branches: list[Branch] = []
    specials: list[SpecialPoint] = []
    for start, stop in ((lo, hi), (hi, lo)):
        for seed in seeds[start][0]:
            if _covered(branches, start, seed.theta):
                continue
            with np.errstate(all="ignore"):
                got = trace_steady(system, name, seed.y, (start, stop), scale=scale, box=box, tol=SWEEP_TOL,
                                   ds_max=DS_MAX, du_max=1.0 / (SWEEP_POINTS - 1))
            if not len(got.param):
                notes.append(f"no branch from {shown(name, start)}: {got.message}")
                continue
            if got.status != 0:
                notes.append(_early(system, name, start, got))
            notes.extend(u.words(lambda v: shown(name, v)) for u in got.unlocated)
            branches.append(_branch(system, name, got))
            specials.extend(_special(system, name, s) for s in got.special_points)
    specials.sort(key=lambda s: s.param)
    at = shown("omega", system.omega)
    return SpeedSweep(system.omega, branches, _unique(specials), [f"at {at}: {n}" for n in notes])


def _early(system: LoopSystem, name: str, start: float, got: Branch) -> str:
    """Why a branch ends before the far end of the range, in people's units."""
    theta, p = math.degrees(float(got.y[-1, 0])), shown(name, float(got.param[-1]))
    where = f"from {shown(name, start)} ends at {p}, θ = {theta:.4g}°"
    if got.status == 1:
        top = math.degrees(system.top())
        why = (f"where the crankcase volume vanishes (the model's top, {top:.4g}°)" if theta > 0.5 * top
               else "at the edge of the model's states")
        return f"the branch {where}: it leaves the model's range {why}"
    return f"the branch {where}: the continuation stalled there"


def _special(system: LoopSystem, name: str, s: SpecialPoint) -> SpecialPoint:
    """The special point with the values the characteristic names there: the speed ``omega``, the
    ``displacement``, and a Hopf pair's ``frequency`` |Im λ| [rad/s] (None at a fold)."""
    at = system.with_inputs(**{name: s.param})
    out = at.output(0.0, s.y[None, :], None)[0]
    frequency = float(np.max(np.abs(hopf_pair(s.spectrum).imag))) if s.type == "hopf" else None
    return replace(s, values={"omega": at.omega, "displacement": float(out[3]), "frequency": frequency})


def _unique(specials: list[SpecialPoint]) -> list[SpecialPoint]:
    """One of each special point two branches both located (traced from either end)."""
    out: list[SpecialPoint] = []
    for s in specials:
        if not any(o.type == s.type and abs(o.param - s.param) <= 1e-9 * max(1.0, abs(s.param))
                   and abs(o.y[0] - s.y[0]) < SAME_END for o in out):
            out.append(s)
    return out


def edge_system(system: LoopSystem, sign: int) -> LoopSystem:
    """The loop whose plate carries M + σ M_s: its steady states are the friction band's edge σ (module doc)."""
    d = system.design
    edge = LoopSystem(d.with_values(moment=d.moment + sign * d.friction_static), system.omega)
    return edge.with_inputs(**system.values)


def band_edges(system: LoopSystem, name: str, span: tuple[float, float],
               window: tuple[float, float]) -> tuple[list[BandEdge], list[str]]:
    """The two edges of the friction band along ``name`` at the system's speed, and what could not be traced."""
    edges: list[BandEdge] = []
    notes: list[str] = []
    for sign in (1, -1):
        got = trace_speed(edge_system(system, sign), name, span, window)
        edges.append(BandEdge(sign, system.omega, got.branches))
        notes.extend(f"{'destroke' if sign > 0 else 'upstroke'} edge of the friction band {n}" for n in got.notes)
    return edges, notes


def _speed(system: LoopSystem, name: str, span: tuple[float, float], window: tuple[float, float]) -> SpeedSweep:
    """The characteristic at one speed, with the friction band's edges when the plate has [friction]."""
    smooth = trace_speed(system, name, span, window)
    if not system.design.friction_static:
        return smooth
    edges, notes = band_edges(system, name, span, window)
    return SpeedSweep(smooth.omega, smooth.branches, smooth.specials, smooth.notes + notes, edges)


def characteristic(system: LoopSystem, name: str, span: tuple[float, float], speeds: list[float],
                   window: tuple[float, float]) -> LoopSweep:
    """The characteristic along ``name`` at each of ``speeds`` (an ``omega`` sweep has one curve)."""
    if name == "omega":
        return LoopSweep(name, span, [_speed(system.with_inputs(omega=span[0]), name, span, window)])
    return LoopSweep(name, span, [_speed(system.with_inputs(omega=w), name, span, window) for w in speeds])
