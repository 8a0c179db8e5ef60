"""The defaults of `swash periodic`: the periodic orbit of the plate under the cylinders' pulses.

The shaft speed is the ``omega`` given, else the spec's ``[operating] omega_max``, else
1,500 rpm; the crankcase pressure the ``crankcase`` given, else the spec's ``[gas] crankcase``
(there is no default: Pc sets where the plate sits). ``sweep`` follows the orbit along
``omega`` or ``crankcase``: ``"omega:600rpm:6000rpm"``, or the name alone for the spec's
[operating] speeds (omega), or the crankcase pressures that hold the envelope's angles
θ_min to θ_max at the speed (crankcase: the control curve of `swash control`). Each result says which values were used.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

from dataclasses import replace

from ..errors import InputError
from ..io.options import did_you_mean
from ..model import Design
from ..model.units import BAR, RPM
from .inputs import (
    about, envelope, gas_design, listed, operating_of, operating_speed, pressure, source_of, span, speed, stops_of,
    value,
)
from .notes import noted, pressures_outside, speeds_outside

if TYPE_CHECKING:
    from ..analyses.periodic import PeriodicResult

__all__ = ["periodic"]
# The analyses are imported when an orbit is computed: the other commands do not load them.

NEEDS_GAS = ("`swash periodic` needs a [gas] table (suction and discharge pressures, kappa, clearance) and a piston "
             "`bore` in [followers]: the orbit is driven by the gas pulses of the cylinders; this spec has no [gas] "
             "table")
WITH_FRICTION = ("`swash periodic` does not take dry friction yet ([friction] static > 0): a periodic orbit reverses "
                 "θ' twice a period, where the friction moment jumps or the plate sticks, and the Floquet multipliers "
                 "of such an orbit need the non-smooth theory (saltation); `swash simulate` integrates the stick-slip")
SWEEP_FORM = "--sweep must be PARAM or PARAM:LO:HI with PARAM omega or crankcase (e.g. omega:600rpm:6000rpm)"
DIMENSIONS = {"omega": "angular_speed", "crankcase": "pressure"}


def _positive_speed(w: float, where: str) -> float:
    """A speed of a periodic orbit: positive, and within the registry's speeds."""
    if not w > 0.0:
        raise InputError(f"{where} must be positive for a periodic orbit (its period is 2π/(n ω)); "
                         f"got {w / RPM:.6g} rpm")
    return speed(w, where)


def _sweep_option(text) -> tuple[str, tuple[float, float] | None] | None:
    """(param, (lo, hi) in SI or None for the spec's default range) of --sweep, or None."""
    if text is None:
        return None
    if isinstance(text, str):
        name, _, rest = text.strip().partition(":")
        name, rest = name.strip(), rest.strip() or None
    elif isinstance(text, (list, tuple)) and len(text) in (1, 3):
        name, rest = text[0], (None if len(text) == 1 else (text[1], text[2]))
    else:
        raise InputError(f"{SWEEP_FORM}; got {text!r}")
    if not isinstance(name, str) or name not in DIMENSIONS:
        raise InputError(f"{SWEEP_FORM}; got {text!r}{did_you_mean(name, DIMENSIONS)}")
    return name, None if rest is None else _checked(name, span(rest, "--sweep", DIMENSIONS[name]), "--sweep")


def _checked(name: str, ends: tuple[float, float], where: str) -> tuple[float, float]:
    lo, hi = ends
    shown = (lambda v: f"{v / RPM:.6g} rpm") if name == "omega" else (lambda v: f"{v / BAR:.6g} bar")
    if not (math.isfinite(lo) and math.isfinite(hi) and lo != hi):
        raise InputError(f"{where}: the sweep of {name} needs two different ends; got {shown(lo)} and {shown(hi)}")
    check = _positive_speed if name == "omega" else pressure
    for end, v in (("LO", lo), ("HI", hi)):
        check(v, f"{where} ({end})")
    return float(lo), float(hi)


