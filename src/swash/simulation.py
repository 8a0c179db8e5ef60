"""Time simulation of eq. 10/11 for batches of designs and initial states.

The swash plate layer over :mod:`swash.numerics.integrate`: the speed profile ω(t),
the right-hand side built from each design's coefficients, stroke stops, and the
summary an engineer reads (settling, overshoot, the equilibrium the run ends on and
whether it left the branch it started on).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from .model import (
    Design,
    acceleration_terms,
    centrifugal_B,
    centrifugal_G_slope,
    follower_inertia_0,
    inertia_A,
    inertia_M2,
    static_moment,
)
from .units import RPM

FOLLOWER_LIMIT = math.radians(89.0)
"""With followers a run stops when |θ| passes 89°: sec⁴θ grows without bound there."""
SETTLING_BAND = 0.02
SETTLING_TIMES = 5.0
"""The default run lasts this many 2 % settling times of the linearisation at the final speed."""
UNDAMPED_PERIODS = 20.0
DEFAULT_T_END = 10.0
NEWTON_ITERATIONS = 30
JUMP = math.radians(5.0)
"""A tracked equilibrium that moves more than this between two samples has vanished."""


@dataclass(frozen=True)
class SpeedProfile:
    """ω(t): constant, a linear ramp, or a table interpolated linearly (held at its ends)."""

    t: np.ndarray
    omega: np.ndarray
    description: str

    @classmethod
    def constant(cls, omega: float) -> SpeedProfile:
        return cls(np.array([0.0]), np.array([float(omega)]), f"constant {omega / RPM:.6g} rpm")

    @classmethod
    def ramp(cls, omega0: float, omega1: float, duration: float) -> SpeedProfile:
        rpm = 1.0 / RPM
        text = f"ramp {omega0 * rpm:.6g} to {omega1 * rpm:.6g} rpm over {duration:.6g} s"
        return cls(np.array([0.0, float(duration)]), np.array([float(omega0), float(omega1)]), text)

    @classmethod
    def table(cls, t, omega, source: str) -> SpeedProfile:
        return cls(np.asarray(t, float), np.asarray(omega, float), f"profile {source}")

    def __call__(self, t):
        return np.interp(t, self.t, self.omega)

    @property
    def end(self) -> float:
        """Time after which ω no longer changes."""
        return float(self.t[-1])

    @property
    def final(self) -> float:
        return float(self.omega[-1])


@dataclass(frozen=True)
class Coefficients:
    """Per-trajectory coefficients of eq. 10 (arrays of shape (m,))."""

    A: np.ndarray
    Bd: np.ndarray
    P0: np.ndarray
    c: np.ndarray
    k: np.ndarray
    theta_bar: np.ndarray
    M: np.ndarray

    @classmethod
    def of(cls, designs: list[Design]) -> Coefficients:
        col = lambda fn: np.array([fn(d) for d in designs], dtype=float)  # noqa: E731
        return cls(
            A=col(inertia_A), Bd=col(centrifugal_B), P0=col(follower_inertia_0),
            c=col(lambda d: d.c), k=col(lambda d: d.k), theta_bar=col(lambda d: d.theta_bar), M=col(lambda d: d.moment),
        )

    def rows(self, idx) -> tuple:
        return tuple(getattr(self, f)[idx] for f in ("A", "Bd", "P0", "c", "k", "theta_bar", "M"))


@dataclass
class Summary:
    """What one run did (SI). ``equilibrium`` is the stable equilibrium at the final speed
    nearest the final state; ``tracked`` the equilibrium followed quasi-statically from the
    start, None where it vanished at ``branch_lost_speed`` (a fold: the plate jumps)."""

    final_theta: float
    min_theta: float
    max_theta: float
    overshoot: float | None
    settling_time: float | None
    equilibrium: float | None
    tracked: float | None
    branch_lost_speed: float | None
    branch_lost_time: float | None
    settled: bool
    on_tracked_branch: bool
    status: str
    message: str
    impacts: int


@dataclass
class Trajectory:
    """One run: samples on a uniform grid, its summary, impacts and sticking intervals."""

    design: Design
    theta0: float
    theta_dot0: float
    t: np.ndarray
    theta: np.ndarray
    theta_dot: np.ndarray
    omega: np.ndarray
    summary: Summary
    impacts: list = field(default_factory=list)
    sticking: list = field(default_factory=list)
    stops: tuple[float, float] | None = None

    @property
    def displacement(self) -> np.ndarray | None:
        """Displacement per revolution n π d²/4 · 2 r tan θ (m³) when the design gives a bore."""
        d = self.design
        if d.bore is None or not d.has_followers:
            return None
        return d.n * math.pi * d.bore**2 / 4.0 * 2.0 * d.r * np.tan(self.theta)


def stiffness(theta, omega, d: Design):
    """f_θ(θ) = ω² G'(θ) + k: the stiffness of the linearisation about an equilibrium."""
    return omega**2 * centrifugal_G_slope(theta, inertia_A(d), centrifugal_B(d), follower_inertia_0(d)) + d.k


