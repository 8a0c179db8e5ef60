"""Mechanical stops and a limit on component 0 of a batch: impacts, sticking, release (and the resting
rows of dry friction, :mod:`.friction`, which share the probing).

Crossings of a stop (or of a limit) are located on the stepper's dense output by
multisection to below one ulp. An impact maps q' → −e q'; the row comes to rest on the
stop instead when the acceleration at rest presses it into the stop and the next bounce
would rise less than the position tolerance (no Zeno chatter). A resting row of the pair alone
is frozen and probes its acceleration, released when it reverses; a system with more states goes
on integrating them while its pair rests, held by :mod:`.friction` (with no friction, M_s = 0).
Component 1 is the time derivative of component 0.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

SECTIONS = 8  # samples per step, probe interval or bracket when locating events
REFINEMENTS = 17  # 8**-18 < 2**-53: brackets end below one ulp (relative)
MIN_FACTOR = 0.2
MAX_FACTOR = 10.0
"""Bounds of the change of a resting row's probe interval."""

STATUS_LIMIT = 1


@dataclass
class Stops:
    """Mechanical stops on component 0: arrays (m,) or scalars, +-inf for none."""

    lo: np.ndarray | float = -np.inf
    hi: np.ndarray | float = np.inf
    restitution: np.ndarray | float = 1.0  # coefficient e in [0, 1]


@dataclass(slots=True)
class Impact:
    """One impact; ``q_dot_after`` is 0 when the plate comes to rest on the stop."""

    trajectory: int
    t: float
    q: float
    q_dot_before: float
    q_dot_after: float
    stop: str  # "lo" or "hi"


def _gaps(q, lo, hi, limit_lo, limit_hi):
    """Distances of q to the lo stop, the hi stop and the nearer limit (negative: beyond)."""
    return q - lo, hi - q, np.minimum(q - limit_lo, limit_hi - q)


def _nodes(left, right):
    """SECTIONS points splitting each interval (left, right], right included."""
    x = left[:, None] + (right - left)[:, None] * (np.arange(1, SECTIONS + 1) / SECTIONS)
    x[:, -1] = right
    return x


def _narrow(x, v, left):
    """Bracket (left, right) of the first negative value v (j, SECTIONS) sampled at x."""
    k = np.argmax(v < 0, axis=1)
    rows = np.arange(x.shape[0])
    return np.where(k > 0, x[rows, k - 1], left), x[rows, k]


def first_crossing(rows: np.ndarray, gap) -> tuple[np.ndarray, np.ndarray]:
    """The rows whose ``gap(sub)`` (a function of x (j, n) in [0, 1], one row of sub each) turns negative
    within the step, and x in (0, 1] of the first time in each: sampled at SECTIONS points, then refined."""
    if rows.size == 0:
        return rows, np.empty(0)
    x = _nodes(np.zeros(rows.size), np.ones(rows.size))
    v = gap(rows)(x)
    hit = (v < 0).any(axis=1)
    if not hit.any():
        return rows[hit], np.empty(0)
    left, right = _narrow(x[hit], v[hit], 0.0)
    return rows[hit], _refine(gap(rows[hit]), left, right)


def _refine(value, left, right):
    """Multisection: shrink brackets with value(left) >= 0 > value(right) onto a sign change.

    Returns the right ends (where value < 0).
    """
    for _ in range(REFINEMENTS):
        x = _nodes(left, right)
        left, right = _narrow(x, value(x), left)
    return right


