"""Eq. 10/11 as a batch for the integrator: right-hand side, Jacobian, and the stiff runs apart.

A heavily damped design is stiff: its fast decay rate c/M2 (tens of thousands per second
for c = 20 N·m·s/rad on Table 1) would hold an explicit method to tiny steps over a run
set by the slow mode. Each run's linearisation at its start and at the equilibrium it is
heading for tells whether DOP853 would be stability-limited (``is_stiff``); those runs
go to the L-stable RODAS with the exact Jacobian, the others stay with DOP853, each
group one vectorised batch. Results are merged back in run order.
"""

from __future__ import annotations

from dataclasses import fields

import numpy as np

from ..model import Coefficients, Design, acceleration_terms
from ..model.equations import acceleration_jacobian
from ..model.parameters import run_limit
from .speed_profile import SpeedProfile

TERMS = ("A", "Bd", "P0", "c", "k", "theta_bar", "M")


class Eq10Batch:
    """θ'' of eq. 10 and its Jacobian for the runs of a batch (design index ``di`` per run)."""

    def __init__(self, designs: list[Design], di: np.ndarray, profile: SpeedProfile):
        self.coef, self.di, self.profile = Coefficients.of(designs), di, profile
        self.single = len(designs) == 1
        self.w_const = float(profile.omega[0]) if profile.constant_speed else None

    def _coef(self, rows):
        return self.coef.take(0 if self.single else self.di[rows])  # one design: scalars, the fast path

    def _terms(self, rows, theta, order: int = 0):
        """The coefficients of the rows, with M + M_gas(θ) for M (and M_gas'(θ) with order 1)."""
        c = self._coef(rows)
        terms = [getattr(c, name) for name in TERMS]
        if c.gas is None:
            return tuple(terms) + ((0.0,) if order else ())
        gas = c.gas.moment(theta, order)
        terms[-1] = terms[-1] + gas[0]
        return tuple(terms) + ((gas[1],) if order else ())

    def _speed(self, t):
        return self.w_const if self.w_const is not None else self.profile(t)

    def rhs(self, t, y, idx):
        acc = acceleration_terms(y[:, 0], y[:, 1], self._speed(t), *self._terms(idx, y[:, 0]))
        return np.stack([y[:, 1], acc], axis=1)

    def jac(self, t, y, idx):
        d_theta, d_theta_dot, _ = acceleration_jacobian(y[:, 0], y[:, 1], self._speed(t), *self._terms(idx, y[:, 0], 1))
        J = np.zeros((len(y), 2, 2))
        J[:, 0, 1] = 1.0
        J[:, 1, 0], J[:, 1, 1] = d_theta, d_theta_dot
        return J

    def dfdt(self, t, y, idx):
        """∂f/∂t through ω(t) (for the ramps and tables of a speed profile)."""
        _, _, d_omega = acceleration_jacobian(y[:, 0], y[:, 1], self.profile(t), *self._terms(idx, y[:, 0], 1))
        return np.stack([np.zeros(len(y)), d_omega * self.profile.rate(t)], axis=1)

    def stiff(self, y0: np.ndarray, y_end: np.ndarray, t_end: float) -> np.ndarray:
        """The runs whose linearisation at the start or at the end makes DOP853 stability-limited."""
        from ..numerics.rosenbrock import is_stiff

        every = np.arange(len(y0))
        at_start = self.jac(np.zeros(len(y0)), y0, every)
        at_end = self.jac(np.full(len(y0), t_end), y_end, every)
        return is_stiff(at_start, (0.0, t_end)) | is_stiff(at_end, (0.0, t_end))


def integrate_runs(designs, di, y0, y_end, profile, t_eval, rtol, atol, stop_rows, progress):
    """Integrate every run: the stiff ones with RODAS, the others with DOP853 (module doc)."""
    from ..numerics.integrate import integrate_batch

    batch = Eq10Batch(designs, di, profile)
    t_end = float(t_eval[-1])
    hi = np.array([run_limit(designs[i].has_followers) for i in di])
    lo = np.where([designs[i].has_gas for i in di], 0.0, -hi)  # with gas the pistons never pass TDC
    stiff = batch.stiff(y0, y_end, t_end)
    parts = []
    for rows, method in ((np.flatnonzero(~stiff), "dop853"), (np.flatnonzero(stiff), "rodas")):
        if not len(rows):
            continue
        sub = Eq10Batch(designs, di[rows], profile)
        res = integrate_batch(
            sub.rhs, (0.0, t_end), y0[rows], t_eval, rtol=rtol, atol=atol, stops=_rows_of(stop_rows, rows),
            q_limit=(lo[rows], hi[rows]), progress=progress, method=method,
            jac=sub.jac, dfdt=None if profile.constant_speed else sub.dfdt)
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
