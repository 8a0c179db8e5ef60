"""Step responses of the crankcase loop (docs/model.md#step-responses).

From the steady state at U0 one input (the valve command, as a rule) jumps to U1 at t = 0. The loop
is stiff: the plate's poles lie near −100 ± 400i s⁻¹, the crankcase's near −0.4 s⁻¹, so the run is
integrated by the L-stable RODAS with the system's exact Jacobian (:func:`~swash.numerics.integrate.integrate_batch`,
``method="rodas"``), whose steps follow the slow gas and not the plate's stability limit. With the
plate taken quasi-static (:class:`~swash.numerics.system.QuasiStatic`) θ follows Pc (and Ps) through
the plate's static balance and only the gas states are integrated.

Figures of the displacement D(t) against the change ΔD = D1 − D0 to the steady state at U1: the
10-90 % rise time t90 − t10 (first crossings), the 2 % settling time (the last time |D − D1| exceeds
0.02 |ΔD|; none when it still does at the end), and the overshoot, the largest excursion beyond D1 in
the direction of the change, over |ΔD| (and in m³/rev). The final state of the run is set against the
steady state at U1, found by Newton from it. With [friction] the plate sticks and slips (dry friction on
the stiff stepper, :mod:`swash.numerics.friction`: while it sticks the crankcase goes on) and comes to
rest inside the band, on or past the edge its motion reached: the figures are against that rest, and the
final state is set against the edge's steady state at U1 (the destroke edge when the displacement fell,
the upstroke edge when it rose).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ...model.loop import LoopSystem
from ...numerics.friction import Friction
from ...numerics.integrate import integrate_batch
from ...numerics.system import QuasiStatic
from .steady import LoopState, choose, polish, state_scale, steady_states
from .sweep import edge_system

PLATES = ("dynamic", "quasi-static")
SAMPLES = {"dynamic": 2001, "quasi-static": 801}
"""Samples of the run (the quasi-static plate solves its balance at each one)."""
RTOL = 1e-8
ATOL_SCALE = 0.1
"""The absolute tolerance of each state is RTOL times ATOL_SCALE times its scale: 1 rad for θ, Pd for the
pressures and, for θ', 1 rad times the plate's natural frequency at U0 (the pair's error in the units
of its energy: θ' of the slow drift is tiny, and no tighter tolerance on it means anything)."""
TIME_CONSTANTS = 10.0
"""Without --t-end the run lasts this many of the slowest time constants at U0 and at U1."""
RISE, SETTLE = (0.1, 0.9), 0.02


@dataclass(frozen=True)
class StepResponse:
    """A step of input ``param`` from ``start`` to ``stop`` at t = 0 (module doc), SI. ``t`` (k,), the full
    states ``y`` (k, d) and the system's outputs (k, 5) at each sample; ``initial`` and ``target`` the
    steady states at U0 and U1; ``final`` the run's last state."""

    param: str
    start: float
    stop: float
    plate: str
    t_end: float
    t: np.ndarray
    y: np.ndarray
    outputs: np.ndarray
    initial: LoopState
    target: LoopState | None
    final: np.ndarray
    rise_time: float | None
    settling_time: float | None
    overshoot: float | None
    overshoot_volume: float | None
    steps: int
    rejected: int
    status: str
    message: str

    @property
    def stable(self) -> bool:
        return self.status == "ok" and self.target is not None and self.target.stable


def _crossing(t: np.ndarray, x: np.ndarray, level: float) -> float | None:
    """The first time x(t) reaches ``level`` (x starting below it), linear between samples."""
    above = np.flatnonzero(x >= level)
    if not above.size:
        return None
    k = int(above[0])
    if k == 0:
        return float(t[0])
    return float(t[k - 1] + (level - x[k - 1]) * (t[k] - t[k - 1]) / (x[k] - x[k - 1]))


def step_figures(t: np.ndarray, x: np.ndarray, x0: float, x1: float) -> tuple:
    """(rise time, settling time, overshoot / |ΔD|, overshoot) of the response x(t) from x0 toward x1."""
    change = x1 - x0
    if not abs(change) > 1e-12 * max(abs(x0), abs(x1), 1e-300):
        return None, None, None, None
    s = (x - x0) / change  # 0 → 1 in the direction of the change
    t10, t90 = (_crossing(t, s, level) for level in RISE)
    rise = None if t10 is None or t90 is None else t90 - t10
    outside = np.flatnonzero(np.abs(s - 1.0) > SETTLE)
    if not outside.size:
        settle = float(t[0])
    elif outside[-1] == len(t) - 1:
        settle = None
    else:
        k = int(outside[-1])
        level = 1.0 + SETTLE if s[k] > 1.0 else 1.0 - SETTLE
        settle = float(t[k] + (level - s[k]) * (t[k + 1] - t[k]) / (s[k + 1] - s[k]))
    beyond = max(float(np.max(s)) - 1.0, 0.0)
    if beyond * abs(change) <= 10.0 * RTOL * max(abs(x0), abs(x1)):  # below the run's noise: none
        beyond = 0.0
    return rise, settle, beyond, beyond * abs(change)


def _t_end(states: list[LoopState | None]) -> float:
    taus = [m.time_constant for s in states if s is not None for m in s.modes if m.time_constant is not None]
    return TIME_CONSTANTS * max(taus) if taus else 10.0


def step_response(system: LoopSystem, param: str, start: float, stop: float, window: tuple[float, float],
                  t_end: float | None = None, plate: str = "dynamic") -> StepResponse | str:
    """The step of ``param`` from ``start`` to ``stop`` (module doc), or why it cannot be run."""
    before, after = system.with_inputs(**{param: start}), system.with_inputs(**{param: stop})
    found, why = steady_states(before, window)
    initial = choose(found)
    if initial is None:
        return f"no steady state at {param} = {start:.9g} to start from: {why}"
    expected = choose(steady_states(after, window)[0])
    t_end = _t_end([initial, expected]) if t_end is None else float(t_end)
    t = np.linspace(0.0, t_end, SAMPLES[plate])
    scale = state_scale(system)
    scale[1] = max(abs(m.eigenvalue) for m in initial.modes)
    d = system.design
    friction = Friction(d.friction_static, d.friction_kinetic) if d.friction_static else None
    if plate == "dynamic":
        run = integrate_batch(after, (0.0, t_end), initial.y[None, :], t, rtol=RTOL, atol=RTOL * ATOL_SCALE * scale,
                              method="rodas", friction=friction)
        y = run.y[0].T
        final = run.y_final[0]
    else:
        reduced = QuasiStatic(after, initial.theta)
        run = integrate_batch(reduced, (0.0, t_end), initial.y[None, 2:], t, rtol=RTOL,
                              atol=RTOL * ATOL_SCALE * scale[2:], method="rodas")
        y = np.array([reduced.full_state(s) for s in run.y[0].T])
        final = reduced.full_state(run.y_final[0])
    outputs = after.output(0.0, y, None)
    if not run.success:
        return f"the integration failed: {run.message[0]}"
    if friction is None:
        target = polish(after, final, window)
    else:  # the band's edge the motion reached (sweep.band_edges); the plate may stick short of it or past it
        target = polish(edge_system(after, 1 if outputs[-1, 3] < initial.displacement else -1), final, window)
    x1 = outputs[-1, 3] if target is None or friction is not None else target.displacement
    rise, settle, over, over_volume = step_figures(t, outputs[:, 3], initial.displacement, x1)
    status, message = "ok", f"{param} from {start:.6g} to {stop:.6g} at t = 0, {plate} plate, {t_end:.4g} s"
    if friction is not None and run.holds:
        message += (f"; the plate sticks at θ = {np.degrees(final[0]):.5g}° from t = {run.holds[-1][1]:.4g} s (the figures "
                    "are against that rest)")
    if target is None:
        status, message = "unsettled", message + "; no steady state at the end of the run (the figures are against " \
                                                 "its last state)"
    return StepResponse(param, start, stop, plate, t_end, t, y, outputs, initial, target, final, rise, settle, over,
                        over_volume, int(run.nsteps[0]), int(run.nrejected[0]), status, message)
