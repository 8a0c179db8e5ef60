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

if TYPE_CHECKING:
    from ..analyses.cycle import CycleResult

__all__ = ["cycle"]
# The package's helpers (_about, _value, ...) and the analysis are imported inside the
# functions: `swash.api` may import this module at its top, before its helpers exist, and
# the other commands do not load the cycle analysis.

NEEDS_GAS = ("`swash cycle` needs a [gas] table (suction and discharge pressures, kappa, clearance) and a piston "
             "`bore` in [followers]: the cycle is that of the gas in the cylinders; this spec has no [gas] table")


def _theta(value) -> float:
    from . import _value

    if value is None:
        raise InputError("--theta is needed: the swash angle of the revolution, from 0 deg to below 89.9 deg "
                         "(e.g. --theta 20deg)")
    theta = _value(value, "--theta", "angle")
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
    from . import _about, _gas_design, _operating_speed, _pressure, _source, _speed

    items = specs if isinstance(specs, (list, tuple)) else [specs]
    th = _theta(theta)
    pc = _pressure(crankcase, "--crankcase")
    w = _speed(omega, "--omega")
    if samples is None:
        samples = SAMPLES
    if isinstance(samples, bool) or not isinstance(samples, int) or not 3 <= samples <= 1_000_000:
        raise InputError(f"samples must be an integer from 3 to 1000000; got {samples!r}")
    jobs = []
    for item in items:
        with _about(item):
            d = _gas_design(item, NEEDS_GAS)
            if pc is not None:
                pc_used, pc_source = pc, "option"
            elif d.crankcase is not None:
                pc_used, pc_source = d.crankcase, "spec"
            else:
                pc_used, pc_source = None, "balance"
            w_used, w_source = _operating_speed(item, w)
        jobs.append((item, d, pc_used, pc_source, w_used, w_source))
    return [one_revolution(d, th, pc_used, w_used, crankcase_source=pc_source, omega_source=w_source,
                           source=_source(item), samples=samples)
            for item, d, pc_used, pc_source, w_used, w_source in jobs]