def stable_equilibria(d: Design, omega: float) -> np.ndarray:
    """All stable roots of f(θ) at speed ω in the model's range (scan and Newton)."""
    lim = FOLLOWER_LIMIT if d.has_followers else math.pi
    th = np.linspace(-lim, lim, 7201)
    f = static_moment(th, omega, d)
    roots = []
    for i in np.flatnonzero(np.sign(f[1:]) != np.sign(f[:-1])):
        r = _newton(d, omega, 0.5 * (th[i] + th[i + 1]), th[i], th[i + 1])
        if r is not None and stiffness(r, omega, d) > 0:
            roots.append(r)
    roots += [float(t) for t in th[f == 0.0] if stiffness(t, omega, d) > 0]
    return np.array(sorted(roots))


def _newton(d: Design, omega: float, x: float, lo: float = -math.inf, hi: float = math.inf) -> float | None:
    for _ in range(NEWTON_ITERATIONS):
        fx, slope = static_moment(x, omega, d), stiffness(x, omega, d)
        if slope == 0.0:
            return None
        step = fx / slope
        x_new = x - step
        if not lo <= x_new <= hi:  # safeguard inside a bracket
            x_new = 0.5 * (lo + hi) if math.isfinite(lo) else x_new
            if static_moment(x_new, omega, d) * static_moment(lo, omega, d) > 0:
                lo = x_new
            else:
                hi = x_new
        if abs(x_new - x) <= 1e-15 * max(1.0, abs(x)):
            return float(x_new)
        x = x_new
    return float(x) if abs(static_moment(x, omega, d)) < 1e-10 * (1.0 + abs(d.k)) else None


def rest_points(d: Design, omega: float, stop: tuple[float, float] | None) -> np.ndarray:
    """Where the plate can come to rest: stable equilibria between the stops, and a stop
    itself where the net moment presses the plate onto it."""
    roots = stable_equilibria(d, omega)
    if stop is None:
        return roots
    lo, hi = stop
    inside = [r for r in roots if lo <= r <= hi]
    if math.isfinite(lo) and static_moment(lo, omega, d) > 0:  # θ'' < 0 at rest on the lower stop
        inside.append(lo)
    if math.isfinite(hi) and static_moment(hi, omega, d) < 0:
        inside.append(hi)
    return np.array(sorted(inside))


def nearest_stable(d: Design, omega: float, theta: float) -> float | None:
    roots = stable_equilibria(d, omega)
    return None if not len(roots) else float(roots[np.argmin(np.abs(roots - theta))])


def track_equilibrium(d: Design, t: np.ndarray, omega: np.ndarray, theta0: float, start: float | None = None):
    """Follow the stable equilibrium nearest θ0 at ω(0) (or ``start``) quasi-statically along ω(t).

    Returns (θ* at the end or None, speed and time where the branch vanished or None).
    """
    x = nearest_stable(d, float(omega[0]), theta0) if start is None else start
    if x is None:
        return None, float(omega[0]), float(t[0])
    for ti, wi in zip(t[1:], omega[1:]):
        y = _newton(d, float(wi), x)
        if y is None or abs(y - x) > JUMP or stiffness(y, float(wi), d) <= 0:
            return None, float(wi), float(ti)
        x = y
    return x, None, None


