"""The control curve: the crankcase pressure that holds each swash angle, and its verdict.

With the averaged gas moment (docs/model.md#gas-forces) the equilibrium is linear in the
crankcase pressure Pc, so the pressure that holds θ at speed ω is explicit:

    Pc(θ; ω) = P*(θ) − q(θ) [ω² G(θ) + k (θ − θ̄) − M],   q(θ) = cos²θ / (n a r)

with P* the balance pressure and G the centrifugal term (``centrifugal_G``). Write it
Pc = c(θ) + w e(θ) with w = ω², c = P* − q (k (θ − θ̄) − M) and e = −q G; then the slope
dPc/dθ = a(θ) + w b(θ), a = c', b = e', is affine in w as well. The equilibrium is stable
under constant Pc where dPc/dθ < 0 (f_θ = −n a r sec²θ dPc/dθ); an extremum of Pc(θ) is a
fold (the stroke jumps, a hysteresis band opens); a Pc outside [Ps, Pd] is unreachable.

The verdict over the speeds [ω_min, ω_max] and the window [θ_lo, θ_hi]. For each θ the
conditions a + w b < 0, c + w e ≤ Pd and c + w e ≥ Ps are affine in w, so the worst of
them over the window (a maximum of affine functions) is convex in w and the speeds at which
all hold form one interval. Hence: the design is controllable iff it is good at ω_min
(checked exactly: the largest slope over the window sits at an end, at the corner or where
d²Pc/dθ² = 0; the extreme Pc at an end, the corner or a fold) and the first speed at which it
fails lies above ω_max. Starting from a good ω_min, at each θ the condition that breaks first
breaks at a closed-form w:

    fold:        w_f(θ) = −a/b  where b > 0      (dPc/dθ reaches 0)
    above Pd:    w_d(θ) = (Pd − c)/e  where e > 0
    below Ps:    w_s(θ) = (Ps − c)/e  where e < 0

and the first failing speed is ω* = sqrt(min over θ of those), a one-dimensional minimum:
at a window edge, at the corner θ_nf (the no-flow angle, where the slope of P* jumps and the
one-sided values count), or at an interior stationary point, where for the fold
(w_f)' ∝ a'b − ab' = 0 (there dPc/dθ = d²Pc/dθ² = 0: a fold pair is born) and for the
bounds c'e + (P − c)e' = 0. The stationary points are bracketed on a grid of each smooth
piece and refined by bracketed Newton with exact θ-derivatives (P* up to the third from
``balance_pressure``), so ω* is located to rounding, far inside 1e-9 relative. On the flow
side of θ_nf the second derivative of P* grows like (θ − θ_nf)^(−1/2); the one-sided slope
there is extrapolated from three points (Richardson in √ε, to about 1e-11 relative).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from ..model import Design, centrifugal_G
from ..model.coefficients import inertia_terms
from ..model.gas import balance_pressure, displacement, mean_torque, no_flow_angle
from ..model.gas_load import cycle_of
from ..model.parameters import PARAMETERS
from ..model.units import BAR, RPM
from .envelope import Envelope
from .results import Source, Table

REASONS = ("fold", "unreachable")
"""Why a design is not controllable: the curve folds (dPc/dθ reaches 0 in the window, edges
included), or it needs a crankcase pressure outside [Ps, Pd]."""
GRID = 401
"""Nodes of the search grid over the window (split at θ_nf); stationary points are refined from it."""
CURVE = 301
"""Points of each output curve over the window (with θ_nf and the folds added)."""
FLOW_STEP = 1e-10
"""Relative offsets θ_nf (1 + m ε), m = 1, 4, 16, of the one-sided slope at the no-flow angle."""
NEWTON_STEPS = 100


@dataclass(frozen=True)
class Plant:
    """The pieces of the control curve of one design: Pc = c(θ) + ω² e(θ) (module doc)."""

    design: Design
    A: float
    Bd: float
    P0: float
    nar: float
    theta_nf: float

    @classmethod
    def of(cls, d: Design) -> Plant:
        gas = cycle_of(d)
        A, Bd, P0 = inertia_terms(d.mG, d.rho, d.r, d.l, d.delta, d.n, d.mP)
        nar = d.n * float(gas.area) * d.r
        return cls(d, float(A), float(Bd), float(P0), nar, float(no_flow_angle(gas)))

    @property
    def gas(self):
        return cycle_of(self.design)

    def jets(self, theta, order: int = 1) -> tuple[np.ndarray, np.ndarray]:
        """c and e and their θ-derivatives up to ``order`` (≤ 3), each of shape (order + 1, *θ.shape)."""
        th = np.asarray(theta, dtype=float)
        d = self.design
        P = balance_pressure(th, self.gas, order)
        s2, c2 = np.sin(2.0 * th), np.cos(2.0 * th)
        q = [(1.0 + c2) / 2.0, -s2, -2.0 * c2, 4.0 * s2][: order + 1]
        q = [v / self.nar for v in q]
        load = [d.k * (th - d.theta_bar) - d.moment, d.k + 0.0 * th] + [0.0 * th] * 2
        G = [centrifugal_G(th, self.A, self.Bd, self.P0, j) for j in range(order + 1)]
        c = [P[m] - sum(math.comb(m, j) * q[j] * load[m - j] for j in range(m + 1)) for m in range(order + 1)]
        e = [-sum(math.comb(m, j) * q[j] * G[m - j] for j in range(m + 1)) for m in range(order + 1)]
        return np.stack(c), np.stack(e)

    def flow_side(self) -> tuple[np.ndarray, np.ndarray]:
        """(c, c') and (e, e') at θ_nf from the flow side (the slope of P* jumps there)."""
        c0, e0 = self.jets(self.theta_nf, 1)
        m = np.array([1.0, 4.0, 16.0])
        c1, _ = self.jets(self.theta_nf * (1.0 + m * FLOW_STEP), 1)
        slope = (8.0 * c1[1, 0] - 6.0 * c1[1, 1] + c1[1, 2]) / 3.0  # kills the √ε and ε terms
        return np.array([c0[0], slope]), e0


# -- results --------------------------------------------------------------------------------

@dataclass(frozen=True)
class Curve:
    """The control curve at one speed: SI arrays over θ (rad), Pc (Pa), stable where dPc/dθ < 0."""

    omega: float
    in_envelope: bool
    theta: np.ndarray
    crankcase: np.ndarray
    slope: np.ndarray
    stable: np.ndarray
    displacement: np.ndarray
    torque: np.ndarray

    @property
    def power(self) -> np.ndarray:
        """Indicated power ⟨T⟩ ω [W]."""
        return self.torque * self.omega

    @property
    def gain(self) -> np.ndarray:
        """The plant gain dθ/dPc = 1/(dPc/dθ) [rad/Pa]; inf at a fold."""
        with np.errstate(divide="ignore"):
            return 1.0 / self.slope


@dataclass(frozen=True)
class Fold:
    """An extremum of Pc(θ) at one speed: ``smooth`` (dPc/dθ = 0) or at the ``corner`` θ_nf."""

    omega: float
    theta: float
    crankcase: float
    kind: str = "smooth"


@dataclass(frozen=True)
class Span:
    """The crankcase pressures that cover the window at one speed, and the smallest plant gain."""

    omega: float
    at_theta_min: float
    at_theta_max: float
    lowest: float
    highest: float
    min_abs_gain: float
    theta_at_min_abs_gain: float


@dataclass(frozen=True)
class Failure:
    """Where the curve first fails: speed, θ and Pc there (SI), and why."""

    reason: str
    speed: float
    theta: float
    crankcase: float


def failure_words(reason: str, speed: float, theta: float, crankcase: float, suction: float, discharge: float) -> str:
    """Why a curve fails (one of :data:`REASONS`) at (ω, θ, Pc), in words and people's units."""
    at = f"{speed / RPM:.6g} rpm (θ = {math.degrees(theta):.4g}°, Pc = {crankcase / BAR:.6g} bar)"
    if reason == "fold":
        return f"fold at {at}: dPc/dθ reaches 0, the stroke jumps"
    side = "above Pd" if crankcase >= discharge else "below Ps"
    return f"unreachable at {at}: the needed Pc is {side} ({suction / BAR:.4g}-{discharge / BAR:.4g} bar)"


