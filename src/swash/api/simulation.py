"""`simulate` in the Python API: the speed profile, the initial angles, the end time and the limits.

Defaults: θ(0) is the operating branch's equilibrium at ω(0) for a spec with an [operating] table (the
branch `check` follows from rest, where the compressor runs), else θ̄ (also where that branch has folded
below ω(0)), kept inside the spec's stops; θ'(0) = 0; tolerances rtol 1e-8, atol 1e-10; 2,001 output samples; an end
time long enough to settle (the profile's end plus five 2 % settling times at the final speed;
a ramp given neither its duration nor the end lasts the whole run, four such allowances long);
with [gas] the cylinders' pulses (``forcing="cycle"``) from φ0 = 0. The analyses are imported
when a simulation runs: the other commands do not load them.
"""

from __future__ import annotations

import math
from dataclasses import replace
from pathlib import Path

import numpy as np

from ..errors import InputError
from ..io import options
from ..io.spec import Spec
from ..model.loop import LoopSystem
from ..model import Coefficients
from ..model.parameters import PARAMETERS, theta_limit
from . import budget, defaults
from . import inputs
from .inputs import about, design_of, envelope, given, listed, operating_of, source_of

MAX_SAMPLES = 1_000_000
MAX_STORED_SAMPLES = 50_000_000
"""Output samples of one simulate batch (each run keeps θ and θ' at every sample)."""
RTOL = (1e-13, 1e-3)
ATOL = (1e-15, 1e-3)
"""The tolerances a run may ask for: tighter cannot be met in floating point, looser is no
simulation (θ wanders by degrees)."""
MAX_TIME = 1e6
"""The longest run, ramp or profile [s]."""
MAX_START_ANGLE = 2 * math.pi
"""|θ(0)| without followers: one turn of the plate either way."""
MAX_START_RATE = 1e4
"""|θ'(0)| [rad/s]."""
STEPS_PER_PERIOD = 40.0
STEP_BUDGET = 2e6
"""A run whose fastest oscillation would need more than this many steps cannot finish in
reasonable time (each step of a batch costs about 0.1 ms)."""
T_END_GIVEN = "given (--t-end)"
T_END_DEFAULT = "default: the profile's end plus five 2 % settling times"
T_END_RAMP = "default: a ramp over the whole run, four settling allowances at the final speed"
T_END_LOOP = "default: the profile's end plus five 2 % settling times of the loop's slowest mode at the final speed"


def positive_time(value, option: str) -> float | None:
    """A duration: a number of seconds or a string with a time unit ("2 s", "500 ms")."""
    if value is None:
        return None
    if isinstance(value, str):
        value = options.quantity(option, value, "time")
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not (math.isfinite(value) and 0 < value <= MAX_TIME):
        raise InputError(f"{option} must be positive and at most {MAX_TIME:g} s; got {value!r}")
    return float(value)


def _tolerances(rtol, atol) -> None:
    for value, option, (lo, hi) in ((rtol, "--rtol", RTOL), (atol, "--atol", ATOL)):
        if isinstance(value, bool) or not isinstance(value, (int, float)) or not lo <= value <= hi:
            raise InputError(f"{option} must be from {lo:g} to {hi:g}; got {value!r}")


def _check_length(designs, speeds, starts, t_end: float, forcing: str | None) -> None:
    """Refuse a run whose fastest small oscillation would take more steps than can finish, or, under the
    cylinders' forcing, whose pulses would (:func:`swash.api.budget.pulses`)."""
    from ..analyses.equilibria import nearest_stable, oscillation_frequency

    fastest = max(float(speeds.omega.max()), speeds.final)
    if forcing == "cycle":
        turns = t_end * float(np.max(np.abs(speeds.omega))) / (2 * math.pi)  # at most: ω held at its largest
        budget.pulses(max(d.n for d in designs) * turns, "--t-end", f"the run of {t_end:g} s")
    for d, angles in zip(designs, starts):
        for a in angles:
            eq = nearest_stable(d, speeds.final, a)
            rate = max(oscillation_frequency(d, float(speeds.omega[0]), a),
                       0.0 if eq is None else oscillation_frequency(d, fastest, eq))
            steps = rate * t_end / (2 * math.pi) * STEPS_PER_PERIOD
            if steps > STEP_BUDGET:
                raise InputError(f"the run of {t_end:g} s is about {steps:.2g} integration steps of the plate's "
                                 f"{rate / (2 * math.pi):.3g} Hz oscillation; at most {STEP_BUDGET:.0e} can finish: "
                                 "shorten --t-end (or the speed profile)")


