"""The gas load over one revolution: instantaneous Fθ and T, kinks, harmonics, extrema.

The model notes, gas section (with paper eq. 7):

    Fθ(φ, θ) = a r sec²θ Σ_i (p_i − Pc)(1 + sin ψ_i),   T(φ, θ) = −a r tanθ Σ_i (p_i − Pc) cos ψ_i

with ψ_i = φ − α_i, α_i = 2π(i−1)/n. The n cylinders are identical and evenly spaced, so
both repeat every 2π/n and contain only the shaft orders 0, n, 2n, … Since Σ_i sin ψ_i =
Σ_i cos ψ_i = 0, Pc enters Fθ only as the constant −n a r sec²θ Pc (``gas.crankcase_slope``)
and T not at all. Valid for 0 ≤ θ < π/2; conventions and the cycle itself are in ``gas``.

API:

- ``instantaneous(phi, theta, gas, crankcase) -> InstantLoad``: Fθ, T, ∂Fθ/∂θ, ∂T/∂θ at fixed φ
- ``scalar_load(gas, crankcase)``: the same at one (φ, θ) in plain floats, for ODE right-hand sides
- ``kink_angles(theta, gas) -> KinkAngles``: φ of TDC, BDC and valve openings of every cylinder
- ``angle_to_next_kink(phi, theta, gas)``: the shaft angle to the next of them
- ``harmonics(theta, gas, crankcase, orders) -> Harmonics``: exact Fourier amplitudes and phases
- ``extrema(theta, gas, crankcase) -> GasExtrema``: exact min and max over a revolution
"""

from __future__ import annotations

import itertools
import math
from dataclasses import dataclass
from functools import lru_cache
from typing import NamedTuple

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .gas import GAUSS_NODES, TDC_SPLIT, TWO_PI, GasCycle, valve_events

Array = NDArray[np.float64]
Mask = NDArray[np.bool_]

PHASE_PER_SUBPIECE = 8.0
"""Harmonics: each smooth piece is cut so that k_max spans at most this phase (rad) per cut."""
EXTREMA_SAMPLES = 16
"""Extrema: sign changes of dF/dφ are bracketed on this many cells per smooth interval."""
EXTREMA_BISECTIONS = 44
"""Bisection steps on each bracket: cells are at most (2π/3)/16 long, so φ to ~1e-14 rad."""
KINK_KINDS = ("TDC", "BDC", "suction opens", "discharge opens")


class InstantLoad(NamedTuple):
    """The gas load of all n cylinders at one (φ, θ): N·m."""

    moment: Array | float
    torque: Array | float
    moment_theta: Array | float
    torque_theta: Array | float


class _State(NamedTuple):
    """Per-design quantities of the cycle that do not depend on φ."""

    n: Array
    ar: Array
    delta: Array
    ddelta: Array
    tan: Array
    sec2: Array
    V0: Array
    V1: Array
    kap: Array
    Ps: Array
    Pd: Array
    p_b: Array
    flows: Mask
    crankcase: Array


def _state(theta: ArrayLike, gas: GasCycle, crankcase: ArrayLike) -> _State:
    ev = valve_events(theta, gas)
    tan = np.tan(np.asarray(theta, dtype=float))
    sec2 = 1.0 + tan * tan
    ar = gas.area * np.asarray(gas.r, dtype=float)
    f = (gas.n, gas.clearance, gas.kappa, gas.suction, gas.discharge, crankcase)
    n, V0, kap, Ps, Pd, Pc = (np.asarray(v, dtype=float) for v in f)
    return _State(n, ar, ar * tan, ar * sec2, tan, sec2, V0, ev.V1, kap, Ps, Pd, ev.p_b, ev.flows, Pc)


def _cylinder_axis(st: _State, ndim: int) -> tuple[Array, Mask | None]:
    """α_i on a leading axis of length max n, and the mask of real cylinders (None if all are)."""
    n_max = int(np.max(st.n))
    i = np.arange(n_max, dtype=float).reshape((n_max,) + (1,) * ndim)
    alpha = TWO_PI * i / st.n
    return alpha, (None if np.all(st.n == n_max) else i < st.n)