@dataclass(frozen=True)
class ControlResult:
    """The control curve of one design over its envelope, at the listed speeds (SI units).

    ``failure`` is the first failure from omega_min up to omega_max (None: controllable);
    ``critical`` the first at any speed from omega_min (None: none up to 1e6 rad/s), whose
    speed less omega_max is the ``margin``.
    """

    envelope: Envelope
    design: Design
    no_flow_angle: float
    failure: Failure | None
    critical: Failure | None
    curves: tuple[Curve, ...]
    folds: tuple[Fold, ...]
    spans: tuple[Span, ...]
    boundary: Curve | None = None
    """The curve at the first failing speed (for the figure), None when controllable."""
    source: Source = field(default_factory=Source)
    notes: tuple[str, ...] = ()
    """Notes on the inputs (curves asked for outside the envelope): computed all the same."""

    @property
    def controllable(self) -> bool:
        return self.failure is None

    @property
    def margin(self) -> float | None:
        return None if self.critical is None else self.critical.speed - self.envelope.omega_max

    def as_dict(self) -> dict:
        f, c = self.failure, self.critical
        return self.source.as_dict() | {
            "envelope": self.envelope.as_dict(),
            "suction": self.design.suction,
            "discharge": self.design.discharge,
            "no_flow_angle": self.no_flow_angle,
            "controllable": self.controllable,
            "reason": None if f is None else f.reason,
            "fail_speed": None if f is None else f.speed,
            "fail_theta": None if f is None else f.theta,
            "fail_crankcase": None if f is None else f.crankcase,
            "critical_reason": None if c is None else c.reason,
            "critical_speed": None if c is None else c.speed,
            "critical_theta": None if c is None else c.theta,
            "critical_crankcase": None if c is None else c.crankcase,
            "margin": self.margin,
            "curves": [{
                "omega": k.omega, "in_envelope": k.in_envelope, "theta": k.theta.tolist(),
                "crankcase": k.crankcase.tolist(), "stable": k.stable.tolist(),
                "displacement": k.displacement.tolist(), "torque": k.torque.tolist(), "power": k.power.tolist(),
                "gain": [g if math.isfinite(g) else None for g in k.gain.tolist()],
            } for k in self.curves],
            "folds": [{"omega": f.omega, "theta": f.theta, "crankcase": f.crankcase, "kind": f.kind}
                      for f in self.folds],
            "span": [{"omega": s.omega, "crankcase_at_theta_min": s.at_theta_min,
                      "crankcase_at_theta_max": s.at_theta_max, "crankcase_min": s.lowest,
                      "crankcase_max": s.highest,
                      "min_abs_gain": s.min_abs_gain if math.isfinite(s.min_abs_gain) else None,
                      "theta_at_min_abs_gain": s.theta_at_min_abs_gain} for s in self.spans],
            "notes": list(self.notes),
        }

    def tables(self) -> dict[str, Table]:
        """control.csv: omega, theta, crankcase, stable (1 or 0), displacement, torque, power, gain
        ("" at a fold)."""
        rows = [[k.omega, t, p, int(s), v, q, w, g if math.isfinite(g) else ""]
                for k in self.curves
                for t, p, s, v, q, w, g in zip(k.theta.tolist(), k.crankcase.tolist(), k.stable.tolist(),
                                               k.displacement.tolist(), k.torque.tolist(), k.power.tolist(),
                                               k.gain.tolist())]
        return {"control.csv": Table(["omega", "theta", "crankcase", "stable", "displacement", "torque", "power",
                                      "gain"], rows)}


