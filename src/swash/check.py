"""The operating-envelope check, vectorised over designs (closed form of ω² along a branch).

Along an equilibrium curve of eq. 10/11 the speed has a closed form: with
G(θ) = (A cos θ − B − δJ3) sin θ − MP0 (tan θ + tan³θ) and N(θ) = M − k (θ − θ̄),

    ω²(θ) = N(θ) / G(θ)                                   (MODEL.md)

The operating branch starts at rest at θs = θ̄ + M/k (ω = 0) and is followed in θ in
the direction in which ω² grows, up to the first of: a fold (dω²/dθ = 0, where
f_θ = −G dω²/dθ vanishes: the plate jumps), a pole (G = 0, ω → ∞) or the end of the
model's range. Before that event ω² grows monotonically, the branch is stable
(f_θ > 0) and θ moves monotonically, so the envelope test reduces to a few root
solves, done for many designs at once. When G(θs) = 0 the branch is θ ≡ θs (as θ = 0
for θ̄ = 0, M = 0), stable while f_θ = ω² G'(θs) + k > 0: it loses stability at a
branch point.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .model import Design, centrifugal_G, centrifugal_G_slope
from .units import RPM

DEFAULT_ENVELOPE = (0.0, 1500.0 * RPM, 0.0, math.radians(30.0))
"""ω from 0 to 1,500 rpm and θ from 0° to 30°, the paper's practical range."""
FOLLOWER_THETA_LIMIT = math.radians(89.9)
GRID = 361
"""Points of the march in θ over half a turn (0.5° apart); events are then refined by bisection."""
BISECT = 52
CHUNK = 2048
"""Designs per vectorised block (keeps the work arrays near a few MB)."""

REASONS = ("fold", "loses_stability", "leaves_window", "outside_window")


@dataclass(frozen=True)
class Envelope:
    """The operating envelope: ω from omega_min to omega_max, θ from theta_min to theta_max."""

    omega_min: float
    omega_max: float
    theta_min: float
    theta_max: float
    source: str = "default"


@dataclass(frozen=True)
class CheckResult:
    """The verdict of one design over one envelope (SI units; None where it does not apply).

    ``fail_speed`` is the first speed at which the design fails and ``reason`` why; the
    operating branch ends at ``critical_speed`` (``critical_type`` "fold", or "branch_point"
    where θ ≡ θs loses stability), at any speed; ``margin`` = critical_speed − omega_max;
    ``return_speed`` is where a run back down returns to it, ``min_stiffness`` the least
    f_θ(θ*) along the operating branch inside the envelope.
    """

    passed: bool
    reason: str | None
    fail_speed: float | None
    fail_theta: float | None
    theta_at_min: float | None
    theta_at_max: float | None
    critical_type: str | None
    critical_speed: float | None
    critical_theta: float | None
    margin: float | None
    min_stiffness: float | None
    return_speed: float | None

    def as_dict(self) -> dict:
        return dict(self.__dict__)


@dataclass
class DesignArrays:
    """The coefficients of f(θ, ω) for many designs: A, B + δJ3, MP0, k, θ̄, M, θ limit."""

    A: np.ndarray
    Bd: np.ndarray
    P: np.ndarray
    k: np.ndarray
    theta_bar: np.ndarray
    M: np.ndarray
    limit: np.ndarray

    @classmethod
    def of(cls, designs: list[Design]) -> DesignArrays:
        col = lambda name: np.array([getattr(d, name) for d in designs], dtype=float)  # noqa: E731
        return cls.from_columns(**{name: col(name) for name in ("mG", "rho", "r", "l", "delta", "k", "theta_bar", "n", "mP", "moment")})

    @classmethod
    def from_columns(cls, *, mG, rho, r, l, delta, k, theta_bar, n=0.0, mP=0.0, moment=0.0) -> DesignArrays:
        """From arrays (or scalars, broadcast) of the Design fields, SI units."""
        mG, rho, r, l, delta, k, theta_bar, n, mP, moment = np.broadcast_arrays(
            *(np.asarray(v, dtype=float) for v in (mG, rho, r, l, delta, k, theta_bar, n, mP, moment))
        )
        followers = (n > 0) & (mP > 0)
        return cls(
            A=rho + mG * l**2,
            Bd=mG * r * l + 2.0 * delta * rho,
            P=np.where(followers, n * mP * r**2 / 2.0, 0.0),
            k=k.copy(),
            theta_bar=theta_bar.copy(),
            M=moment.copy(),
            limit=np.where(followers, FOLLOWER_THETA_LIMIT, math.pi),
        )

    def __len__(self) -> int:
        return len(self.A)

    def take(self, sl) -> DesignArrays:
        return DesignArrays(*(getattr(self, f)[sl] for f in self.__dataclass_fields__))


