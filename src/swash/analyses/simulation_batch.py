"""Eq. 10/11 as a batch for the integrator: right-hand side, Jacobian, and the stiff runs apart.

A heavily damped design is stiff: its fast decay rate c/M2 (tens of thousands per second
for c = 20 N·m·s/rad on Table 1) would hold an explicit method to tiny steps over a run
set by the slow mode. Each run's linearisation at its start and at the equilibrium it is
heading for tells whether DOP853 would be stability-limited (``is_stiff``); those runs
go to the L-stable RODAS with the exact Jacobian, the others stay with DOP853, each
group one vectorised batch. Results are merged back in run order.

With a gas cycle the moment on θ is either its cycle average M_gas(θ; Pc) (``forcing
"averaged"``) or the forcing of the cylinders Fθ(φ(t), θ) (``"cycle"``), φ(t) = φ0 + ∫ω dt.
The forcing has kinks in φ at the dead centres and valve events: every step ends on the next
one (predicted from the state at its start, so a valve event that moves with θ is met to
within the step's change of θ), and the step is held below a quarter of the forcing period.
"""

from __future__ import annotations

from dataclasses import fields

import numpy as np

from ..model import Coefficients, Design, acceleration_terms
from ..model.equations import acceleration_jacobian
from ..model.parameters import run_limit
from .speed_profile import SpeedProfile

TERMS = ("A", "Bd", "P0", "c", "k", "theta_bar", "M")
FORCINGS = ("cycle", "averaged")
"""How the gas acts on the plate in a simulation: the cylinders' pulses, or their cycle average."""
STEPS_PER_PULSE = 4.0
"""The longest step with the cycle forcing, as a fraction of its period 2π/(n ω)."""
PHI_STEP = 1e-6
"""The step [rad] of the central difference ∂Fθ/∂φ (the stiff integrator's ∂f/∂t)."""


class Eq10Batch:
    """θ'' of eq. 10 and its Jacobian for the runs of a batch (design index ``di`` per run)."""

    def __init__(self, designs: list[Design], di: np.ndarray, profile: SpeedProfile, forcing: str = "averaged",
                 phi0: float = 0.0):
        self.coef, self.di, self.profile = Coefficients.of(designs), di, profile
        self.single = len(designs) == 1
        self.w_const = float(profile.omega[0]) if profile.constant_speed else None
        self.cycle = forcing == "cycle" and self.coef.gas is not None
        self.phi0 = phi0
        self._one = None

    def phi(self, t):
        """The shaft angle φ(t) = φ0 + ∫ω dt (piston 1 at ψ = φ)."""
        return self.phi0 + self.profile.angle(t)

    def _coef(self, rows):
        if self.single:  # one design: scalars, the fast path
            if self._one is None:
                self._one = self.coef.take(0)
            return self._one
        return self.coef.take(self.di[rows])

    def _terms(self, rows, t, theta, order: int = 0):
        """The coefficients of the rows, with M plus the gas moment for M (and its θ-derivative
        with order 1): M_gas(θ) averaged, or Fθ(φ(t), θ) of the cylinders."""
        c = self._coef(rows)
        terms = [getattr(c, name) for name in TERMS]
        if c.gas is None:
            return tuple(terms) + ((0.0,) if order else ())
        if self.cycle:
            load = c.gas.instant(self.phi(t), theta)
            gas = (load.moment, load.moment_theta)
        else:
            gas = c.gas.moment(theta, order)
        terms[-1] = terms[-1] + gas[0]
        return tuple(terms) + ((gas[1],) if order else ())

    def _speed(self, t):
        return self.w_const if self.w_const is not None else self.profile(t)

    def rhs(self, t, y, idx):
        out = np.empty_like(y)
        out[:, 0] = y[:, 1]
        out[:, 1] = acceleration_terms(y[:, 0], y[:, 1], self._speed(t), *self._terms(idx, t, y[:, 0]))
        return out

    def jac(self, t, y, idx):
        d_theta, d_theta_dot, _ = acceleration_jacobian(y[:, 0], y[:, 1], self._speed(t),
                                                        *self._terms(idx, t, y[:, 0], 1))
        J = np.zeros((len(y), 2, 2))
        J[:, 0, 1] = 1.0
        J[:, 1, 0], J[:, 1, 1] = d_theta, d_theta_dot
        return J

    def dfdt(self, t, y, idx):
        """∂f/∂t through ω(t) (for the ramps and tables of a speed profile) and, with the cycle
        forcing, through φ(t): ∂Fθ/∂φ · ω / M2, ∂Fθ/∂φ by a central difference."""
        w = self.profile(t)
        _, _, d_omega = acceleration_jacobian(y[:, 0], y[:, 1], w, *self._terms(idx, t, y[:, 0], 1))
        out = d_omega * self.profile.rate(t)
        if self.cycle:
            c = self._coef(idx)
            phi = self.phi(t)
            pulse = (c.gas.instant(phi + PHI_STEP, y[:, 0]).moment - c.gas.instant(phi - PHI_STEP, y[:, 0]).moment)
            sec2 = 1.0 / np.cos(y[:, 0]) ** 2
            out = out + pulse / (2.0 * PHI_STEP) * w / (c.A + 3.0 * c.P0 * sec2 * sec2)  # M2(θ), eq. 10
        return np.stack([np.zeros(len(y)), out], axis=1)

    def step_limit(self, t, y, idx):
        """With the cycle forcing: the time to the next kink of Fθ (dead centres and valve events
        at the current θ), so that steps end on them; φ(t + Δt) from ω and dω/dt at t."""
        c = self._coef(idx)
        dphi = c.gas.angle_to_next_kink(self.phi(t), y[:, 0])
        w, rate = self.profile(t), self.profile.rate(t)
        root = np.sqrt(np.maximum(w * w + 2.0 * rate * dphi, 0.0))
        with np.errstate(divide="ignore", invalid="ignore"):
            dt = 2.0 * dphi / (w + root)
        return np.where(np.isfinite(dt) & (dt > 0.0), dt, np.inf)

    def stiff(self, y0: np.ndarray, y_end: np.ndarray, t_end: float) -> np.ndarray:
        """The runs whose linearisation at the start or at the end makes DOP853 stability-limited."""
        from ..numerics.rosenbrock import is_stiff

        every = np.arange(len(y0))
        at_start = self.jac(np.zeros(len(y0)), y0, every)
        at_end = self.jac(np.full(len(y0), t_end), y_end, every)
        return is_stiff(at_start, (0.0, t_end)) | is_stiff(at_end, (0.0, t_end))