# -- the search grid ------------------------------------------------------------------------

@dataclass(frozen=True)
class _End:
    """A one-sided end of a smooth piece: θ, (c, c') and (e, e')."""

    theta: float
    c: np.ndarray
    e: np.ndarray


@dataclass(frozen=True)
class _Grid:
    """The window split at θ_nf into smooth pieces: nodes, their jets (order 2), which cells lie
    inside one piece, and the one-sided ends of the pieces (window edges and both sides of θ_nf)."""

    x: np.ndarray
    c: np.ndarray
    e: np.ndarray
    cell: np.ndarray
    ends: tuple[_End, ...]
    corner: tuple[_End, _End] | None


def _grid(plant: Plant, lo: float, hi: float) -> _Grid:
    nf = plant.theta_nf
    cuts = [lo] + ([nf] if lo < nf < hi else []) + [hi]
    pieces = []
    for a, b in zip(cuts[:-1], cuts[1:]):
        n = max(int(round(GRID * (b - a) / (hi - lo))), 24)
        x = np.linspace(a, b, n)
        if a == nf:  # the flow side: its first node just inside (d²P*/dθ² is infinite at θ_nf)
            x[0] = nf * (1.0 + FLOW_STEP)
        pieces.append(x)
    x = np.concatenate(pieces)
    cell = np.ones(len(x) - 1, dtype=bool)
    cell[np.cumsum([len(p) for p in pieces])[:-1] - 1] = False
    c, e = plant.jets(x, 2)

    def end(theta: float, flow_side: bool) -> _End:
        if flow_side:
            cs, es = plant.flow_side()
            return _End(theta, cs, es)
        cs, es = plant.jets(theta, 1)
        return _End(theta, cs, es)

    corner = (end(nf, False), end(nf, True)) if len(pieces) == 2 else None
    ends = (end(lo, lo == nf), end(hi, False)) + (corner or ())
    return _Grid(x, c, e, cell, ends, corner)