def _bisect(fn, lo, hi, steps: int = BISECT):
    """Vectorised bisection for fn(x) = 0 with fn(lo), fn(hi) of opposite signs (or NaN rows)."""
    f_lo = fn(lo)
    for _ in range(steps):
        mid = 0.5 * (lo + hi)
        f_mid = fn(mid)
        left = np.sign(f_mid) == np.sign(f_lo)
        lo = np.where(left, mid, lo)
        f_lo = np.where(left, f_mid, f_lo)
        hi = np.where(left, hi, mid)
    return 0.5 * (lo + hi)


def _first(mask: np.ndarray) -> np.ndarray:
    """Index of the first True per row, or -1."""
    idx = np.argmax(mask, axis=1)
    return np.where(mask.any(axis=1), idx, -1)


def check_arrays(D: DesignArrays, env: Envelope) -> dict[str, np.ndarray]:
    """The envelope check for every design in D (see module doc); arrays of results."""
    out = {key: [] for key in CheckResult.__dataclass_fields__}
    for start in range(0, len(D), CHUNK):
        part = _check_block(D.take(slice(start, start + CHUNK)), env)
        for key in out:
            out[key].append(part[key])
    return {key: np.concatenate(v) for key, v in out.items()}


def _check_block(D: DesignArrays, env: Envelope) -> dict[str, np.ndarray]:
    n = len(D)
    A, Bd, P, k, tb, M, lim = (x[:, None] for x in (D.A, D.Bd, D.P, D.k, D.theta_bar, D.M, D.limit))
    if not np.any(D.P):
        P = 0.0  # no followers in this block: G without its tan terms
    ts = tb + M / k  # rest state at ω = 0
    g_s = centrifugal_G(ts, A, Bd, P)
    scale = np.abs(A) + np.abs(Bd) + np.abs(P)
    trivial = (np.abs(g_s) <= 1e-13 * scale)[:, 0]
    d = np.where(g_s > 0, -1.0, 1.0)  # ω² = −k(θ − θs)/G grows where (θ − θs) has the sign of −G(θs)

    # march: θ_j = θs + d s_j up to the model's limit
    span = np.where(d > 0, lim - ts, ts + lim)  # distance to the limit in the marching direction
    s = np.linspace(0.0, 1.0, GRID)[None, :] * span
    th = ts + d * s
    G = centrifugal_G(th, A, Bd, P)
    w2 = (M - k * (th - tb)) / np.where(G == 0.0, np.nan, G)
    w2[:, 0] = 0.0
    dw = np.diff(w2, axis=1)
    stop_fold = dw < 0.0  # ω² stops growing: a fold lies within the last two intervals
    stop_pole = np.diff(np.sign(G), axis=1) != 0  # G changes sign: ω → ∞ (or 0/0 at θs)
    stop_pole[:, 0] = False
    j_fold, j_pole = _first(stop_fold), _first(stop_pole)
    big = GRID + 1
    jf = np.where(j_fold < 0, big, j_fold)
    jp = np.where(j_pole < 0, big, j_pole)
    has_fold = (jf < jp) & (jf < big) & ~trivial
    rows = np.arange(n)

    # refine the fold: h(θ) = −k G − N G' = 0, bracketed by grid points j−1 .. j+1
    jf_c = np.clip(jf, 1, GRID - 2)
    lo_t, hi_t = th[rows, jf_c - 1], th[rows, jf_c + 1]
    A1, Bd1, k1, tb1, M1 = (x[:, 0] for x in (A, Bd, k, tb, M))
    P1 = P if np.isscalar(P) else P[:, 0]

    def h(t):
        return -k1 * centrifugal_G(t, A1, Bd1, P1) - (M1 - k1 * (t - tb1)) * centrifugal_G_slope(t, A1, Bd1, P1)

    fold_t = np.where(has_fold, _bisect(h, lo_t, hi_t), np.nan)
    with np.errstate(invalid="ignore", divide="ignore"):
        fold_w = np.sqrt((M1 - k1 * (fold_t - tb1)) / centrifugal_G(fold_t, A1, Bd1, P1))
    fold_w = np.where(has_fold, fold_w, np.nan)
    # the pole, where G changes sign between grid points jp and jp + 1: ω² → ∞ there
    jp_c = np.clip(jp, 0, GRID - 2)
    pole_t = _bisect(lambda t: centrifugal_G(t, A1, Bd1, P1), th[rows, jp_c], th[rows, jp_c + 1])
    # how far the monotone part reaches: to the fold, the pole, or the limit
    reach_t = np.where(has_fold, fold_t, np.where(jp < big, pole_t, ts[:, 0] + d[:, 0] * span[:, 0]))
    reach_w = np.where(has_fold, fold_w, np.where(jp < big, np.inf, np.sqrt(np.abs(w2[rows, -1]))))

    def theta_at_each(w):
        """θ on the monotone part where ω² = w² for a speed per design."""
        target = np.asarray(w, dtype=float) ** 2
        ok = target < reach_w**2
        hi = np.where(ok, reach_t, ts[:, 0])

        def fn(t):
            with np.errstate(invalid="ignore", divide="ignore"):
                v = (M1 - k1 * (t - tb1)) / centrifugal_G(t, A1, Bd1, P1) - target
            return np.where(t == ts[:, 0], -target, v)

        t = _bisect(fn, ts[:, 0].copy(), hi)
        return np.where(target == 0.0, ts[:, 0], np.where(ok, t, np.nan))

    t_min = theta_at_each(np.full(n, env.omega_min))
    t_max = theta_at_each(np.full(n, env.omega_max))
    # window exit: θ moves monotonically in direction d from θs
    edge = np.where(d[:, 0] > 0, env.theta_max, env.theta_min)
    with np.errstate(invalid="ignore", divide="ignore"):
        edge_w = np.sqrt((M1 - k1 * (edge - tb1)) / centrifugal_G(edge, A1, Bd1, P1))
    beyond_edge = (edge - ts[:, 0]) * d[:, 0] < 0  # the rest state is already past the edge
    reaches_edge = ~beyond_edge & ((reach_t - edge) * d[:, 0] > 0)
    edge_w = np.where(reaches_edge, edge_w, np.inf)

    # trivial branch θ ≡ θs: loses stability where ω² G'(θs) + k = 0
    dgs = centrifugal_G_slope(ts[:, 0], A1, Bd1, P1)
    with np.errstate(invalid="ignore", divide="ignore"):
        bp_w = np.where(trivial & (dgs < 0), np.sqrt(-k1 / dgs), np.inf)

    inside = lambda t: (t >= env.theta_min) & (t <= env.theta_max)  # noqa: E731
    reason = np.full(n, None, dtype=object)
    fail_w = np.full(n, np.nan)
    fail_t = np.full(n, np.nan)
    ts1 = ts[:, 0]
    # candidate failures with their speeds; the earliest wins
    cand_w = np.stack(
        [
            np.where(trivial, np.inf, np.where(has_fold & (fold_w <= env.omega_max), fold_w, np.inf)),
            np.where(trivial & (bp_w <= env.omega_max), bp_w, np.inf),
            np.where(trivial, np.where(inside(ts1), np.inf, env.omega_min), np.where(edge_w <= env.omega_max, edge_w, np.inf)),
        ]
    )
    cand_t = np.stack([fold_t, ts1, np.where(trivial, ts1, edge)])
    start_out = np.where(trivial, ~inside(ts1), ~np.isnan(t_min) & ~inside(np.nan_to_num(t_min, nan=ts1)))
    first = np.argmin(cand_w, axis=0)
    w_first = cand_w[first, np.arange(n)]
    failed = np.isfinite(w_first) | start_out
    names = np.array(["fold", "loses_stability", "leaves_window"], dtype=object)
    reason = np.where(failed, names[first], None)
    fail_w = np.where(failed, np.maximum(w_first, env.omega_min), np.nan)
    fail_t = np.where(failed, cand_t[first, np.arange(n)], np.nan)
    reason = np.where(start_out, "outside_window", reason)
    fail_w = np.where(start_out, env.omega_min, fail_w)
    fail_t = np.where(start_out, np.where(trivial, ts1, t_min), fail_t)

    # smallest stiffness f_θ = ω² G'(θ) + k on the operating branch, from omega_min up to the
    # failure (or omega_max): at the grid points of the monotone part and at both ends
    w_top = np.where(failed & ~start_out, np.minimum(fail_w, env.omega_max), env.omega_max)
    t_top = np.where(failed & ~start_out, theta_at_each(w_top), t_max)
    j_end = np.minimum(np.minimum(jf, jp), GRID - 1)
    cols = np.arange(GRID)[None, :]
    on_way = (cols <= j_end[:, None]) & (w2 >= env.omega_min**2) & (w2 <= w_top[:, None] ** 2)
    grid_stiff = np.where(on_way, w2 * centrifugal_G_slope(th, A, Bd, P) + k, np.inf)
    ends = [env.omega_min**2 * centrifugal_G_slope(t_min, A1, Bd1, P1) + k1, w_top**2 * centrifugal_G_slope(t_top, A1, Bd1, P1) + k1]
    min_stiff = np.nanmin(np.stack([grid_stiff.min(axis=1), *[np.where(np.isnan(e), np.inf, e) for e in ends]]), axis=0)
    triv_stiff = np.minimum(env.omega_min**2 * dgs, np.minimum(w_top, env.omega_max) ** 2 * dgs) + k1
    min_stiff = np.where(trivial, triv_stiff, min_stiff)
    min_stiff = np.where((reason == "fold") | (reason == "loses_stability"), 0.0, min_stiff)
    min_stiff = np.where(np.isfinite(min_stiff) & ~start_out, min_stiff, np.nan)

    return {
        "passed": ~failed,
        "reason": reason,
        "fail_speed": fail_w,
        "fail_theta": fail_t,
        "theta_at_min": np.where(trivial, ts1, t_min),
        "theta_at_max": np.where(trivial, np.where(bp_w > env.omega_max, ts1, np.nan), t_max),
        "critical_type": np.where(
            trivial, np.where(np.isfinite(bp_w), "branch_point", None), np.where(has_fold, "fold", None)
        ),
        "critical_speed": np.where(trivial, np.where(np.isfinite(bp_w), bp_w, np.nan), fold_w),
        "critical_theta": np.where(trivial, np.where(np.isfinite(bp_w), ts1, np.nan), fold_t),
        "margin": np.where(trivial, bp_w, fold_w) - env.omega_max,
        "min_stiffness": min_stiff,
        "return_speed": _return_speeds(A1, Bd1, P1, k1, tb1, M1, D.limit, d[:, 0], fold_t, fold_w, has_fold & (fold_w <= env.omega_max)),
    }