def _polytrope(x: Array, st: _State, growing: Mask) -> tuple[Array, Array, Array]:
    """u = 1 + sin ψ, V and p_poly = Pd (V0/V)^κ (growing) or p_b (V1/V)^κ at x = ψ + π/2."""
    u = 2.0 * np.sin(x / 2.0) ** 2
    V = st.V0 + st.delta * u
    p_poly = np.where(growing, st.Pd * (st.V0 / V) ** st.kap, st.p_b * (st.V1 / V) ** st.kap)
    return u, V, p_poly


def _sum_cylinders(f: Array, mask: Mask | None) -> Array:
    return np.sum(f if mask is None else np.where(mask, f, 0.0), axis=0)


def instantaneous(phi: ArrayLike, theta: ArrayLike, gas: GasCycle, crankcase: ArrayLike) -> InstantLoad:
    """Fθ(φ, θ), T(φ, θ) summed over the n cylinders, and their θ-derivatives at fixed φ.

    ∂/∂θ holds φ fixed (the variational equations of eq. 10 need it); at a valve event
    the constant-pressure side is taken. The all-scalar call skips numpy (ODE right-hand sides).
    """
    if all(np.ndim(v) == 0 for v in (phi, theta, crankcase, *_gas_values(gas))):
        phi_, theta_, crankcase_ = (np.asarray(v, dtype=float).item() for v in (phi, theta, crankcase))
        return _instantaneous_scalar(phi_, theta_, gas, crankcase_)
    st = _state(theta, gas, crankcase)
    phi = np.asarray(phi, dtype=float)
    ndim = np.broadcast(phi, st.delta, st.n, st.crankcase).ndim
    alpha, mask = _cylinder_axis(st, ndim)
    x = np.mod(phi - alpha + np.pi / 2.0, TWO_PI)
    growing = x <= np.pi
    u, V, p_poly = _polytrope(x, st, growing)
    p = np.clip(p_poly, st.Ps, st.Pd)
    inside = (p_poly > st.Ps) & (p_poly < st.Pd)
    ref_rate = np.where(growing | ~st.flows, 0.0, 2.0 / st.V1)
    p_theta = np.where(inside, st.kap * p_poly * st.ddelta * (ref_rate - u / V), 0.0)
    excess, cos_psi = p - st.crankcase, np.sin(x)
    along_u = _sum_cylinders(excess * u, mask)
    along_cos = _sum_cylinders(excess * cos_psi, mask)
    theta_u = _sum_cylinders(p_theta * u, mask)
    theta_cos = _sum_cylinders(p_theta * cos_psi, mask)
    return InstantLoad(
        moment=st.ar * st.sec2 * along_u,
        torque=-st.ar * st.tan * along_cos,
        moment_theta=st.ar * st.sec2 * (2.0 * st.tan * along_u + theta_u),
        torque_theta=-st.ar * (st.sec2 * along_cos + st.tan * theta_cos),
    )


def _gas_values(gas: GasCycle) -> tuple:
    return (gas.n, gas.bore, gas.r, gas.clearance, gas.kappa, gas.suction, gas.discharge)


def _instantaneous_scalar(phi: float, theta: float, gas: GasCycle, crankcase: float) -> InstantLoad:
    """The same sums as :func:`instantaneous` in plain floats (tens of µs instead of ~100)."""
    return _scalar_sums(phi, theta, *_scalar_constants(gas, crankcase))


def _scalar_constants(gas: GasCycle, crankcase: float) -> tuple:
    """(a r, V0, κ, Ps, Pd, V4 − V0, Pc, (cos α_i, sin α_i), V0/V4) of one design as Python floats."""
    n, d, r, V0, kap, Ps, Pd = (float(v) for v in _gas_values(gas))
    swept = V0 * math.expm1(math.log(Pd / Ps) / kap)  # V4 − V0; the flow test of ``gas``
    turns = tuple((math.cos(a), math.sin(a)) for a in (TWO_PI * i / n for i in range(int(n))))
    rho = math.exp(-math.log(Pd / Ps) / kap)  # V0/V4 = V2/V1 when gas flows
    return math.pi * d * d / 4.0 * r, V0, kap, Ps, Pd, swept, float(crankcase), turns, rho


