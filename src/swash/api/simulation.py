"""The defaults of a simulation: the speed profile, the initial angles, the end time and the limits."""

from __future__ import annotations

import math
from pathlib import Path

from ..analyses.equilibria import default_t_end, whole_run_ramp
from ..analyses.simulation import simulate
from ..analyses.speed_profile import SpeedProfile
from ..errors import InputError
from ..io import options
from ..io.spec import Spec
from ..model.parameters import PARAMETERS, theta_limit

MAX_SAMPLES = 1_000_000
MAX_STORED_SAMPLES = 50_000_000
"""Output samples of one simulate batch (each run keeps θ and θ' at every sample)."""
T_END_GIVEN = "given (--t-end)"
T_END_DEFAULT = "default: the profile's end plus five 2 % settling times"
T_END_RAMP = "default: a ramp over the whole run, four settling allowances at the final speed"


def _positive_time(value, option: str) -> float | None:
    if value is None:
        return None
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not (math.isfinite(value) and value > 0):
        raise InputError(f"{option} must be positive; got {value}")
    return float(value)


def _profile(omega, profile, ramp_time, t_end):
    """ω(t) from the options; a ramp with neither --ramp-time nor --t-end comes back as its two speeds."""
    if isinstance(profile, SpeedProfile):
        return profile
    if (omega is None) == (profile is None):
        raise InputError("give one of --omega (3000rpm, or a ramp 0rpm:6000rpm) and --omega-profile FILE.csv")
    if profile is not None:
        return options.speed_profile(Path(profile))
    value = options.speed("--omega", omega) if isinstance(omega, str) else omega
    if isinstance(value, tuple):
        w0, w1 = value
        for w in (w0, w1):
            if PARAMETERS["omega"].problem(w) is not None:
                raise InputError(f"--omega: speeds must be {PARAMETERS['omega'].rule()}; got {omega!r}")
        duration = ramp_time if ramp_time is not None else t_end
        return (w0, w1) if duration is None else SpeedProfile.ramp(w0, w1, duration)
    problem = PARAMETERS["omega"].problem(float(value))
    if problem is not None:
        raise InputError(f"--omega {problem}")
    return SpeedProfile.constant(float(value))


def _check_starts(items, designs, angles) -> None:
    for item, d in zip(items, designs):
        where = item.source if isinstance(item, Spec) and item.source else "design"
        limit = theta_limit(d.has_followers)
        stop = item.stop_limits() if isinstance(item, Spec) else None
        for a in angles or [d.theta_bar]:
            if d.has_followers and abs(a) >= limit:
                raise InputError(f"{where}: --theta0 must lie within ±{math.degrees(limit):.3g} deg with followers; "
                                 f"got {math.degrees(a):g} deg")
            if stop is not None and not stop[0] <= a <= stop[1]:
                raise InputError(f"{where}: the initial angle {math.degrees(a):g} deg lies outside the stops")


def run_simulation(items, designs, sources, *, omega, profile, ramp_time, t_end, theta0, theta_dot0, rtol, atol,
                   samples, progress):
    """Resolve the defaults of `swash simulate` and run the batch (see :func:`swash.api.simulate`)."""
    t_end = _positive_time(t_end, "--t-end")
    ramp_time = _positive_time(ramp_time, "--ramp-time")
    if not (isinstance(rtol, (int, float)) and 0 < rtol < 1) or not (isinstance(atol, (int, float)) and atol > 0):
        raise InputError(f"--rtol must lie in (0, 1) and --atol be positive; got {rtol}, {atol}")
    if isinstance(samples, bool) or not isinstance(samples, int) or not 2 <= samples <= MAX_SAMPLES:
        raise InputError(f"--samples must be from 2 to {MAX_SAMPLES}; got {samples}")
    if not math.isfinite(theta_dot0):
        raise InputError(f"--theta-dot0 must be finite; got {theta_dot0}")
    speeds = _profile(omega, profile, ramp_time, t_end)
    angles = options.initial_angles("--theta0", theta0) if isinstance(theta0, str) else theta0
    _check_starts(items, designs, angles)
    note = T_END_GIVEN if t_end is not None else T_END_DEFAULT
    if isinstance(speeds, tuple):
        speeds = whole_run_ramp(designs, *speeds, angles or [None])
        t_end, note = speeds.end, T_END_RAMP
    if t_end is None:
        t_end = max(default_t_end(d, speeds, a) for d in designs for a in (angles or [d.theta_bar]))
    count = len(designs) * (len(angles) if angles else 1)
    if count * samples > MAX_STORED_SAMPLES:
        raise InputError(f"{count} runs of {samples} samples are more than the {MAX_STORED_SAMPLES:.0e} samples a batch "
                         "may hold; use fewer --theta0 values or --samples")
    stops = [s.stop_limits() if isinstance(s, Spec) else None for s in items]
    return simulate(designs, speeds, theta0=angles, theta_dot0=theta_dot0, t_end=t_end, t_end_source=note, rtol=rtol,
                    atol=atol, samples=samples, stops=stops, sources=sources, progress=progress)
