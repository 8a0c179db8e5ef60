"""Time simulation of eq. 10/11 for batches of designs and initial states.

The swash plate layer over :mod:`swash.numerics.integrate`: the right-hand side built
from each design's coefficients under a speed profile ω(t), stroke stops, and the summary
an engineer reads (settling, overshoot, the equilibrium the run ends on and whether it
left the branch it started on; see :mod:`.equilibria`).
"""

from __future__ import annotations

import math

import numpy as np

from ..model import Design
from ..model.parameters import FOLLOWER_THETA_LIMIT, RUN_TURNS_LIMIT
from .equilibria import SETTLING_BAND, Equilibria, EquilibriumCache, default_t_end
from .results import Source
from .simulation_batch import FORCINGS, integrate_runs, pulse_period
from .simulation_loop import TOP_MESSAGE, LoopEquilibria, LoopRuns, LoopStart, integrate_loop_runs, loop_t_end
from .simulation_result import Run, Summary, Trajectory, trajectory_table
from .speed_profile import SpeedProfile
from .transient import noise_floor, overshoot, ripple_window

STATUS_WORDS = {0: "finished", 1: "model limit", -1: "failed"}
LIMIT_MESSAGE = (f"|θ| reached {math.degrees(FOLLOWER_THETA_LIMIT):.3g}° at t = {{t:.6g}} s: sec⁴θ grows without "
                 "bound, eq. 10 no longer holds")
TURNS_MESSAGE = (f"|θ| passed {RUN_TURNS_LIMIT} turns of the plate at t = {{t:.6g}} s: the moment overwhelms the "
                 "spring, no mechanism winds that far")
TAIL_REVOLUTIONS = 3
"""With the cycle forcing the output grid adds a fine grid over the last revolutions: the ripple."""
POINTS_PER_PULSE = 50
"""Points per period of the cylinders' forcing on that fine grid."""
ZERO_STROKE_MESSAGE = ("θ reached 0° (zero stroke) at t = {t:.6g} s: the pistons would pass top dead centre, "
                       "the gas cycle holds for θ >= 0 only")


def output_grid(designs: list[Design], profile: SpeedProfile, t_end: float, samples: int,
                forcing: str | None) -> tuple[np.ndarray, float | None]:
    """The sample times: a uniform grid of ``samples`` points, with the cycle forcing joined by
    POINTS_PER_PULSE points per pulse over the last TAIL_REVOLUTIONS revolutions (and its start)."""
    uniform = np.linspace(0.0, t_end, samples)
    period = pulse_period(designs, profile) if forcing == "cycle" else None
    if period is None or profile.final == 0.0:
        return uniform, None
    start = max(0.0, t_end - TAIL_REVOLUTIONS * 2.0 * math.pi / abs(profile.final))
    count = int(math.ceil((t_end - start) / period * POINTS_PER_PULSE)) + 1
    return np.union1d(uniform, np.linspace(start, t_end, count)), start



def summarise(d: Design, key: int, cache: Equilibria, t, theta, omega, theta0: float, status: str,
              message: str, impacts: int, t_settle_from: float, stop=None) -> Summary:
    """The summary of one run (see :class:`Summary`)."""
    eq = cache.nearest(key, d, float(omega[-1]), float(theta[-1]), stop, (float(theta.min()), float(theta.max())))
    tracked, lost_w, lost_t = cache.track(key, d, theta0, len(t))
    settling = None
    if eq is not None and status == "finished":
        settling = settling_time(t, np.abs(theta - eq), SETTLING_BAND * max(abs(eq - theta0), math.radians(1.0)),
                                 t_settle_from)
    settled = settling is not None
    on_tracked = bool(settled and tracked is not None and abs(tracked - eq) < 1e-6)
    return Summary(
        final_theta=float(theta[-1]), min_theta=float(theta.min()), max_theta=float(theta.max()),
        overshoot=None, settling_time=settling, equilibrium=eq, tracked=tracked,
        branch_lost_speed=lost_w, branch_lost_time=lost_t, settled=settled, on_tracked_branch=on_tracked,
        status=status, message=message, impacts=impacts,
    )


def _stop_rows(stops, di):
    from ..numerics.integrate import Stops

    if stops is None or all(s is None for s in stops):
        return None
    per = [stops[i] if stops[i] is not None else (-np.inf, np.inf, 0.0) for i in di]
    return Stops(*(np.array(col, dtype=float) for col in zip(*per)))


def _heading(designs, runs, profile, cache: EquilibriumCache) -> np.ndarray:
    """Where each run is heading: the stable equilibrium at the final speed nearest its start
    (the roots found once per design and scan window, shared by its runs and their summaries)."""
    out = []
    for i, th in runs:
        eq = cache.nearest(i, designs[i], profile.final, th)
        out.append([th if eq is None else eq, 0.0])
    return np.array(out, dtype=float)


