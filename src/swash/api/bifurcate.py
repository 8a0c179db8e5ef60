"""`bifurcate` in the Python API: the bifurcation diagram in one parameter (eqs. 10-11).

Options first, then the spec's [sweep] table, then the defaults: ω from 0 to the spec's
omega_max (1,500 rpm without one); θ̄ over ±89°; other parameters from 0 to twice the
design's value; θ over ±180° (±89.9° with followers, 0° to 89.9° with [gas]).
"""

from __future__ import annotations

import math
from dataclasses import replace

from ..errors import InputError
from ..io.options import did_you_mean
from ..io.spec import Spec
from ..model import Design
from ..model.parameters import PARAMETERS, SWEEPABLE, default_range, design_value
from .inputs import (
    cut_note, design_of, in_design, in_domain, in_model, needs_crankcase, one_spec, operating_of, source_of, span,
    speed,
)
from .notes import noted


@one_spec
def bifurcate(spec: Spec | Design, param: str | None = None, range=None, theta=None, omega=None):
    """The bifurcation diagram in ``param`` over ``range`` (module doc for the defaults)."""
    from ..analyses.bifurcation import trace_equilibria

    d = design_of(spec)
    sweep = spec.sweep if isinstance(spec, Spec) else None
    name = param or (sweep.param if sweep else None)
    if name is None:
        raise InputError("give --param (the spec has no [sweep] table)")
    if name not in SWEEPABLE:
        raise InputError(f"--param must be one of {', '.join(SWEEPABLE)}; got {name!r}{did_you_mean(name, SWEEPABLE)}")
    if not d.provides(PARAMETERS[name].needs):
        raise InputError(f"--param {name} needs a spec with a [{PARAMETERS[name].needs}] table")
    same = sweep is not None and sweep.param == name
    p_where, p_range = ("--range", span(range, "--range", PARAMETERS[name].dimension)) if range is not None else (
        "[sweep] range", sweep.range if same else None)
    t_where, t_range = ("--theta", span(theta, "--theta", "angle")) if theta is not None else (
        "[sweep] theta_range", sweep.theta if sweep else None)
    w = speed(omega, "--omega") if omega is not None else (sweep.omega if sweep else None)
    if name != "omega" and w is None:
        raise InputError(f"--omega is needed to sweep {name} (the fixed shaft speed; or `omega` in the spec's "
                         "[sweep] table)")
    if name == "omega" and omega is not None:
        raise InputError("--omega is the fixed speed of a non-omega sweep; give the speed range with --range")
    if p_range is None:
        p_where, p_range = "the default range", _default_range(spec, d, name)
    p_range = in_domain(p_where, name, *p_range)
    bounded = in_design(d, p_where, name, *p_range)
    needs_crankcase(d, "bifurcate", (name,))
    t_range = _window(d, t_where, t_range)
    diagram = replace(trace_equilibria(d, name, (bounded.lo, bounded.hi), t_range, w), source=source_of(spec),
                      range_cut=bounded.as_dict())
    return noted(diagram, cut_note(p_where, name, bounded))


def _default_range(spec, d: Design, name: str) -> tuple[float, float]:
    """The default range of ``name`` about the design's value (or the speeds up to omega_max)."""
    operating = operating_of(spec)
    nominal = design_value(d, name)
    if nominal is None and PARAMETERS[name].default_span != "speed":
        raise InputError(f"--range is needed to sweep {name}: the spec gives no {name} to sweep about")
    try:
        return default_range(name, nominal or 0.0, operating.omega_max if operating else None)
    except ValueError as exc:
        raise InputError(f"--range is needed to sweep {name}: {exc}") from None


def _window(d: Design, where: str, t_range) -> tuple[float, float]:
    """The θ window: the one given, inside the model's range, else the whole range."""
    low, high = d.theta_range
    t_range = t_range or (low, high)
    in_model(d, where, *t_range)
    if not (t_range[0] < t_range[1] and low - 1e-12 <= t_range[0] and t_range[1] <= high + 1e-12):
        allowed = (f"{math.degrees(low):.3g} deg..{math.degrees(high):.3g} deg"
                   + (" with [gas]" if d.has_gas else " with followers" if d.has_followers else ""))
        raise InputError(f"{where} must lie within {allowed} with START < STOP; "
                         f"got {math.degrees(t_range[0]):.6g}:{math.degrees(t_range[1]):.6g} deg")
    return t_range