def _return_speeds(A, Bd, P, k, tb, M, lim, d, fold_t, fold_w, folded):
    """Where a run back down returns: the fold of the branch the plate jumped to.

    Past the fold the plate moves on in direction d to the next root of f at the fold
    speed; following that branch down in speed, its own fold is the return speed.
    Vectorised over the designs that fold.
    """
    out = np.full(len(A), np.nan)
    rows = np.flatnonzero(folded)
    if not len(rows):
        return out
    A, Bd, k, tb, M, lim, d, t0, w = (x[rows] for x in (A, Bd, k, tb, M, lim, d, fold_t, fold_w))
    P = P if np.isscalar(P) else P[rows]
    col = lambda x: x if np.isscalar(x) else x[:, None]  # noqa: E731
    end = np.where(d > 0, lim, -lim)
    frac = np.linspace(0.0, 1.0, GRID)[None, 1:]
    t = col(t0) + frac * col(end - t0)
    f = col(w * w) * centrifugal_G(t, col(A), col(Bd), col(P)) + col(k) * (t - col(tb)) - col(M)
    j = _first(np.sign(f[:, 1:]) != np.sign(f[:, :-1]))
    landed = j >= 0
    n = len(rows)
    t_land = t[np.arange(n), np.clip(j, 0, GRID - 2)]
    with np.errstate(invalid="ignore", divide="ignore"):
        def w2_of(x):
            return (col(M) - col(k) * (x - col(tb))) / centrifugal_G(x, col(A), col(Bd), col(P))

        # march from the landing root in the direction in which ω² falls
        probe = w2_of(col(t_land) + col(d) * 1e-6)[:, 0] - w2_of(col(t_land))[:, 0]
        back = np.where(probe < 0, d, -d)
        stop = np.where(back == d, end, t0)
        tt = col(t_land) + np.linspace(0.0, 1.0, GRID)[None, :] * col(stop - t_land)
        w2 = w2_of(tt)
        dw = np.diff(w2, axis=1)
        turn = _first((dw > 0) & np.isfinite(dw))
    ok = landed & (turn >= 0)
    jt = np.clip(turn, 1, GRID - 2)
    r = np.arange(n)
    lo, hi = tt[r, jt - 1], tt[r, jt + 1]

    def h(x):
        return -k * centrifugal_G(x, A, Bd, P) - (M - k * (x - tb)) * centrifugal_G_slope(x, A, Bd, P)

    tr = _bisect(h, lo, hi)
    with np.errstate(invalid="ignore", divide="ignore"):
        wr2 = (M - k * (tr - tb)) / centrifugal_G(tr, A, Bd, P)
    good = ok & (wr2 > 0) & np.isfinite(wr2)
    out[rows[good]] = np.sqrt(wr2[good])
    return out


