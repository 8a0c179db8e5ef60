"""Dry (Coulomb) friction on the mechanical pair (q, q') of a batch: sliding, reversal, sticking, release.

A row slides with a sign s = ±1 (the direction of q'), and the kinetic moment M_k adds
−s M_k / M2(q) to q'' (M2: the system's ``inertia``), s held fixed over a step so that every
step integrates a smooth right-hand side. Where q' reaches 0 (located on the dense output, the
step ending there) the net moment at rest N = M2 · q''(t, (q, 0)) without friction decides:
|N| ≤ M_s and the row sticks (q' = 0 exactly, q held) until |N(t)| exceeds M_s, when it slides
off with s = sign(N); |N| > M_s and it reverses with s = sign(N). A reversal with M_k = 0 does
not change the right-hand side, so it does not end the step either. Rows resting on a stop
leave it when N points away from it by more than M_s. Nothing here knows the swash plate.

A system with states beyond the pair (a crankcase pressure, say) keeps integrating them while the
pair is held: the row stays free with (q', q'') set to 0 (``held``), and the release, M_s − |N| turning
negative, is located on each step's dense output like a reversal. A rest on a stop of such a system is
held the same way (M_s − side N turning negative: N pulls the plate off the stop by more than M_s; with
no friction M_s = 0), so that its other states go on while the plate rests. A system of the pair alone
is frozen whole while it sticks or rests (its rest probed, :mod:`.events`).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass
class Friction:
    """Static and kinetic dry-friction moments on the mechanical pair: arrays (m,) or scalars, M_k ≤ M_s."""

    static: np.ndarray | float = 0.0
    kinetic: np.ndarray | float = 0.0


class WithFriction:
    """The system with its kinetic friction added, s per row from the shared ``slide`` array; ``free``
    is the system without it (the moment at rest that decides sticking)."""

    def __init__(self, system, friction: Friction, m: int):
        self.free = system
        self.static = np.broadcast_to(np.asarray(friction.static, dtype=float), (m,)).copy()
        self.kinetic = np.broadcast_to(np.asarray(friction.kinetic, dtype=float), (m,)).copy()
        if np.any(self.static < 0.0) or np.any(self.kinetic < 0.0) or np.any(self.kinetic > self.static):
            raise ValueError("friction needs 0 <= kinetic <= static")
        self.slide = np.zeros(m)
        self.held = np.zeros(m, dtype=bool)
        self.hold_states = len(system.states) > 2
        """Whether a held row goes on integrating its other states (module doc)."""
        self.states = system.states
        self.autonomous = getattr(system, "autonomous", False)
        self.dfdt = None if getattr(system, "dfdt", None) is None else self._dfdt
        self.step_limit = getattr(system, "step_limit", None)

    def _term(self, t, y, idx):
        """−s M_k / M2 and its q-derivative s M_k M2' / M2² for rows idx (0 without a kinetic moment)."""
        if not self.kinetic.any():
            return 0.0, 0.0
        m2, dm2 = self.free.inertia(t, y, idx)
        force = self.slide[idx] * self.kinetic[idx]
        return -force / m2, force * dm2 / (m2 * m2)

    def rhs(self, t, y, idx):
        out = np.array(self.free.rhs(t, y, idx), dtype=float)
        out[:, 1] += self._term(t, y, idx)[0]
        out[self.held[idx], :2] = 0.0
        return out

    def jac(self, t, y, idx):
        out = np.array(self.free.jac(t, y, idx), dtype=float)
        out[:, 1, 0] += self._term(t, y, idx)[1]
        out[self.held[idx], :2] = 0.0
        return out

    def _dfdt(self, t, y, idx):
        out = np.array(self.free.dfdt(t, y, idx), dtype=float)
        out[self.held[idx], :2] = 0.0
        return out

    def net_moment(self, t, y, idx):
        """N = M2 q''(t, (q, 0)) without friction: the moment that sets a resting row in motion."""
        rest = np.array(y, dtype=float)
        rest[:, 1] = 0.0
        return self.free.inertia(t, rest, idx)[0] * np.asarray(self.free.rhs(t, rest, idx), dtype=float)[:, 1]


