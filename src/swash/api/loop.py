"""The defaults of `swash loop`: the crankcase loop's steady state, characteristic, step response and
linear model (docs/model.md#the-crankcase-loop).

The shaft speed is ``omega``, else the spec's ``[operating] omega_max``, else 1,500 rpm; the valve
command, the suction pressure (without a ``[suction_line]``) and the evaporator's inflow (with one)
are the spec's; the θ window is the spec's ``[operating]`` theta_min/theta_max (else 0° to 30°).
``sweep`` "P:LO:HI" follows the steady states through P at each of ``speeds`` (default: the speed
given with ``omega``, else five over the spec's speeds); ``step`` "P:U0:U1" runs a step of P from the
steady state at U0. P is the valve command (``current`` of an ECV, ``area`` of an orifice), ``omega``,
``suction`` (without a suction line) or ``inflow`` (with one). Option strings carry their unit
("3000rpm", "0.8A", "0.2mm^2", "60g/s"): a bare number is refused, for a speed in rpm and a current
in mA look alike to it (a bare 0 is 0 in any unit, and allowed; a bare pressure is read in Pa, as in
every option). Each result says which values were used.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

from ..errors import InputError
from ..io.spec import Spec
from ..io.units import bare, to_si
from ..model import Design
from ..model.parameters import PARAMETERS
from ..model.units import BAR
from .inputs import about, design_of, envelope, listed, operating_of, operating_speed, source_of, value
from .notes import noted

if TYPE_CHECKING:
    from ..analyses.loop.result import LoopResult
# The analyses are imported when a loop is computed: the other commands do not load them.

__all__ = ["loop"]

NEEDS_LOOP = ("`swash loop` needs the crankcase loop: a [crankcase] table (volume, temperature, viscosity, piston "
              "gap, seal length, bleed) and a [valve] table beside [gas] and the pistons' bore; this spec has none")
UNITS = {"current": "A", "area": "mm^2", "inflow": "g/s"}
"""The unit the hint names for a bare current, area or mass flow."""
PLATES = ("dynamic", "quasi-static")
DEFAULT_SPEEDS = 5


def _united(x, option: str, name: str) -> float:
    """One value of input ``name``: a number (SI) or a string that carries its unit, in its domain. A speed
    follows the rule of every option (:mod:`swash.io.options`); a current, an area or a mass flow, bare in
    no unit people use, needs its unit too (a bare 0 is 0 in any unit)."""
    from ..analyses.loop.steady import REGISTRY

    if isinstance(x, str) and name in UNITS and bare(x) and to_si(x, "dimensionless") != 0.0:
        text = x.strip()
        raise InputError(f"{option}: {text} has no unit: write {text}{UNITS[name]} (a current, an area or a mass flow "
                         "in an option carries its unit)")
    v = value(x, option, PARAMETERS[REGISTRY[name]].dimension)
    problem = PARAMETERS[REGISTRY[name]].problem(v)
    if problem is not None:
        raise InputError(f"{option}: {name} {problem}")
    return v


def _triple(text, option: str, form: str) -> tuple[str, object, object]:
    """P:A:B of --sweep and --step (a string, or a (name, a, b) tuple)."""
    if isinstance(text, str):
        parts = [p.strip() for p in text.split(":")]
    elif isinstance(text, (list, tuple)):
        parts = list(text)
    else:
        parts = []
    if len(parts) != 3 or not all(isinstance(p, str) or isinstance(p, (int, float)) for p in parts):
        raise InputError(f"{option} must be {form}; got {text!r}")
    return str(parts[0]), parts[1], parts[2]


def _input_names(d: Design) -> tuple[str, ...]:
    return ("current" if d.valve == "ecv" else "area", "omega", "inflow" if d.has_suction_line else "suction")


def _input(d: Design, name: str, option: str) -> str:
    names = _input_names(d)
    if name not in names:
        line = "with a [suction_line]" if d.has_suction_line else "without a [suction_line]"
        raise InputError(f"{option}: {name!r} is no input of this loop ({d.valve} valve, {line}); one of "
                         f"{', '.join(names)}")
    return name


def _checked_pair(d: Design, name: str, a: float, b: float, option: str) -> None:
    """Two different values of a swept or stepped input (a suction pressure below Pd)."""
    if a == b:
        raise InputError(f"{option}: the two values of {name} must differ; both are {a:.6g} (SI)")
    if name == "suction" and max(a, b) >= d.discharge:
        raise InputError(f"{option}: the suction pressure must stay below the discharge pressure "
                         f"{d.discharge / BAR:.6g} bar; got {max(a, b) / BAR:.6g} bar")


def _speeds(value, omega: float | None, item, option: str = "--speeds") -> list[float]:
    """--speeds: a comma list with units, else [--omega], else five over the spec's [operating] speeds."""
    if value is not None:
        texts = value.split(",") if isinstance(value, str) else list(value)
        if not texts or any(isinstance(t, str) and not t.strip() for t in texts):
            raise InputError(f"{option} must be a comma list of speeds, e.g. 1500rpm,3000rpm; got {value!r}")
        return [_united(t.strip() if isinstance(t, str) else t, f"{option} (speed {i})", "omega")
                for i, t in enumerate(texts, start=1)]
    if omega is not None:
        return [omega]
    op = operating_of(item)
    if op is not None and op.omega_min is not None and op.omega_max is not None:
        lo, hi = max(op.omega_min, op.omega_max / 10.0), op.omega_max
        return [lo + (hi - lo) * i / (DEFAULT_SPEEDS - 1) for i in range(DEFAULT_SPEEDS)]
    return [operating_speed(item, None)[0]]


