"""The verdict of a control curve over the envelope: controllable, or where it first fails (package doc)."""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace

import numpy as np

from ...model import Design
from ...model.parameters import PARAMETERS
from ...model.units import BAR, RPM
from ...numerics.roots import bracketed_roots
from ..envelope import Envelope
from ..results import Source, Table
from .curve import Curve, Fold, Plant, SearchGrid, Span, at_speeds, curves_at, search_grid, sign_changes



@dataclass(frozen=True)
class Failure:
    """Where the curve first fails: speed, θ and Pc there (SI), and why."""

    reason: str
    speed: float
    theta: float
    crankcase: float


def failure_words(reason: str, speed: float, theta: float, crankcase: float, suction: float, discharge: float) -> str:
    """Why a curve fails (one of :data:`swash.analyses.reasons.CONTROL`) at (ω, θ, Pc), in words and people's units."""
    at = f"{speed / RPM:.6g} rpm (θ = {math.degrees(theta):.4g}°, Pc = {crankcase / BAR:.6g} bar)"
    if reason == "fold":
        return f"fold at {at}: dPc/dθ reaches 0, the stroke jumps"
    side = "above Pd" if crankcase >= discharge else "below Ps"
    which = "an edge of the friction band Pc ± ΔPc is" if reason == "band_unreachable" else "the needed Pc is"
    return f"unreachable at {at}: {which} {side} ({suction / BAR:.4g}-{discharge / BAR:.4g} bar)"


@dataclass(frozen=True)
class ControlResult:
    """The control curve of one design over its envelope, at the listed speeds (SI units).

    ``failure`` is the first failure from omega_min up to omega_max (None: controllable);
    ``critical`` the first at any speed from omega_min (None: none up to 1e6 rad/s), whose
    speed less omega_max is the ``margin``.
    """

    envelope: Envelope
    design: Design
    no_flow_angle: float
    failure: Failure | None
    critical: Failure | None
    curves: tuple[Curve, ...]
    folds: tuple[Fold, ...]
    spans: tuple[Span, ...]
    boundary: Curve | None = None
    """The curve at the first failing speed (for the figure), None when controllable."""
    source: Source = field(default_factory=Source)
    notes: tuple[str, ...] = ()
    """Notes on the inputs (curves asked for outside the envelope): computed all the same."""

    @property
    def controllable(self) -> bool:
        return self.failure is None

    @property
    def margin(self) -> float | None:
        return None if self.critical is None else self.critical.speed - self.envelope.omega_max

    def as_dict(self) -> dict:
        f, c = self.failure, self.critical
        return self.source.as_dict() | {
            "envelope": self.envelope.as_dict(),
            "suction": self.design.suction,
            "discharge": self.design.discharge,
            "no_flow_angle": self.no_flow_angle,
            "controllable": self.controllable,
            "reason": None if f is None else f.reason,
            "fail_speed": None if f is None else f.speed,
            "fail_theta": None if f is None else f.theta,
            "fail_crankcase": None if f is None else f.crankcase,
            "critical_reason": None if c is None else c.reason,
            "critical_speed": None if c is None else c.speed,
            "critical_theta": None if c is None else c.theta,
            "critical_crankcase": None if c is None else c.crankcase,
            "margin": self.margin,
            "curves": [{
                "omega": k.omega, "in_envelope": k.in_envelope, "theta": k.theta.tolist(),
                "crankcase": k.crankcase.tolist(), "stable": k.stable.tolist(),
                "displacement": k.displacement.tolist(), "torque": k.torque.tolist(), "power": k.power.tolist(),
                "gain": [g if math.isfinite(g) else None for g in k.gain.tolist()],
                "band_half_width": None if k.band_half_width is None else k.band_half_width.tolist(),
            } for k in self.curves],
            "folds": [{"omega": f.omega, "theta": f.theta, "crankcase": f.crankcase, "kind": f.kind}
                      for f in self.folds],
            "band_width": None if not self.design.has_friction else [_band_width(k) for k in self.curves],
            "span": [{"omega": s.omega, "crankcase_at_theta_min": s.at_theta_min,
                      "crankcase_at_theta_max": s.at_theta_max, "crankcase_min": s.lowest,
                      "crankcase_max": s.highest,
                      "min_abs_gain": s.min_abs_gain if math.isfinite(s.min_abs_gain) else None,
                      "theta_at_min_abs_gain": s.theta_at_min_abs_gain} for s in self.spans],
            "notes": list(self.notes),
        }

    def tables(self) -> dict[str, Table]:
        """control.csv: omega, theta, crankcase, stable (1 or 0), displacement, torque, power, gain
        ("" at a fold)."""
        rows = [[k.omega, t, p, int(s), v, q, w, g if math.isfinite(g) else ""]
                for k in self.curves
                for t, p, s, v, q, w, g in zip(k.theta.tolist(), k.crankcase.tolist(), k.stable.tolist(),
                                               k.displacement.tolist(), k.torque.tolist(), k.power.tolist(),
                                               k.gain.tolist())]
        return {"control.csv": Table(["omega", "theta", "crankcase", "stable", "displacement", "torque", "power",
                                      "gain"], rows)}


