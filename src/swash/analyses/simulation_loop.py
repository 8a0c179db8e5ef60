"""The crankcase loop in `simulate` (docs/model.md#the-loop-in-time).

A spec with [crankcase] is simulated as its loop: the states (θ, θ', Pc[, Ps]) of
:class:`~swash.model.loop.LoopSystem` under the spec's valve command, with ω(t) from the speed profile
(:class:`~swash.model.loop_drive.DrivenLoop`). The plate feels the averaged gas moment M_gas(θ; Pc, Ps):
that is the loop's own model, and the cylinders' pulses are not part of it. The loop is stiff by
construction (the plate's pair near −100 ± 400i s⁻¹ beside a crankcase time constant of seconds), so every
loop run is integrated by RODAS with the exact Jacobian: the simulation's stiffness test reads the real
parts alone (~100 s⁻¹) and would leave runs shorter than ~30 s to DOP853, whose steps the pair's
|λ| ≈ 400 s⁻¹ bounds to ~8 ms. The absolute tolerance ``atol`` [rad] holds for θ; for θ' it is ``atol``
times the plate's natural frequency at the start (the largest |λ| of the loop's Jacobian there: the pair's
error in the units of its energy, as in a step response; a tighter one on the slow drift of θ' quadruples
the steps and means nothing), for the pressures ``atol`` times Pd.

The start: θ(0) is the given one, else the loop's steady state at ω(0) when the spec has [operating] (its θ
window chooses among several), else θ̄; Pc(0) (and Ps(0)) are those of the loop's steady state at ω(0) or,
where it has none, of the slow point at θ(0): the Pc at which the plate rests there (and the Ps that
balances the suction line). :class:`LoopStart` says which.

The summary's equilibrium is the loop's stable steady state at the final speed nearest the final θ; the
tracked one is the steady state at the start followed through ω by continuation over the profile's
segments, lost where it folds or turns unstable (a Hopf point). The default end is the profile's end plus
five 2 % settling times, ln 50 τ, of the loop's slowest mode at the final speed.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..model import Design
from ..model.loop import LoopSystem
from ..model.loop_drive import DrivenLoop
from ..model.parameters import RPM
from ..numerics.steady import trace_steady
from .equilibria import DEFAULT_T_END, SETTLING_BAND, SETTLING_TIMES
from .loop.steady import LoopState, choose, slow_point, state_box, state_scale, steady_states
from .loop.sweep import DS_MAX, SWEEP_POINTS, SWEEP_TOL
from .speed_profile import SpeedProfile

TOP_MESSAGE = ("θ reached {theta:.4g}° at t = {t:.6g} s, where the crankcase volume would vanish (the loop's top: "
               "the pistons take all of Vc0)")


@dataclass(frozen=True)
class LoopStart:
    """The initial state ``y`` of one loop run and where its parts came from (``origin`` "steady state" or
    "slow point"; ``note`` in words)."""

    y: np.ndarray
    origin: str
    note: str


@dataclass(frozen=True)
class LoopRuns:
    """The loop runs of a batch: the starts of each design's runs (one per initial angle) and its θ window."""

    starts: list[list[LoopStart]]
    windows: list[tuple[float, float]]


def _bar(p: float) -> str:
    return f"{p / 1e5:.6g} bar"