def _refine(fn, lo: np.ndarray, hi: np.ndarray, f_lo: np.ndarray) -> np.ndarray:
    """Roots of fn in the brackets [lo, hi] (opposite signs at the ends), all at once.

    ``fn(t, idx)`` gives (value, derivative) for the brackets ``idx``; Newton steps that leave
    the bracket are replaced by bisection, so every root converges to rounding.
    """
    lo, hi, f_lo = (np.array(v, dtype=float) for v in (lo, hi, f_lo))
    t = 0.5 * (lo + hi)
    active = np.arange(len(t))
    for _ in range(NEWTON_STEPS):
        if not len(active):
            break
        f, df = fn(t[active], active)
        zero = f == 0.0
        left = np.sign(f) == np.sign(f_lo[active])
        lo[active] = np.where(left | zero, t[active], lo[active])
        hi[active] = np.where(left & ~zero, hi[active], t[active])
        f_lo[active] = np.where(left, f, f_lo[active])
        with np.errstate(divide="ignore", invalid="ignore"):
            step = t[active] - f / df
        inside = np.isfinite(step) & (step > lo[active]) & (step < hi[active])
        new = np.where(inside, step, 0.5 * (lo[active] + hi[active]))
        new = np.where(zero, t[active], new)
        width = hi[active] - lo[active]
        done = zero | (np.abs(new - t[active]) <= 4e-16 * np.abs(t[active])) | (width <= 4e-16 * np.abs(t[active]))
        t[active] = new
        active = active[~done]
    return t