def _notes(item, d: Design) -> list[str]:
    notes = []
    if isinstance(item, Spec) and item.crankcase is not None \
            and "discharge_coefficient" not in item.crankcase.model_fields_set:
        notes.append(f"discharge coefficient Cd = {d.discharge_coefficient:g} of the bleed and the valve (the default)")
    if d.valve == "ecv" and not d.has_suction_line:
        notes.append(f"the ECV senses the given suction pressure Ps = {d.suction / BAR:.6g} bar (the spec has no "
                     "[suction_line]: Ps is held)")
    return notes


def loop(specs, omega=None, sweep=None, speeds=None, step=None, t_end=None, plate=None,
         linearize: bool = False) -> list[LoopResult]:
    """The crankcase loop of each spec (a spec or Design, or a list of them): one result each.

    ``omega`` a speed ("3000rpm"); ``sweep`` "P:LO:HI" or (P, lo, hi); ``speeds`` a comma list or a list;
    ``step`` "P:U0:U1" or (P, u0, u1); ``t_end`` the step's duration [s] ("60s"); ``plate`` "dynamic"
    (default) or "quasi-static" for the step; ``linearize`` adds the state-space model. Every input is
    checked before any analysis runs.
    """
    from ..analyses.loop.result import StepRequest, SweepRequest, loop_analysis

    items = listed(specs)
    w = None if omega is None else _united(omega, "--omega", "omega")
    if sweep is not None and step is not None:
        raise InputError("give --sweep or --step, not both (each writes its own loop.csv and loop.png)")
    if plate is not None and plate not in PLATES:
        raise InputError(f"--plate must be one of {', '.join(PLATES)}; got {plate!r}")
    if plate is not None and step is None:
        raise InputError("--plate applies to a --step (the steady states and the characteristic hold the plate at rest)")
    if t_end is not None and step is None:
        raise InputError("--t-end applies to a --step")
    duration = None if t_end is None else _duration(t_end)
    jobs = []
    for item in items:
        with about(item):
            d = design_of(item)
            if not d.has_loop:
                raise InputError(NEEDS_LOOP)
            w_used, w_source = operating_speed(item, w)
            env = envelope(item)
            names = _input_names(d)
            inputs = {names[0]: d.current if d.valve == "ecv" else d.valve_area,
                      names[2]: d.inflow if d.has_suction_line else d.suction}
            swept = stepped = None
            if sweep is not None:
                name, lo, hi = _triple(sweep, "--sweep", "P:LO:HI, e.g. current:0A:1.2A")
                name = _input(d, name, "--sweep")
                lo, hi = _united(lo, "--sweep (LO)", name), _united(hi, "--sweep (HI)", name)
                _checked_pair(d, name, lo, hi, "--sweep")
                swept = SweepRequest(name, (lo, hi), [] if name == "omega" else _speeds(speeds, w, item))
            elif speeds is not None:
                raise InputError("--speeds applies to a --sweep (the speeds of its characteristics)")
            if step is not None:
                name, a, b = _triple(step, "--step", "P:U0:U1, e.g. current:0.3A:0.9A")
                name = _input(d, name, "--step")
                a, b = _united(a, "--step (U0)", name), _united(b, "--step (U1)", name)
                _checked_pair(d, name, a, b, "--step")
                if plate == "quasi-static" and d.friction_static:
                    raise InputError("--plate quasi-static with [friction]: a plate held by dry friction is not in "
                                     "balance at every instant; drop --plate (the dynamic plate sticks and slips) or "
                                     "the [friction] table")
                stepped = StepRequest(name, a, b, duration, plate or "dynamic")
        jobs.append((item, d, w_used, w_source, inputs, (env.theta_min, env.theta_max), swept, stepped))
    out = []
    for item, d, w_used, w_source, inputs, window, swept, stepped in jobs:
        sources = {"omega": w_source, "window": env_source(item)}
        result = loop_analysis(d, w_used, inputs, window, sweep=swept, step=stepped, linearize=linearize,
                               source=source_of(item), sources=sources)
        out.append(noted(result, *_notes(item, d), *result.notes))
    return out


def env_source(item) -> str:
    op = operating_of(item)
    return "spec" if op is not None and (op.theta_min is not None or op.theta_max is not None) else "default"


def _duration(x) -> float:
    t = value(x, "--t-end", "time")
    if not (t is not None and math.isfinite(t) and 0.0 < t <= 1e5):
        raise InputError(f"--t-end must be a positive duration up to 1e5 s, e.g. 60s; got {x!r}")
    return t