def linear_settling_time(d: Design, omega: float, theta: float) -> float | None:
    """2 % settling time of M2 ξ'' + c ξ' + f_θ ξ = 0 at θ (None when undamped or unstable)."""
    m2 = inertia_M2(theta, d)
    kk = stiffness(theta, omega, d)
    if kk <= 0 or d.c <= 0:
        return None
    s = np.roots([m2, d.c, kk])
    rate = float(np.min(-s.real))
    return math.log(1.0 / SETTLING_BAND) / rate


def default_t_end(d: Design, profile: SpeedProfile, theta0: float) -> float:
    """Long enough to settle: the profile's end plus five 2 % settling times at the final speed."""
    eq = nearest_stable(d, profile.final, theta0)
    if eq is None:
        return max(profile.end, DEFAULT_T_END)
    ts = linear_settling_time(d, profile.final, eq)
    if ts is None:  # undamped: a number of periods of the small oscillation
        m2 = inertia_M2(eq, d)
        kk = stiffness(eq, profile.final, d)
        period = 2 * math.pi * math.sqrt(m2 / kk) if kk > 0 else DEFAULT_T_END
        return profile.end + UNDAMPED_PERIODS * period
    return profile.end + SETTLING_TIMES * ts


class EquilibriumCache:
    """Stable equilibria and quasi-static tracks per design, shared by the runs of a batch."""

    def __init__(self, profile: SpeedProfile, t_eval: np.ndarray):
        self.profile = profile
        self.t = t_eval
        self.omega = profile(t_eval)
        self._roots: dict = {}
        self._tracks: dict = {}

    def roots(self, key: int, d: Design, omega: float, stop=None) -> np.ndarray:
        if (key, omega, stop) not in self._roots:
            self._roots[key, omega, stop] = rest_points(d, omega, stop)
        return self._roots[key, omega, stop]

    def nearest(self, key: int, d: Design, omega: float, theta: float, stop=None) -> float | None:
        r = self.roots(key, d, omega, stop)
        return None if not len(r) else float(r[np.argmin(np.abs(r - theta))])

    def track(self, key: int, d: Design, theta0: float, n: int):
        """Follow the stable equilibrium nearest θ0 at ω(0) along ω(t) up to sample n."""
        start = self.nearest(key, d, float(self.omega[0]), theta0)
        if start is None:
            return None, float(self.omega[0]), float(self.t[0])
        if (key, start, n) not in self._tracks:
            w = self.omega[:n]
            moving = np.r_[True, np.diff(w) != 0.0]  # only where ω changes
            self._tracks[key, start, n] = track_equilibrium(d, self.t[:n][moving], w[moving], start, start)
        return self._tracks[key, start, n]


RAMP_ALLOWANCES = 4.0
"""A ramp with no duration lasts the whole run: this many settling allowances at its final speed."""


def whole_run_ramp(designs: list[Design], omega0: float, omega1: float, thetas: list[float | None]) -> SpeedProfile:
    """A linear ramp over the whole run when neither its duration nor the end time is given."""
    final = SpeedProfile.constant(omega1)
    allowance = max(default_t_end(d, final, d.theta_bar if th is None else th) for d in designs for th in thetas)
    return SpeedProfile.ramp(omega0, omega1, RAMP_ALLOWANCES * allowance)


def summarise(d: Design, key: int, cache: EquilibriumCache, t, theta, omega, theta0: float, status: str,
              message: str, impacts: int, t_settle_from: float, stop=None) -> Summary:
    eq = cache.nearest(key, d, float(omega[-1]), float(theta[-1]), stop)
    tracked, lost_w, lost_t = cache.track(key, d, theta0, len(t))
    overshoot = settling = None
    settled = False
    if eq is not None:
        change = eq - theta0
        scale = max(abs(change), math.radians(1.0))
        band = SETTLING_BAND * scale
        err = np.abs(theta - eq)
        after = t >= t_settle_from
        outside = np.flatnonzero(after & (err > band))
        settled = bool(err[-1] <= band and status == "finished")
        if settled:
            settling = float(t[outside[-1] + 1]) if len(outside) else float(t[np.argmax(after)])
        past = (theta - eq) * np.sign(change) if change != 0 else np.abs(theta - eq)
        overshoot = float(max(0.0, past[after].max()) / scale) if after.any() else 0.0
    on_tracked = bool(settled and tracked is not None and abs(tracked - eq) < 1e-6)
    return Summary(
        final_theta=float(theta[-1]), min_theta=float(theta.min()), max_theta=float(theta.max()),
        overshoot=overshoot, settling_time=settling, equilibrium=eq, tracked=tracked,
        branch_lost_speed=lost_w, branch_lost_time=lost_t, settled=settled, on_tracked_branch=on_tracked,
        status=status, message=message, impacts=impacts,
    )


