"""The operating branch of many designs at once, followed through ω²(θ) = N(θ)/G(θ).

N(θ) = M − k (θ − θ̄) + M_gas(θ; Pc) is the load (the gas moment with a [gas] table) and G(θ)
the centrifugal term (docs/model.md#envelope-check). Everything is vectorised over designs:
1-D arrays hold one value per design, 2-D arrays (designs, points) a grid of θ per design.
"""

from __future__ import annotations

import numpy as np

from ..model import Coefficients, centrifugal_G, centrifugal_G_jet
from ..numerics.roots import bracketed_roots

GRID = 361
"""Points of the march in θ over half a turn (0.5° apart); events are then refined by bracketing."""
GAS_GRID = 181
"""Points of the march with a gas cycle, over at most 89.9° (0.5° apart, as without)."""
REST_GRID = 91
"""Points of the scan for the rest angle with a gas cycle (1° apart)."""
TRIVIAL_RTOL = 1e-13
"""|G(θs)| below this times the size of its terms: the branch is θ ≡ θs."""
PROBE = 1e-6
"""The step [rad] that tells which way ω² falls from a landing point."""


def first_true(mask: np.ndarray) -> np.ndarray:
    """Index of the first True per row, or -1."""
    idx = np.argmax(mask, axis=1)
    return np.where(mask.any(axis=1), idx, -1)


def _col(x, t):
    return x[:, None] if np.ndim(t) == 2 and np.ndim(x) == 1 else x


class Load:
    """G, N, ω² = N/G and the fold function of a block of designs (see module doc)."""

    def __init__(self, C: Coefficients):
        self.C = C
        self.P = C.P0 if C.has_tan_terms else 0.0  # no followers: G without its tan terms

    def take(self, rows) -> Load:
        return Load(self.C.take(rows))

    def G(self, t, order: int = 0):
        C = self.C
        return centrifugal_G(t, _col(C.A, t), _col(C.Bd, t), _col(self.P, t), order)

    def G_jet(self, t):
        """(G, G') from one evaluation of the basis."""
        C = self.C
        return centrifugal_G_jet(t, _col(C.A, t), _col(C.Bd, t), _col(self.P, t))

    def N(self, t):
        C = self.C
        spring = _col(C.M, t) - _col(C.k, t) * (t - _col(C.theta_bar, t))
        return spring if C.gas is None else spring + C.gas.moment(t)[0]

    def N_slope(self, t):
        """N'(θ) = −k + M_gas'(θ)."""
        C = self.C
        k = -_col(C.k, t) + 0.0 * t
        return k if C.gas is None else k + C.gas.moment(t, 1)[1]

    def w2(self, t):
        with np.errstate(invalid="ignore", divide="ignore"):
            return self.N(t) / self.G(t)

    def fold_function(self, t):
        """N' G − N G': zero where dω²/dθ = 0, a fold of an equilibrium curve."""
        G, G1 = self.G_jet(t)
        return self.N_slope(t) * G - self.N(t) * G1

    def stiffness(self, w, t):
        """f_θ = ω² G'(θ) − N'(θ) on an equilibrium curve."""
        return w**2 * self.G(t, 1) - self.N_slope(t)

    def rest(self):
        """θs, where N(θs) = 0: the state at rest (ω = 0).

        Without gas θs = θ̄ + M/k (the callers keep it inside the model). With gas N is not
        linear: θs is the smallest angle of [0, limit) where N falls through 0 (the lowest
        stable rest), found on a grid and refined; NaN where there is none.
        """
        C = self.C
        if C.gas is None:
            with np.errstate(divide="ignore", invalid="ignore"):
                return C.theta_bar + C.M / C.k
        th = C.lower[:, None] + np.linspace(0.0, 1.0, REST_GRID)[None, :] * (C.limit - C.lower)[:, None]
        N = self.N(th)
        j = first_true((N[:, :-1] > 0.0) & (N[:, 1:] <= 0.0))
        rows = np.arange(len(C))
        jc = np.clip(j, 0, REST_GRID - 2)
        ts = bracketed_roots(self.N, th[rows, jc], th[rows, jc + 1])
        return np.where(j >= 0, ts, np.nan)