def simulate(
    designs: list[Design],
    profile: SpeedProfile,
    *,
    theta0: list[float] | None = None,
    starts: list[list[float]] | None = None,
    theta0_sources: list[str] | None = None,
    theta_dot0: float = 0.0,
    t_end: float | None = None,
    t_end_source: str = "given",
    rtol: float = 1e-8,
    atol: float = 1e-10,
    samples: int = 2001,
    stops: list[tuple[float, float, float] | None] | None = None,
    sources: list[Source] | None = None,
    progress=None,
    forcing: str | None = None,
    phi0: float = 0.0,
    loop: LoopRuns | None = None,
) -> list[Trajectory]:
    """Integrate eq. 10/11 for every (design, θ0) pair in one vectorised batch.

    θ0 is ``theta0`` for every design, or ``starts`` per design (``theta0_sources`` saying where each
    came from), else each design's θ̄; ``stops`` gives (θ_min, θ_max, e) per design.
    With followers and no stops a run ends when |θ| reaches 89.9° (the model's limit).
    With a gas cycle ``forcing`` is "cycle" (the cylinders' pulses, φ(t) = φ0 + ∫ω dt) or
    "averaged" (M_gas(θ; Pc)); the designs of one batch all have gas or none has. With ``loop`` (designs
    with a crankcase loop, all of them) each run integrates the loop from its start (:mod:`.simulation_loop`).
    """
    if forcing is not None and forcing not in FORCINGS:
        raise ValueError(f"forcing must be one of {FORCINGS}; got {forcing!r}")
    loop_starts = [] if loop is None else [s for per_design in loop.starts for s in per_design]
    runs = _runs(designs, theta0, starts, loop)
    di = np.array([i for i, _ in runs])
    if t_end is None:
        t_end = _default_t_end(designs, profile, runs, loop)
    gas = any(d.has_gas for d in designs)
    forcing = "averaged" if loop is not None else (forcing or "cycle") if gas else None
    t_eval, ripple_from = output_grid(designs, profile, float(t_end), samples, forcing)
    y0 = np.array([[th, theta_dot0] for _, th in runs], dtype=float)
    stop_rows = _stop_rows(stops, di)
    cache: Equilibria
    if loop is not None:
        cache = loop_cache = LoopEquilibria(profile, t_eval, dict(enumerate(loop.windows)))
        res = integrate_loop_runs(designs, di, [s.y for s in loop_starts], profile, t_eval, rtol, atol, progress,
                                  stop_rows)
        stiff = np.ones(len(runs), dtype=bool)
    else:
        cache = EquilibriumCache(profile, t_eval)
        res, stiff = integrate_runs(designs, di, y0, _heading(designs, runs, profile, cache), profile, t_eval, rtol,
                                    atol, stop_rows, progress, forcing or "averaged", phi0,
                                    ripple_window(profile, float(t_end), forcing))
    batch = Run(profile, float(t_end), t_end_source, forcing, float(phi0), ripple_from, rtol, atol)
    omega = profile(res.t)
    impacts_of, sticking_of, holds_of, reversals_of = _events_by_run(res)
    out = []
    for r, (key, th0) in enumerate(runs):
        d = designs[key]
        n = int(res.n_valid[r])
        t, theta, theta_dot = res.t[:n], res.y[r, 0, :n], res.y[r, 1, :n]
        impacts = impacts_of.get(r, [])
        status, message = _end_words(res, r, d, loop is not None)
        stop = _run_stop(stop_rows, r)
        summary = summarise(d, key, cache, t, theta, omega[:n], th0, status, message, len(impacts), profile.end, stop)
        summary.final_theta = float(res.y_final[r, 0])  # the state where the run ended, an event's included
        if loop is not None:
            pressures, theta0_source = _loop_samples(res, r, n, d, loop_starts[r]), loop_starts[r].note
            _settled_on_stop(summary, loop_cache.held, key, d, float(omega[n - 1]), stop, t, pressures["crankcase"],
                             profile.end)
        else:
            pressures = {}
            theta0_source = theta0_sources[key] if theta0_sources else ("given" if theta0 is not None else "θ̄")
        traj = Trajectory(d, th0, float(y0[r, 1]) if loop is None else float(loop_starts[r].y[1]), t, theta,
                          theta_dot, omega[:n], summary, batch, impacts, sticking_of.get(r, []), stop,
                          sources[key] if sources else Source(), "rodas" if stiff[r] else "dop853",
                          holds_of.get(r, []), reversals_of.get(r, []), theta0_source=theta0_source,
                          trace=res.traces.get(r), **pressures)
        _overshoot(traj)
        out.append(traj)
    return out


def _runs(designs: list[Design], theta0: list[float] | None, starts: list[list[float]] | None,
          loop: LoopRuns | None) -> list[tuple[int, float]]:
    """(design index, θ0) of every run: the loop's starts, else ``starts`` per design, ``theta0`` for every
    design, or each design's θ̄."""
    if loop is not None:
        return [(i, float(s.y[0])) for i, per_design in enumerate(loop.starts) for s in per_design]
    if starts is None:
        starts = [list(theta0) if theta0 is not None else [d.theta_bar] for d in designs]
    return [(i, th) for i in range(len(designs)) for th in starts[i]]