def _profile(omega, profile, ramp_time, t_end):
    """ω(t) from the options; a ramp with neither --ramp-time nor --t-end comes back as its two speeds."""
    from ..analyses.speed_profile import SpeedProfile

    if isinstance(profile, SpeedProfile):
        return profile
    if (omega is None) == (profile is None):
        raise InputError("give one of --omega (3000rpm, or a ramp 0rpm:6000rpm) and --omega-profile FILE.csv")
    if profile is not None:
        if ramp_time is not None:
            raise InputError("--ramp-time applies to a ramp --omega LO:HI, not to --omega-profile")
        return options.speed_profile(Path(profile))
    speed = options.speed("--omega", omega) if isinstance(omega, str) else (
        tuple(omega) if isinstance(omega, (list, tuple)) else omega)
    if isinstance(speed, tuple):
        if len(speed) != 2:
            raise InputError(f"--omega: a ramp has two speeds; got {omega!r}")
        w0, w1 = speed
        for w in (w0, w1):
            if PARAMETERS["omega"].problem(w) is not None:
                raise InputError(f"--omega: speeds must be {PARAMETERS['omega'].rule()}; got {omega!r}")
        duration = ramp_time if ramp_time is not None else t_end
        return (w0, w1) if duration is None else SpeedProfile.ramp(w0, w1, duration)
    if ramp_time is not None:
        raise InputError(f"--ramp-time needs a ramp --omega LO:HI; {omega!r} is one speed")
    problem = PARAMETERS["omega"].problem(speed)
    if problem is not None:
        raise InputError(f"--omega {problem}")
    return SpeedProfile.constant(float(speed))


def _undamped_note(designs, note: str) -> str:
    """The default end's note says what it was made of: no settling time without damping."""
    if all(d.c == 0.0 for d in designs):
        return "default: the profile's end plus 20 periods of the small oscillation (undamped: no settling)"
    return note


THETA0_GIVEN = "given (--theta0)"
THETA0_OPERATING = "the operating branch's equilibrium at ω(0) (the spec has [operating])"
THETA0_BAR = "θ̄"


def _default_start(item, d, w0: float) -> tuple[float, str]:
    """θ(0) when --theta0 is not given (module doc) and where it came from."""
    import numpy as np

    from ..analyses.operating_branch import OperatingBranch

    stop = item.stop_limits() if isinstance(item, Spec) else None
    theta, source = d.theta_bar, THETA0_BAR
    if isinstance(item, Spec) and item.operating is not None and d.k > 0:
        at = float(OperatingBranch(Coefficients.of([d])).theta_at(w0)[0])
        if np.isfinite(at):
            theta, source = at, THETA0_OPERATING
        else:
            source = f"θ̄ (the operating branch has folded below ω(0) = {w0 * 30 / math.pi:.6g} rpm)"
    if stop is not None and not stop[0] <= theta <= stop[1]:
        theta = min(max(theta, stop[0]), stop[1])
        source += ", on the stop it lies beyond"
    return float(theta), source


def _starts(items, designs, angles, w0: float) -> tuple[list[list[float]], list[str]]:
    """The initial angles of each design (--theta0, else :func:`_default_start`) and their source."""
    if angles:
        return [list(angles)] * len(designs), [THETA0_GIVEN] * len(designs)
    for item, d in zip(items, designs):
        _needs_crankcase(item, d)
    if designs and designs[0].has_loop:  # the loop's own start, found with its state (_loop_runs)
        return [[d.theta_bar] for d in designs], ["the loop's steady state at ω(0)"] * len(designs)
    pairs = [_default_start(item, d, w0) for item, d in zip(items, designs)]
    return [[a] for a, _ in pairs], [why for _, why in pairs]


def _needs_crankcase(item, d) -> None:
    if d.has_gas and d.crankcase is None and not d.has_loop:
        where = item.source if isinstance(item, Spec) and item.source else "design"
        raise InputError(f"{where}: `gas.crankcase` is needed for simulate: the crankcase pressure sets the gas "
                         "moment on the plate; give it in the spec's [gas] table")


def _check_starts(items, designs, starts) -> None:
    for item, d, angles in zip(items, designs, starts):
        where = item.source if isinstance(item, Spec) and item.source else "design"
        limit = theta_limit(d.has_followers)
        stop = item.stop_limits() if isinstance(item, Spec) else None
        _needs_crankcase(item, d)
        for a in angles:
            if d.has_gas and a < 0.0:
                raise InputError(f"{where}: --theta0 must be >= 0 deg with [gas] (the cycle holds for 0 <= theta < 90 "
                                 f"deg); got {math.degrees(a):g} deg")
            if d.has_followers and abs(a) >= limit:
                raise InputError(f"{where}: --theta0 must lie within ±{math.degrees(limit):.3g} deg with followers; "
                                 f"got {math.degrees(a):g} deg")
            if abs(a) > MAX_START_ANGLE:
                raise InputError(f"{where}: --theta0 must lie within ±360 deg (one turn of the plate); "
                                 f"got {math.degrees(a):g} deg")
            if stop is not None and not stop[0] <= a <= stop[1]:
                raise InputError(f"{where}: the initial angle {math.degrees(a):g} deg lies outside the stops")