STATUS_WORDS = {0: "finished", 1: "model limit", -1: "failed"}


def simulate(
    designs: list[Design],
    profile: SpeedProfile,
    *,
    theta0: list[float] | None = None,
    theta_dot0: float = 0.0,
    t_end: float | None = None,
    rtol: float = 1e-8,
    atol: float = 1e-10,
    samples: int = 2001,
    stops: list[tuple[float, float, float] | None] | None = None,
    progress=None,
) -> list[Trajectory]:
    """Integrate eq. 10/11 for every (design, θ0) pair in one vectorised batch.

    θ0 defaults to each design's θ̄; ``stops`` gives (θ_min, θ_max, e) per design.
    With followers and no stops a run ends when |θ| passes 89°.
    """
    from .numerics.integrate import Stops, integrate_batch

    runs = [(i, th) for i, d in enumerate(designs) for th in (theta0 if theta0 is not None else [d.theta_bar])]
    di = np.array([i for i, _ in runs])
    run_designs = [designs[i] for i in di]
    if t_end is None:
        t_end = max(default_t_end(d, profile, th) for d in designs for th in {th for i, th in runs if designs[i] is d})
    coef = Coefficients.of(designs)
    t_eval = np.linspace(0.0, t_end, samples)
    y0 = np.array([[th, theta_dot0] for _, th in runs], dtype=float)
    constant = bool(np.all(profile.omega == profile.omega[0]))
    w_const = float(profile.omega[0])

    def rhs(t, y, idx):
        terms = coef.rows(0) if len(designs) == 1 else coef.rows(di[idx])
        w = w_const if constant else profile(t)
        acc = acceleration_terms(y[:, 0], y[:, 1], w, *terms)
        return np.stack([y[:, 1], acc], axis=1)

    stop_rows = None
    if stops is not None and any(s is not None for s in stops):
        per = [stops[i] if stops[i] is not None else (-np.inf, np.inf, 0.0) for i in di]
        stop_rows = Stops(*(np.array(col, dtype=float) for col in zip(*per)))
    limit = np.array([FOLLOWER_LIMIT if d.has_followers else np.inf for d in run_designs])
    res = integrate_batch(rhs, (0.0, t_end), y0, t_eval, rtol=rtol, atol=atol, stops=stop_rows,
                          q_limit=limit if np.isfinite(limit).any() else None, progress=progress)
    out = []
    omega = profile(res.t)
    cache = EquilibriumCache(profile, res.t)
    impacts_of: dict[int, list] = {}
    for imp in res.impacts:
        impacts_of.setdefault(imp.trajectory, []).append(imp)
    sticking_of: dict[int, list] = {}
    for j, a, b in res.sticking:
        sticking_of.setdefault(j, []).append((a, b))
    for r, ((key, th0), d) in enumerate(zip(runs, run_designs)):
        n = int(res.n_valid[r])
        t, theta, theta_dot = res.t[:n], res.y[r, 0, :n], res.y[r, 1, :n]
        impacts = impacts_of.get(r, [])
        status = STATUS_WORDS[int(res.status[r])]
        message = res.message[r] if res.status[r] != 0 else ""
        if res.status[r] == 1:
            message = f"|θ| reached 89° at t = {res.t_final[r]:.6g} s: sec⁴θ grows without bound, eq. 10 no longer holds"
        stop = None if stop_rows is None else (float(stop_rows.lo[r]), float(stop_rows.hi[r]))
        if stop is not None and not (math.isfinite(stop[0]) or math.isfinite(stop[1])):
            stop = None
        summary = summarise(d, key, cache, t, theta, omega[:n], th0, status, message, len(impacts), profile.end, stop)
        sticking = sticking_of.get(r, [])
        out.append(Trajectory(d, th0, theta_dot0, t, theta, theta_dot, omega[:n], summary, impacts, sticking, stop))
    return out