def _scalar_sums(phi: float, theta: float, ar: float, V0: float, kap: float, Ps: float, Pd: float,
                 swept: float, crankcase: float, turns: tuple, rho: float) -> InstantLoad:
    """The sums of :func:`instantaneous` at one (φ, θ): each cylinder's angle past TDC x_i by
    turning (cos x, sin x) of piston 1 through α_i, its phase by the sign of sin x (the volume
    grows for 0 ≤ x ≤ π), and the valve events as volumes (V4 on re-expansion, V2 = V1 V0/V4
    on compression), so that a power is taken only on a polytrope."""
    tan = math.tan(theta)
    sec2 = 1.0 + tan * tan
    delta, ddelta = ar * tan, ar * sec2
    V1 = V0 + 2.0 * delta
    flows = swept / delta < 2.0 if delta > 0.0 else swept == 0.0
    if flows:
        p_b, rate, V4, V2 = Ps, 2.0 / V1, V0 + swept, V1 * rho  # rate: d ln V1/dθ over ddelta
    else:
        p_b, rate, V4, V2 = Pd * (V0 / V1) ** kap, 0.0, math.inf, V0
    c1, s1 = -math.sin(phi), math.cos(phi)  # cos and sin of x_1 = φ + π/2
    along_u = along_cos = theta_u = theta_cos = 0.0
    for ca, sa in turns:
        cos_x = c1 * ca + s1 * sa
        sin_x = s1 * ca - c1 * sa  # = cos ψ_i
        u = 1.0 - cos_x
        V = V0 + delta * u
        if sin_x >= 0.0:  # the volume grows: re-expansion from Pd until V4, then suction
            if V0 < V < V4:
                p = Pd * (V0 / V) ** kap
                p_theta = -kap * p * ddelta * u / V
            else:
                p, p_theta = (Pd if V <= V0 else Ps), 0.0
        elif V > V2 and (V < V1 or not flows):  # compression from p_b at BDC until V2
            p = p_b * (V1 / V) ** kap
            p_theta = kap * p * ddelta * (rate - u / V)
        else:
            p, p_theta = (Pd if V <= V2 else Ps), 0.0
        theta_u += p_theta * u
        theta_cos += p_theta * sin_x
        along_u += (p - crankcase) * u
        along_cos += (p - crankcase) * sin_x
    return InstantLoad(
        moment=ar * sec2 * along_u,
        torque=-ar * tan * along_cos,
        moment_theta=ar * sec2 * (2.0 * tan * along_u + theta_u),
        torque_theta=-ar * (sec2 * along_cos + tan * theta_cos),
    )


class ScalarLoad:
    """The load of one design at one (φ, θ) in plain floats, for ODE right-hand sides.

    Calling it gives the same sums as the scalar path of :func:`instantaneous`, with the design's
    constants converted once and no dispatch on the inputs' types (about 6 µs a call instead of
    16 for 7 pistons). :meth:`valve_angles` gives where the valves open at θ, the kinks of the
    load that move with θ.
    """

    def __init__(self, gas: GasCycle, crankcase: float):
        if not all(np.ndim(v) == 0 for v in (crankcase, *_gas_values(gas))):
            raise ValueError("ScalarLoad needs one design: every field of the cycle and the crankcase pressure scalar")
        self._constants = _scalar_constants(gas, crankcase)

    def __call__(self, phi: float, theta: float) -> InstantLoad:
        return _scalar_sums(phi, theta, *self._constants)

    def valve_angles(self, theta: float) -> tuple[float, float] | None:
        """(x_s, x_d): the angles past TDC (x = ψ + π/2) at which suction and discharge open at θ,
        the closed forms of :func:`swash.model.gas.valve_events`; None when no gas flows."""
        ar, _, _, _, _, swept, _, _, rho = self._constants
        delta = ar * math.tan(theta)
        if not delta > 0.0 or not swept / delta < 2.0:  # the flow test of :func:`_scalar_sums`
            return None
        half = swept / delta / 2.0
        x_d = math.pi + 2.0 * math.asin(math.sqrt(min(max(1.0 - rho * (1.0 - half), 0.0), 1.0)))
        return 2.0 * math.asin(math.sqrt(half)), x_d


