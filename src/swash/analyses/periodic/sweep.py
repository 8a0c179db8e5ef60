"""The orbit followed along ω or Pc by continuation, with the points where a multiplier leaves the unit circle
(:mod:`swash.analyses.periodic`)."""

from __future__ import annotations

import math
import re
from dataclasses import replace
from functools import lru_cache

from ...model import Design
from ...model.units import BAR, RPM
from ...numerics.branches import Branch, SpecialPoint
from ...numerics.periodic import trace_orbits
from ..shooting_cost import ORBIT_STEPS, PERIODS_PER_POINT, SWEEP_STEPS, shooting_cost
from .figures import OrbitPoint, orbit_point
from .problem import (
    JUMP, Plate, averaged_equilibrium, natural_frequency, no_equilibrium_message, on_stop_message, past_stop_message,
    start_equilibrium,
)
from .result import PeriodicResult, Sweep

PARAMS = ("omega", "crankcase")
"""What --sweep may follow."""
SWEEP_POINTS = 200
"""Orbits along a sweep: the largest continuation step is the range over SWEEP_POINTS − 1 (the
step control may take smaller ones; the special points are located besides)."""
SWEEP_TOL = 1e-10
"""Integration and Newton tolerance along a sweep (one orbit alone: 1e-12): the figures of a
sweep are shown to 6 digits, and its special points are located to 1e-10 of the parameter."""


def periodic_sweep(d: Design, param: str, span: tuple[float, float], omega: float, crankcase: float,
                   near: float | None = None, points: int = SWEEP_POINTS, stops=None, **info) -> PeriodicResult:
    """The orbit followed along ``param`` (omega or crankcase) over ``span``; the other parameter fixed
    at ``omega`` or ``crankcase``. Starts at span[0] from the averaged equilibrium nearest ``near``; the
    sweep ends where an orbit reaches a stop (``stops`` as in :func:`~.orbit.periodic_at`)."""
    from ..stops import resting_stop

    if param not in PARAMS:
        raise ValueError(f"param must be one of {PARAMS}; got {param!r}")
    info = {"omega_source": "option", "crankcase_source": "option"} | info
    p0, p1 = (float(v) for v in span)

    def at(p):
        return (p, crankcase) if param == "omega" else (omega, p)

    w0, pc0 = at(p0)
    dc = d.with_values(crankcase=pc0)
    start, _ = start_equilibrium(dc, w0, near)
    if start is None:
        return PeriodicResult(d, w0, crankcase=pc0, status="no_equilibrium", orbit=None,
                              message=no_equilibrium_message(d, w0, pc0) + " (the start of the sweep)", **info)
    stop = resting_stop(start, stops)
    if stop is not None:
        return PeriodicResult(d, w0, crankcase=pc0, status="on_stop", orbit=None, start=start,
                              message=on_stop_message(w0, pc0, start, stop) + " (the start of the sweep)", **info)
    too_long = _sweep_cost(d, at, (p0, p1), start, points)
    if too_long:
        untraced = Sweep(param, p0, p1, (), (), 2, too_long)
        return PeriodicResult(d, w0, crankcase=pc0, status="not_found", orbit=None, sweep=untraced, message=too_long,
                              start=start, **info)

    @lru_cache(maxsize=1)  # the last one kept: along ω every orbit has the same Pc
    def plate_at(pc: float) -> Plate:
        return Plate.of(d.with_values(crankcase=pc))

    def build(p):
        w, pc = at(p)
        return plate_at(pc).problem(w, pc)

    branch = trace_orbits(build, (p0, p1), (start, 0.0), dp_max=abs(p1 - p0) / (points - 1),
                          rtol=SWEEP_TOL, atol=SWEEP_TOL, tol=SWEEP_TOL)
    pts, struck = _orbit_points(d, param, at, branch, plate_at, start, stops)
    specials = _special_points(d, param, at, branch, pts, p0)
    kept = [] if not pts else [u for u in branch.unlocated if _on_kept(u.param, p0, getattr(pts[-1], param))]
    unlocated = tuple(u.words(lambda v: _sweep_value(v, param)) for u in kept)
    sweep = Sweep(param, p0, p1, tuple(pts), tuple(specials), 3 if struck else branch.status,
                  struck or _sweep_message(branch, param), unlocated)
    if not pts:  # the first shot's own words, after the numerics' "no periodic orbit at p = ...:"
        message = f"no periodic orbit at the start of the sweep: {struck}" if struck else (
            f"no periodic orbit found from the averaged equilibrium θ = {math.degrees(start):.6g}° at the start of "
            f"the sweep ({_sweep_value(p0, param)}): "
            f"{branch.message.partition(': ')[2] if branch.status == -1 else sweep.message}")
        return PeriodicResult(d, w0, crankcase=pc0, status="not_found", orbit=None, sweep=sweep, message=message,
                              start=start, **info)
    return _sweep_result(d, sweep, info)


