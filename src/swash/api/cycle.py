"""The defaults of `swash cycle`: one revolution of the gas cycle at a fixed swash angle.

``theta`` is required, in [0, 89.9°) (0 is zero stroke). The crankcase pressure is the
``crankcase`` given, else the spec's ``[gas] crankcase``, else the balance pressure P*(θ) at
which the gas alone holds θ (mean moment 0). The shaft speed of the indicated power is the
``omega`` given, else the spec's ``[operating] omega_max``, else 1,500 rpm. Each result says
which was used (``crankcase_source``, ``omega_source``).
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

from ..errors import InputError
from ..model.parameters import FOLLOWER_THETA_LIMIT
from .inputs import about, gas_design, listed, operating_of, operating_speed, pressure, source_of, speed, value
from .notes import no_flow, noted, pressures_outside, speeds_outside

if TYPE_CHECKING:
    from ..analyses.cycle import CycleResult

__all__ = ["cycle"]
# The analysis is imported when a cycle is computed: the other commands do not load it.

NEEDS_GAS = ("`swash cycle` needs a [gas] table (suction and discharge pressures, kappa, clearance) and a piston "
             "`bore` in [followers]: the cycle is that of the gas in the cylinders; this spec has no [gas] table")


def _theta(given) -> float:
    if given is None:
        raise InputError("--theta is needed: the swash angle of the revolution, from 0 deg to below 89.9 deg "
                         "(e.g. --theta 20deg)")
    theta = value(given, "--theta", "angle")
    if not 0.0 <= theta < FOLLOWER_THETA_LIMIT:
        raise InputError(f"--theta must be from 0 deg to below {math.degrees(FOLLOWER_THETA_LIMIT):.3g} deg (the gas "
                         f"cycle holds for 0 <= theta < 90 deg: the pistons never pass top dead centre); "
                         f"got {math.degrees(theta):.6g} deg")
    return theta


def cycle(specs, theta, crankcase=None, omega=None, *, samples: int | None = None) -> list[CycleResult]:
    """One revolution of each spec's gas cycle at swash angle ``theta`` (see `swash cycle`).

    ``specs``: a loaded spec or Design, or a list of them; ``theta``, ``crankcase`` [Pa] and
    ``omega`` [rad/s] in SI or as strings with units ("20deg", "6.5bar", "3000rpm").
    ``samples``: points per revolution of the sampled curves (rounded up to a multiple of n;
    default 3,600). Every input is checked before any is computed; returns one result per spec.
    """
    from ..analyses.cycle import SAMPLES, one_revolution

    items = listed(specs)
    th = _theta(theta)
    pc = pressure(crankcase, "--crankcase")
    w = speed(omega, "--omega")
    if samples is None:
        samples = SAMPLES
    if isinstance(samples, bool) or not isinstance(samples, int) or not 3 <= samples <= 1_000_000:
        raise InputError(f"samples must be an integer from 3 to 1000000; got {samples!r}")
    jobs = []
    for item in items:
        with about(item):
            d = gas_design(item, NEEDS_GAS)
            if pc is not None:
                pc_used, pc_source = pc, "option"
            elif d.crankcase is not None:
                pc_used, pc_source = d.crankcase, "spec"
            else:
                pc_used, pc_source = None, "balance"
            w_used, w_source = operating_speed(item, w)
        jobs.append((item, d, pc_used, pc_source, w_used, w_source))
    results = []
    for item, d, pc_used, pc_source, w_used, w_source in jobs:
        r = one_revolution(d, th, pc_used, w_used, crankcase_source=pc_source, omega_source=w_source,
                           source=source_of(item), samples=samples)
        results.append(noted(r, speeds_outside(operating_of(item), [r.omega]), pressures_outside(d, [r.crankcase]),
                             no_flow(r.theta, r.flows, r.no_flow_angle)))
    return results