def scalar_load(gas: GasCycle, crankcase: float) -> ScalarLoad:
    """``load(phi, theta) -> InstantLoad`` of one design in plain floats (:class:`ScalarLoad`)."""
    return ScalarLoad(gas, crankcase)


@dataclass(frozen=True)
class KinkAngles:
    """Shaft angles where some cylinder's pressure has a kink (TDC, BDC, valve openings).

    ``phi`` holds all 4n of them in [0, 2π), sorted (kink axis first); the pattern repeats
    every ``period`` = 2π/n, whose 4 angles in [0, 2π/n) are ``per_period`` with ``kind``
    indexing KINK_KINDS. Without flow the valve events sit on BDC and TDC (duplicates).
    """

    phi: Array
    period: Array
    per_period: Array
    kind: NDArray[np.int_]


def _period_kinks(theta: ArrayLike, gas: GasCycle) -> tuple[Array, NDArray[np.int_], Array]:
    """(angles in [0, 2π/n) sorted along a leading axis of 4, their kinds, the period)."""
    ev = valve_events(theta, gas)
    period = TWO_PI / np.asarray(gas.n, dtype=float)
    psi = np.stack(np.broadcast_arrays(-np.pi / 2.0, np.pi / 2.0, ev.psi_suction, ev.psi_discharge, period)[:4])
    reduced = np.mod(psi, period)  # φ = ψ + α_i, and every α_i is a multiple of the period
    reduced = np.where(reduced >= period, reduced - period, reduced)
    kind = np.argsort(reduced, axis=0, kind="stable")
    return np.take_along_axis(reduced, kind, axis=0), kind, period + 0.0 * reduced[0]


def angle_to_next_kink(phi: ArrayLike, theta: ArrayLike, gas: GasCycle, skip: float = 1e-10) -> Array:
    """How far the shaft turns from φ to the next kink of Fθ (dead centre or valve event of any
    cylinder) at swash angle θ, kinks closer than ``skip`` [rad] counted as passed: where a step
    of an integrator should end."""
    per_period, _, period = _period_kinks(theta, gas)
    ahead = per_period - np.mod(np.asarray(phi, dtype=float), period)
    ahead = np.where(ahead <= skip, ahead + period, ahead)
    return np.min(ahead, axis=0)


def kink_angles(theta: ArrayLike, gas: GasCycle) -> KinkAngles:
    """The kinks of Fθ(φ) and T(φ) over a revolution (one n for all designs)."""
    n = np.unique(np.asarray(gas.n))
    if n.size != 1:
        raise ValueError(f"kink_angles needs one number of pistons `n` for all designs; got {n.tolist()}")
    per_period, kind, period = _period_kinks(theta, gas)
    shifts = period * np.arange(int(n[0])).reshape((-1, 1) + (1,) * period.ndim)
    phi = (per_period[None] + shifts).reshape((-1,) + per_period.shape[1:])
    return KinkAngles(phi=phi, period=period, per_period=per_period, kind=kind)


@dataclass(frozen=True)
class Harmonics:
    """Amplitudes A_k ≥ 0 and phases φ_k of A_k cos(kφ + φ_k) in Fθ(φ) and T(φ), N·m.

    Order 0 holds the mean itself (signed, phase 0). Leading axis: the orders asked for.
    """

    orders: NDArray[np.int_]
    moment_amplitude: Array
    moment_phase: Array
    torque_amplitude: Array
    torque_phase: Array