def _sweep_range(name: str, spec, d: Design, omega: float) -> tuple[tuple[float, float], str]:
    """The default range of a sweep given by its name alone, and where it came from."""
    if name == "omega":
        operating = operating_of(spec)
        lo = operating.omega_min if operating is not None else None
        hi = operating.omega_max if operating is not None else None
        if lo is None or hi is None:
            raise InputError("--sweep omega without a range needs [operating] omega_min and omega_max in the spec; "
                             "give the range, e.g. --sweep omega:600rpm:6000rpm")
        where = "[operating] omega_min/omega_max"
        return _checked(name, (lo, hi), where), where
    # the crankcase pressures that hold the envelope's angles at this speed (the control curve)
    from ..analyses.control import control_curve

    env = envelope(spec)
    held = control_curve(d, env, [omega]).spans[0]
    where = (f"the control curve at {omega / RPM:.6g} rpm, θ {math.degrees(env.theta_min):.4g}°-"
             f"{math.degrees(env.theta_max):.4g}°")
    lo, hi = held.at_theta_min, held.at_theta_max
    if not (math.isfinite(lo) and math.isfinite(hi)):
        raise InputError(f"--sweep crankcase: {where} does not exist (no Pc holds an end of the window); give the "
                         "range, e.g. --sweep crankcase:5bar:8bar")
    return _checked(name, (lo, hi), where), where


def periodic(specs, omega=None, crankcase=None, sweep=None) -> list[PeriodicResult]:
    """The periodic orbit of each spec (a spec or Design, or a list of them) at constant speed.

    ``omega`` [rad/s] and ``crankcase`` [Pa] in SI or as strings with units ("3000rpm", "6.5bar");
    ``sweep`` "omega:LO:HI", "crankcase:LO:HI", the name alone, or (name, lo, hi). Every input
    is checked before any orbit is computed; returns one result per spec.
    """
    from ..analyses.periodic import periodic_at, periodic_sweep

    items = listed(specs)
    w = value(omega, "--omega", "angular_speed")
    if w is not None:
        _positive_speed(w, "--omega")
    pc = pressure(crankcase, "--crankcase")
    swept = _sweep_option(sweep)
    name = swept[0] if swept else None
    if name == "omega" and w is not None:
        raise InputError("--omega is the fixed speed of a crankcase sweep; give the speed range in --sweep")
    if name == "crankcase" and pc is not None:
        raise InputError("--crankcase is the fixed pressure of an omega sweep; give the pressure range in --sweep")
    jobs = []
    for item in items:
        with about(item):
            d = gas_design(item, NEEDS_GAS)
            if d.has_friction:
                raise InputError(WITH_FRICTION)
            w_used, w_source = operating_speed(item, w)
            if pc is not None:
                pc_used, pc_source = pc, "option"
            elif d.crankcase is not None:
                pc_used, pc_source = d.crankcase, "spec"
            elif name == "crankcase":
                pc_used, pc_source = None, "sweep"
            else:
                raise InputError("the crankcase pressure is needed: give --crankcase (e.g. 6.5bar) or `crankcase` in "
                                 "the spec's [gas] table (it sets where the plate sits)")
            ends = where = None
            if name is not None:
                ends, where = (swept[1], "--sweep") if swept[1] is not None else _sweep_range(name, item, d, w_used)
            if name == "omega":
                w_used, w_source = ends[0], "sweep"
            elif name == "crankcase":
                pc_used, pc_source = ends[0], "sweep"
        jobs.append((item, d, w_used, w_source, pc_used, pc_source, None if name is None else (name, ends, where)))
    out = []
    for item, d, w_used, w_source, pc_used, pc_source, swept in jobs:
        info = {"omega_source": w_source, "crankcase_source": pc_source, "source": source_of(item),
                "stops": stops_of(item)}
        if swept is None:
            result = periodic_at(d, w_used, pc_used, **info)
        else:
            result = periodic_sweep(d, swept[0], swept[1], w_used, pc_used, **info)
            result = replace(result, sweep_source=swept[2])
        out.append(noted(result, *_notes(item, d, result)))
    return out


def _notes(item, d: Design, r) -> tuple[str | None, str | None]:
    """A speed outside the spec's [operating] speeds, a Pc outside [Ps, Pd] (the ends of a sweep)."""
    sw = r.sweep
    speeds = (sw.start, sw.stop) if sw is not None and sw.param == "omega" else (r.omega,)
    pressures = (sw.start, sw.stop) if sw is not None and sw.param == "crankcase" else (r.crankcase,)
    return speeds_outside(operating_of(item), speeds), pressures_outside(d, pressures)