def _default_t_end(designs: list[Design], profile: SpeedProfile, runs: list[tuple[int, float]],
                   loop: LoopRuns | None) -> float:
    """The end time when none is given: the longest the runs need to settle (:func:`.equilibria.default_t_end`,
    a loop's :func:`.simulation_loop.loop_t_end`)."""
    if loop is not None:
        return max(loop_t_end(d, profile, w) for d, w in zip(designs, loop.windows))
    return max(default_t_end(designs[i], profile, th) for i, th in runs)


def _events_by_run(res) -> tuple[dict[int, list], dict[int, list], dict[int, list], dict[int, list]]:
    """The batch's impacts, sticking intervals (t_start, t_end), friction holds (t_start, t_end, θ) and
    reversals (t, θ), each grouped by run."""
    impacts_of: dict[int, list] = {}
    for imp in res.impacts:
        impacts_of.setdefault(imp.trajectory, []).append(imp)
    sticking_of: dict[int, list] = {}
    for j, a, b in res.sticking:
        sticking_of.setdefault(j, []).append((a, b))
    holds_of: dict[int, list] = {}
    for j, a, b, q in res.holds:
        holds_of.setdefault(j, []).append((a, b, q))
    reversals_of: dict[int, list] = {}
    for j, a, q in res.reversals:
        reversals_of.setdefault(j, []).append((a, q))
    return impacts_of, sticking_of, holds_of, reversals_of


def _end_words(res, r: int, d: Design, loop: bool) -> tuple[str, str]:
    """(status, message) of run r: how it ended, and at a model limit which one (zero stroke, the loop's top,
    the followers' 89.9° or the plate's turns)."""
    status = STATUS_WORDS[int(res.status[r])]
    message = res.message[r] if res.status[r] != 0 else ""
    if res.status[r] == 1:
        at_zero = d.has_gas and res.y_final[r, 0] <= 0.0
        message = (ZERO_STROKE_MESSAGE if at_zero else TOP_MESSAGE if loop else LIMIT_MESSAGE
                   if d.has_followers else TURNS_MESSAGE).format(t=res.t_final[r],
                                                                theta=math.degrees(res.y_final[r, 0]))
    return status, message


def _run_stop(stop_rows, r: int) -> tuple[float, float] | None:
    """Run r's stops (θ_min, θ_max), None without any."""
    stop = None if stop_rows is None else (float(stop_rows.lo[r]), float(stop_rows.hi[r]))
    if stop is not None and not (math.isfinite(stop[0]) or math.isfinite(stop[1])):
        return None
    return stop


def settling_time(t, err, band: float, t_from: float) -> float | None:
    """When ``err`` (at the samples t) enters ``band`` for good, counted from t_from; None when it ends outside."""
    if err[-1] > band:
        return None
    after = t >= t_from
    outside = np.flatnonzero(after & (err > band))
    return float(t[outside[-1] + 1]) if len(outside) else float(t[np.argmax(after)])


def _settled_on_stop(s: Summary, held, key: int, d: Design, omega: float, stop, t, crankcase, t_settle_from: float) -> None:
    """A loop run that ends resting on a stop: θ is held there from the moment the plate arrives, so the run
    has settled only when Pc has too, within SETTLING_BAND of its change (at least 1 % of the rest's Pc) of
    the pressure the loop rests at with the plate held (``held``: :meth:`.simulation_loop.LoopEquilibria.held`)."""
    if not s.settled or stop is None or s.equilibrium not in stop:
        return
    rest = held(key, d, omega, s.equilibrium, 1.0 if s.equilibrium == stop[0] else -1.0)
    if rest is None:  # the summary's rest on a stop is one the loop rests on: not reached
        return
    target = float(rest[0])
    band = SETTLING_BAND * max(abs(target - float(crankcase[0])), 0.01 * abs(target))
    pc_settling = settling_time(t, np.abs(crankcase - target), band, t_settle_from)
    if pc_settling is None:
        s.settled, s.settling_time, s.on_tracked_branch = False, None, False
    elif s.settling_time is not None:
        s.settling_time = max(s.settling_time, pc_settling)


def _loop_samples(res, r: int, n: int, d: Design, start: LoopStart) -> dict:
    """A loop run's pressures at its n samples, where it started and the state where it ended."""
    return {"crankcase": res.y[r, 2, :n], "suction": res.y[r, 3, :n] if d.has_suction_line else None,
            "start": start, "final_state": res.y_final[r, :len(start.y)]}


def _overshoot(traj: Trajectory) -> None:
    """The summary's overshoot (:func:`.transient.overshoot`): past the equilibrium, beyond the settled ripple."""
    s = traj.summary
    if s.equilibrium is None:
        return
    ripple = traj.settled_ripple
    band = (ripple.lo, ripple.hi) if ripple is not None and ripple.settled else None
    o = overshoot(traj.theta, traj.theta0, s.equilibrium, noise_floor(s.equilibrium, traj.run.rtol, traj.run.atol),
                  band)
    s.overshoot, s.overshoot_angle = o.fraction, o.angle


__all__ = ["Run", "Summary", "Trajectory", "simulate", "summarise", "trajectory_table"]