@lru_cache(maxsize=64)
def _harmonic_rule(cuts: int, graded: bool) -> tuple[Array, Array]:
    """Composite Gauss rule on [0, 1]: ``cuts`` equal parts, plus TDC_SPLIT when graded."""
    t, w = np.polynomial.legendre.leggauss(GAUSS_NODES)
    edges = np.linspace(0.0, 1.0, cuts + 1)
    if graded:
        edges = np.unique(np.append(edges, TDC_SPLIT))
    tau = np.concatenate([lo + (hi - lo) * (t + 1.0) / 2.0 for lo, hi in itertools.pairwise(edges)])
    weight = np.concatenate([(hi - lo) * w / 2.0 for lo, hi in itertools.pairwise(edges)])
    return tau, weight


def harmonics(theta: ArrayLike, gas: GasCycle, crankcase: ArrayLike, orders: ArrayLike) -> Harmonics:
    """Exact shaft-order content of Fθ and T: one cylinder's Fourier coefficient by Gauss
    quadrature on its four smooth pieces, times Σ_i e^{−ikα_i} = n if n | k else 0."""
    k = np.asarray(orders, dtype=int).reshape(-1)
    st = _state(theta, gas, crankcase)
    ev = valve_events(theta, gas)
    ndim = np.broadcast(st.delta, st.n, st.crankcase).ndim
    cuts = max(1, math.ceil(int(k.max(initial=0)) * math.pi / PHASE_PER_SUBPIECE))
    x_s, x_d = ev.psi_suction + np.pi / 2.0, ev.psi_discharge + np.pi / 2.0
    pieces = ((0.0, x_s, True), (np.pi, x_s, False), (x_d, np.pi, True), (x_d, TWO_PI, False))
    coeff_F = coeff_T = 0.0
    for start, end, graded in pieces:  # graded pieces run from their TDC end
        tau, w = (v.reshape((-1,) + (1,) * ndim) for v in _harmonic_rule(cuts, graded))
        x = start + (end - start) * tau
        _, _, p_poly = _polytrope(x, st, x <= np.pi)
        excess = np.clip(p_poly, st.Ps, st.Pd) - st.crankcase
        weight = w * np.abs(end - start)
        wave = np.exp(-1j * k.reshape((-1,) + (1,) * (ndim + 1)) * (x - np.pi / 2.0))
        coeff_F = coeff_F + np.sum(weight * excess * 2.0 * np.sin(x / 2.0) ** 2 * wave, axis=1)
        coeff_T = coeff_T + np.sum(weight * excess * np.sin(x) * wave, axis=1)
    k_b = k.reshape((-1,) + (1,) * ndim)
    cylinders = np.where(k_b % st.n.astype(int) == 0, st.n, 0.0)
    total_F = cylinders * st.ar * st.sec2 * coeff_F / TWO_PI
    total_T = -cylinders * st.ar * st.tan * coeff_T / TWO_PI
    return Harmonics(k, *_amplitude_phase(k_b, total_F), *_amplitude_phase(k_b, total_T))


def _amplitude_phase(k: NDArray[np.int_], c: np.ndarray) -> tuple[Array, Array]:
    """Fθ = c_0 + Σ_{k≥1} 2|c_k| cos(kφ + arg c_k), from the complex coefficients c_k."""
    amplitude = np.where(k == 0, c.real, 2.0 * np.abs(c))
    phase = np.where((k == 0) | (np.abs(c) == 0.0), 0.0, np.angle(c))
    return amplitude, phase


@dataclass(frozen=True)
class GasExtrema:
    """Minimum and maximum over a revolution of Fθ(φ) and T(φ) [N·m], with a φ in
    [0, 2π/n) where each occurs (it recurs every 2π/n)."""

    moment_min: Array
    moment_min_phi: Array
    moment_max: Array
    moment_max_phi: Array
    torque_min: Array
    torque_min_phi: Array
    torque_max: Array
    torque_max_phi: Array