def loop_start(d: Design, omega0: float, window: tuple[float, float], theta0: float | None, theta_dot0: float,
               from_steady: bool) -> LoopStart:
    """The start of a run at ω(0) = ``omega0`` (module doc); ValueError when the loop has none."""
    system = LoopSystem(d, omega0)
    found, why = steady_states(system, window)
    state = choose(found)
    at = f"{omega0 / RPM:.6g} rpm"
    if theta0 is None:
        theta0, said = (state.theta, "steady") if from_steady and state is not None else (d.theta_bar, "θ̄")
    else:
        said = "given"
    gases = ("Pc(0), Ps(0)" if system.suction_line else "Pc(0)")
    if state is not None:
        y = state.y.copy()
        y[0], y[1] = theta0, theta_dot0
        pressures = f"Pc(0) = {_bar(state.crankcase)}" + (f", Ps(0) = {_bar(state.suction)}" if system.suction_line
                                                         else "")
        if said == "steady" and theta_dot0 == 0.0:
            note = f"start: the loop's steady state at {at}, θ = {math.degrees(theta0):.6g}°, {pressures}"
        else:
            where = {"steady": "the steady state's", "θ̄": "θ̄", "given": "given"}[said]
            note = (f"start: θ(0) = {math.degrees(theta0):.6g}° ({where}), {pressures} of the loop's steady state "
                    f"at {at}")
        return LoopStart(y, "steady state", note)
    pc, ps = slow_point(system, np.array([theta0]))
    y = np.array([theta0, theta_dot0, pc[0]] + ([ps[0]] if system.suction_line else []))
    lo, hi = state_box(system)
    if not (np.all(np.isfinite(y)) and np.all(y[2:] >= lo[2:]) and np.all(y[2:] <= hi[2:])):
        raise ValueError(f"no start for the loop at {at}: it has no steady state ({why}), and no {gases} holds the "
                         f"plate at rest at θ(0) = {math.degrees(theta0):.6g}°; give --theta0 where one does")
    pressures = f"Pc(0) = {_bar(y[2])}" + (f", Ps(0) = {_bar(y[3])}" if system.suction_line else "")
    return LoopStart(y, "slow point", f"start: θ(0) = {math.degrees(theta0):.6g}°, {pressures}, where the plate rests "
                                      f"at θ(0) (the loop has no steady state at {at}: {why})")


def loop_t_end(d: Design, profile: SpeedProfile, window: tuple[float, float]) -> float:
    """The profile's end plus five 2 % settling times of the slowest mode of the loop's steady state at the
    final speed (the profile's end or DEFAULT_T_END, the longer, where it has no stable one)."""
    state = choose(steady_states(LoopSystem(d, profile.final), window)[0])
    taus = [m.time_constant for m in state.modes if m.time_constant is not None] if state is not None else []
    if state is None or not state.stable or not taus:
        return max(profile.end, DEFAULT_T_END)
    return profile.end + SETTLING_TIMES * math.log(1.0 / SETTLING_BAND) * max(taus)


def loop_system(d: Design, profile: SpeedProfile):
    """The loop of ``d`` under ω(t): the loop itself at a constant speed, else a :class:`DrivenLoop`."""
    system = LoopSystem(d, float(profile(0.0)))
    return system if profile.constant_speed else DrivenLoop(system, profile)


def integrate_loop_runs(designs: list[Design], di: np.ndarray, y0: list[np.ndarray], profile: SpeedProfile,
                        t_eval: np.ndarray, rtol: float, atol: float, progress, stop_rows=None):
    """Every loop run by RODAS (module doc), one batch per design, merged in run order; the states of a design
    without a suction line padded with NaN to the widest. With [friction] the plate sticks and slips, and on a
    stop (``stop_rows``, :class:`swash.numerics.events.Stops` per run) it rests, while the crankcase goes on
    (:mod:`swash.numerics.friction`)."""
    from ..numerics.friction import Friction
    from ..numerics.integrate import integrate_batch
    from .simulation_batch import merge, rows_of, traced_runs

    width = max(len(y) for y in y0)
    parts = []
    keys = sorted(set(int(i) for i in di))
    traced = np.isin(np.arange(len(y0)), traced_runs(len(y0)))
    for key in keys:
        d, rows = designs[key], np.flatnonzero(di == key)
        system, at_start = loop_system(d, profile), LoopSystem(d, float(profile(0.0)))
        start = np.array([y0[r] for r in rows])
        J = at_start.jac(np.zeros(len(rows)), start, np.zeros(len(rows), dtype=int))
        natural = max(float(np.max(np.abs(np.linalg.eigvals(J)))), 1.0)
        scale = np.r_[1.0, natural, np.full(start.shape[1] - 2, float(d.discharge))]
        top = at_start.top()
        res = integrate_batch(system, (0.0, float(t_eval[-1])), start, t_eval, rtol=rtol, atol=atol * scale,
                              q_limit=(np.zeros(len(rows)), np.full(len(rows), top)),
                              progress=progress if len(keys) == 1 else None, method="rodas",
                              friction=Friction(d.friction_static, d.friction_kinetic) if d.friction_static else None,
                              stops=rows_of(stop_rows, rows), trace=traced[rows])
        parts.append((rows, _padded(res, width)))
    return merge(parts, len(y0))