def pulse_period(designs: list[Design], profile: SpeedProfile) -> float | None:
    """The shortest period 2π/(n ω) of the cylinders' forcing over the run (None without gas)."""
    counts = [d.n for d in designs if d.has_gas]
    fastest = float(np.max(np.abs(profile.omega)))
    if not counts or fastest == 0.0:
        return None
    return 2.0 * np.pi / (max(counts) * fastest)


def integrate_runs(designs, di, y0, y_end, profile, t_eval, rtol, atol, stop_rows, progress, forcing="averaged",
                   phi0=0.0):
    """Integrate every run: the stiff ones with RODAS, the others with DOP853 (module doc)."""
    from ..numerics.integrate import integrate_batch

    batch = Eq10Batch(designs, di, profile, forcing, phi0)
    period = pulse_period(designs, profile) if batch.cycle else None
    max_step = np.inf if period is None else period / STEPS_PER_PULSE
    t_end = float(t_eval[-1])
    hi = np.array([run_limit(designs[i].has_followers) for i in di])
    lo = np.where([designs[i].has_gas for i in di], 0.0, -hi)  # with gas the pistons never pass TDC
    stiff = batch.stiff(y0, y_end, t_end)
    parts = []
    for rows, method in ((np.flatnonzero(~stiff), "dop853"), (np.flatnonzero(stiff), "rodas")):
        if not len(rows):
            continue
        sub = Eq10Batch(designs, di[rows], profile, forcing, phi0)
        res = integrate_batch(
            sub.rhs, (0.0, t_end), y0[rows], t_eval, rtol=rtol, atol=atol, stops=_rows_of(stop_rows, rows),
            q_limit=(lo[rows], hi[rows]), progress=progress, method=method, max_step=max_step,
            jac=sub.jac, dfdt=None if profile.constant_speed and not sub.cycle else sub.dfdt,
            step_limit=sub.step_limit if sub.cycle else None)
        parts.append((rows, res))
    return merge(parts, len(y0)), stiff


def _rows_of(stops, rows):
    if stops is None:
        return None
    from ..numerics.integrate import Stops

    return Stops(*(np.asarray(getattr(stops, f.name))[rows] for f in fields(stops)))


def merge(parts, m: int):
    """One BatchResult from those of groups of runs (``parts``: (rows, result)), in run order."""
    from ..numerics.integrate import BatchResult

    if len(parts) == 1 and np.array_equal(parts[0][0], np.arange(m)):
        return parts[0][1]
    first = parts[0][1]
    y = np.empty((m,) + first.y.shape[1:])
    out = {name: np.empty(m, dtype=getattr(first, name).dtype) for name in ("n_valid", "t_final", "status", "nsteps",
                                                                          "nrejected")}
    y_final = np.empty((m, first.y_final.shape[1]))
    message, impacts, sticking = [""] * m, [], []
    for rows, res in parts:
        y[rows], y_final[rows] = res.y, res.y_final
        for name in out:
            out[name][rows] = getattr(res, name)
        for r, text in zip(rows, res.message):
            message[r] = text
        impacts += [type(i)(int(rows[i.trajectory]), i.t, i.q, i.q_dot_before, i.q_dot_after, i.stop) for i in res.impacts]
        sticking += [(int(rows[j]), a, b) for j, a, b in res.sticking]
    impacts.sort(key=lambda i: (i.trajectory, i.t))
    return BatchResult(t=first.t, y=y, message=message, impacts=impacts, sticking=sorted(sticking),
                       nfev=sum(res.nfev for _, res in parts), y_final=y_final, **out)
