"""What a run would cost, estimated before it starts: work that would go on for hours is refused, with
the estimate and the option that makes it smaller.

The unit costs were measured on a loaded two-core machine (unloaded they are about half): one envelope
check of a design without gas about 30 µs, with [gas] about 1 ms (its branch is marched through the gas
moment); one step of a simulation under the cylinders' forcing about 2 ms, with about 15 steps a pulse
(every step ends on the next kink of the forcing, docs/model.md#the-cycle-forcing-in-time).
"""

from __future__ import annotations

from ..errors import InputError

CHECK_SECONDS = 3e-5
GAS_CHECK_SECONDS = 1e-3
"""Seconds per envelope check (a tolerance sample, a map grid point)."""
PULSE_STEPS = 15.0
CYCLE_STEP_SECONDS = 2e-3
"""Steps a pulse and seconds a step of a simulation under the cylinders' forcing."""
MAX_SECONDS = 900.0
"""Work estimated beyond this is refused: a quarter of an hour (the estimates hold to a factor of two or so)."""


def shown(seconds: float) -> str:
    """A duration for people: "3.2 h", "45 min", "12 s", "5 days"."""
    for unit, size in (("days", 86400.0), ("h", 3600.0), ("min", 60.0)):
        if seconds >= 2 * size:
            return f"{seconds / size:.3g} {unit}"
    return f"{seconds:.3g} s"


def checks(count: float, gas: bool, option: str, what: str, workers: int = 1) -> None:
    """Refuse ``count`` envelope checks that would take more than MAX_SECONDS (``workers`` share them)."""
    each = GAS_CHECK_SECONDS if gas else CHECK_SECONDS
    seconds = count * each / max(workers, 1)
    if seconds > MAX_SECONDS:
        most = MAX_SECONDS * max(workers, 1) / each
        raise InputError(f"{option}: {what} would take about {shown(seconds)} ({count:.3g} envelope checks at about "
                         f"{each * 1e3:.3g} ms each{' with [gas]' if gas else ''}); at most about {most:.2g} finish "
                         f"within {shown(MAX_SECONDS)}: make {option} smaller")


def pulses(count: float, option: str, what: str) -> None:
    """Refuse a simulation under the cylinders' forcing of ``count`` pulses that would take hours."""
    seconds = count * PULSE_STEPS * CYCLE_STEP_SECONDS
    if seconds > MAX_SECONDS:
        most = MAX_SECONDS / (PULSE_STEPS * CYCLE_STEP_SECONDS)
        raise InputError(f"{what} holds about {count:.3g} pulses of the cylinders, {count * PULSE_STEPS:.2g} integration "
                         f"steps of the cycle forcing, about {shown(seconds)}; at most about {most:.2g} pulses finish "
                         f"within {shown(MAX_SECONDS)}: shorten {option}, or use --forcing averaged (no pulses, about "
                         "ten times faster)")
