"""The result of `swash periodic` (:mod:`swash.analyses.periodic`): one orbit, or the orbits of a sweep with its
special points; its JSON document and tables."""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from ...model import Design
from ...numerics.branches import SpecialPoint
from ..results import Source, Table
from .figures import OrbitCurve, OrbitPoint


def special_point_dict(s: SpecialPoint) -> dict:
    """A special point of the sweep in the JSON document: the orbit's start (θ0, θ'0), its multipliers,
    and the quantities the sweep names there (ω, Pc, the averaged equilibrium, its natural frequency,
    n ω over it)."""
    v = s.values
    return {"type": s.type, "param": s.param, "omega": v["omega"], "crankcase": v["crankcase"],
            "theta0": float(s.y[0]), "theta_dot0": float(s.y[1]),
            "multipliers": [[float(m.real), float(m.imag)] for m in s.spectrum],
            "averaged_equilibrium": v["averaged_equilibrium"], "natural_frequency": v["natural_frequency"],
            "frequency_ratio": v["frequency_ratio"]}


@dataclass(frozen=True)
class Sweep:
    """Orbits along ``param`` from ``start`` to ``stop``; ``complete`` when the end was reached. Each special
    point carries the orbit's start (θ0, θ'0) as its state, its multipliers, and ``values`` omega,
    crankcase, averaged_equilibrium, natural_frequency and frequency_ratio (n ω over the natural
    frequency; None where there is no averaged equilibrium); ``unlocated`` says which crossings were
    seen but not located, and why."""

    param: str
    start: float
    stop: float
    points: tuple[OrbitPoint, ...]
    special_points: tuple[SpecialPoint, ...]
    status: int
    message: str
    unlocated: tuple[str, ...] = ()

    @property
    def complete(self) -> bool:
        return self.status == 0

    def as_dict(self) -> dict:
        return {"param": self.param, "start": self.start, "stop": self.stop, "complete": self.complete,
                "message": self.message, "unlocated": list(self.unlocated)}


@dataclass(frozen=True)
class PeriodicResult:
    """The periodic orbit of one design (SI), or with a sweep the orbits along it.

    ``orbit`` is the orbit at (omega, crankcase), or with a sweep the least stable orbit of
    the sweep (the largest |μ|); None when none was found (``status``, ``message`` say why).
    ``stable`` is the verdict: that orbit stable and, with a sweep, every orbit stable and the
    end of the range reached.
    """

    design: Design
    omega: float
    omega_source: str
    crankcase: float
    crankcase_source: str
    status: str
    message: str
    orbit: OrbitPoint | None
    curve: OrbitCurve | None = None
    sweep: Sweep | None = None
    source: Source = field(default_factory=Source)
    sweep_source: str | None = None
    start: float | None = None
    """The averaged equilibrium the shooting started from (reported when no orbit was found)."""
    notes: tuple[str, ...] = ()
    """Notes on the inputs (a speed outside [operating], a Pc outside [Ps, Pd]): computed all the same."""

    @property
    def stable(self) -> bool:
        if self.orbit is None or not self.orbit.stable:
            return False
        return self.sweep is None or (self.sweep.complete and all(p.stable for p in self.sweep.points))

    @property
    def found(self) -> bool:
        return self.orbit is not None

    def as_dict(self) -> dict:
        o = self.orbit
        d = self.design
        doc = self.source.as_dict() | {
            "omega": o.omega if o else self.omega, "omega_source": self.omega_source,
            "crankcase": o.crankcase if o else self.crankcase, "crankcase_source": self.crankcase_source,
            "suction": d.suction, "discharge": d.discharge,
            "period": o.period if o else 2.0 * math.pi / (d.n * self.omega),
            "found": self.found, "status": self.status, "message": self.message,
        }
        keys = ("theta0", "theta_dot0", "theta_mean", "theta_min", "theta_max", "theta_min_phi", "theta_max_phi",
                "ripple", "multipliers", "max_abs_multiplier", "multiplier_accuracy", "trace_integral",
                "averaged_equilibrium", "averaging_error", "natural_frequency", "mean_torque", "torque_min", "torque_max",
                "torque_peak_to_peak", "indicated_power", "torque_harmonics", "theta_harmonics", "newton_iterations")
        point = o.as_dict() if o else {"averaged_equilibrium": self.start}
        doc |= {key: point.get(key) for key in keys}
        doc["stable"] = self.stable
        doc["notes"] = list(self.notes)
        if self.sweep is not None:
            doc["sweep"] = self.sweep.as_dict() | {"source": self.sweep_source}
            doc["points"] = [p.as_dict() for p in self.sweep.points]
            doc["special_points"] = [special_point_dict(s) for s in self.sweep.special_points]
        return doc

    def tables(self) -> dict[str, Table]:
        """periodic.csv: one row per orbit (the sweep's points, or the one orbit); orbit.csv without a
        sweep: one period sampled (t, phi, theta, theta_dot, moment, torque)."""
        columns = ["omega", "crankcase", "theta_mean", "theta_min", "theta_max", "ripple", "averaged_equilibrium",
                   "max_abs_multiplier", "stable", "mean_torque", "torque_peak_to_peak"]
        points = self.sweep.points if self.sweep is not None else ([self.orbit] if self.orbit else [])
        rows = [[p.omega, p.crankcase, p.theta_mean, p.theta_min, p.theta_max, p.ripple,
                 "" if p.averaged_equilibrium is None else p.averaged_equilibrium, p.max_abs_multiplier,
                 int(p.stable), p.mean_torque, p.torque_peak_to_peak] for p in points]
        out = {"periodic.csv": Table(columns, rows)}
        if self.sweep is None:
            c = self.curve
            rows = [] if c is None else [list(r) for r in zip(c.t.tolist(), c.phi.tolist(), c.theta.tolist(),
                                                              c.theta_dot.tolist(), c.moment.tolist(),
                                                              c.torque.tolist())]
            out["orbit.csv"] = Table(["t", "phi", "theta", "theta_dot", "moment", "torque"], rows)
        return out
