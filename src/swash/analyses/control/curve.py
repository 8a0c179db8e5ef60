"""The control curve of one design: Pc(θ; ω) = c(θ) + ω² e(θ) and what each speed's curve holds.

The plant (c, e and their θ-derivatives), the curves at listed speeds, and the search grid
over the window split at the no-flow angle θ_nf, on which the folds, the range of Pc and the
largest slope at each speed are found exactly (the package doc has the method).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ...model import Design, centrifugal_G_jet
from ...model.coefficients import inertia_terms
from ...model.gas import balance_pressure, displacement, mean_torque, no_flow_angle
from ...model.gas_load import cycle_of
from ...numerics.roots import bracketed_roots
from ..envelope import Envelope

GRID = 401
"""Nodes of the search grid over the window (split at θ_nf); stationary points are refined from it."""
CURVE = 301
"""Points of each output curve over the window (with θ_nf and the folds added)."""
FLOW_STEP = 1e-10
"""Relative offsets θ_nf (1 + m ε), m = 1, 4, 16, of the one-sided slope at the no-flow angle."""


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
        G = centrifugal_G_jet(th, self.A, self.Bd, self.P0, order)
        c = [P[m] - sum(math.comb(m, j) * q[j] * load[m - j] for j in range(m + 1)) for m in range(order + 1)]
        e = [-sum(math.comb(m, j) * q[j] * G[m - j] for j in range(m + 1)) for m in range(order + 1)]
        return np.stack(c), np.stack(e)

    def band_half_width(self, theta) -> np.ndarray | None:
        """ΔPc(θ) = M_s cos²θ / (n a r) of the friction band (None without friction)."""
        if not self.design.has_friction:
            return None
        return self.design.friction_static * np.cos(np.asarray(theta, dtype=float)) ** 2 / self.nar

    def band_edge(self, sign: int) -> Plant:
        """The plant of the band's edge Pc(θ) + sign ΔPc(θ): the design with the moment M + sign M_s."""
        d = self.design
        return Plant.of(d.with_values(moment=d.moment + sign * d.friction_static, friction_static=0.0,
                                      friction_kinetic=0.0))

    def flow_side(self) -> tuple[np.ndarray, np.ndarray]:
        """(c, c') and (e, e') at θ_nf from the flow side (the slope of P* jumps there)."""
        c0, e0 = self.jets(self.theta_nf, 1)
        m = np.array([1.0, 4.0, 16.0])
        c1, _ = self.jets(self.theta_nf * (1.0 + m * FLOW_STEP), 1)
        slope = (8.0 * c1[1, 0] - 6.0 * c1[1, 1] + c1[1, 2]) / 3.0  # kills the √ε and ε terms
        return np.array([c0[0], slope]), e0



# -- the curves -----------------------------------------------------------------------------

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
    band_half_width: np.ndarray | None = None
    """With dry friction: ΔPc(θ) = M_s cos²θ / (n a r) [Pa], the plate holds its stroke while Pc stays
    within Pc(θ) ± ΔPc (docs/model.md#dry-friction); None without friction."""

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


# -- the search grid ------------------------------------------------------------------------

@dataclass(frozen=True)
class PieceEnd:
    """A one-sided end of a smooth piece: θ, (c, c') and (e, e')."""

    theta: float
    c: np.ndarray
    e: np.ndarray


@dataclass(frozen=True)
class SearchGrid:
    """The window split at θ_nf into smooth pieces: nodes, their jets (order 2), which cells lie
    inside one piece, and the one-sided ends of the pieces (window edges and both sides of θ_nf)."""

    x: np.ndarray
    c: np.ndarray
    e: np.ndarray
    cell: np.ndarray
    ends: tuple[PieceEnd, ...]
    corner: tuple[PieceEnd, PieceEnd] | None


def search_grid(plant: Plant, lo: float, hi: float) -> SearchGrid:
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

    def end(theta: float, flow_side: bool) -> PieceEnd:
        if flow_side:
            cs, es = plant.flow_side()
            return PieceEnd(theta, cs, es)
        cs, es = plant.jets(theta, 1)
        return PieceEnd(theta, cs, es)

    corner = (end(nf, False), end(nf, True)) if len(pieces) == 2 else None
    ends = (end(lo, lo == nf), end(hi, False)) + (corner or ())
    return SearchGrid(x, c, e, cell, ends, corner)