class CheckError(ValueError):
    """A design that the check cannot judge (no bias spring)."""


NO_SPRING = "`k` must be positive for check: without a bias spring the operating angle is not set by it"


def check(designs: list[Design], env: Envelope) -> list[CheckResult]:
    """The envelope check of each design (vectorised; see module doc). Needs k > 0."""
    for dsg in designs:
        if not dsg.k > 0:
            raise CheckError(NO_SPRING)
    res = check_arrays(DesignArrays.of(designs), env)
    out = []
    for i in range(len(designs)):
        vals = {}
        for key in CheckResult.__dataclass_fields__:
            v = res[key][i]
            if key == "passed":
                vals[key] = bool(v)
            elif key in ("reason", "critical_type"):
                vals[key] = v
            else:
                v = float(v)
                vals[key] = v if math.isfinite(v) else None
        out.append(CheckResult(**vals))
    return out


def _bounds(option, operating, name: str, default: tuple[float, float]):
    """One pair of bounds: the option's, else the spec table's (each end falling back), else the default."""
    if option is not None:
        return tuple(option), "options"
    lo, hi = (getattr(operating, f"{name}_{end}", None) for end in ("min", "max"))
    if lo is None and hi is None:
        return default, "default"
    return (default[0] if lo is None else lo, default[1] if hi is None else hi), "spec"


