"""Vectorised integration of a batch of independent trajectories.

All trajectories are advanced together with numpy, but each one keeps its own
time, step size, accept/reject decision and RMS error norm, exactly as
scipy's ``solve_ivp`` treats a single system. The stepper is DOP853
(:mod:`.dop853`), or for stiff problems the L-stable RODAS (:mod:`.rosenbrock`). Mechanical stops on component 0 (component 1 being its time
derivative) are resolved on the dense output (:mod:`.events`): impacts with
restitution, sticking while the acceleration presses the plate into the stop,
and release once it reverses.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

import numpy as np

from .dense_trace import StepTrace, TraceRecorder
from .dop853 import Dop853
from .events import STATUS_LIMIT, Impact, StopEvents, Stops
from .friction import Friction, FrictionEvents, WithFriction

if TYPE_CHECKING:
    from .rosenbrock import Rodas

SAFETY = 0.9  # step size control, as scipy's RungeKutta solvers
MIN_FACTOR = 0.2
MIN_RTOL = 100 * np.finfo(float).eps  # scipy raises smaller rtol to this
SAMPLE_CHUNK = 4096  # samples interpolated at once (keeps the work in cache)
PROGRESS_STEP = 0.01  # report progress in steps of 1 % of the work

STATUS_FAILED = -1
STATUS_FINISHED = 0

__all__ = ["STATUS_FAILED", "STATUS_FINISHED", "STATUS_LIMIT", "BatchResult", "Friction", "Impact", "Stops",
           "integrate_batch"]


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
    y_final: np.ndarray  # (m, d) the state at t_final (an event's exact state, not a grid sample)
    holds: list = field(default_factory=list)  # (trajectory, t_start, t_end, q): stuck by dry friction
    reversals: list = field(default_factory=list)  # (trajectory, t, q): q' through 0 without sticking
    traces: dict[int, StepTrace] = field(default_factory=dict)  # trajectory → the dense output of its steps

    @property
    def success(self) -> bool:
        """True when no trajectory failed."""
        return bool(np.all(self.status >= 0))


def integrate_batch(
    system: Any,
    t_span: tuple[float, float],
    y0: np.ndarray,
    t_eval: np.ndarray,
    *,
    rtol: float = 1e-8,
    atol: float | np.ndarray = 1e-10,
    stops: Stops | None = None,
    q_limit: float | np.ndarray | tuple | None = None,
    max_step: float = np.inf,
    progress: Callable[[float], object] | None = None,
    method: str = "dop853",
    friction: Friction | None = None,
    trace: np.ndarray | None = None,
    trace_from: float | np.ndarray = -np.inf,
) -> BatchResult:
    """Integrate m independent trajectories y' = f(t, y) of a system (:mod:`.system`) with DOP853, or
    with the L-stable RODAS of :mod:`.rosenbrock` for stiff ones (``method="rodas"``: it uses the
    system's ``jac`` and, unless the system is ``autonomous``, its ``dfdt``).

    The system's ``rhs(t, y, idx)`` gets the times (j,), states (j, d) and trajectory indices (j,) of
    the active rows. ``y0`` is (m, d); ``t_eval`` a sorted grid inside ``t_span``; ``atol`` a scalar or
    (d,). ``stops`` (on the system's mechanical pair, components 0 and 1) adds impacts and sticking; a
    trajectory whose |y[0]| reaches ``q_limit`` (or, for a pair ``(lo, hi)`` of arrays, whose y[0]
    leaves [lo, hi]) ends with status 1. ``progress(fraction)`` is called now and then. The system's
    ``step_limit(t, y, idx)`` (j,), where it has one, is the longest step each row may take from
    (t, y): a step that would pass it ends exactly there (where the right-hand side has a kink, say).
    ``friction`` adds dry friction on the mechanical pair (:mod:`.friction`; the system must give its
    ``inertia(t, y, idx)`` → (M2, dM2/dq), as must a system of more states than the pair with ``stops``,
    whose rests are held the same way): the result's ``holds`` and ``reversals`` log where rows stuck
    and where q' passed through zero. ``trace`` (a mask or indices of rows) keeps the dense output of every
    accepted step of those rows (:mod:`.dense_trace`; the result's ``traces``) that ends after ``trace_from``
    (a time, or one per row).
    """
    m, d = np.shape(y0)[0], np.shape(y0)[-1]  # (a y0 that is not (m, d) is refused by the batch)
    if friction is not None and np.any(np.asarray(friction.static) > 0.0):
        system = WithFriction(system, friction, m)
    elif stops is not None and d > 2 and np.any(np.isfinite(stops.lo) | np.isfinite(stops.hi)):
        # a rest on a stop holds the pair while the other states go on (:mod:`.friction`, with M_s = 0)
        if not hasattr(system, "inertia"):
            raise ValueError("stops on a system of more states than its mechanical pair need its inertia(t, y, idx)")
        friction = Friction()
        system = WithFriction(system, friction, m)
    else:
        friction = None
    stepper: Dop853 | Rodas
    if method == "dop853":
        stepper = Dop853()
    elif method == "rodas":
        from .rosenbrock import Rodas

        dfdt = None if getattr(system, "autonomous", False) else getattr(system, "dfdt", None)
        stepper = Rodas(system.jac, dfdt)
    else:
        raise ValueError(f"unknown method {method!r}; 'dop853' or 'rodas'")
    batch = _Batch(system.rhs, t_span, y0, t_eval, rtol, atol, stops, q_limit, max_step, stepper,
                   getattr(system, "step_limit", None), system if friction is not None else None)
    if trace is not None:
        traced = np.zeros(m, dtype=bool)
        traced[np.asarray(trace)] = True
        batch.recorder = TraceRecorder(traced, stepper.interpolate, np.broadcast_to(trace_from, (m,)))
    batch.run(progress)
    return batch.result()


def _check_grid(t0: float, t_end: float, y0: np.ndarray, t_eval: np.ndarray) -> None:
    if not t_end > t0:
        raise ValueError("t_span must be increasing (forward integration only)")
    if y0.ndim != 2 or y0.size == 0 or not np.all(np.isfinite(y0)):
        raise ValueError("y0 must be a finite, non-empty array of shape (m, d)")
    if t_eval.ndim != 1 or np.any(np.diff(t_eval) < 0) or np.any(t_eval < t0) or np.any(t_eval > t_end):
        raise ValueError("t_eval must be a sorted 1-D grid inside t_span")


class _Batch:
    """The state of all trajectories and the step loop; stops are a collaborator (``events``)."""

    def __init__(self, fun, t_span, y0, t_eval, rtol, atol, stops, q_limit, max_step, method, step_limit=None,
                 friction_system=None):
        self.step_limit = step_limit
        self.recorder: TraceRecorder | None = None
        self.t0, self.t_end = float(t_span[0]), float(t_span[1])
        y0 = np.array(y0, dtype=float)
        self.t_eval = np.asarray(t_eval, dtype=float)
        _check_grid(self.t0, self.t_end, y0, self.t_eval)
        m, d = y0.shape
        self.fun = fun
        self.nfev = 0
        self.rtol = max(float(rtol), MIN_RTOL)
        self.atol = np.broadcast_to(np.asarray(atol, dtype=float), (d,))
        self.max_step = float(max_step)
        self.method = method
        self.events = StopEvents(self, stops, q_limit, y0)
        self.friction = None if friction_system is None else FrictionEvents(self, friction_system, np.asarray(y0))

        every = np.arange(m)
        self.t = np.full(m, self.t0)
        self.y = y0
        self.f = self.call(self.t, y0, every)
        self.h_abs = self.method.initial_step(self.call, every, self.t0, y0, self.f, self.t_end, self.rtol,
                                              self.atol, self.max_step)
        self.rejected = np.zeros(m, dtype=bool)
        self.nonfinite = np.zeros(m, dtype=bool)
        self.running = np.ones(m, dtype=bool)
        self.status = np.full(m, STATUS_FINISHED)
        self.message = ["reached t_end"] * m
        self.nsteps = np.zeros(m, dtype=int)
        self.nrejected = np.zeros(m, dtype=int)
        self.next_out = np.zeros(m, dtype=int)
        self.y_out = np.empty((m, d, self.t_eval.size))
        self.events.start()
        if self.friction is not None:
            self.friction.start(every[self.running])

    def call(self, t, y, idx):
        """Evaluate fun on rows idx, counting calls."""
        self.nfev += 1
        dy = np.asarray(self.fun(t, y, idx), dtype=float)
        if dy.shape != y.shape:
            raise ValueError(f"fun returned shape {dy.shape}, expected {y.shape}")
        return dy

    def run(self, progress):
        """Advance every trajectory until it ends."""
        reported = 0.0
        span = self.t_end - self.t0
        stuck = self.events.stuck
        while self.running.any():
            free = np.flatnonzero(self.running & ~stuck)
            if free.size:
                self._advance_free(free)
            resting = np.flatnonzero(self.running & stuck)
            if resting.size:
                self.events.advance_stuck(resting)
            self._finish(np.flatnonzero(self.running & (self.t >= self.t_end)))
            if progress is not None:
                done = float(np.mean(np.where(self.running, (self.t - self.t0) / span, 1.0)))
                if done >= reported + PROGRESS_STEP:
                    reported = done
                    progress(done)
        if progress is not None and reported < 1.0:
            progress(1.0)

    def _step_sizes(self, idx):
        """The trial step of rows idx (rows whose step underflowed fail and are dropped)."""
        h_abs = self.h_abs[idx]
        t = self.t[idx]
        min_step = 10 * np.abs(np.nextafter(t, np.inf) - t)
        retry = self.rejected[idx]
        clamped = np.where(h_abs > self.max_step, self.max_step, np.maximum(h_abs, min_step))
        h_abs = np.where(retry, h_abs, clamped)
        underflow = retry & (h_abs < min_step)
        self._fail(idx[underflow])
        keep = ~underflow
        return idx[keep], t[keep], h_abs[keep], retry[keep]

    def _advance_free(self, idx):
        """One step attempt for every free trajectory in idx."""
        idx, t, h_abs, retry = self._step_sizes(idx)
        if idx.size == 0:
            return
        y, f = self.y[idx], self.f[idx]
        t_new = np.minimum(t + h_abs, self.t_end)
        limited = np.zeros(len(idx), dtype=bool)
        if self.step_limit is not None:
            t_limit = t + np.asarray(self.step_limit(t, y, idx), dtype=float)
            limited = t_limit < t_new
            t_new = np.where(limited, t_limit, t_new)
        h = t_new - t
        y_new, f_new, err, work = self.method.attempt(self.call, idx, t, y, f, h, self.rtol, self.atol)
        accept = err < 1.0
        with np.errstate(divide="ignore", invalid="ignore"):
            factor = SAFETY * err**self.method.error_exponent
        grow = np.minimum(self.method.max_factor, factor)
        grow = np.where(retry, np.minimum(1.0, grow), grow)
        shrink = np.fmax(MIN_FACTOR, factor)  # a non-finite trial shrinks by 5
        proposed = np.abs(h) * np.where(accept, grow, shrink)
        self.h_abs[idx] = np.where(accept & limited, np.maximum(proposed, h_abs), proposed)  # a cut step keeps its size
        self.rejected[idx] = ~accept
        self.nonfinite[idx] = ~np.isfinite(err)
        self.nsteps[idx] += accept
        self.nrejected[idx] += ~accept
        if accept.any():
            self._complete_steps(idx[accept], t[accept], y[accept], f[accept], t_new[accept], y_new[accept],
                                 f_new[accept], self.method.select(work, accept))

    def _complete_steps(self, idx, t, y, f, t_new, y_new, f_new, work):
        """Accepted steps from (t, y) to (t_new, y_new): sample, resolve events.

        The dense output is built only for steps that pass a sample time or may cross a
        stop or the limit (:meth:`StopEvents.may_cross`)."""
        if self.friction is not None:
            self.friction.pin(idx, y_new)
        self.t[idx], self.y[idx], self.f[idx] = t_new, y_new, f_new
        sampled = np.searchsorted(self.t_eval, t_new, side="right") > self.next_out[idx]
        near = self.events.may_cross(idx, t_new - t, y, f, y_new, f_new)
        if self.friction is not None:  # a row held on a stop does not cross it
            near &= ~self.friction.s.held[idx]
        turning = (self.friction.may_reverse(idx, t_new - t, y, f, y_new, f_new) if self.friction is not None
                   else np.zeros(len(idx), dtype=bool))
        dense = sampled | near | turning
        if self.recorder is not None:
            dense |= self.recorder.wants(idx, t + (t_new - t))  # as the recorder tests t + h
        if not dense.any():
            return
        idx, t, y, t_new, y_new = idx[dense], t[dense], y[dense], t_new[dense], y_new[dense]
        near, turning = near[dense], turning[dense]
        h = t_new - t
        F = self.method.dense(self.call, self.method.select(work, dense), idx, t, y, y_new, h)
        y_old = np.ascontiguousarray(y.T)
        if self.friction is not None:
            self.friction.pin_dense(idx, F, y_old)
        interpolate = self.method.interpolate

        crossed, x = self.events.locate(idx, F[:, 0], y[:, 0], interpolate, near)
        t_stop = t_new.copy()
        t_stop[crossed] = np.minimum(t[crossed] + x * h[crossed], t_new[crossed])
        none = np.empty(0, dtype=int)
        reversed_, released = (none, none) if self.friction is None else (
            self.friction.reversals(idx, t, h, F, y_old, turning, t_stop, interpolate),
            self.friction.releases(idx, t, h, F, y_old, t_stop, interpolate))
        if self.recorder is not None:
            ended = np.zeros(len(idx), dtype=bool)
            ended[np.concatenate([crossed, reversed_, released]).astype(int)] = True
            self.recorder.add(idx, t, h, (t_stop - t) / h, ended, F, y_old)

        def values(rows, counts, tk):
            u = (tk - np.repeat(t[rows], counts)) / np.repeat(h[rows], counts)
            F_rows = np.repeat(F[:, :, rows], counts, axis=2)
            return interpolate(F_rows, np.repeat(y_old[:, rows], counts, axis=1), u)

        self.sample(idx, t_stop, values)
        friction = self.friction  # reversals and releases come only with dry friction
        if reversed_.size and friction is not None:  # a reversal before any stop in its step: that step ends at the reversal
            crossed, x = crossed[~np.isin(crossed, reversed_)], x[~np.isin(crossed, reversed_)]
            u = (t_stop[reversed_] - t[reversed_]) / h[reversed_]
            friction.handle(idx[reversed_], t_stop[reversed_], interpolate(F[:, :, reversed_], y_old[:, reversed_], u).T)
        if released.size and friction is not None:
            u = (t_stop[released] - t[released]) / h[released]
            friction.let_go(idx[released], t_stop[released], interpolate(F[:, :, released], y_old[:, released], u).T)
        if crossed.size:
            y_event = interpolate(F[:, :, crossed], y_old[:, crossed], x).T
            self.events.handle(idx[crossed], t_stop[crossed], y_event)

    def sample(self, idx, t_stop, values):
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
        self.events.finish(idx, self.t_end)
        if self.friction is not None:
            self.friction.close_held(idx, self.t_end)
        self.running[idx] = False

    def _fail(self, idx):
        """Rows idx failed: the step size underflowed. A rest or a hold they were in ends where they stopped."""
        self.events.finish(idx, self.t[idx])
        if self.friction is not None:
            self.friction.close_held(idx, self.t[idx])
        self.running[idx] = False
        self.status[idx] = STATUS_FAILED
        for i in idx:
            cause = "non-finite state or derivative, " if self.nonfinite[i] else ""
            self.message[i] = f"{cause}step size underflow at t = {self.t[i]:.9g}"

    def result(self) -> BatchResult:
        """Fill the samples after each trajectory's end and pack the result."""
        early = np.flatnonzero(self.next_out < self.t_eval.size)
        later = np.arange(self.t_eval.size) >= self.next_out[early, None]
        self.y_out[early] = np.where(later[:, None, :], self.y[early, :, None], self.y_out[early])
        return BatchResult(
            t=self.t_eval,
            y=self.y_out,
            n_valid=np.searchsorted(self.t_eval, self.t, side="right"),
            t_final=self.t.copy(),
            status=self.status,
            message=self.message,
            impacts=self.events.impacts(),
            sticking=sorted(self.events.sticking),
            holds=sorted(self.friction.holds) if self.friction is not None else [],
            reversals=sorted(self.friction.reversal_log) if self.friction is not None else [],
            nfev=self.nfev,
            nsteps=self.nsteps,
            nrejected=self.nrejected,
            y_final=self.y.copy(),
            traces={} if self.recorder is None else self.recorder.traces(),
        )