def sign_changes(x: np.ndarray, f: np.ndarray, cell: np.ndarray):
    """Cells of the grid where f changes sign (cells inside one piece), per row of f (rows, nodes).

    Returns (row, lo, hi) and the exact zeros at nodes as (row, node index)."""
    sign = np.sign(f)
    change = (sign[:, :-1] * sign[:, 1:] < 0) & cell
    rows, cols = np.nonzero(change)
    zr, zc = np.nonzero(sign == 0)
    return rows, x[cols], x[cols + 1], zr, zc


def _speed_roots(plant: Plant, g: SearchGrid, w: np.ndarray, order: int):
    """Roots of dPc/dθ (order 1: folds) or of d²Pc/dθ² (order 2) in the window at each w (rows)."""
    f = g.c[order][None, :] + w[:, None] * g.e[order][None, :]
    rows, lo, hi, zr, zc = sign_changes(g.x, f, g.cell)

    def fn(t):
        c, e = plant.jets(t, order + 1)
        ww = w[rows]
        return c[order] + ww * e[order], c[order + 1] + ww * e[order + 1]

    roots = bracketed_roots(fn, lo, hi, with_slope=True) if len(rows) else np.empty(0)
    return np.concatenate([rows, zr]), np.concatenate([roots, g.x[zc]])


@dataclass(frozen=True)
class AtSpeed:
    """What one speed's curve needs over the window (module doc), exact."""

    folds: list            # Fold per speed
    pc_range: list         # ((Pc min, θ), (Pc max, θ)) per speed
    slope_max: list        # (largest dPc/dθ, θ) per speed
    slope_abs_max: list    # (largest |dPc/dθ|, θ) per speed
    ends: list             # (Pc at θ_lo, Pc at θ_hi) per speed


def at_speeds(plant: Plant, g: SearchGrid, omegas: np.ndarray) -> AtSpeed:
    w = np.asarray(omegas, dtype=float) ** 2
    fold_rows, fold_t = _speed_roots(plant, g, w, 1)
    bend_rows, bend_t = _speed_roots(plant, g, w, 2)
    c_f, e_f = plant.jets(fold_t, 0)
    c_b, e_b = plant.jets(bend_t, 1)
    out = AtSpeed([], [], [], [], [])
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


def curves_at(plant: Plant, g: SearchGrid, env: Envelope, omegas: np.ndarray):
    lo, hi = env.theta_min, env.theta_max
    base = np.linspace(lo, hi, CURVE)
    if lo < plant.theta_nf < hi:
        base = np.sort(np.append(base, plant.theta_nf))
    s = at_speeds(plant, g, omegas)
    all_folds = [f for per in s.folds for f in per]
    nodes = np.concatenate([base, [f.theta for f in all_folds]])
    smooth_fold = np.concatenate([np.zeros(len(base), dtype=bool), [f.kind == "smooth" for f in all_folds]])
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
        # dPc/dθ = 0 at a located fold, not its rounding
        slope = np.where(smooth_fold[order], 0.0, c[1, order] + w * e[1, order])
        stable = slope < 0.0
        if corner is not None:  # at θ_nf both one-sided slopes count
            at = nodes[order] == plant.theta_nf
            right = float(corner[1].c[1] + w * corner[1].e[1])
            stable = np.where(at, stable & (right < 0.0), stable)
        curves.append(Curve(omega, env.omega_min <= omega <= env.omega_max, nodes[order], pc, slope, stable,
                            vol[order], torque[order], plant.band_half_width(nodes[order])))
        (low, _), (high, _) = s.pc_range[i]
        steep, t_steep = s.slope_abs_max[i]
        spans.append(Span(omega, s.ends[i][0], s.ends[i][1], low, high,
                          math.inf if steep == 0.0 else 1.0 / abs(steep), t_steep))
    return tuple(curves), tuple(all_folds), tuple(spans)