def _band_width(k: Curve) -> dict:
    """The friction band's width 2 ΔPc at the window's ends, of a curve of a design with dry friction."""
    if k.band_half_width is None:
        raise ValueError("the curve has no friction band (the design has no dry friction)")
    return {"omega": k.omega, "at_theta_min": 2.0 * float(k.band_half_width[0]),
            "at_theta_max": 2.0 * float(k.band_half_width[-1])}


# -- the verdict ----------------------------------------------------------------------------

def _start_failure(plant: Plant, g: SearchGrid, omega: float, folds: bool = True) -> Failure | None:
    """The failure at the lowest speed itself, if the curve is not good there (unreachable first; a band
    edge, ``folds`` False, fails only by being unreachable)."""
    s = at_speeds(plant, g, np.array([omega]))
    Ps, Pd = plant.design.suction, plant.design.discharge
    (low, t_low), (high, t_high) = s.pc_range[0]
    if high > Pd or low < Ps:
        theta, pc = (t_high, high) if high - Pd >= Ps - low else (t_low, low)
        return Failure("unreachable", omega, theta, pc)
    if not folds:
        return None
    slope, t_slope = s.slope_max[0]
    if slope >= 0.0:
        found = s.folds[0]
        if found:
            return Failure("fold", omega, found[0].theta, found[0].crankcase)
        c, e = plant.jets(t_slope, 0)
        return Failure("fold", omega, t_slope, float(c[0] + omega**2 * e[0]))
    return None