class OperatingBranch(Load):
    """The branch from rest at θs, marched in the direction in which ω² grows (module doc)."""

    def __init__(self, C: Coefficients):
        super().__init__(C)
        self.ts = self.rest()
        g_s = self.G(self.ts)
        self.trivial = np.abs(g_s) <= TRIVIAL_RTOL * (np.abs(C.A) + np.abs(C.Bd) + np.abs(C.P0))
        self.d = np.where(g_s > 0, -1.0, 1.0)  # ω² grows where (θ − θs) has the sign of −G(θs)
        self.span = np.where(self.d > 0, C.limit - self.ts, self.ts - C.lower)  # to the limit, marching
        self.grid = GRID if C.gas is None else GAS_GRID
        self._march()

    def _march(self):
        """θ_j = θs + d s_j up to the model's limit; the first fold or pole on the way."""
        rows = np.arange(len(self.C))
        th = self.ts[:, None] + self.d[:, None] * (np.linspace(0.0, 1.0, self.grid)[None, :] * self.span[:, None])
        G, self.G1_grid = self.G_jet(th)
        with np.errstate(invalid="ignore", divide="ignore"):
            w2 = self.N(th) / np.where(G == 0.0, np.nan, G)
        w2[:, 0] = 0.0
        stop_fold = np.diff(w2, axis=1) < 0.0  # ω² stops growing: a fold within the last two intervals
        stop_pole = np.diff(np.sign(G), axis=1) != 0  # G changes sign: ω → ∞ (or 0/0 at θs)
        stop_pole[:, 0] = False
        big = self.grid + 1
        jf, jp = first_true(stop_fold), first_true(stop_pole)
        self.jf, self.jp = np.where(jf < 0, big, jf), np.where(jp < 0, big, jp)
        self.has_fold = (self.jf < self.jp) & (self.jf < big) & ~self.trivial
        self.th, self.w2_grid = th, w2  # and G1_grid, G' on the grid
        jf_c = np.clip(self.jf, 1, self.grid - 2)
        self.fold_t = np.where(self.has_fold, bracketed_roots(self.fold_function, th[rows, jf_c - 1], th[rows, jf_c + 1]), np.nan)
        with np.errstate(invalid="ignore"):
            self.fold_w = np.where(self.has_fold, np.sqrt(self.w2(self.fold_t)), np.nan)
        jp_c = np.clip(self.jp, 0, self.grid - 2)  # the pole, where G changes sign between grid points
        pole_t = bracketed_roots(self.G, th[rows, jp_c], th[rows, jp_c + 1])
        pole = self.jp < big
        self.reach_t = np.where(self.has_fold, self.fold_t, np.where(pole, pole_t, self.ts + self.d * self.span))
        self.reach_w = np.where(self.has_fold, self.fold_w, np.where(pole, np.inf, np.sqrt(np.abs(w2[rows, -1]))))

    def theta_at(self, w) -> np.ndarray:
        """θ on the monotone part where ω² = w² (a speed per design; NaN beyond its reach)."""
        target = np.broadcast_to(np.asarray(w, dtype=float), self.ts.shape) ** 2
        ok = target < self.reach_w**2
        # the bracket: the cell of the march where ω² passes the target (ω² grows up to the fold or
        # pole, so the grid points below it come first); past the last grid point, up to the reach
        rows = np.arange(len(self.ts))
        last = np.minimum(np.minimum(self.jf, self.jp), self.grid - 1)
        on_part = np.arange(self.grid)[None, :] <= last[:, None]
        k = np.maximum(np.sum(on_part & (self.w2_grid < target[:, None]), axis=1) - 1, 0)
        lo = np.where(ok, self.th[rows, k], self.ts)
        hi = np.where(ok, np.where(k < last, self.th[rows, np.minimum(k + 1, self.grid - 1)], self.reach_t), self.ts)

        def fn(t):
            return np.where(t == self.ts, -target, self.w2(t) - target)

        t = bracketed_roots(fn, lo, hi)
        return np.where(target == 0.0, self.ts, np.where(ok, t, np.nan))


def return_speeds(b: OperatingBranch, folded: np.ndarray) -> np.ndarray:
    """Where a run back down returns: the fold of the branch the plate jumped to.

    Past the fold the plate moves on in direction d to the next root of f at the fold
    speed; following that branch down in speed, its own fold is the return speed.
    Vectorised over the designs that fold.
    """
    out = np.full(len(b.C), np.nan)
    rows = np.flatnonzero(folded)
    if not len(rows):
        return out
    sub = b.take(rows)
    d, t0, w = b.d[rows], b.fold_t[rows], b.fold_w[rows]
    end = np.where(d > 0, sub.C.limit, sub.C.lower)
    t = t0[:, None] + np.linspace(0.0, 1.0, b.grid)[None, 1:] * (end - t0)[:, None]
    f = (w * w)[:, None] * sub.G(t) - sub.N(t)
    j = first_true(np.sign(f[:, 1:]) != np.sign(f[:, :-1]))
    landed = j >= 0
    n = len(rows)
    r = np.arange(n)
    t_land = t[r, np.clip(j, 0, b.grid - 2)]
    probe = sub.w2(t_land + d * PROBE) - sub.w2(t_land)  # march from the landing root where ω² falls
    back = np.where(probe < 0, d, -d)
    stop = np.where(back == d, end, t0)
    tt = t_land[:, None] + np.linspace(0.0, 1.0, b.grid)[None, :] * (stop - t_land)[:, None]
    dw = np.diff(sub.w2(tt), axis=1)
    turn = first_true((dw > 0) & np.isfinite(dw))
    ok = landed & (turn >= 0)
    jt = np.clip(turn, 1, b.grid - 2)
    tr = bracketed_roots(sub.fold_function, tt[r, jt - 1], tt[r, jt + 1])
    wr2 = sub.w2(tr)
    good = ok & (wr2 > 0) & np.isfinite(wr2)
    out[rows[good]] = np.sqrt(wr2[good])
    return out