def _slopes(phi: Array, ref: Array, st: _State, ndim: int) -> tuple[Array, Array]:
    """dFθ/dφ and dT/dφ on the smooth interval containing ``ref``: each cylinder keeps the
    branch it has at ``ref``, so the one-sided slopes at the interval's kinks come out right."""
    alpha, mask = _cylinder_axis(st, ndim)
    x_ref = np.mod(ref - alpha + np.pi / 2.0, TWO_PI)
    growing = x_ref <= np.pi
    _, _, p_ref = _polytrope(x_ref, st, growing)
    inside = (p_ref > st.Ps) & (p_ref < st.Pd)
    x = x_ref + (phi - ref)
    u, V, p_poly = _polytrope(x, st, growing)
    p = np.where(inside, p_poly, np.clip(p_ref, st.Ps, st.Pd))
    sin_x = np.sin(x)
    p_x = np.where(inside, -st.kap * p_poly * st.delta * sin_x / V, 0.0)
    excess = p - st.crankcase
    dF = st.ar * st.sec2 * _sum_cylinders(p_x * u + excess * sin_x, mask)
    dT = -st.ar * st.tan * _sum_cylinders(p_x * sin_x + excess * np.cos(x), mask)
    return dF, dT


def _bisect(lo: Array, hi: Array, slope_lo: Array, slope, ref: Array) -> Array:
    """Roots of ``slope`` bracketed by [lo, hi] (where the signs differ), else lo."""
    bracketed = (slope_lo <= 0.0) != (slope(hi, ref) <= 0.0)
    for _ in range(EXTREMA_BISECTIONS):
        mid = 0.5 * (lo + hi)
        same = (slope(mid, ref) <= 0.0) == (slope_lo <= 0.0)
        lo, hi = np.where(same, mid, lo), np.where(same, hi, mid)
    return np.where(bracketed, 0.5 * (lo + hi), lo)


def extrema(theta: ArrayLike, gas: GasCycle, crankcase: ArrayLike) -> GasExtrema:
    """Exact extremes of Fθ(φ) and T(φ): the kinks are candidates, and so are the stationary
    points found by bisection on the analytic dφ-slope between consecutive kinks."""
    st = _state(theta, gas, crankcase)
    kinks, _, period = _period_kinks(theta, gas)
    shape = np.broadcast_shapes(kinks.shape[1:], st.delta.shape, st.n.shape, st.crankcase.shape)
    lead = (1,) * (len(shape) - kinks.ndim + 1)
    kinks = np.broadcast_to(kinks.reshape((4,) + lead + kinks.shape[1:]), (4,) + shape)
    period = np.broadcast_to(period, shape)
    ndim = len(shape)
    ends = np.concatenate([kinks[1:], kinks[:1] + period[None]])
    s = np.arange(EXTREMA_SAMPLES + 1).reshape((-1,) + (1,) * (ndim + 1)) / EXTREMA_SAMPLES
    grid = kinks[None] + (ends - kinks)[None] * s  # (cells + 1, 4 intervals, ...)
    ref = np.broadcast_to(0.5 * (kinks + ends), grid.shape)
    dF, dT = _slopes(grid, ref, st, ndim + 2)
    out = {}
    for name, which, slope in (("moment", 0, dF), ("torque", 1, dT)):

        def one(phi, at, which=which):
            return _slopes(phi, at, st, ndim + 2)[which]

        roots = _bisect(grid[:-1], grid[1:], slope[:-1], one, ref[:-1])
        candidates = np.concatenate([kinks, roots.reshape((-1,) + roots.shape[2:])])
        values = getattr(instantaneous(candidates, theta, gas, crankcase), name)
        for label, pick in (("min", np.argmin), ("max", np.argmax)):
            at = pick(values, axis=0)[None]
            out[f"{name}_{label}"] = np.take_along_axis(values, at, axis=0)[0]
            out[f"{name}_{label}_phi"] = np.mod(np.take_along_axis(candidates, at, axis=0)[0], period)
    return GasExtrema(**out)
