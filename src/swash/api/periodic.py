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

from ..errors import InputError
from ..io.spec import Spec
from ..model import Design
from ..model.units import BAR, RPM

if TYPE_CHECKING:
    from ..analyses.periodic import PeriodicResult

__all__ = ["periodic"]
# The package's helpers and the analysis are imported inside the functions: `swash.api` binds
# this module's function at its top, before its helpers exist, and other commands do not load it.

NEEDS_GAS = ("`swash periodic` needs a [gas] table (suction and discharge pressures, kappa, clearance) and a piston "
             "`bore` in [followers]: the orbit is driven by the gas pulses of the cylinders; this spec has no [gas] "
             "table")
SWEEP_FORM = "--sweep must be PARAM or PARAM:LO:HI with PARAM omega or crankcase (e.g. omega:600rpm:6000rpm)"
DIMENSIONS = {"omega": "angular_speed", "crankcase": "pressure"}


def _positive_speed(w: float, where: str) -> float:
    """A speed of a periodic orbit: positive, and within the registry's speeds."""
    from . import _speed

    if not w > 0.0:
        raise InputError(f"{where} must be positive for a periodic orbit (its period is 2π/(n ω)); "
                         f"got {w / RPM:.6g} rpm")
    return _speed(w, where)


def _sweep_option(text) -> tuple[str, tuple[float, float] | None] | None:
    """(param, (lo, hi) in SI or None for the spec's default range) of --sweep, or None."""
    if text is None:
        return None
    from . import _span

    if isinstance(text, str):
        name, _, rest = text.strip().partition(":")
        name, rest = name.strip(), rest.strip() or None
    elif isinstance(text, (list, tuple)) and len(text) in (1, 3):
        name, rest = text[0], (None if len(text) == 1 else (text[1], text[2]))
    else:
        raise InputError(f"{SWEEP_FORM}; got {text!r}")
    if not isinstance(name, str) or name not in DIMENSIONS:
        raise InputError(f"{SWEEP_FORM}; got {text!r}")
    span = None if rest is None else _checked(name, _span(rest, "--sweep", DIMENSIONS[name]), "--sweep")
    return name, span


def _checked(name: str, span: tuple[float, float], where: str) -> tuple[float, float]:
    lo, hi = span
    shown = (lambda v: f"{v / RPM:.6g} rpm") if name == "omega" else (lambda v: f"{v / BAR:.6g} bar")
    if not (math.isfinite(lo) and math.isfinite(hi) and lo != hi):
        raise InputError(f"{where}: the sweep of {name} needs two different ends; got {shown(lo)} and {shown(hi)}")
    from . import _pressure

    check = _positive_speed if name == "omega" else _pressure
    for end, v in (("LO", lo), ("HI", hi)):
        check(v, f"{where} ({end})")
    return float(lo), float(hi)


def _sweep_range(name: str, spec, d: Design, omega: float) -> tuple[tuple[float, float], str]:
    """The default range of a sweep given by its name alone, and where it came from."""
    if name == "omega":
        operating = spec.operating if isinstance(spec, Spec) else None
        lo = operating.omega_min if operating is not None else None
        hi = operating.omega_max if operating is not None else None
        if lo is None or hi is None:
            raise InputError("--sweep omega without a range needs [operating] omega_min and omega_max in the spec; "
                             "give the range, e.g. --sweep omega:600rpm:6000rpm")
        where = "[operating] omega_min/omega_max"
        return _checked(name, (lo, hi), where), where
    # the crankcase pressures that hold the envelope's angles at this speed (the control curve)
    from ..analyses.control import control_curve
    from . import envelope

    env = envelope(spec)
    span = control_curve(d, env, [omega]).spans[0]
    where = (f"the control curve at {omega / RPM:.6g} rpm, θ {math.degrees(env.theta_min):.4g}°-"
             f"{math.degrees(env.theta_max):.4g}°")
    lo, hi = span.at_theta_min, span.at_theta_max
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
    from dataclasses import replace

    from ..analyses.periodic import periodic_at, periodic_sweep
    from . import _about, _gas_design, _operating_speed, _pressure, _source, _value

    items = specs if isinstance(specs, (list, tuple)) else [specs]
    w = _value(omega, "--omega", "angular_speed")
    if w is not None:
        _positive_speed(w, "--omega")
    pc = _pressure(crankcase, "--crankcase")
    swept = _sweep_option(sweep)
    name = swept[0] if swept else None
    if name == "omega" and w is not None:
        raise InputError("--omega is the fixed speed of a crankcase sweep; give the speed range in --sweep")
    if name == "crankcase" and pc is not None:
        raise InputError("--crankcase is the fixed pressure of an omega sweep; give the pressure range in --sweep")
    jobs = []
    for item in items:
        with _about(item):
            d = _gas_design(item, NEEDS_GAS)
            w_used, w_source = _operating_speed(item, w)
            if pc is not None:
                pc_used, pc_source = pc, "option"
            elif d.crankcase is not None:
                pc_used, pc_source = d.crankcase, "spec"
            elif name == "crankcase":
                pc_used, pc_source = None, "sweep"
            else:
                raise InputError("the crankcase pressure is needed: give --crankcase (e.g. 6.5bar) or `crankcase` in "
                                 "the spec's [gas] table (it sets where the plate sits)")
            span = where = None
            if name is not None:
                span, where = (swept[1], "--sweep") if swept[1] is not None else _sweep_range(name, item, d, w_used)
            if name == "omega":
                w_used, w_source = span[0], "sweep"
            elif name == "crankcase":
                pc_used, pc_source = span[0], "sweep"
        jobs.append((item, d, w_used, w_source, pc_used, pc_source, None if name is None else (name, span, where)))
    out = []
    for item, d, w_used, w_source, pc_used, pc_source, swept in jobs:
        info = {"omega_source": w_source, "crankcase_source": pc_source, "source": _source(item)}
        if swept is None:
            result = periodic_at(d, w_used, pc_used, **info)
        else:
            result = periodic_sweep(d, swept[0], swept[1], w_used, pc_used, **info)
            result = replace(result, sweep_source=swept[2])
        out.append(result)
    return out