def _brackets(x: np.ndarray, f: np.ndarray, cell: np.ndarray):
    """Cells of the grid where f changes sign (cells inside one piece), per row of f (rows, nodes).

    Returns (row, lo, hi, f_lo) and the exact zeros at nodes as (row, node index)."""
    sign = np.sign(f)
    change = (sign[:, :-1] * sign[:, 1:] < 0) & cell
    rows, cols = np.nonzero(change)
    zr, zc = np.nonzero(sign == 0)
    return rows, x[cols], x[cols + 1], f[rows, cols], zr, zc


def _speed_roots(plant: Plant, g: _Grid, w: np.ndarray, order: int):
    """Roots of dPc/dθ (order 1: folds) or of d²Pc/dθ² (order 2) in the window at each w (rows)."""
    f = g.c[order][None, :] + w[:, None] * g.e[order][None, :]
    rows, lo, hi, f_lo, zr, zc = _brackets(g.x, f, g.cell)

    def fn(t, idx):
        c, e = plant.jets(t, order + 1)
        ww = w[rows[idx]]
        return c[order] + ww * e[order], c[order + 1] + ww * e[order + 1]

    roots = _refine(fn, lo, hi, f_lo) if len(rows) else np.empty(0)
    return np.concatenate([rows, zr]), np.concatenate([roots, g.x[zc]])


@dataclass(frozen=True)
class _AtSpeed:
    """What one speed's curve needs over the window (module doc), exact."""

    folds: list            # Fold per speed
    pc_range: list         # ((Pc min, θ), (Pc max, θ)) per speed
    slope_max: list        # (largest dPc/dθ, θ) per speed
    slope_abs_max: list    # (largest |dPc/dθ|, θ) per speed
    ends: list             # (Pc at θ_lo, Pc at θ_hi) per speed


def _at_speeds(plant: Plant, g: _Grid, omegas: np.ndarray) -> _AtSpeed:
    w = np.asarray(omegas, dtype=float) ** 2
    fold_rows, fold_t = _speed_roots(plant, g, w, 1)
    bend_rows, bend_t = _speed_roots(plant, g, w, 2)
    c_f, e_f = plant.jets(fold_t, 0)
    c_b, e_b = plant.jets(bend_t, 1)
    out = _AtSpeed([], [], [], [], [])
    grid_slope = g.c[1][None, :] + w[:, None] * g.e[1][None, :]
    for i, wi in enumerate(w):
        omega = float(omegas[i])
        folds = [Fold(omega, float(t), float(c_f[0, j] + wi * e_f[0, j]))
                 for j, t in enumerate(fold_t) if fold_rows[j] == i]
        if g.corner is not None:
            left, right = (float(end.c[1] + wi * end.e[1]) for end in g.corner)
            if left * right <= 0.0:  # the slope changes sign across the corner: an extremum there
                end = g.corner[0]
                folds.append(Fold(omega, end.theta, float(end.c[0] + wi * end.e[0]), "corner"))
        folds.sort(key=lambda f: f.theta)
        pcs = [(float(end.c[0] + wi * end.e[0]), end.theta) for end in g.ends] + [(f.crankcase, f.theta) for f in folds]
        slopes = ([(float(end.c[1] + wi * end.e[1]), end.theta) for end in g.ends]
                  + [(float(c_b[1, j] + wi * e_b[1, j]), float(t)) for j, t in enumerate(bend_t) if bend_rows[j] == i]
                  + [(float(s), float(t)) for s, t in zip(grid_slope[i], g.x)])
        out.folds.append(folds)
        out.pc_range.append((min(pcs), max(pcs)))
        out.slope_max.append(max(slopes))
        out.slope_abs_max.append(max(slopes, key=lambda v: abs(v[0])))
        out.ends.append((pcs[0][0], pcs[1][0]))
    return out


# -- the verdict ----------------------------------------------------------------------------