def _first_failure(plant: Plant, g: SearchGrid, omega_lo: float, kinds=("fold", "above", "below")) -> Failure | None:
    """The first speed above a good omega_lo at which the curve fails: min over θ of w_f, w_d, w_s (of
    the ``kinds`` asked for: a band edge fails only by leaving [Ps, Pd])."""
    Ps, Pd = plant.design.suction, plant.design.discharge
    c, e = g.c, g.e
    candidates = []  # (w, reason, θ)

    def closed_form(c0, c1, e0, e1):
        with np.errstate(divide="ignore", invalid="ignore"):
            wf = np.where(e1 > 0.0, -c1 / np.where(e1 > 0.0, e1, 1.0), np.inf)
            wd = np.where(e0 > 0.0, (Pd - c0) / np.where(e0 > 0.0, e0, 1.0), np.inf)
            ws = np.where(e0 < 0.0, (Ps - c0) / np.where(e0 < 0.0, e0, 1.0), np.inf)
        return {"fold": wf, "above": wd, "below": ws}

    def add(values: dict, thetas):
        for key, wv in values.items():
            if key not in kinds:
                continue
            for wi, ti in zip(np.atleast_1d(wv).tolist(), np.atleast_1d(thetas).tolist()):
                if math.isfinite(wi):
                    candidates.append((wi, "fold" if key == "fold" else "unreachable", ti))

    add(closed_form(c[0], c[1], e[0], e[1]), g.x)  # the grid (a safety net; the refined points beat it)
    for end in g.ends:
        add(closed_form(end.c[0], end.c[1], end.e[0], end.e[1]), end.theta)
    # interior stationary points of each closed form: h = 0, refined with h' (module doc)
    hs = {
        "fold": (c[2] * e[1] - c[1] * e[2], e[1] > 0.0),
        "above": (c[1] * e[0] + (Pd - c[0]) * e[1], e[0] > 0.0),
        "below": (c[1] * e[0] + (Ps - c[0]) * e[1], e[0] < 0.0),
    }
    for key, (h, valid) in hs.items():
        if key not in kinds:
            continue
        cell = g.cell & valid[:-1] & valid[1:]
        _, lo, hi, _, zc = sign_changes(g.x, h[None, :], cell)
        bound = Pd if key == "above" else Ps

        def fn(t, key=key, bound=bound):
            cj, ej = plant.jets(t, 3)
            if key == "fold":
                return cj[2] * ej[1] - cj[1] * ej[2], cj[3] * ej[1] - cj[1] * ej[3]
            return cj[1] * ej[0] + (bound - cj[0]) * ej[1], cj[2] * ej[0] + (bound - cj[0]) * ej[2]

        t = np.concatenate([bracketed_roots(fn, lo, hi, with_slope=True) if len(lo) else np.empty(0), g.x[zc]])
        if len(t):
            cj, ej = plant.jets(t, 1)
            add({key: closed_form(cj[0], cj[1], ej[0], ej[1])[key]}, t)
    if not candidates:
        return None
    w, reason, theta = min(candidates, key=lambda v: (v[0], v[1] != "unreachable"))
    w = max(w, omega_lo**2)
    if not w <= PARAMETERS["omega"].hi ** 2:
        return None
    cj, ej = plant.jets(theta, 0)  # Pc is continuous: either side of θ_nf
    return Failure(reason, math.sqrt(w), theta, float(cj[0] + w * ej[0]))



# -- the analysis ---------------------------------------------------------------------------

def control_curve(d: Design, env: Envelope, speeds) -> ControlResult:
    """The control curve of a design with a gas cycle over the envelope, at the listed speeds (rad/s).

    Inputs are checked by :func:`swash.api.control.control` (θ window inside [0, 89.9°], speeds
    in the model's domain); the crankcase pressure of the design is not used.
    """
    plant = Plant.of(d)
    lo, hi = env.theta_min, env.theta_max
    g = search_grid(plant, lo, hi)
    failure = _start_failure(plant, g, env.omega_min)
    critical = failure if failure is not None else _first_failure(plant, g, env.omega_min)
    if d.has_friction:  # the band's edges must be reachable too (docs/model.md#dry-friction)
        for sign in (-1, 1):
            edge = plant.band_edge(sign)
            ge = search_grid(edge, lo, hi)
            found = _start_failure(edge, ge, env.omega_min, folds=False)
            found = found or _first_failure(edge, ge, env.omega_min, kinds=("above", "below"))
            if found is not None and (critical is None or found.speed < critical.speed):
                critical = replace(found, reason="band_unreachable")
    # the first failure at any speed from omega_min is a failure of the envelope when it is inside it
    failure = critical if critical is not None and critical.speed <= env.omega_max else None
    omegas = np.asarray(sorted(set(float(w) for w in speeds)), dtype=float)
    curves, folds, spans = curves_at(plant, g, env, omegas)
    boundary = None if failure is None else curves_at(plant, g, env, np.array([failure.speed]))[0][0]
    return ControlResult(env, d, plant.theta_nf, failure, critical, curves, folds, spans, boundary)