def resolve_envelope(operating, omega: tuple[float, float] | None, theta: tuple[float, float] | None) -> Envelope:
    """The envelope from the options, else the spec's [operating] table, else the defaults.

    ``operating`` is the spec's table (or None); each bound is taken from the first of
    these that gives it, and ``source`` says which were used.
    """
    w_lo, w_hi, t_lo, t_hi = DEFAULT_ENVELOPE
    (w_lo, w_hi), src_w = _bounds(omega, operating, "omega", (w_lo, w_hi))
    (t_lo, t_hi), src_t = _bounds(theta, operating, "theta", (t_lo, t_hi))
    sources = f"omega: {src_w}, theta: {src_t}"
    if not (0.0 <= w_lo < w_hi and math.isfinite(w_hi)):
        raise CheckError(f"the speed range must satisfy 0 <= omega_min < omega_max; got {w_lo}:{w_hi} rad/s")
    if not (-math.pi / 2 < t_lo < t_hi < math.pi / 2):
        raise CheckError(f"the angle window must lie inside ±90 deg with theta_min < theta_max; got {t_lo}:{t_hi} rad")
    return Envelope(w_lo, w_hi, t_lo, t_hi, sources)


SUGGEST_SUBDIVISIONS = 32
SUGGEST_ROUNDS = 7
"""Boundary refinement: each round splits the bracket into 32 (32⁷ ≈ 3e10)."""