def _start_failure(plant: Plant, g: _Grid, omega: float) -> Failure | None:
    """The failure at the lowest speed itself, if the curve is not good there (unreachable first)."""
    s = _at_speeds(plant, g, np.array([omega]))
    Ps, Pd = plant.design.suction, plant.design.discharge
    (low, t_low), (high, t_high) = s.pc_range[0]
    if high > Pd or low < Ps:
        theta, pc = (t_high, high) if high - Pd >= Ps - low else (t_low, low)
        return Failure("unreachable", omega, theta, pc)
    slope, t_slope = s.slope_max[0]
    if slope >= 0.0:
        folds = s.folds[0]
        if folds:
            return Failure("fold", omega, folds[0].theta, folds[0].crankcase)
        c, e = plant.jets(t_slope, 0)
        return Failure("fold", omega, t_slope, float(c[0] + omega**2 * e[0]))
    return None


def _first_failure(plant: Plant, g: _Grid, omega_lo: float) -> Failure | None:
    """The first speed above a good omega_lo at which the curve fails: min over θ of w_f, w_d, w_s."""
    Ps, Pd = plant.design.suction, plant.design.discharge
    c, e = g.c, g.e
    candidates = []  # (w, reason, θ)

    def closed_form(c0, c1, e0, e1):
        with np.errstate(divide="ignore", invalid="ignore"):
            wf = np.where(e1 > 0.0, -c1 / np.where(e1 > 0.0, e1, 1.0), np.inf)
            wd = np.where(e0 > 0.0, (Pd - c0) / np.where(e0 > 0.0, e0, 1.0), np.inf)
            ws = np.where(e0 < 0.0, (Ps - c0) / np.where(e0 < 0.0, e0, 1.0), np.inf)
        return {"fold": wf, "above": wd, "below": ws}

    def add(values: dict, thetas):
        for key, wv in values.items():
            for wi, ti in zip(np.atleast_1d(wv).tolist(), np.atleast_1d(thetas).tolist()):
                if math.isfinite(wi):
                    candidates.append((wi, "fold" if key == "fold" else "unreachable", ti))

    add(closed_form(c[0], c[1], e[0], e[1]), g.x)  # the grid (a safety net; the refined points beat it)
    for end in g.ends:
        add(closed_form(end.c[0], end.c[1], end.e[0], end.e[1]), end.theta)
    # interior stationary points of each closed form: h = 0, refined with h' (module doc)
    hs = {
        "fold": (c[2] * e[1] - c[1] * e[2], e[1] > 0.0),
        "above": (c[1] * e[0] + (Pd - c[0]) * e[1], e[0] > 0.0),
        "below": (c[1] * e[0] + (Ps - c[0]) * e[1], e[0] < 0.0),
    }
    for key, (h, valid) in hs.items():
        cell = g.cell & valid[:-1] & valid[1:]
        _, lo, hi, f_lo, _, zc = _brackets(g.x, h[None, :], cell)
        bound = Pd if key == "above" else Ps

        def fn(t, idx, key=key, bound=bound):
            cj, ej = plant.jets(t, 3)
            if key == "fold":
                return cj[2] * ej[1] - cj[1] * ej[2], cj[3] * ej[1] - cj[1] * ej[3]
            return cj[1] * ej[0] + (bound - cj[0]) * ej[1], cj[2] * ej[0] + (bound - cj[0]) * ej[2]

        t = np.concatenate([_refine(fn, lo, hi, f_lo) if len(lo) else np.empty(0), g.x[zc]])
        if len(t):
            cj, ej = plant.jets(t, 1)
            add({key: closed_form(cj[0], cj[1], ej[0], ej[1])[key]}, t)
    if not candidates:
        return None
    w, reason, theta = min(candidates, key=lambda v: (v[0], v[1] != "unreachable"))
    w = max(w, omega_lo**2)
    if not w <= PARAMETERS["omega"].hi ** 2:
        return None
    cj, ej = plant.jets(theta, 0)  # Pc is continuous: either side of θ_nf
    return Failure(reason, math.sqrt(w), theta, float(cj[0] + w * ej[0]))


