"""What a run's transient did: the overshoot past the equilibrium it ends at, and the settled
ripple under the cylinders' pulses (docs/model.md#time-simulation).

Overshoot: the largest excursion of θ past the final equilibrium θ_eq, on the far side from θ0,
over the whole run (a speed profile included: the stroke went that far beyond where it ends),
beyond the band the plate rides when settled (half of it, the last revolution's extreme on that
side, with the cycle forcing) and beyond the run's numerical noise (NOISE_TOLERANCES integration
tolerances, atol + rtol |θ_eq|). It is given in rad and as a fraction of the change |θ_eq − θ0|
(None when the run starts at its equilibrium: there is no change to be a fraction of).

Ripple: with the cycle forcing, θ over the last two whole revolutions at the final speed is
integrated again from the run's state at their start, with the run's tolerances, landing on
every dead centre and valve event (:func:`swash.numerics.variational.integrate_variational`),
and its extremes are located on that dense output (not on samples). The ripple is max − min of
the last revolution when the two revolutions agree (their extremes within SETTLED_RIPPLE of the
ripple, or the noise); otherwise the run has not settled and no ripple is given.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

NOISE_TOLERANCES = 10.0
"""An excursion within this many integration tolerances (atol + rtol |θ|) is numerical noise."""
SETTLED_RIPPLE = 1e-3
"""Two revolutions are the same orbit when their extremes agree to this fraction of the ripple."""
REVOLUTIONS = 2
"""Whole revolutions at the final speed the ripple is judged on."""


def noise_floor(theta: float, rtol: float, atol: float) -> float:
    """The smallest excursion [rad] that is not the integration's noise at θ."""
    return NOISE_TOLERANCES * (atol + rtol * abs(theta))


@dataclass(frozen=True)
class Overshoot:
    """How far θ went past θ_eq (rad, ≥ 0) and that as a fraction of |θ_eq − θ0| (None at no change)."""

    angle: float
    fraction: float | None


def overshoot(theta: np.ndarray, theta0: float, equilibrium: float, floor: float,
              band: tuple[float, float] | None = None) -> Overshoot:
    """The overshoot (module doc) of samples ``theta`` from ``theta0`` to ``equilibrium``; ``band`` the
    settled extremes (lo, hi) of the ripple about it, if any; ``floor`` the noise (:func:`noise_floor`)."""
    change = equilibrium - theta0
    theta = np.asarray(theta, dtype=float)
    sides = [1.0] if change > floor else [-1.0] if change < -floor else [1.0, -1.0]
    angle = 0.0
    for s in sides:
        edge = 0.0 if band is None else max(0.0, s * ((band[1] if s > 0 else band[0]) - equilibrium))
        past = float(np.max(s * (theta - equilibrium))) - edge
        angle = max(angle, past)
    angle = angle if angle > floor else 0.0
    return Overshoot(angle, angle / abs(change) if abs(change) > floor else None)


@dataclass(frozen=True)
class Ripple:
    """θ's extremes over the last revolution (rad) and whether the revolution before had the same."""

    lo: float
    hi: float
    settled: bool
    reason: str

    @property
    def value(self) -> float | None:
        return self.hi - self.lo if self.settled else None


def settled_ripple(traj, rtol: float, atol: float) -> Ripple | None:
    """The ripple of a finished run under the cycle forcing (module doc); None without one."""
    run = traj.run
    w = run.profile.final
    if run.forcing != "cycle" or w == 0.0 or traj.summary.status != "finished":
        return None
    revolution = 2.0 * math.pi / abs(w)
    t_end = float(traj.t[-1])
    start = t_end - REVOLUTIONS * revolution
    if start < max(run.profile.end, 0.0):
        where = "the speed profile ends" if run.profile.end > 0.0 else "the run starts"
        return Ripple(math.nan, math.nan, False, f"the run ends less than {REVOLUTIONS} revolutions after {where}")
    i = int(np.argmin(np.abs(traj.t - start)))
    t0 = float(traj.t[i])
    if traj.t[i] < run.profile.end:
        i += 1
        t0 = float(traj.t[i])
    state = (float(traj.theta[i]), float(traj.theta_dot[i]))
    phi = float(run.phi(t0))
    span = (t_end - t0) / REVOLUTIONS
    extremes = []
    for _ in range(REVOLUTIONS):
        flow = _revolution(traj.design, w, phi, state, span, rtol, atol)
        if not flow.success:
            return Ripple(math.nan, math.nan, False, f"the last revolutions could not be integrated again: {flow.message}")
        _, lo, _, hi = flow.extrema(0)
        extremes.append((lo, hi))
        state, phi = (float(flow.y[0]), float(flow.y[1])), phi + w * span
    (lo0, hi0), (lo1, hi1) = extremes
    stops = traj.stops
    if stops is not None and not (stops[0] < min(lo0, lo1) and max(hi0, hi1) < stops[1]):
        return Ripple(lo1, hi1, False, "the plate touches a stop in the last revolutions")
    tol = SETTLED_RIPPLE * (hi1 - lo1) + noise_floor(hi1, rtol, atol)
    if abs(lo1 - lo0) > tol or abs(hi1 - hi0) > tol:
        change = max(abs(lo1 - lo0), abs(hi1 - hi0))
        return Ripple(lo1, hi1, False, f"not settled: the extremes of the last two revolutions differ by "
                                       f"{math.degrees(change):.3g}° (ripple {math.degrees(hi1 - lo1):.3g}°)")
    return Ripple(lo1, hi1, True, "")


def _revolution(d, omega: float, phi: float, state, span: float, rtol: float, atol: float):
    """One revolution of θ under the cycle forcing from ``state`` at shaft angle ``phi``, landing on the
    dead centres (breakpoints) and the valve openings (switches)."""
    from ..model.plate import ConstantSpeed, PlateSystem
    from ..numerics.variational import integrate_variational
    from .periodic import Plate

    fun, _, switches = PlateSystem([d], speed=ConstantSpeed(omega), forcing="cycle", phi0=phi).point(0)
    pulse = 2.0 * math.pi / (d.n * abs(omega))
    shift = phi / omega
    marks = sorted({float((b - shift) % pulse) for b in Plate.of(d).breakpoints(abs(omega))})
    breaks = [m + k * pulse for k in range(int(span / pulse) + 2) for m in marks]
    breaks = [b for b in breaks if 0.0 < b < span * (1.0 - 1e-12)]
    return integrate_variational(fun, None, (0.0, span), state, breakpoints=breaks, rtol=rtol, atol=atol,
                                 variational=False, switches=switches)