def _forcing(designs, forcing, phi0) -> tuple[str | None, float]:
    """How the gas acts: "cycle" (the default with [gas]) or "averaged" (a crankcase loop's only one); and φ0 [rad]."""
    from ..analyses.simulation_batch import FORCINGS

    gas = {d.has_gas for d in designs}
    if len(gas) > 1:
        raise InputError("simulate runs specs with [gas] and specs without it in separate runs: give them apart")
    if len({d.has_loop for d in designs}) > 1:
        raise InputError("simulate runs specs with a crankcase loop ([crankcase]) and specs without one in separate "
                         "runs: give them apart")
    if forcing is not None and forcing not in FORCINGS:
        raise InputError(f"--forcing must be one of {', '.join(FORCINGS)}; got {forcing!r}")
    if designs[0].has_loop:
        if forcing == "cycle" or phi0 is not None:
            option = "--forcing cycle" if forcing == "cycle" else "--phi0"
            raise InputError(f"{option}: a spec with [crankcase] is simulated as its crankcase loop, whose plate feels "
                             "the averaged gas moment M_gas(θ; Pc, Ps) (the loop's model: the cylinders' pulses are not "
                             "part of it); drop the option, or the [crankcase] table for the cycle forcing at a fixed "
                             "gas.crankcase")
        return "averaged", 0.0
    if True not in gas:
        for value, option in ((forcing, "--forcing"), (phi0, "--phi0")):
            if value is not None:
                raise InputError(f"{option} is about the gas in the cylinders: it needs a spec with a [gas] table")
        return None, 0.0
    angle = given(inputs.value(phi0, "--phi0", "angle"), 0.0)
    if not abs(angle) <= MAX_START_ANGLE:
        raise InputError(f"--phi0 must be an angle within ±360 deg; got {phi0!r}")
    return forcing or "cycle", float(angle)


def simulate(specs, omega=None, *, profile=None, ramp_time=None, t_end=None, theta0=None, theta_dot0=None,
             rtol: float | None = None, atol: float | None = None, samples: int | None = None, progress=None,
             forcing=None, phi0=None) -> list:
    """Time simulations (see `swash simulate`; module doc for the defaults): ``omega`` a speed
    ("3000rpm") or a ramp ("0rpm:6000rpm"), or ``profile`` a SpeedProfile or a CSV file of t [s]
    and rpm. With [gas], ``forcing`` is "cycle" (the cylinders' pulses) or "averaged", and ``phi0``
    the shaft angle at t = 0. One run per spec and initial angle, all in one batch."""
    items = listed(specs)
    return run_simulation(items, [design_of(s) for s in items], [source_of(s) for s in items], omega=omega,
                          profile=profile, ramp_time=ramp_time, t_end=t_end, theta0=theta0, theta_dot0=theta_dot0,
                          rtol=rtol, atol=atol, samples=samples, progress=progress, forcing=forcing, phi0=phi0)