class FrictionEvents:
    """Reversal and sticking of the rows of one batch (module doc); works with its stops' resting rows."""

    def __init__(self, batch, system: WithFriction, y0: np.ndarray):
        self.b, self.s = batch, system
        self.active = self.s.static > 0.0
        self.s.slide[:] = np.sign(y0[:, 1])
        self.holds: list[tuple[int, float, float, float]] = []
        """(trajectory, t_start, t_end, q): where and how long a row stuck by friction."""
        self.reversal_log: list[tuple[int, float, float]] = []
        """(trajectory, t, q): where q' passed through 0 without sticking."""
        self.hold_start, self.hold_q = np.zeros(len(y0)), np.zeros(len(y0))
        """When and where each held row (a system with more states) came to rest."""
        self.hold_side = np.zeros(len(y0))
        """What holds each held row: 0 dry friction, +1 the lo stop, −1 the hi stop."""

    def hold(self, idx, side: float = 0.0) -> None:
        """Rows idx come to rest, stuck by friction (side 0) or on the lo (+1) or hi (−1) stop: frozen whole
        (the pair alone, :meth:`.events.StopEvents.freeze`), or held with their other states going on."""
        b = self.b
        if idx.size == 0:
            return
        self.s.slide[idx] = 0.0
        if not self.s.hold_states:
            b.events.freeze(idx, side)
            return
        self.s.held[idx] = True
        self.hold_side[idx] = side
        self.hold_start[idx], self.hold_q[idx] = b.t[idx], b.y[idx, 0]
        b.f[idx] = b.call(b.t[idx], b.y[idx], idx)

    def start(self, every: np.ndarray) -> None:
        """Rows at rest that the static moment holds stick; the others slide off in the direction of N."""
        b, ev = self.b, self.b.events
        resting = self.active & (b.y[:, 1] == 0.0) & ~ev.stuck & ~self.s.held  # not already on a stop
        rest = every[resting[every]]
        if rest.size == 0:
            return
        N = self.s.net_moment(b.t[rest], b.y[rest], rest)
        held = np.abs(N) <= self.s.static[rest]
        self.s.slide[rest] = np.where(held, 0.0, np.sign(N))
        self.hold(rest[held])
        moving = rest[~held]
        if moving.size:
            b.f[moving] = b.call(b.t[moving], b.y[moving], moving)

    def reversals(self, idx, t, h, F, y_old, turning, t_stop, interpolate) -> np.ndarray:
        """The positions (in idx) of the accepted steps that end at a reversal of q', earlier than their stop
        crossing if any; t_stop is moved there. A reversal that changes nothing (no stick, no kinetic moment)
        only flips the row's sign."""
        if not turning.any():
            return np.empty(0, dtype=int)
        rows, xr = self.locate(idx, F[:, 1], y_old[1], interpolate, turning)
        if rows.size == 0:
            return rows
        t_rev = np.minimum(t[rows] + xr * h[rows], t_stop[rows])
        earlier = t_rev < t_stop[rows]
        rows, t_rev, xr = rows[earlier], t_rev[earlier], xr[earlier]
        ends = self.decide(idx[rows], t_rev, interpolate(F[:, :, rows], y_old[:, rows], xr).T)
        rows = rows[ends]
        t_stop[rows] = t_rev[ends]
        return rows

    def releases(self, idx, t, h, F, y_old, t_stop, interpolate) -> np.ndarray:
        """The positions (in idx) of held rows whose step ends where the net moment breaks loose (a system with
        more states than the pair); t_stop is moved there."""
        if not self.s.hold_states:
            return np.empty(0, dtype=int)
        rows, x = self.locate_release(idx, t, h, F, y_old, interpolate)
        if rows.size:
            t_stop[rows] = np.minimum(t[rows] + x * h[rows], t_stop[rows])
        return rows

    def locate_release(self, idx, t, h, F, y_old, interpolate) -> tuple[np.ndarray, np.ndarray]:
        """Positions in idx of held rows whose step takes N past what holds them (M_s, or a stop: :meth:`held_by`),
        and x in (0, 1] of the first time (N on the dense output of every state)."""
        from .events import first_crossing

        def gap(sub):
            def g(x):
                y = interpolate(F[:, :, sub, None], y_old[:, sub, None], x[None])  # (d, j, n)
                n = x.shape[1]
                states = np.moveaxis(y, 0, -1).reshape(-1, y.shape[0])
                times = (t[sub, None] + x * h[sub, None]).ravel()
                N = self.s.net_moment(times, states, np.repeat(idx[sub], n)).reshape(x.shape)
                return self.held_by(idx[sub], self.hold_side[idx[sub]], N)
            return g

        return first_crossing(np.flatnonzero(self.s.held[idx]), gap)

    def pin(self, idx, y_new) -> None:
        """Held rows of idx end their step where they were held, q' = 0, to the last bit (the stepper's linear
        algebra leaves rounding there)."""
        held = self.s.held[idx]
        if held.any():
            y_new[held, 0] = self.hold_q[idx[held]]
            y_new[held, 1] = 0.0

    def pin_dense(self, idx, F, y_old) -> None:
        """The dense output (F (k, d, j), y_old (d, j)) of held rows of idx is their rest, exactly, for the pair."""
        held = self.s.held[idx]
        if held.any():
            F[:, :2, held] = 0.0
            y_old[0, held], y_old[1, held] = self.hold_q[idx[held]], 0.0

    def let_go(self, idx, t, y) -> None:
        """Held rows idx slide off at times t, states y (their step ended there): in the direction of N, or
        away from their stop."""
        b, s = self.b, self.s
        b.t[idx], b.y[idx] = t, y
        b.y[idx, 1] = 0.0
        s.held[idx] = False
        self.release(idx, self.hold_side[idx], b.t[idx], b.y[idx])
        self._log(idx, t)
        b.f[idx] = b.call(b.t[idx], b.y[idx], idx)

    def close_held(self, idx, t_end) -> None:
        """Log the holds of rows idx still held at the end of their run (at t_end: one time, or one per row)."""
        ends = np.broadcast_to(np.asarray(t_end, dtype=float), idx.shape)
        held = self.s.held[idx]
        self._log(idx[held], ends[held].copy())

    def _log(self, idx, t_end) -> None:
        """The holds of rows idx ending at t_end: a friction hold in ``holds``, a rest on a stop with the stops'."""
        on_stop = self.hold_side[idx] != 0.0
        self.b.events.sticking += [(int(i), float(self.hold_start[i]), float(t_)) for i, t_ in
                                   zip(idx[on_stop], t_end[on_stop])]
        self.holds += [(int(i), float(self.hold_start[i]), float(t_), float(self.b.y[i, 0])) for i, t_ in
                       zip(idx[~on_stop], t_end[~on_stop])]

    def held_by(self, idx, side, N) -> np.ndarray:
        """How firmly rows idx stay at rest under the moment N (their rows, any trailing shape): M_s − |N| held
        by friction (side 0), M_s − side N on a stop (side ±1); negative, the row moves."""
        side = np.reshape(side, np.shape(side) + (1,) * (np.ndim(N) - 1))
        Ms = np.reshape(self.s.static[idx], np.shape(side))
        return np.where(side == 0.0, Ms - np.abs(N), Ms - side * N)

    def may_reverse(self, idx, h, y, f, y_new, f_new) -> np.ndarray:
        """Rows idx whose accepted step may take q' through 0: sliding rows with friction whose q' changes
        sign, or comes within the step's reach h |q''| of 0 at either end."""
        rows = self.active[idx] & (self.s.slide[idx] != 0.0)
        held = self.s.held[idx]
        if not rows.any():
            return held
        s = self.s.slide[idx]
        reach = h * np.maximum(np.abs(f[:, 1]), np.abs(f_new[:, 1]))
        return held | (rows & ((s * y_new[:, 1] <= reach) | (s * y[:, 1] <= reach)))

    def locate(self, idx, Fv, v_old, interpolate, near) -> tuple[np.ndarray, np.ndarray]:
        """Positions in idx of the steps in which s q' turns negative, and x in (0, 1] of the first time."""
        from .events import first_crossing

        def gap(sub):
            s, F, v = self.s.slide[idx[sub], None], Fv[:, sub, None], v_old[sub, None]
            return lambda x: s * interpolate(F, v, x)

        return first_crossing(np.flatnonzero(near), gap)

    def decide(self, idx, t, y) -> np.ndarray:
        """At a reversal of rows idx (times t, states y there): True where the step must end there (the row
        sticks, or the kinetic moment changes sides); the sign of the others flips in place."""
        N = self.s.net_moment(t, y, idx)
        stick = np.abs(N) <= self.s.static[idx]
        flip = ~stick
        self.s.slide[idx[flip]] = np.sign(N[flip])
        self.reversal_log += [(int(i), float(tk), float(q)) for i, tk, q in zip(idx[flip], t[flip], y[flip, 0])]
        return stick | (self.s.kinetic[idx] > 0.0)

    def handle(self, idx, t, y) -> None:
        """Rows idx reached q' = 0 at times t, states y, and their step ended there."""
        b = self.b
        b.t[idx], b.y[idx] = t, y
        b.y[idx, 1] = 0.0
        N = self.s.net_moment(b.t[idx], b.y[idx], idx)
        stick = np.abs(N) <= self.s.static[idx]
        self.hold(idx[stick])
        moving = idx[~stick]
        if moving.size:
            b.f[moving] = b.call(b.t[moving], b.y[moving], moving)

    def pressing(self, idx, side, times, rest) -> np.ndarray:
        """How firmly resting rows idx are held at the times (j, n): M_s − |N| for a friction hold (side 0),
        M_s − side N on a stop; negative: the row moves."""
        n = times.shape[1]
        rows = np.repeat(idx, n)
        N = self.s.net_moment(times.ravel(), np.repeat(rest, n, axis=0), rows).reshape(times.shape)
        return self.held_by(idx, side, N)

    def release(self, idx, side, t, rest) -> None:
        """Rows idx leave their rest at times t: they slide in the direction of N (away from a stop)."""
        N = self.s.net_moment(t, rest, idx)
        self.s.slide[idx] = np.where(side == 0.0, np.sign(N), side)

    def close(self, idx, t_start, t_end, rest) -> None:
        """Log the friction holds of rows idx ending at t_end."""
        self.holds += [(int(i), float(a), float(b_), float(q)) for i, a, b_, q in zip(idx, t_start, t_end, rest[:, 0])]