# -- the analysis ---------------------------------------------------------------------------

def control_curve(d: Design, env: Envelope, speeds) -> ControlResult:
    """The control curve of a design with a gas cycle over the envelope, at the listed speeds (rad/s).

    Inputs are checked by :func:`swash.api.control.control` (θ window inside [0, 89.9°], speeds
    in the model's domain); the crankcase pressure of the design is not used.
    """
    plant = Plant.of(d)
    lo, hi = env.theta_min, env.theta_max
    g = _grid(plant, lo, hi)
    failure = _start_failure(plant, g, env.omega_min)
    critical = failure if failure is not None else _first_failure(plant, g, env.omega_min)
    if failure is None and critical is not None and critical.speed <= env.omega_max:
        failure = critical
    omegas = np.asarray(sorted(set(float(w) for w in speeds)), dtype=float)
    curves, folds, spans = _curves(plant, g, env, omegas)
    boundary = None if failure is None else _curves(plant, g, env, np.array([failure.speed]))[0][0]
    return ControlResult(env, d, plant.theta_nf, failure, critical, curves, folds, spans, boundary)


def curve_at(d: Design, omega: float, theta, envelope: Envelope | None = None) -> Curve:
    """The control curve of a design at one speed ω (rad/s) over the angles ``theta`` (rad, in
    [0, 89.9°]): Pc, dPc/dθ, stability, displacement and mean torque, vectorised over θ."""
    plant = Plant.of(d)
    th = np.asarray(theta, dtype=float)
    c, e = plant.jets(th, 1)
    w = float(omega) ** 2
    pc, slope = c[0] + w * e[0], c[1] + w * e[1]
    gas = plant.gas
    inside = True if envelope is None else envelope.omega_min <= omega <= envelope.omega_max
    return Curve(float(omega), inside, th, pc, slope, slope < 0.0, displacement(th, gas), mean_torque(th, gas))


def _curves(plant: Plant, g: _Grid, env: Envelope, omegas: np.ndarray):
    lo, hi = env.theta_min, env.theta_max
    base = np.linspace(lo, hi, CURVE)
    if lo < plant.theta_nf < hi:
        base = np.sort(np.append(base, plant.theta_nf))
    s = _at_speeds(plant, g, omegas)
    all_folds = [f for per in s.folds for f in per]
    nodes = np.concatenate([base, [f.theta for f in all_folds]])
    c, e = plant.jets(nodes, 1)
    gas = plant.gas
    vol, torque = displacement(nodes, gas), mean_torque(nodes, gas)
    corner = g.corner
    curves, spans = [], []
    for i, omega in enumerate(omegas.tolist()):
        w = omega * omega
        mine = np.concatenate([np.arange(len(base)),
                               len(base) + np.flatnonzero([f.omega == omega for f in all_folds]).astype(int)])
        order = mine[np.argsort(nodes[mine], kind="stable")]
        pc = c[0, order] + w * e[0, order]
        slope = c[1, order] + w * e[1, order]
        stable = slope < 0.0
        if corner is not None:  # at θ_nf both one-sided slopes count
            at = nodes[order] == plant.theta_nf
            right = float(corner[1].c[1] + w * corner[1].e[1])
            stable = np.where(at, stable & (right < 0.0), stable)
        curves.append(Curve(omega, env.omega_min <= omega <= env.omega_max, nodes[order], pc, slope, stable,
                            vol[order], torque[order]))
        (low, _), (high, _) = s.pc_range[i]
        steep, t_steep = s.slope_abs_max[i]
        spans.append(Span(omega, s.ends[i][0], s.ends[i][1], low, high,
                          math.inf if steep == 0.0 else 1.0 / abs(steep), t_steep))
    return tuple(curves), tuple(all_folds), tuple(spans)
