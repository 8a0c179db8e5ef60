"""Notes on suspicious input: the result is computed all the same, and says so.

A note is one sentence about a value the user gave: a speed outside the spec's [operating]
speeds, a crankcase pressure outside [Ps, Pd], an angle at which no gas flows, a curve asked
for outside the envelope. Each is worded here once, is kept in the result (``notes``, a key of
its ``--json`` document) and is issued as a :class:`swash.errors.SwashNote` warning for API
users; the command line prints each on stderr, one line per note.
"""

from __future__ import annotations

import math
import warnings
from dataclasses import replace

from ..errors import SwashNote
from ..model import Design
from ..model.units import BAR, RPM

SLACK = 1e-12
"""Relative slack of a bound, so that a value the spec itself gives is inside it."""


def speeds_outside(operating, speeds) -> str | None:
    """Speeds outside the spec's [operating] omega_min to omega_max (either may be missing)."""
    lo, hi = (operating.omega_min, operating.omega_max) if operating is not None else (None, None)
    outside = [w for w in speeds
               if (lo is not None and w < lo * (1 - SLACK)) or (hi is not None and w > hi * (1 + SLACK))]
    if not outside:
        return None
    shown = ", ".join(f"{w / RPM:.6g} rpm" for w in outside)
    return (f"{shown} outside the spec's [operating] speeds {'-' if lo is None else f'{lo / RPM:.6g}'} to "
            f"{'-' if hi is None else f'{hi / RPM:.6g}'} rpm")


def pressures_outside(design: Design, pressures) -> str | None:
    """Crankcase pressures outside [Ps, Pd]: no control valve can hold them."""
    beyond = [p for p in pressures if not design.suction <= p <= design.discharge]
    if not beyond:
        return None
    return (f"Pc = {', '.join(f'{p / BAR:.6g}' for p in beyond)} bar lies outside [Ps, Pd] = "
            f"[{design.suction / BAR:.6g}, {design.discharge / BAR:.6g}] bar: the control valve cannot hold it "
            "(computed all the same)")


def no_flow(theta: float, flows: bool, no_flow_angle: float) -> str | None:
    """No valve opens at this swash angle: the cycle moves no gas."""
    if flows:
        return None
    why = ("zero stroke: V = V0 and the gas stays at Pd" if theta == 0.0 else
           f"below the no-flow angle {math.degrees(no_flow_angle):.6g} deg the re-expanding gas never falls to Ps")
    return (f"no gas flows at θ = {math.degrees(theta):.6g} deg ({why}): no valve opens, the mean torque, the power "
            "and the volumetric efficiency are 0")


def speeds_beyond_envelope(envelope, outside) -> str | None:
    """Curves asked for at speeds ``outside`` the envelope: drawn, but the verdict covers the envelope."""
    if not outside:
        return None
    return (f"{', '.join(f'{w / RPM:.6g} rpm' for w in outside)} outside the envelope {envelope.omega_min / RPM:.6g}-"
            f"{envelope.omega_max / RPM:.6g} rpm: drawn, but the verdict covers the envelope")


def noted(result, *notes: str | None):
    """The result with its notes (those not None), each also issued as a SwashNote warning."""
    kept = tuple(n for n in notes if n)
    for text in kept:
        warnings.warn(f"{result.source.title}: {text}", SwashNote, stacklevel=3)
    return replace(result, notes=kept) if kept else result