def _padded(res, width: int):
    """The result with its states padded by NaN columns to ``width``."""
    extra = width - res.y.shape[1]
    if extra == 0:
        return res
    from dataclasses import replace

    y = np.concatenate([res.y, np.full((res.y.shape[0], extra, res.y.shape[2]), np.nan)], axis=1)
    y_final = np.concatenate([res.y_final, np.full((len(res.y_final), extra), np.nan)], axis=1)
    return replace(res, y=y, y_final=y_final)


class HeldPlate:
    """The loop's pressures with the plate held at θ, θ' = 0: a system of the protocol (:mod:`swash.numerics.system`)
    of the states after the pair."""

    autonomous = True

    def __init__(self, loop: LoopSystem, theta: float):
        self.loop, self.theta = loop, float(theta)
        self.states = loop.states[2:]

    def full(self, y: np.ndarray) -> np.ndarray:
        """The loop's states (j, d) of pressures y (j, d − 2)."""
        pair = np.broadcast_to([self.theta, 0.0], (len(y), 2))
        return np.concatenate([pair, y], axis=1)

    def rhs(self, t, y, idx):
        return np.asarray(self.loop.rhs(t, self.full(y), idx))[:, 2:]

    def jac(self, t, y, idx):
        return np.asarray(self.loop.jac(t, self.full(y), idx))[:, 2:, 2:]


def held_rest(d: Design, omega: float, theta: float, side: float) -> np.ndarray | None:
    """The pressures (Pc, and Ps with a suction line) the loop comes to rest at with the plate on the stop at θ
    (side +1 the lower, −1 the upper) at ω, or None where it does not rest there: the pressures' steady state
    with the plate held (Newton from the slow point, :func:`swash.numerics.steady.steady_state`) must be stable
    and its moment at rest press the plate into the stop (with [friction], pull it off by no more than M_s,
    as the integrator's hold)."""
    from ..numerics.steady import steady_state

    loop = LoopSystem(d, omega)
    held = HeldPlate(loop, theta)
    lo, hi = state_box(loop)
    start = np.array([p[0] for p in slow_point(loop, np.array([theta]))][:len(held.states)])
    if not np.all(np.isfinite(start)):
        start = 0.5 * (lo[2:] + hi[2:])
    found = steady_state(held, start, scale=state_scale(loop)[2:], box=(lo[2:], hi[2:]))
    if not found.stable:
        return None
    at_rest, row, now = held.full(found.y[None]), np.zeros(1, dtype=int), np.zeros(1)
    pull = side * float(np.asarray(loop.rhs(now, at_rest, row))[0, 1])  # θ'' at rest, positive off the stop
    if d.friction_static == 0.0:
        holds = pull < 0.0
    else:  # held unless pulled off by more than M_s
        holds = pull * float(loop.inertia(now, at_rest, row)[0][0]) <= d.friction_static
    return found.y if holds else None