def _orbit_points(d: Design, param: str, at, branch: Branch, plate_at, start: float,
                  stops) -> tuple[list[OrbitPoint], str | None]:
    """The figures of the branch's orbits, each with the averaged equilibrium followed from ``start``, up to
    the first orbit that reaches a stop; and why the sweep ends there (None: no orbit reaches one)."""
    pts: list[OrbitPoint] = []
    avg: float | None = start
    for p, o in zip(branch.param.tolist(), branch.orbits):
        struck = past_stop_message(o.extrema(0)[1], o.extrema(0)[3], stops)
        if struck:
            where = f"{p * 30 / math.pi:.6g} rpm" if param == "omega" else f"{p / 1e5:.6g} bar"
            return pts, f"at {where}: {struck}"
        w, pc = at(p)
        dp = d.with_values(crankcase=pc)
        avg = averaged_equilibrium(dp, w, avg if avg is not None else float(o.mean[0]))
        if avg is None or abs(avg - o.mean[0]) > JUMP:
            avg = averaged_equilibrium(dp, w, float(o.mean[0]))
        pts.append(orbit_point(o, plate_at(pc), w, pc, avg))
    return pts, None


def _special_points(d: Design, param: str, at, branch: Branch, pts: list[OrbitPoint],
                    p0: float) -> list[SpecialPoint]:
    """The branch's special points on the part of it that was kept (up to the last orbit point), each with the
    averaged equilibrium nearest the orbit point beside it; none when no orbit was kept (the first reaches a stop)."""
    if not pts:
        return []
    specials = []
    for s in branch.special_points:
        w, pc = at(s.param)
        dp = d.with_values(crankcase=pc)
        near_avg = min(pts, key=lambda q: abs(getattr(q, param) - s.param)).averaged_equilibrium
        avg = averaged_equilibrium(dp, w, near_avg if near_avg is not None else float(s.y[0]))
        wn = None if avg is None else natural_frequency(dp, w, avg)
        values = {"omega": w, "crankcase": pc, "averaged_equilibrium": avg, "natural_frequency": wn,
                  "frequency_ratio": d.n * w / wn if wn else None}
        specials.append(replace(s, values=values))
    return [sp for sp in specials if _on_kept(sp.param, p0, getattr(pts[-1], param))]


def _on_kept(p: float, p0: float, last: float) -> bool:
    """Whether p lies on the part of the sweep that was kept: from its start p0 to its last orbit."""
    return (p - p0) * (p - last) <= 0


def _sweep_result(d: Design, sweep: Sweep, info: dict) -> PeriodicResult:
    """The verdict of a sweep with orbits: its least stable orbit (the largest |μ|), stable only if every
    orbit is and the end of the range was reached."""
    pts = sweep.points
    worst = max(pts, key=lambda q: q.max_abs_multiplier)
    unstable = [q for q in pts if q.verdict == "unstable"]
    neutral = [q for q in pts if q.verdict == "neutral"]
    if not sweep.complete:
        status = "not_found"
        message = f"the sweep stopped: {sweep.message}"
    elif unstable or neutral:
        status = "unstable" if unstable else "neutral"
        message = (f"{status} orbits at {len(unstable or neutral)} of {len(pts)} points; max |μ| = "
                   f"{worst.max_abs_multiplier:.6g}")
    else:
        status = "stable"
        message = f"stable at all {len(pts)} points; max |μ| = {worst.max_abs_multiplier:.6g}"
    return PeriodicResult(d, worst.omega, crankcase=worst.crankcase, status=status, message=message, orbit=worst,
                          sweep=sweep, **info)


def _sweep_cost(d: Design, at, span, start: float, points: int) -> str | None:
    """Why the sweep is not traced (its orbits would take too many steps, :mod:`.shooting_cost`), or None."""
    costs = []
    for p in span:
        w, pc = at(p)
        dp = d.with_values(crankcase=pc)
        theta, _ = start_equilibrium(dp, w, start)
        costs.append(shooting_cost(dp, w, start if theta is None else theta))
    worst = max(costs, key=lambda c: c.steps)
    option = "start of --sweep" if at(span[0])[0] != at(span[1])[0] else "--omega"
    if worst.steps > ORBIT_STEPS:
        return worst.message(ORBIT_STEPS, option=option)
    count = points * PERIODS_PER_POINT
    if count * worst.steps > SWEEP_STEPS:
        return worst.message(SWEEP_STEPS, count, f"the sweep's {points} orbits", option)
    return None


def _sweep_value(p: float, param: str) -> str:
    """A swept value as people read it: "600 rpm", "6.5 bar"."""
    return f"{p / RPM:.6g} rpm" if param == "omega" else f"{p / BAR:.6g} bar"


def _sweep_message(branch: Branch, param: str) -> str:
    def shown(p):
        return _sweep_value(p, param)

    if branch.status == 0:
        return f"reached {shown(float(branch.param[-1]))}"
    if branch.status == 1:
        fold = branch.special_points[-1].param
        return (f"fold of periodic orbits at {shown(fold)}: a multiplier reaches +1, the orbit turns back and the "
                "ripple jumps to another response beyond it")
    last = f" after {shown(float(branch.param[-1]))}" if len(branch.param) else ""
    said = re.sub(r"p = ([-+.\deE]+)", lambda m: shown(float(m[1])), branch.message)  # numerics speak SI, "p = 62.83"
    return f"the continuation failed{last}: {said}"