def run_simulation(items, designs, sources, *, omega, profile, ramp_time, t_end, theta0, theta_dot0, rtol, atol,
                   samples, progress, forcing=None, phi0=None):
    """Resolve the defaults of `swash simulate` and run the batch (see :func:`simulate`)."""
    from ..analyses.equilibria import default_t_end, whole_run_ramp
    from ..analyses.simulation import simulate as run_batch

    forcing, phi0 = _forcing(designs, forcing, phi0)
    t_end = positive_time(t_end, "--t-end")
    ramp_time = positive_time(ramp_time, "--ramp-time")
    rtol, atol = given(rtol, defaults.RTOL), given(atol, defaults.ATOL)
    _tolerances(rtol, atol)
    samples = given(samples, defaults.TRAJECTORY_SAMPLES)
    if isinstance(samples, bool) or not isinstance(samples, int) or not 2 <= samples <= MAX_SAMPLES:
        raise InputError(f"--samples must be from 2 to {MAX_SAMPLES}; got {samples}")
    theta_dot0 = given(inputs.value(theta_dot0, "--theta-dot0", "angular_speed", "deg/s"), defaults.THETA_DOT0)
    if not abs(theta_dot0) <= MAX_START_RATE:
        raise InputError(f"--theta-dot0 must be finite and at most {MAX_START_RATE:g} rad/s in magnitude; got {theta_dot0!r}")
    speeds = _profile(omega, profile, ramp_time, t_end)
    angles = options.initial_angles("--theta0", theta0)
    starts, sources_of_theta0 = _starts(items, designs, angles, speeds[0] if isinstance(speeds, tuple)
                                        else float(speeds(0.0)))
    loop = designs[0].has_loop
    if angles or not loop:  # a loop's own start is found (and kept inside the stops) with its state
        _check_starts(items, designs, starts)
    note = T_END_GIVEN if t_end is not None else T_END_DEFAULT
    windows = [_window(item) for item in items] if loop else None
    if isinstance(speeds, tuple):
        speeds = _loop_ramp(designs, windows, *speeds) if loop else whole_run_ramp(designs, *speeds, starts)
        t_end, note = speeds.end, T_END_RAMP
    if t_end is None:
        t_end = (max(_loop_t_end(d, speeds, w) for d, w in zip(designs, windows)) if loop else
                 max(default_t_end(d, speeds, a) for d, angles in zip(designs, starts) for a in angles))
        note = T_END_LOOP if loop else _undamped_note(designs, note)
    if not t_end <= MAX_TIME:
        raise InputError(f"the run would last {t_end:.3g} s, more than the {MAX_TIME:g} s allowed: give --t-end")
    if not loop:
        _check_length(designs, speeds, starts, t_end, forcing)
    count = sum(len(a) for a in starts)
    if count * samples > MAX_STORED_SAMPLES:
        raise InputError(f"{count} runs of {samples} samples are more than the {MAX_STORED_SAMPLES:.0e} samples a batch "
                         "may hold; use fewer --theta0 values or --samples")
    stops = [s.stop_limits() if isinstance(s, Spec) else None for s in items]
    runs = _loop_runs(items, designs, windows, float(speeds(0.0)), angles, theta_dot0) if loop else None
    return run_batch(designs, speeds, starts=None if loop else starts, theta0_sources=None if loop else sources_of_theta0,
                     theta_dot0=theta_dot0, t_end=t_end, t_end_source=note, rtol=rtol,
                    atol=atol, samples=samples, stops=stops, sources=sources, progress=progress, forcing=forcing,
                    phi0=phi0, loop=runs)


# -- the crankcase loop (analyses/simulation_loop.py) -------------------------------------------

def _window(item) -> tuple[float, float]:
    env = envelope(item)
    return env.theta_min, env.theta_max


def _loop_t_end(d, speeds, window) -> float:
    from ..analyses.simulation_loop import loop_t_end

    return loop_t_end(d, speeds, window)


def _loop_ramp(designs, windows, w0: float, w1: float):
    """A ramp over the whole run: RAMP_ALLOWANCES loop allowances at the final speed."""
    from ..analyses.equilibria import RAMP_ALLOWANCES
    from ..analyses.speed_profile import SpeedProfile

    final = SpeedProfile.constant(w1)
    return SpeedProfile.ramp(w0, w1, RAMP_ALLOWANCES * max(_loop_t_end(d, final, w) for d, w in zip(designs, windows)))


def _loop_runs(items, designs, windows, omega0: float, angles, theta_dot0: float):
    """The start of every loop run: θ(0) given, else the steady state at ω(0) with [operating], else θ̄; the
    pressures of the loop's steady state at ω(0) (module doc of analyses/simulation_loop.py)."""
    from ..analyses.simulation_loop import LoopRuns, loop_start

    starts = []
    for item, d, window in zip(items, designs, windows):
        with about(item):
            top = LoopSystem(d, omega0).top()
            for a in angles or []:
                if a >= top:
                    raise InputError(f"--theta0 must lie below {math.degrees(top):.4g} deg with [crankcase], where the "
                                     f"pistons would take the whole crankcase volume; got {math.degrees(a):g} deg")
            stop = item.stop_limits() if isinstance(item, Spec) else None
            try:
                starts.append([_inside(loop_start(d, omega0, window, a, theta_dot0, operating_of(item) is not None),
                                       stop) for a in (angles or [None])])
            except ValueError as e:
                raise InputError(str(e)) from None
    return LoopRuns(starts, windows)


def _inside(start, stop):
    """A loop run's start with its θ(0) kept inside the spec's stops (a given θ(0) is checked before)."""
    if stop is None or stop[0] <= start.y[0] <= stop[1]:
        return start
    y = start.y.copy()
    y[0] = min(max(y[0], stop[0]), stop[1])
    return replace(start, y=y, note=f"{start.note}; θ(0) kept inside the stops: {math.degrees(y[0]):.6g}°")