class LoopEquilibria:
    """The loop's steady states that the summaries of a batch are judged against (module doc); the
    interface of :class:`~swash.analyses.equilibria.EquilibriumCache`. ``windows`` maps each design's key
    to its θ window."""

    def __init__(self, profile: SpeedProfile, t_eval: np.ndarray, windows: dict[int, tuple[float, float]]):
        self.profile, self.t = profile, t_eval
        self.windows = windows
        self._states: dict = {}
        self._rests: dict = {}
        self._tracks: dict = {}

    def states(self, key: int, d: Design, omega: float) -> list[LoopState]:
        if (key, omega) not in self._states:
            self._states[key, omega] = steady_states(LoopSystem(d, omega), self.windows[key])[0]
        return self._states[key, omega]

    def _nearest_state(self, key: int, d: Design, omega: float, theta: float) -> LoopState | None:
        stable = [s for s in self.states(key, d, omega) if s.stable]
        return min(stable, key=lambda s: abs(s.theta - theta)) if stable else None

    def nearest(self, key: int, d: Design, omega: float, theta: float, stop=None, around=None) -> float | None:
        """θ of the rest at ``omega`` nearest ``theta``: a stable steady state between the ``stop`` (θ_min, θ_max),
        or a stop the loop rests on (:func:`held_rest`)."""
        lo, hi = (-math.inf, math.inf) if stop is None else stop
        rests = [s.theta for s in self.states(key, d, omega) if s.stable and lo <= s.theta <= hi]
        rests += [edge for side, edge in ((1.0, lo), (-1.0, hi))
                  if math.isfinite(edge) and self.held(key, d, omega, edge, side) is not None]
        return min(rests, key=lambda r: abs(r - theta)) if rests else None

    def held(self, key: int, d: Design, omega: float, edge: float, side: float) -> np.ndarray | None:
        """:func:`held_rest`, once per design, speed and stop for the runs of a batch."""
        if (key, omega, edge, side) not in self._rests:
            self._rests[key, omega, edge, side] = held_rest(d, omega, edge, side)
        return self._rests[key, omega, edge, side]

    def track(self, key: int, d: Design, theta0: float, n: int):
        """(θ of the tracked steady state at sample n − 1 or None, the speed and time where it was lost or None)."""
        w0 = float(self.profile(0.0))
        start = self._nearest_state(key, d, w0, theta0)
        if start is None:
            return None, w0, float(self.t[0])
        if (key, start.theta, n) not in self._tracks:
            self._tracks[key, start.theta, n] = self._follow(key, d, start, float(self.t[n - 1]))
        return self._tracks[key, start.theta, n]

    def _segments(self, t_last: float) -> list[tuple[float, float, float, float]]:
        """(t_a, ω_a, t_b, ω_b) of the profile's linear pieces up to t_last where ω changes."""
        knots = [0.0] + [float(t) for t in self.profile.t if 0.0 < t < t_last] + [t_last]
        speeds = [float(self.profile(t)) for t in knots]
        return [(knots[i], speeds[i], knots[i + 1], speeds[i + 1]) for i in range(len(knots) - 1)
                if speeds[i] != speeds[i + 1]]

    def _follow(self, key: int, d: Design, start: LoopState, t_last: float):
        y = start.y
        system = LoopSystem(d, start.omega)
        scale, box = state_scale(system), state_box(system)
        for ta, wa, tb, wb in self._segments(t_last):
            with np.errstate(all="ignore"):
                got = trace_steady(system, "omega", y, (wa, wb), scale=scale, box=box, tol=SWEEP_TOL, ds_max=DS_MAX,
                                   du_max=1.0 / (SWEEP_POINTS - 1))
            lost = [s.param for s in got.special_points] + ([float(got.param[-1])] if got.status != 0 and len(
                got.param) else [])
            if not len(got.param):
                return None, wa, ta
            if lost:
                w = float(lost[0])
                return None, w, ta + (w - wa) / (wb - wa) * (tb - ta)
            y = got.y[-1]
        return float(y[0]), None, None




def loop_gas_load(d: Design, theta: np.ndarray, crankcase: np.ndarray, suction: np.ndarray | None = None):
    """(M_gas(θ; Pc, Ps) [N·m], the mean shaft torque ⟨T⟩(θ; Ps) [N·m]) at the samples of a loop run."""
    from ..model.gas import gas_moment

    system = LoopSystem(d, 0.0)
    y = np.stack([theta, 0.0 * theta, crankcase] + ([suction] if suction is not None else []), axis=1)
    moment = gas_moment(theta, system.cycle_at(system.suction_of(y)), crankcase, 0)[0]
    return np.asarray(moment), system.output(0.0, y, None)[:, 4]


__all__ = ["LoopEquilibria", "LoopRuns", "LoopStart", "TOP_MESSAGE", "integrate_loop_runs", "loop_gas_load",
           "loop_start", "loop_system", "loop_t_end"]