class StopEvents:
    """The stops, the limit and the resting state of every row of one batch."""

    def __init__(self, batch, stops: Stops | None, q_limit, y0: np.ndarray):
        m, d = y0.shape
        self.b = batch
        stops = Stops() if stops is None else stops
        self.lo = np.broadcast_to(np.asarray(stops.lo, dtype=float), (m,))
        self.hi = np.broadcast_to(np.asarray(stops.hi, dtype=float), (m,))
        self.has_stops = bool(np.any(np.isfinite(self.lo) | np.isfinite(self.hi)))
        if self.has_stops and d < 2:
            raise ValueError("stops need the mechanical pair (q, q_dot) as components 0 and 1")
        self.e = np.broadcast_to(np.asarray(stops.restitution, dtype=float), (m,))
        if isinstance(q_limit, tuple):  # (lo, hi)
            limit_lo, limit_hi = q_limit
        else:  # |q| <= q_limit
            limit_hi = np.inf if q_limit is None else q_limit
            limit_lo = -np.asarray(limit_hi, dtype=float)
        self.limit_lo = np.broadcast_to(np.asarray(limit_lo, dtype=float), (m,))
        self.limit_hi = np.broadcast_to(np.asarray(limit_hi, dtype=float), (m,))
        if np.any((self.e < 0) | (self.e > 1)) or np.any(self.lo >= self.hi):
            raise ValueError("need restitution in [0, 1] and lo < hi")
        if np.any((y0[:, 0] < self.lo) | (y0[:, 0] > self.hi)):
            raise ValueError("initial states must lie between the stops")
        self.has_events = (np.isfinite(self.lo) | np.isfinite(self.hi) | np.isfinite(self.limit_lo)
                           | np.isfinite(self.limit_hi))
        self.stuck = np.zeros(m, dtype=bool)
        self.side = np.zeros(m)  # +1 resting on lo, -1 resting on hi, 0 held by dry friction
        self.h_probe = np.zeros(m)  # probe interval of resting rows
        self.stick_start = np.zeros(m)
        self.impact_log: list[tuple[np.ndarray, ...]] = []  # arrays of impact calls
        self.sticking: list[tuple[int, float, float]] = []

    def start(self) -> None:
        """Rows that start beyond the limit end; rows at rest on a stop and pressed into it rest."""
        b, every = self.b, np.arange(len(self.lo))
        over = (b.y[:, 0] >= self.limit_hi) | (b.y[:, 0] <= self.limit_lo)
        self.stop_at_limit(every[over])
        if self.has_stops:
            for side, stop in ((1.0, self.lo), (-1.0, self.hi)):
                rest = (b.y[:, 0] == stop) & (b.y[:, 1] == 0) & (side * b.f[:, 1] < 0)
                self.stick(every[rest & ~over], side)

    def locate(self, idx, Fq, q_old, interpolate, near=None):
        """Steps that cross a stop or the limit: their positions in idx and x in (0, 1].

        Fq are the dense-output coefficients of q over the steps of rows idx, which start
        from q_old; x locates the first crossing in each. ``near`` (bool, like idx) marks
        the rows to search (default: every row with events).
        """

        def gap(rows):
            i = idx[rows]
            bounds = self.lo[i, None], self.hi[i, None], self.limit_lo[i, None], self.limit_hi[i, None]
            F_rows, q_rows = Fq[:, rows, None], q_old[rows, None]
            return lambda x: np.minimum.reduce(_gaps(interpolate(F_rows, q_rows, x), *bounds))

        return first_crossing(np.flatnonzero(self.has_events[idx] if near is None else near), gap)

    def may_cross(self, idx, h, y, f, y_new, f_new):
        """Rows idx whose accepted step (length h, from state y and derivative f to y_new, f_new)
        may cross a stop or the limit: those with events whose q comes within the reach of
        the step of one, from either end. The reach over a step, h |q'| + h² max |q''| from
        the derivatives at its ends, is twice Taylor's h²|q''|/2, so only a step whose q''
        inside exceeds twice its value at both ends could cross unseen. Without a component 1
        that is q' (d < 2) every row with events may cross."""
        rows = self.has_events[idx]
        if y.shape[1] < 2 or not rows.any():
            return rows
        bounds = self.lo[idx], self.hi[idx], self.limit_lo[idx], self.limit_hi[idx]
        curve = h * h * np.maximum(np.abs(f[:, 1]), np.abs(f_new[:, 1]))
        with np.errstate(invalid="ignore"):
            reach_old = h * np.abs(f[:, 0]) + curve
            reach_new = h * np.abs(f_new[:, 0]) + curve
            far = ((np.minimum.reduce(_gaps(y[:, 0], *bounds)) > reach_old)
                   & (np.minimum.reduce(_gaps(y_new[:, 0], *bounds)) > reach_new))
        return rows & ~far

    def handle(self, idx, t, y):
        """Apply the crossings located at times t (states y) of rows idx."""
        b = self.b
        gaps = np.stack(_gaps(y[:, 0], self.lo[idx], self.hi[idx], self.limit_lo[idx], self.limit_hi[idx]))
        kind = np.argmin(gaps[::-1], axis=0)  # 0 limit, 1 hi, 2 lo; limit first on ties
        b.t[idx], b.y[idx] = t, y
        limited = idx[kind == 0]
        q = b.y[limited, 0]
        lo, hi = self.limit_lo[limited], self.limit_hi[limited]
        b.y[limited, 0] = np.where(q - lo < hi - q, lo, hi)
        self.stop_at_limit(limited)
        self.impact(idx[kind == 2], 1.0)
        self.impact(idx[kind == 1], -1.0)

    def stop_at_limit(self, idx):
        """End rows idx, whose q reached a limit."""
        b = self.b
        b.running[idx] = False
        b.status[idx] = STATUS_LIMIT
        for i in idx:
            b.message[i] = (f"q reached the limit of [{self.limit_lo[i]:.6g}, {self.limit_hi[i]:.6g}] "
                            f"at t = {b.t[i]:.9g}")

    def impact(self, idx, side):
        """Impacts of rows idx on the lo (side +1) or hi (side -1) stop.

        The rebound is q_dot -> -e q_dot.  The plate comes to rest instead when
        the acceleration at rest presses it into the stop and the next bounce
        would rise less than the position tolerance above it (apex
        q_dot**2 / (2 |a|)): such bounces are invisible at the requested
        accuracy, and stopping them avoids Zeno chatter.
        """
        if idx.size == 0:
            return
        b = self.b
        stop = self.lo[idx] if side > 0 else self.hi[idx]
        t, v_before = b.t[idx], b.y[idx, 1].copy()
        v_after = -self.e[idx] * v_before
        v_after = np.where(side * v_after < 0, 0.0, v_after)  # never into the stop
        b.y[idx, 0] = stop
        b.y[idx, 1] = 0.0
        f_rest = b.call(t, b.y[idx], idx)
        accel = f_rest[:, 1]
        tol_q = b.atol[0] + b.rtol * np.abs(stop)
        rest = (side * accel < 0) & (v_after**2 <= 2 * np.abs(accel) * tol_q)
        v_after[rest] = 0.0
        b.y[idx, 1] = v_after
        b.f[idx] = f_rest
        if b.friction is not None:
            b.friction.s.slide[idx] = np.sign(v_after)
        moving = v_after != 0.0
        if moving.any():
            b.f[idx[moving]] = b.call(t[moving], b.y[idx[moving]], idx[moving])
        self.impact_log.append((idx, t, stop, v_before, v_after, np.full(idx.size, side)))
        self.stick(idx[rest], side)

    def stick(self, idx, side):
        """Rows idx come to rest on the lo (side +1) or hi (side -1) stop: frozen (:meth:`freeze`), or with a
        system of more states, held while those go on (:meth:`.friction.FrictionEvents.hold`)."""
        if self.b.friction is not None:
            self.b.friction.hold(idx, side)
        else:
            self.freeze(idx, side)

    def freeze(self, idx, side):
        """Rows idx start resting, frozen whole, on the lo (side +1) or hi (side -1) stop, or held by dry
        friction (side 0)."""
        self.stuck[idx] = True
        self.h_probe[idx] = self.b.h_abs[idx]
        self.side[idx] = side
        self.stick_start[idx] = self.b.t[idx]

    def advance_stuck(self, idx):
        """Probe the acceleration of resting rows; release them when it reverses.

        The next probe interval is the time the acceleration, extrapolated
        linearly over this one, would take to reach zero, within factors
        MIN_FACTOR and MAX_FACTOR of this interval but never shorter than the
        step size the trajectory had when it came to rest (so probing always
        progresses).
        """
        b = self.b
        t, rest = b.t[idx], b.y[idx]
        t_next = np.minimum(t + np.minimum(self.h_probe[idx], b.max_step), b.t_end)
        times = _nodes(t, t_next)
        v = self._pressing(idx)(times)
        h = t_next - t
        with np.errstate(divide="ignore", invalid="ignore"):
            rate = np.abs(v[:, -1] - v[:, 0]) / (times[:, -1] - times[:, 0])
            to_zero = np.clip(np.abs(v[:, -1]) / rate, MIN_FACTOR * h, MAX_FACTOR * h)
        self.h_probe[idx] = np.fmax(to_zero, b.h_abs[idx])

        rows = np.flatnonzero((v < 0).any(axis=1))
        t_stop = t_next.copy()
        if rows.size:
            left, right = _narrow(times[rows], v[rows], t[rows])
            t_stop[rows] = _refine(self._pressing(idx[rows]), left, right)
        b.sample(idx, t_stop, lambda rows, counts, tk: np.repeat(rest[rows].T, counts, axis=1))
        b.t[idx] = t_stop

        out = idx[rows]
        self._close(out, b.t[out], rest[rows])
        self.stuck[out] = False
        if out.size:
            if b.friction is not None:
                b.friction.release(out, self.side[out], b.t[out], rest[rows])
            b.f[out] = b.call(b.t[out], rest[rows], out)

    def _close(self, idx, t_end, rest) -> None:
        """Log the resting intervals of rows idx ending at t_end: on a stop, or held by friction."""
        held = self.side[idx] == 0.0
        self.sticking += [(int(i), float(self.stick_start[i]), float(t)) for i, t in zip(idx[~held], t_end[~held])]
        if held.any():
            self.b.friction.close(idx[held], self.stick_start[idx[held]], t_end[held], rest[held])

    def _pressing(self, idx):
        """times (j, n) -> how hard resting rows idx are pressed into their stop.

        Negative values mean the acceleration points away from the stop.
        """
        side, rest = self.side[idx], self.b.y[idx]
        friction = self.b.friction

        def value(times):
            if friction is not None:
                return friction.pressing(idx, side, times, rest)
            n = times.shape[1]
            accel = self.b.call(times.ravel(), np.repeat(rest, n, axis=0), np.repeat(idx, n))
            return -side[:, None] * accel[:, 1].reshape(times.shape)

        return value

    def finish(self, idx, t_end) -> None:
        """Rows idx ended at t_end (one time, or one per row): close their resting intervals."""
        ends = np.broadcast_to(np.asarray(t_end, dtype=float), idx.shape)
        resting = self.stuck[idx]
        self._close(idx[resting], ends[resting].copy(), self.b.y[idx[resting]])

    def impacts(self) -> list[Impact]:
        """The logged impacts, by trajectory and time."""
        if not self.impact_log:
            return []
        columns = [np.concatenate(c) for c in zip(*self.impact_log)]
        order = np.lexsort((columns[1], columns[0]))
        i, t, q, before, after, side = (c[order].tolist() for c in columns)
        return [
            Impact(trajectory, time, where, speed_before, speed_after, "lo" if stop > 0 else "hi")
            for trajectory, time, where, speed_before, speed_after, stop in zip(i, t, q, before, after, side)
        ]