@dataclass(frozen=True)
class Suggestion:
    """A changed design that passes the envelope: ``field`` set to ``value``."""

    field: str
    value: float
    design: Design
    result: CheckResult


def _passes(designs: list[Design], env: Envelope) -> np.ndarray:
    return check_arrays(DesignArrays.of(designs), env)["passed"].astype(bool)


def _refine(make, env: Envelope, fail_at: float, pass_at: float) -> float:
    """The boundary between a failing and a passing value, to ~1e-10 of the bracket: returns a passing value."""
    for _ in range(SUGGEST_ROUNDS):
        xs = np.linspace(fail_at, pass_at, SUGGEST_SUBDIVISIONS + 1)
        ok = _passes([make(x) for x in xs], env)
        first = int(np.argmax(ok))  # ok[-1] is the passing end
        fail_at, pass_at = xs[max(first - 1, 0)], xs[first]
        if first == 0:
            break
    return float(pass_at)


def _nearest_passing(make, env: Envelope, current: float, grid: np.ndarray) -> float | None:
    ok = _passes([make(x) for x in grid], env)
    if not ok.any():
        return None
    cands = []
    idx = np.flatnonzero(ok)
    for i in idx:
        # boundary between grid[i] (passing) and its failing neighbour towards the current value
        j = i - 1 if grid[i] > current else i + 1
        if 0 <= j < len(grid) and not ok[j]:
            cands.append(_refine(make, env, grid[j], grid[i]))
        elif (grid[i] - current) * (grid[j if 0 <= j < len(grid) else i] - current) <= 0:
            cands.append(float(grid[i]))
    if not cands:
        return None
    return min(cands, key=lambda x: abs(x - current))


def suggest(design: Design, env: Envelope) -> dict[str, Suggestion | None]:
    """For a failing design: the smallest spring k, the nearest λ and the nearest θ̄ that pass."""
    out: dict[str, Suggestion | None] = {}

    def done(field: str, value: float | None, make) -> None:
        if value is None:
            out[field] = None
            return
        d = make(value)
        out[field] = Suggestion(field, value, d, check([d], env)[0])

    k_make = lambda k: design.with_values(k=float(k))  # noqa: E731
    ks = design.k * np.geomspace(1.0, 1e4, 80)
    ok = _passes([k_make(k) for k in ks], env)
    if ok.any():
        i = int(np.argmax(ok))
        done("k", _refine(k_make, env, ks[i - 1], ks[i]) if i > 0 else float(ks[0]), k_make)
    else:
        done("k", None, k_make)

    lam_make = lambda lam: design.with_values(**{"lambda": float(lam)})  # noqa: E731
    done("lambda", _nearest_passing(lam_make, env, design.lam, design.lam * np.geomspace(0.25, 4.0, 241)), lam_make)

    tb_make = lambda tb: design.with_values(theta_bar=float(tb))  # noqa: E731
    grid = np.linspace(-math.radians(89.0), math.radians(89.0), 357)
    done("theta_bar", _nearest_passing(tb_make, env, design.theta_bar, grid), tb_make)
    return out
