"""`control` in the Python API: the control curve of each spec, its defaults resolved here.

The envelope is resolved field by field as for :func:`swash.api.check` (options, else the
spec's [operating] table, else 0 to 1,500 rpm and 0° to 30°; ``omega`` alone keeps the spec's
θ window). The speeds of the curves default to five spread evenly over the envelope, both
ends included. The spec's crankcase pressure is not needed: this analysis solves for it.
"""

from __future__ import annotations

import math
from dataclasses import replace
from typing import TYPE_CHECKING

from ..errors import InputError
from ..io import options
from ..model.parameters import FOLLOWER_THETA_LIMIT
from .inputs import about, design_of, envelope, listed, operating_of, source_of, speed
from .notes import noted, speeds_beyond_envelope

if TYPE_CHECKING:
    from ..analyses.control import ControlResult
# The analysis is imported when a curve is made: the other commands do not load it.

DEFAULT_SPEEDS = 5
"""Curves drawn when no speeds are given: evenly over the envelope's speeds, both ends included."""


def control(specs, omega=None, theta=None, speeds=None) -> list[ControlResult]:
    """The control curve of each spec (a spec or Design, or a list of them): a list of results.

    ``omega`` and ``theta`` are ranges ("600rpm:6000rpm", "3deg:26.5deg" or pairs in SI);
    ``speeds`` the speeds of the curves: a comma list ("600rpm,1500rpm"), or a list of values
    (numbers in rad/s or strings with units). Every input is checked before any curve is made.
    """
    from ..analyses.control import control_curve

    items = listed(specs)
    asked = _speeds(speeds)
    jobs = []
    for spec in items:
        with about(spec):
            d = design_of(spec)
            if not d.has_gas:
                raise InputError("control needs a spec with a [gas] table: the control curve is the crankcase "
                                 "pressure that balances the gas moment on the pistons")
            env = envelope(spec, omega, theta)
            if env.theta_max > FOLLOWER_THETA_LIMIT + 1e-12:
                raise InputError(f"{_theta_source(spec, theta)} must end at or below "
                                 f"{math.degrees(FOLLOWER_THETA_LIMIT):.3g} deg with [gas] (the cycle holds for "
                                 f"0 <= theta < 90 deg); got {math.degrees(env.theta_max):.6g} deg")
            ws = asked if asked is not None else [
                env.omega_min + (env.omega_max - env.omega_min) * i / (DEFAULT_SPEEDS - 1) for i in range(DEFAULT_SPEEDS)]
        jobs.append((spec, d, env, ws))
    results = []
    for spec, d, env, ws in jobs:
        r = replace(control_curve(d, env, ws), source=source_of(spec))
        results.append(noted(r, speeds_beyond_envelope(env, [k.omega for k in r.curves if not k.in_envelope])))
    return results


def _theta_source(spec, theta) -> str:
    if theta is not None:
        return "--theta"
    operating = operating_of(spec)
    if operating is not None and (operating.theta_min is not None or operating.theta_max is not None):
        return "[operating] theta_min/theta_max"
    return "the default angles"


def _speeds(given) -> list[float] | None:
    """--speeds in rad/s: None, a comma list, one value, or a list of numbers or strings."""
    if given is None:
        return None
    if isinstance(given, str):
        return options.speeds("--speeds", given)
    values = list(given) if isinstance(given, (list, tuple)) else [given]
    if not values:
        raise InputError("--speeds must hold at least one speed")
    if len(values) > options.MAX_SPEEDS:
        raise InputError(f"--speeds: give at most {options.MAX_SPEEDS} speeds; got {len(values)}")
    out = []
    for i, v in enumerate(values, start=1):
        out.append(speed(v, f"--speeds (speed {i})"))
    return out
