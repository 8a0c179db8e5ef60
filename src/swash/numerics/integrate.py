"""Vectorised DOP853 integration of a batch of independent trajectories.

All trajectories are advanced together with numpy, but each one keeps its own
time, step size, accept/reject decision and RMS error norm, exactly as
scipy's ``solve_ivp(method="DOP853")`` treats a single system.  Mechanical
stops on component 0 (component 1 being its time derivative) are resolved on
the 7th-order dense output: impacts with restitution, sticking while the
acceleration presses the plate into the stop, and release once it reverses.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

SAFETY = 0.9  # step size control, as scipy's RungeKutta solvers
MIN_FACTOR = 0.2
MAX_FACTOR = 10.0
ERROR_EXPONENT = -1.0 / 8.0  # the DOP853 error estimator is of order 7
MIN_RTOL = 100 * np.finfo(float).eps  # scipy raises smaller rtol to this
SECTIONS = 8  # samples per step, probe interval or bracket when locating events
REFINEMENTS = 17  # 8**-18 < 2**-53: brackets end below one ulp (relative)
SAMPLE_CHUNK = 4096  # samples interpolated at once (keeps the work in cache)
PROGRESS_STEP = 0.01  # report progress in steps of 1 % of the work

STATUS_FAILED = -1
STATUS_FINISHED = 0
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


@dataclass
class BatchResult:
    """Samples and diagnostics of :func:`integrate_batch`.

    ``y[i, :, :n_valid[i]]`` are samples of trajectory ``i`` up to its final
    time ``t_final[i]``; later samples repeat its final state.
    """

    t: np.ndarray  # (k,) output grid
    y: np.ndarray  # (m, d, k)
    n_valid: np.ndarray  # (m,) samples with t <= t_final
    t_final: np.ndarray  # (m,)
    status: np.ndarray  # (m,) 0 reached t_end, 1 hit q_limit, -1 failed
    message: list[str]
    impacts: list[Impact]
    sticking: list[tuple[int, float, float]]  # (trajectory, t_start, t_end)
    nfev: int  # calls of fun, each vectorised over the active trajectories
    nsteps: np.ndarray  # (m,) accepted steps
    nrejected: np.ndarray  # (m,) rejected steps

    @property
    def success(self) -> bool:
        """True when no trajectory failed."""
        return bool(np.all(self.status >= 0))


def integrate_batch(
    fun: Callable[..., np.ndarray],
    t_span: tuple[float, float],
    y0: np.ndarray,
    t_eval: np.ndarray,
    *,
    rtol: float = 1e-8,
    atol: float | np.ndarray = 1e-10,
    stops: Stops | None = None,
    q_limit: float | np.ndarray | None = None,
    max_step: float = np.inf,
    progress: Callable[[float], object] | None = None,
) -> BatchResult:
    """Integrate m independent trajectories y' = fun(t, y) with DOP853.

    ``fun(t, y, idx=idx)`` gets the times (j,), states (j, d) and trajectory
    indices (j,) of the active rows and returns their derivatives (j, d).
    ``y0`` is (m, d); ``t_eval`` a sorted grid inside ``t_span``; ``atol`` a
    scalar or (d,).  ``stops`` (requires d == 2) adds impacts and sticking on
    component 0; a trajectory whose |y[0]| reaches ``q_limit`` ends with
    status 1.  ``progress(fraction)`` is called now and then.
    """
    batch = _Batch(fun, t_span, y0, t_eval, rtol, atol, stops, q_limit, max_step)
    batch.run(progress)
    return batch.result()


def _sparse(rows) -> list[list[tuple[int, float]]]:
    """Nonzero (index, coefficient) pairs of each coefficient row."""
    return [[(j, float(c)) for j, c in enumerate(row) if c != 0.0] for row in rows]


def _combine(K: np.ndarray, terms: list[tuple[int, float]]) -> np.ndarray:
    """Sum of c * K[j]; elementwise in a fixed order, so rows never interact."""
    (j, c), *rest = terms
    out = c * K[j]
    for j, c in rest:
        out += c * K[j]
    return out


def _interpolate(F: np.ndarray, y_old: np.ndarray, x: np.ndarray) -> np.ndarray:
    """DOP853 dense output with coefficients F (7, ...) at x in [0, 1], as scipy."""
    x_bar = 1.0 - x
    y = F[-1] * x
    for i, f in enumerate(F[-2::-1], start=1):
        y += f
        y *= x_bar if i % 2 else x
    return y + y_old


def _rms(x: np.ndarray) -> np.ndarray:
    """RMS norm of each row."""
    return np.sqrt(np.mean(x * x, axis=1))


def _gaps(q, lo, hi, limit):
    """Distances of q to the lo stop, the hi stop and the |q| limit (negative: beyond)."""
    return q - lo, hi - q, limit - np.abs(q)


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


def _refine(value, left, right):
    """Multisection: shrink brackets with value(left) >= 0 > value(right) onto a sign change.

    Returns the right ends (where value < 0).
    """
    for _ in range(REFINEMENTS):
        x = _nodes(left, right)
        left, right = _narrow(x, value(x), left)
    return right


class _Batch:
    """State of all trajectories and the step, event and sticking machinery."""

    def __init__(self, fun, t_span, y0, t_eval, rtol, atol, stops, q_limit, max_step):
        from scipy.integrate._ivp import dop853_coefficients as coef

        self.t0, self.t_end = float(t_span[0]), float(t_span[1])
        if not self.t_end > self.t0:
            raise ValueError("t_span must be increasing (forward integration only)")
        y0 = np.array(y0, dtype=float)
        if y0.ndim != 2 or y0.size == 0 or not np.all(np.isfinite(y0)):
            raise ValueError("y0 must be a finite, non-empty array of shape (m, d)")
        self.t_eval = np.asarray(t_eval, dtype=float)
        if (
            self.t_eval.ndim != 1
            or np.any(np.diff(self.t_eval) < 0)
            or np.any(self.t_eval < self.t0)
            or np.any(self.t_eval > self.t_end)
        ):
            raise ValueError("t_eval must be a sorted 1-D grid inside t_span")
        m, d = y0.shape
        self.fun = fun
        self.nfev = 0
        self.rtol = max(float(rtol), MIN_RTOL)
        self.atol = np.broadcast_to(np.asarray(atol, dtype=float), (d,))
        self.max_step = float(max_step)

        n = coef.N_STAGES
        self.n_stages = n
        self.c = coef.C[:n]
        self.c_extra = coef.C[n + 1 :]  # scipy's DOP853.C_EXTRA
        self.a = _sparse(coef.A[s, :s] for s in range(n))
        self.a_extra = _sparse(coef.A[s, :s] for s in range(n + 1, coef.N_STAGES_EXTENDED))
        self.b, self.e3, self.e5 = _sparse([coef.B, coef.E3, coef.E5])
        self.d_terms = _sparse(coef.D)
        self.n_extended = coef.N_STAGES_EXTENDED
        self.n_dense = coef.INTERPOLATOR_POWER

        stops = Stops() if stops is None else stops
        self.lo = np.broadcast_to(np.asarray(stops.lo, dtype=float), (m,))
        self.hi = np.broadcast_to(np.asarray(stops.hi, dtype=float), (m,))
        has_stops = np.any(np.isfinite(self.lo) | np.isfinite(self.hi))
        if has_stops and d != 2:
            raise ValueError("stops need d == 2 (q, q_dot)")
        self.e = np.broadcast_to(np.asarray(stops.restitution, dtype=float), (m,))
        limit = np.inf if q_limit is None else q_limit
        self.limit = np.broadcast_to(np.asarray(limit, dtype=float), (m,))
        if np.any((self.e < 0) | (self.e > 1)) or np.any(self.lo >= self.hi):
            raise ValueError("need restitution in [0, 1] and lo < hi")
        if np.any((y0[:, 0] < self.lo) | (y0[:, 0] > self.hi)):
            raise ValueError("initial states must lie between the stops")
        self.has_events = (
            np.isfinite(self.lo) | np.isfinite(self.hi) | np.isfinite(self.limit)
        )

        every = np.arange(m)
        self.t = np.full(m, self.t0)
        self.y = y0
        self.f = self._call(self.t, y0, every)
        self.h_abs = self._initial_step(every)
        self.rejected = np.zeros(m, dtype=bool)
        self.nonfinite = np.zeros(m, dtype=bool)
        self.running = np.ones(m, dtype=bool)
        self.stuck = np.zeros(m, dtype=bool)
        self.side = np.zeros(m)  # +1 resting on lo, -1 resting on hi
        self.h_probe = np.zeros(m)  # probe interval of resting rows
        self.stick_start = np.zeros(m)
        self.status = np.full(m, STATUS_FINISHED)
        self.message = ["reached t_end"] * m
        self.nsteps = np.zeros(m, dtype=int)
        self.nrejected = np.zeros(m, dtype=int)
        self.next_out = np.zeros(m, dtype=int)
        self.y_out = np.empty((m, d, self.t_eval.size))
        self.impact_log: list[tuple[np.ndarray, ...]] = []  # arrays of _impact calls
        self.sticking: list[tuple[int, float, float]] = []

        over = np.abs(y0[:, 0]) >= self.limit
        self._stop_at_limit(every[over])
        if has_stops:
            for side, stop in ((1.0, self.lo), (-1.0, self.hi)):
                rest = (y0[:, 0] == stop) & (y0[:, 1] == 0) & (side * self.f[:, 1] < 0)
                self._stick(every[rest & ~over], side)

    # -- right-hand side and DOP853 step -----------------------------------

    def _call(self, t, y, idx):
        """Evaluate fun on rows idx, counting calls."""
        self.nfev += 1
        dy = np.asarray(self.fun(t, y, idx=idx), dtype=float)
        if dy.shape != y.shape:
            raise ValueError(f"fun returned shape {dy.shape}, expected {y.shape}")
        return dy

    def _initial_step(self, idx):
        """scipy's select_initial_step, row by row."""
        y0, f0 = self.y[idx], self.f[idx]
        interval = self.t_end - self.t0
        scale = self.atol + np.abs(y0) * self.rtol
        d0, d1 = _rms(y0 / scale), _rms(f0 / scale)
        with np.errstate(divide="ignore", invalid="ignore"):
            h0 = np.where((d0 < 1e-5) | (d1 < 1e-5), 1e-6, 0.01 * d0 / d1)
            h0 = np.minimum(h0, interval)
            f1 = self._call(self.t0 + h0, y0 + h0[:, None] * f0, idx)
            d2 = _rms((f1 - f0) / scale) / h0
            h1 = np.where(
                (d1 <= 1e-15) & (d2 <= 1e-15),
                np.maximum(1e-6, h0 * 1e-3),
                (0.01 / np.maximum(d1, d2)) ** (-ERROR_EXPONENT),
            )
        return np.minimum(np.minimum(100 * h0, h1), min(interval, self.max_step))

    def _rk_step(self, idx, t, y, f, h):
        """The 12 DOP853 stages plus f(t + h, y_new); returns stages K and y_new."""
        K = np.empty((self.n_extended,) + y.shape)
        K[0] = f
        hc = h[:, None]
        for s in range(1, self.n_stages):
            K[s] = self._call(t + self.c[s] * h, y + hc * _combine(K, self.a[s]), idx)
        y_new = y + hc * _combine(K, self.b)
        K[self.n_stages] = self._call(t + h, y_new, idx)
        return K, y_new

    def _error_norm(self, K, h, scale):
        """scipy's DOP853 error norm, per row."""
        e5 = np.sum((_combine(K, self.e5) / scale) ** 2, axis=1)
        e3 = np.sum((_combine(K, self.e3) / scale) ** 2, axis=1)
        denom = e5 + 0.01 * e3
        with np.errstate(divide="ignore", invalid="ignore"):
            norm = np.abs(h) * e5 / np.sqrt(denom * scale.shape[1])
        return np.where(denom == 0.0, 0.0, norm)

    def _dense(self, K, idx, t, y, y_new, h):
        """Coefficients F (7, d, j) of the dense output (3 extra stages)."""
        hc = h[:, None]
        for s, (terms, c) in enumerate(zip(self.a_extra, self.c_extra)):
            K[self.n_stages + 1 + s] = self._call(
                t + c * h, y + hc * _combine(K, terms), idx
            )
        F = np.empty((self.n_dense,) + y.shape[::-1])
        delta = y_new - y
        F[0] = delta.T
        F[1] = (hc * K[0] - delta).T
        F[2] = (2 * delta - hc * (K[self.n_stages] + K[0])).T
        for r, terms in enumerate(self.d_terms, start=3):
            F[r] = (hc * _combine(K, terms)).T
        return F

    # -- main loop -----------------------------------------------------------

    def run(self, progress):
        """Advance every trajectory until it ends."""
        reported = 0.0
        span = self.t_end - self.t0
        while self.running.any():
            free = np.flatnonzero(self.running & ~self.stuck)
            if free.size:
                self._advance_free(free)
            stuck = np.flatnonzero(self.running & self.stuck)
            if stuck.size:
                self._advance_stuck(stuck)
            self._finish(np.flatnonzero(self.running & (self.t >= self.t_end)))
            if progress is not None:
                done = np.mean(np.where(self.running, (self.t - self.t0) / span, 1.0))
                if done >= reported + PROGRESS_STEP:
                    reported = done
                    progress(float(done))
        if progress is not None and reported < 1.0:
            progress(1.0)

    def _advance_free(self, idx):
        """One step attempt for every free trajectory in idx."""
        h_abs = self.h_abs[idx]
        t = self.t[idx]
        min_step = 10 * np.abs(np.nextafter(t, np.inf) - t)
        retry = self.rejected[idx]
        clamped = np.where(h_abs > self.max_step, self.max_step, np.maximum(h_abs, min_step))
        h_abs = np.where(retry, h_abs, clamped)
        underflow = retry & (h_abs < min_step)
        self._fail(idx[underflow])
        keep = ~underflow
        idx, t, h_abs = idx[keep], t[keep], h_abs[keep]
        if idx.size == 0:
            return
        y, f = self.y[idx], self.f[idx]

        t_new = np.minimum(t + h_abs, self.t_end)
        h = t_new - t
        K, y_new = self._rk_step(idx, t, y, f, h)
        scale = self.atol + np.maximum(np.abs(y), np.abs(y_new)) * self.rtol
        err = self._error_norm(K, h, scale)
        accept = err < 1.0
        with np.errstate(divide="ignore", invalid="ignore"):
            factor = SAFETY * err**ERROR_EXPONENT
        grow = np.minimum(MAX_FACTOR, factor)
        grow = np.where(retry[keep], np.minimum(1.0, grow), grow)
        shrink = np.fmax(MIN_FACTOR, factor)  # a non-finite trial shrinks by 5
        self.h_abs[idx] = np.abs(h) * np.where(accept, grow, shrink)
        self.rejected[idx] = ~accept
        self.nonfinite[idx] = ~np.isfinite(err)
        self.nsteps[idx] += accept
        self.nrejected[idx] += ~accept

        if accept.any():
            self._complete_steps(
                idx[accept], t[accept], y[accept], t_new[accept], y_new[accept],
                np.compress(accept, K, axis=1),
            )

    def _complete_steps(self, idx, t, y, t_new, y_new, K):
        """Accepted steps from (t, y) to (t_new, y_new): sample, resolve events."""
        self.t[idx], self.y[idx], self.f[idx] = t_new, y_new, K[self.n_stages]
        sampled = np.searchsorted(self.t_eval, t_new, side="right") > self.next_out[idx]
        dense = sampled | self.has_events[idx]
        if not dense.any():
            return
        idx, t, y, t_new, y_new = idx[dense], t[dense], y[dense], t_new[dense], y_new[dense]
        h = t_new - t
        F = self._dense(np.compress(dense, K, axis=1), idx, t, y, y_new, h)
        y_old = np.ascontiguousarray(y.T)

        crossed, x = self._locate_crossings(idx, F[:, 0], y[:, 0])
        t_stop = t_new.copy()
        t_stop[crossed] = np.minimum(t[crossed] + x * h[crossed], t_new[crossed])

        def values(rows, counts, tk):
            u = (tk - np.repeat(t[rows], counts)) / np.repeat(h[rows], counts)
            F_rows = np.repeat(F[:, :, rows], counts, axis=2)
            return _interpolate(F_rows, np.repeat(y_old[:, rows], counts, axis=1), u)

        self._sample(idx, t_stop, values)
        if crossed.size:
            y_event = _interpolate(F[:, :, crossed], y_old[:, crossed], x).T
            self._handle_events(idx[crossed], t_stop[crossed], y_event)

    # -- stops and limit -------------------------------------------------------

    def _locate_crossings(self, idx, Fq, q_old):
        """Steps that cross a stop or the limit: their positions in idx and x in (0, 1].

        Fq (7, j) are the dense-output coefficients of q over the steps of rows
        idx, which start from q_old; x locates the first crossing in each.
        """

        def gap(rows):
            i = idx[rows]
            bounds = self.lo[i, None], self.hi[i, None], self.limit[i, None]
            F_rows, q_rows = Fq[:, rows, None], q_old[rows, None]
            return lambda x: np.minimum.reduce(_gaps(_interpolate(F_rows, q_rows, x), *bounds))

        rows = np.flatnonzero(self.has_events[idx])
        if rows.size == 0:
            return rows, np.empty(0)
        x = _nodes(np.zeros(rows.size), np.ones(rows.size))
        v = gap(rows)(x)
        hit = (v < 0).any(axis=1)
        left, right = _narrow(x[hit], v[hit], 0.0)
        return rows[hit], _refine(gap(rows[hit]), left, right)

    def _handle_events(self, idx, t, y):
        """Apply the crossings located at times t (states y) of rows idx."""
        gaps = np.stack(_gaps(y[:, 0], self.lo[idx], self.hi[idx], self.limit[idx]))
        kind = np.argmin(gaps[::-1], axis=0)  # 0 limit, 1 hi, 2 lo; limit first on ties
        self.t[idx], self.y[idx] = t, y
        limited = idx[kind == 0]
        self.y[limited, 0] = np.copysign(self.limit[limited], self.y[limited, 0])
        self._stop_at_limit(limited)
        self._impact(idx[kind == 2], 1.0)
        self._impact(idx[kind == 1], -1.0)

    def _stop_at_limit(self, idx):
        """End rows idx, whose |q| reached the limit."""
        self.running[idx] = False
        self.status[idx] = STATUS_LIMIT
        for i in idx:
            self.message[i] = f"|q| reached q_limit = {self.limit[i]:.6g} at t = {self.t[i]:.9g}"

    def _impact(self, idx, side):
        """Impacts of rows idx on the lo (side +1) or hi (side -1) stop.

        The rebound is q_dot -> -e q_dot.  The plate comes to rest instead when
        the acceleration at rest presses it into the stop and the next bounce
        would rise less than the position tolerance above it (apex
        q_dot**2 / (2 |a|)): such bounces are invisible at the requested
        accuracy, and stopping them avoids Zeno chatter.
        """
        if idx.size == 0:
            return
        stop = self.lo[idx] if side > 0 else self.hi[idx]
        t, v_before = self.t[idx], self.y[idx, 1].copy()
        v_after = -self.e[idx] * v_before
        v_after = np.where(side * v_after < 0, 0.0, v_after)  # never into the stop
        self.y[idx, 0] = stop
        self.y[idx, 1] = 0.0
        f_rest = self._call(t, self.y[idx], idx)
        accel = f_rest[:, 1]
        tol_q = self.atol[0] + self.rtol * np.abs(stop)
        rest = (side * accel < 0) & (v_after**2 <= 2 * np.abs(accel) * tol_q)
        v_after[rest] = 0.0
        self.y[idx, 1] = v_after
        self.f[idx] = f_rest
        moving = v_after != 0.0
        if moving.any():
            self.f[idx[moving]] = self._call(t[moving], self.y[idx[moving]], idx[moving])
        self.impact_log.append((idx, t, stop, v_before, v_after, np.full(idx.size, side)))
        self._stick(idx[rest], side)

    def _stick(self, idx, side):
        """Rows idx start resting on the lo (side +1) or hi (side -1) stop."""
        self.stuck[idx] = True
        self.h_probe[idx] = self.h_abs[idx]
        self.side[idx] = side
        self.stick_start[idx] = self.t[idx]

    def _advance_stuck(self, idx):
        """Probe the acceleration of resting rows; release them when it reverses.

        The next probe interval is the time the acceleration, extrapolated
        linearly over this one, would take to reach zero, within factors
        MIN_FACTOR and MAX_FACTOR of this interval but never shorter than the
        step size the trajectory had when it came to rest (so probing always
        progresses).
        """
        t, rest = self.t[idx], self.y[idx]
        t_next = np.minimum(t + np.minimum(self.h_probe[idx], self.max_step), self.t_end)
        times = _nodes(t, t_next)
        v = self._pressing(idx)(times)
        h = t_next - t
        with np.errstate(divide="ignore", invalid="ignore"):
            rate = np.abs(v[:, -1] - v[:, 0]) / (times[:, -1] - times[:, 0])
            to_zero = np.clip(np.abs(v[:, -1]) / rate, MIN_FACTOR * h, MAX_FACTOR * h)
        self.h_probe[idx] = np.fmax(to_zero, self.h_abs[idx])

        rows = np.flatnonzero((v < 0).any(axis=1))
        t_stop = t_next.copy()
        if rows.size:
            left, right = _narrow(times[rows], v[rows], t[rows])
            t_stop[rows] = _refine(self._pressing(idx[rows]), left, right)
        self._sample(idx, t_stop, lambda rows, counts, tk: np.repeat(rest[rows].T, counts, axis=1))
        self.t[idx] = t_stop

        out = idx[rows]
        self.sticking += [(int(i), float(self.stick_start[i]), float(self.t[i])) for i in out]
        self.stuck[out] = False
        if out.size:
            self.f[out] = self._call(self.t[out], rest[rows], out)

    def _pressing(self, idx):
        """times (j, n) -> how hard resting rows idx are pressed into their stop.

        Negative values mean the acceleration points away from the stop.
        """
        side, rest = self.side[idx], self.y[idx]

        def value(times):
            n = times.shape[1]
            accel = self._call(times.ravel(), np.repeat(rest, n, axis=0), np.repeat(idx, n))
            return -side[:, None] * accel[:, 1].reshape(times.shape)

        return value

    # -- bookkeeping -----------------------------------------------------------

    def _sample(self, idx, t_stop, values):
        """Store samples of rows idx at the grid times up to t_stop not yet stored.

        ``values(rows, counts, tk)`` returns the states (d, p) at the times tk
        of the rows ``idx[rows]`` (a slice), each one repeated ``counts`` times.
        Rows are handled in groups of about SAMPLE_CHUNK samples.
        """
        stop = np.searchsorted(self.t_eval, t_stop, side="right")
        start = self.next_out[idx]
        self.next_out[idx] = stop
        counts = stop - start
        ends = np.cumsum(counts)
        if ends[-1] == 0:
            return
        n_out = self.t_eval.size
        out = self.y_out.reshape(-1)
        cuts = np.searchsorted(ends, np.arange(SAMPLE_CHUNK, ends[-1], SAMPLE_CHUNK))
        bounds = np.unique(np.concatenate([[0], cuts, [idx.size]]))
        for lo, hi in zip(bounds[:-1], bounds[1:]):
            n = counts[lo:hi]
            k = np.arange(n.sum()) + np.repeat(start[lo:hi] - np.cumsum(n) + n, n)
            flat = np.repeat(idx[lo:hi] * (self.y_out.shape[1] * n_out), n) + k
            for c, state in enumerate(values(slice(lo, hi), n, self.t_eval[k])):
                out[flat + c * n_out] = state

    def _finish(self, idx):
        """Rows idx reached t_end."""
        self.sticking += [
            (int(i), float(self.stick_start[i]), self.t_end) for i in idx[self.stuck[idx]]
        ]
        self.running[idx] = False

    def _fail(self, idx):
        """Rows idx failed: the step size underflowed."""
        self.running[idx] = False
        self.status[idx] = STATUS_FAILED
        for i in idx:
            cause = "non-finite state or derivative, " if self.nonfinite[i] else ""
            self.message[i] = f"{cause}step size underflow at t = {self.t[i]:.9g}"

    def _impacts(self) -> list[Impact]:
        """The logged impacts, by trajectory and time."""
        if not self.impact_log:
            return []
        columns = [np.concatenate(c) for c in zip(*self.impact_log)]
        order = np.lexsort((columns[1], columns[0]))
        i, t, q, before, after, side = (c[order].tolist() for c in columns)
        return [
            Impact(*row[:5], "lo" if row[5] > 0 else "hi")
            for row in zip(i, t, q, before, after, side)
        ]

    def result(self) -> BatchResult:
        """Fill the samples after each trajectory's end and pack the result."""
        early = np.flatnonzero(self.next_out < self.t_eval.size)
        later = np.arange(self.t_eval.size) >= self.next_out[early, None]
        self.y_out[early] = np.where(
            later[:, None, :], self.y[early, :, None], self.y_out[early]
        )
        return BatchResult(
            t=self.t_eval,
            y=self.y_out,
            n_valid=np.searchsorted(self.t_eval, self.t, side="right"),
            t_final=self.t.copy(),
            status=self.status,
            message=self.message,
            impacts=self._impacts(),
            sticking=sorted(self.sticking),
            nfev=self.nfev,
            nsteps=self.nsteps,
            nrejected=self.nrejected,
        )
