"""Gas forces on the pistons: the ideal compressor cycle (the model notes, gas section).

Conventions: piston i sits at α_i = 2π(i−1)/n, ψ_i = φ − α_i, TDC at ψ = −π/2 is held
fixed and V = V0 + a r tanθ (1 + sin ψ). Internally x = ψ + π/2 (angle past TDC) and
1 + sin ψ = 2 sin²(x/2), which keeps full relative accuracy near TDC. Valid for
0 ≤ θ < π/2 only; inputs are assumed valid (validation happens elsewhere). SI units,
absolute pressures. Every function broadcasts over θ and the fields of :class:`GasCycle`.

API (this module; the ripple over a revolution is in ``gas_ripple``):

- ``GasCycle(n, bore, r, clearance, kappa, suction, discharge)``, ``.area``
- ``cylinder_volume(psi, theta, gas)``, ``displacement(theta, gas)``
- ``valve_events(theta, gas) -> ValveEvents``, ``no_flow_angle(gas)``
- ``cylinder_pressure(psi, theta, gas)``
- ``balance_pressure(theta, gas, order=1)``: P* and its θ-derivatives, shape (order+1, ...)
- ``balance_pressure_gradient(theta, gas) -> dict``: ∂P*/∂q, q in suction, discharge,
  kappa, clearance
- ``crankcase_slope(theta, gas, order=0)``: ∂M_gas/∂Pc = −n a r sec²θ and its θ-derivatives
- ``gas_moment(theta, gas, crankcase, order=1)``: M_gas and its θ-derivatives
- ``mean_torque(theta, gas)``, ``volumetric_efficiency(theta, gas)``,
  ``indicated_power(theta, gas, omega)``

Derivatives in θ are Taylor coefficients (``gas_taylor``) propagated through the closed-form
valve events and the quadrature, with the pieces mapped onto fixed intervals, so the higher
orders are exact derivatives of the computed lower ones.

Smoothness at the no-flow angle θ_nf: P* is continuous but its slope jumps, because above
θ_nf the BDC pressure p_b = max(Ps, Pd (V0/V1)^κ) stays at Ps instead of falling with V1;
and on the flow side d²P*/dθ² grows like (θ − θ_nf)^(−1/2), the suction event moving with
infinite speed. At θ = θ_nf exactly the no-flow side's values are returned; with Pd = Ps,
θ_nf = 0 and every θ ≥ 0 counts as flowing (P* ≡ Ps).
"""

from __future__ import annotations

import itertools
import math
from dataclasses import dataclass
from functools import cache

import numpy as np
from numpy.typing import ArrayLike, NDArray

from . import gas_taylor as tj

Array = NDArray[np.float64]

GAUSS_NODES = 16
"""Gauss-Legendre nodes on each of the two sub-pieces of a polytropic piece."""
TDC_SPLIT = 0.2
"""A polytropic piece is split at this fraction of its length from its TDC end: the
integrand's complex singularity (V = 0) lies near TDC, at a distance relative to the
piece set by the pressure ratio alone (P* to ~1e-14 up to Pd/Ps = 30, 2e-13 at 100)."""
MAX_ORDER = 3
"""Highest θ-derivative of P* and M_gas offered."""
CHUNK = 2048
"""P* is evaluated on flat chunks of this many (design, θ) points: the node arrays stay in cache."""
TWO_PI = 2.0 * math.pi


@dataclass(frozen=True)
class GasCycle:
    """The ideal compressor cycle of one design's cylinders (all absolute pressures, SI).

    ``n`` pistons (n ≥ 3) of bore d on a pitch circle of radius r, clearance (dead)
    volume V0 > 0 per cylinder at TDC, polytropic exponent 1 ≤ κ ≤ 1.67 (κ = 1 is the
    isothermal cycle, handled exactly), suction Ps > 0 and discharge Pd ≥ Ps.
    Any field may be an array: designs broadcast against each other and against θ.
    """

    n: int | ArrayLike
    bore: float | ArrayLike
    r: float | ArrayLike
    clearance: float | ArrayLike
    kappa: float | ArrayLike
    suction: float | ArrayLike
    discharge: float | ArrayLike

    @property
    def area(self) -> Array:
        """Piston area a = π d²/4."""
        return np.pi * np.asarray(self.bore, dtype=float) ** 2 / 4.0


@dataclass(frozen=True)
class ValveEvents:
    """The valve events of one cylinder in closed form (the model notes, gas section).

    ``psi_suction`` is where suction opens (V = V4), ``psi_discharge`` where discharge
    opens (V = V2). Without flow (V4 ≥ V1) no valve opens: the pressure follows
    Pd (V0/V)^κ all round, and by convention ψ_s = π/2 (BDC), ψ_d = 3π/2 (TDC), V2 = V0.
    """

    V1: Array
    V4: Array
    p_b: Array
    V2: Array
    flows: NDArray[np.bool_]
    psi_suction: Array
    psi_discharge: Array


def _fields(gas: GasCycle) -> tuple[Array, ...]:
    """(n, a, r, V0, κ, Ps, Pd) as float arrays."""
    values = (gas.n, gas.bore, gas.r, gas.clearance, gas.kappa, gas.suction, gas.discharge)
    n, d, r, V0, kap, Ps, Pd = (np.asarray(v, dtype=float) for v in values)
    return n, np.pi * d * d / 4.0, r, V0, kap, Ps, Pd


def _re_expansion_swept(V0: Array, kap: Array, Ps: Array, Pd: Array) -> tuple[Array, Array]:
    """(V4 − V0, V0/V4), with V4 = V0 (Pd/Ps)^(1/κ); expm1 keeps Pd ≈ Ps accurate."""
    log_ratio = np.log(Pd / Ps)
    return V0 * np.expm1(log_ratio / kap), np.exp(-log_ratio / kap)


def cylinder_volume(psi: ArrayLike, theta: ArrayLike, gas: GasCycle) -> Array:
    """V = V0 + a r tanθ (1 + sin ψ): TDC at ψ = −π/2 holds V0 at every stroke."""
    _, a, r, V0, *_ = _fields(gas)
    x = np.asarray(psi, dtype=float) + np.pi / 2.0
    return V0 + a * r * np.tan(theta) * 2.0 * np.sin(x / 2.0) ** 2


def displacement(theta: ArrayLike, gas: GasCycle) -> Array:
    """Swept volume per revolution n a 2 r tanθ (stroke s = 2 r tanθ)."""
    n, a, r, *_ = _fields(gas)
    return n * a * 2.0 * r * np.tan(theta)


def no_flow_angle(gas: GasCycle) -> Array:
    """The θ below which no valve opens: V1 = V4, i.e. tanθ = (V4 − V0)/(2 a r)."""
    _, a, r, V0, kap, Ps, Pd = _fields(gas)
    return np.arctan(_re_expansion_swept(V0, kap, Ps, Pd)[0] / (2.0 * a * r))


def _suction_fraction(theta: ArrayLike, gas: GasCycle) -> tuple[Array, NDArray[np.bool_], Array]:
    """(u_s, flows, Δ): u_s = (V4 − V0)/Δ = 1 + sin ψ_s, Δ = a r tanθ; gas flows iff u_s < 2."""
    _, a, r, V0, kap, Ps, Pd = _fields(gas)
    swept, _ = _re_expansion_swept(V0, kap, Ps, Pd)
    delta = a * r * np.tan(theta)
    safe = np.where(delta > 0.0, delta, 1.0)
    u_s = np.where(delta > 0.0, swept / safe, np.where(swept > 0.0, np.inf, 0.0))  # Pd = Ps flows at θ = 0+
    return u_s, u_s < 2.0, delta


def valve_events(theta: ArrayLike, gas: GasCycle) -> ValveEvents:
    """V1, V4, p_b, V2, flow and the ψ of suction and discharge opening, all closed form."""
    *_, V0, kap, Ps, Pd = _fields(gas)
    u_s, flows, delta = _suction_fraction(theta, gas)
    swept, rho = _re_expansion_swept(V0, kap, Ps, Pd)
    V1 = V0 + 2.0 * delta
    half = np.where(flows, u_s / 2.0, 0.0)
    x_s = np.where(flows, 2.0 * np.arcsin(np.sqrt(half)), np.pi)
    # 2 − u_d = 2(1 − ρ) + ρ u_s measured from BDC: u_d = ρ (2 − u_s) exactly.
    x_d = np.where(flows, np.pi + 2.0 * np.arcsin(np.sqrt(np.clip(1.0 - rho * (1.0 - half), 0.0, 1.0))), TWO_PI)
    return ValveEvents(
        V1=V1,
        V4=V0 + swept + 0.0 * V1,  # broadcast like the others
        p_b=np.where(flows, Ps, Pd * (V0 / V1) ** kap),
        V2=np.where(flows, V1 * rho, V0),
        flows=flows,
        psi_suction=x_s - np.pi / 2.0,
        psi_discharge=x_d - np.pi / 2.0,
    )


def cylinder_pressure(psi: ArrayLike, theta: ArrayLike, gas: GasCycle) -> Array:
    """p of one cylinder at any ψ (wrapped into one cycle): re-expansion and suction while
    the volume grows, compression and discharge while it shrinks (the model notes, gas section).

    Both polytropes lie on the right side of their valve pressure, so p = clip(p_poly, Ps, Pd)
    with p_poly = Pd (V0/V)^κ growing and p_b (V1/V)^κ shrinking.
    """
    _, a, r, V0, kap, Ps, Pd = _fields(gas)
    ev = valve_events(theta, gas)
    x = np.mod(np.asarray(psi, dtype=float) + np.pi / 2.0, TWO_PI)
    V = V0 + a * r * np.tan(theta) * 2.0 * np.sin(x / 2.0) ** 2
    growing = x <= np.pi
    p_poly = np.where(growing, Pd * (V0 / V) ** kap, ev.p_b * (ev.V1 / V) ** kap)
    return np.clip(p_poly, Ps, Pd)


@cache
def _graded_rule() -> tuple[Array, Array]:
    """Composite Gauss rule on [0, 1], split at TDC_SPLIT: nodes τ and weights (Σ w = 1)."""
    t, w = np.polynomial.legendre.leggauss(GAUSS_NODES)
    edges = (0.0, TDC_SPLIT, 1.0)
    tau = np.concatenate([lo + (hi - lo) * (t + 1.0) / 2.0 for lo, hi in itertools.pairwise(edges)])
    weight = np.concatenate([(hi - lo) * w / 2.0 for lo, hi in itertools.pairwise(edges)])
    return tau, weight


@dataclass(frozen=True)
class _Cycle:
    """Jets in θ of one design's polytropic pieces at the Gauss nodes (leading node axis).

    Piece e is re-expansion x ∈ [0, x_s], piece c compression x ∈ [π, x_d]; ``length_*``
    are their lengths and ``w`` the unit weights. Without flow both follow Pd (V0/V)^κ.
    """

    fields: tuple[Array, ...]
    flows: NDArray[np.bool_]
    x_s: list
    x_d: list
    w: Array
    length_e: list
    length_c: list
    u_e: list
    V_e: list
    p_e: list
    u_c: list
    V_c: list
    p_c: list
    V_ref: list
    delta: list
    ddelta: list


def _cycle(theta: ArrayLike, gas: GasCycle, K: int) -> _Cycle:
    """Valve events and the integrand's parts as jets of order K in θ (closed form events)."""
    fields = _fields(gas)
    _, a, r, V0, kap, Ps, Pd = fields
    th = np.asarray(theta, dtype=float)
    shape = np.broadcast_shapes(th.shape, *(f.shape for f in fields))
    th = np.broadcast_to(th, shape)
    s, c = tj.sin_cos(tj.variable(th, K))
    tan = tj.div(s, c)
    sec2 = tj.mul(tan, tan)
    sec2[0] = sec2[0] + 1.0
    delta, ddelta = [a * r * t for t in tan], [a * r * t for t in sec2]
    swept, rho = _re_expansion_swept(V0, kap, Ps, Pd)
    u_s0, flows, _ = _suction_fraction(th, gas)
    one = tj.const(1.0, delta)
    stroked = flows & (delta[0] > 0.0)
    half_us = tj.div(tj.const(swept / 2.0, delta), tj.where(stroked, delta, one))
    half_us = tj.where(stroked, half_us, tj.const(0.0, delta))
    half_us[0] = np.where(flows, u_s0, 0.0) / 2.0  # the flow test's own u_s: 1 − u_s/2 > 0 exactly
    gap = [o - h for o, h in zip(one, half_us)]  # 1 − u_s/2 = (V1 − V4)/(V1 − V0) > 0 with flow
    gap = tj.where(flows, gap, one)
    x_s = [2.0 * y for y in tj.arcsin(tj.sqrt(half_us), gap)]
    rho_gap = [rho * g for g in gap]
    x_d = [2.0 * y for y in tj.arcsin(tj.sqrt([o - g for o, g in zip(one, rho_gap)]), rho_gap)]
    x_d[0] = x_d[0] + np.pi
    x_s = tj.where(flows, x_s, tj.const(np.pi, delta))
    x_d = tj.where(flows, x_d, tj.const(TWO_PI, delta))
    tau, w = _graded_rule()
    tau = tau.reshape((-1,) + (1,) * len(shape))
    w = w.reshape(tau.shape)
    x_e = [xk * tau for xk in x_s]
    length_c = [x_d[0] - np.pi] + x_d[1:]
    x_c = [xk - lk * tau for xk, lk in zip(x_d, length_c)]
    V1 = [2.0 * d for d in delta]
    V1[0] = V1[0] + V0
    V_ref = tj.where(flows, V1, tj.const(V0, delta))
    u_e, V_e = _node_volumes(x_e, delta, V0)
    u_c, V_c = _node_volumes(x_c, delta, V0)
    p_e = [Pd * pk for pk in tj.power(tj.div(V_e, tj.const(V0, V_e)), -kap)]
    p_c = [np.where(flows, Ps, Pd) * pk for pk in tj.power(tj.div(V_c, V_ref), -kap)]
    return _Cycle(fields, flows, x_s, x_d, w, x_s, length_c, u_e, V_e, p_e, u_c, V_c, p_c, V_ref, delta, ddelta)


def _node_volumes(x: list, delta: list, V0: Array) -> tuple[list, list]:
    """u = 1 + sin ψ = 2 sin²(x/2) and V = V0 + Δ u at the nodes."""
    s = [np.sin(x[0] / 2.0)] if len(x) == 1 else tj.sin_cos([xk / 2.0 for xk in x])[0]
    u = [2.0 * v for v in tj.mul(s, s)]
    V = tj.mul(delta, u)
    V[0] = V[0] + V0
    return u, V


def _piece_sum(length: list, w: Array, f: list) -> list:
    return tj.mul(length, [np.sum(w * fk, axis=0) for fk in f])


def _polytropic_mean(cy: _Cycle, f_e: Array, f_c: Array) -> Array:
    """(1/2π) ∫ f (1 + sin ψ) dψ over the two polytropic pieces, f given at their nodes."""
    e = cy.length_e[0] * np.sum(cy.w * f_e * cy.u_e[0], axis=0)
    return (e + cy.length_c[0] * np.sum(cy.w * f_c * cy.u_c[0], axis=0)) / TWO_PI


def _in_chunks(fn, theta: ArrayLike, gas: GasCycle):
    """fn(theta, gas) on flat chunks of the broadcast inputs; fn's leading axes are kept."""
    values = (theta, gas.n, gas.bore, gas.r, gas.clearance, gas.kappa, gas.suction, gas.discharge)
    shape = np.broadcast_shapes(*(np.shape(v) for v in values))
    size = math.prod(shape)
    if size <= CHUNK:
        return fn(theta, gas)
    flat = [np.broadcast_to(np.asarray(v, dtype=float), shape).reshape(-1) for v in values]
    parts = [fn(flat[0][i : i + CHUNK], GasCycle(*(f[i : i + CHUNK] for f in flat[1:]))) for i in range(0, size, CHUNK)]

    def join(items):
        return np.concatenate(items, axis=-1).reshape(items[0].shape[:-1] + shape)

    if isinstance(parts[0], dict):
        return {key: join([part[key] for part in parts]) for key in parts[0]}
    return join(parts)


def balance_pressure(theta: ArrayLike, gas: GasCycle, order: int = 1) -> Array:
    """P*(θ) = ⟨p (1 + sin ψ)⟩ and its θ-derivatives up to ``order`` (≤ 3), shape (order+1, ...).

    The balance pressure: the Pc at which the gas alone holds θ (the model notes, gas
    section). Valve events in closed form, a graded Gauss rule on the two polytropic
    pieces and exact integrals of the constant-pressure ones; dP*/dθ integrates ∂p/∂θ
    (the valve terms of Leibniz's rule cancel because p is continuous). P*(0) = Pd.
    At the no-flow angle the no-flow side's derivatives are returned (see the module notes).
    """
    if not 0 <= order <= MAX_ORDER:
        raise ValueError(f"`order` must be between 0 and {MAX_ORDER}; got {order}")
    return _in_chunks(lambda th, g: _balance_pressure(th, g, order), theta, gas)


def _balance_pressure_lean(theta: ArrayLike, gas: GasCycle, order: int) -> Array:
    """P* and dP*/dθ (order ≤ 1) by the same closed-form events and graded Gauss rule as the
    jets of :func:`_cycle`, written out without them: the hot path of simulations and checks,
    where a few angles are asked for at a time (the jet form costs several times more there)."""
    _, a, r, V0, kap, Ps, Pd = _fields(gas)
    th = np.asarray(theta, dtype=float)
    shape = np.broadcast_shapes(th.shape, a.shape, r.shape, V0.shape, kap.shape, Ps.shape, Pd.shape)
    swept, rho = _re_expansion_swept(V0, kap, Ps, Pd)
    tan = np.tan(th)
    delta = a * r * tan
    with np.errstate(divide="ignore", invalid="ignore"):
        u_s = np.where(delta > 0.0, swept / np.where(delta > 0.0, delta, 1.0), np.where(swept > 0.0, np.inf, 0.0))
    flows = u_s < 2.0
    half = np.where(flows, u_s, 0.0) / 2.0
    gap = np.where(flows, 1.0 - half, 1.0)
    x_s = np.where(flows, 2.0 * np.arctan2(np.sqrt(half), np.sqrt(gap)), np.pi)
    rho_gap = rho * gap
    x_d = np.where(flows, np.pi + 2.0 * np.arctan2(np.sqrt(np.maximum(1.0 - rho_gap, 0.0)), np.sqrt(rho_gap)), TWO_PI)
    tau, w = _graded_rule()
    tau = tau.reshape((-1,) + (1,) * len(shape))
    w = w.reshape(tau.shape)
    length_c = x_d - np.pi
    u_e = 2.0 * np.sin(x_s * tau / 2.0) ** 2
    u_c = 2.0 * np.sin((x_d - length_c * tau) / 2.0) ** 2
    V_e, V_c = V0 + delta * u_e, V0 + delta * u_c
    V_ref = np.where(flows, V0 + 2.0 * delta, V0)
    p_e = Pd * (V_e / V0) ** -kap
    p_c = np.where(flows, Ps, Pd) * (V_c / V_ref) ** -kap
    constant = Ps * (np.pi - x_s + np.sin(x_s)) + Pd * (TWO_PI - x_d + np.sin(x_d))
    out = [(x_s * np.sum(w * p_e * u_e, axis=0) + length_c * np.sum(w * p_c * u_c, axis=0) + constant) / TWO_PI]
    if order >= 1:
        ddelta = a * r * (1.0 + tan * tan)
        h_e = -kap * p_e * ddelta * u_e * (u_e / V_e)
        h_c = kap * p_c * ddelta * u_c * (np.where(flows, 2.0 / V_ref, 0.0) - u_c / V_c)
        out.append((x_s * np.sum(w * h_e, axis=0) + length_c * np.sum(w * h_c, axis=0)) / TWO_PI)
    return np.stack([np.broadcast_to(o, shape) for o in out])


def _balance_pressure(theta: ArrayLike, gas: GasCycle, order: int, lean: bool = True) -> Array:
    if order <= 1 and lean:
        return _balance_pressure_lean(theta, gas, order)
    cy = _cycle(theta, gas, max(order - 1, 0))
    _, _, _, _, kap, Ps, Pd = cy.fields
    xs, xd = cy.x_s[0], cy.x_d[0]
    constant = Ps * (np.pi - xs + np.sin(xs)) + Pd * (TWO_PI - xd + np.sin(xd))  # suction, discharge
    out = [_polytropic_mean(cy, cy.p_e[0], cy.p_c[0]) + constant / TWO_PI]
    if order >= 1:
        slope = tj.div(cy.u_e, cy.V_e)
        h_e = [-kap * hk for hk in tj.mul(tj.mul(cy.p_e, cy.ddelta), tj.mul(cy.u_e, slope))]
        ref_rate = tj.where(cy.flows, tj.div(tj.const(2.0, cy.V_ref), cy.V_ref), tj.const(0.0, cy.V_ref))
        rate_c = [rk - sk for rk, sk in zip(ref_rate, tj.div(cy.u_c, cy.V_c))]
        h_c = [kap * hk for hk in tj.mul(tj.mul(cy.p_c, cy.ddelta), tj.mul(cy.u_c, rate_c))]
        total = [e + c for e, c in zip(_piece_sum(cy.length_e, cy.w, h_e), _piece_sum(cy.length_c, cy.w, h_c))]
        out += [math.factorial(k) * tk / TWO_PI for k, tk in enumerate(total)]
    return np.stack(np.broadcast_arrays(*out))


def balance_pressure_gradient(theta: ArrayLike, gas: GasCycle) -> dict[str, Array]:
    """∂P*/∂q for q in suction, discharge, kappa, clearance (Pa/Pa, Pa, Pa/m³).

    As for dP*/dθ the valve terms cancel (p is continuous), so each is ⟨∂p/∂q (1 + sin ψ)⟩
    on the pieces at fixed valve events; V_ref/V − 1 is formed without cancellation.
    """
    return _in_chunks(_balance_gradient, theta, gas)


def _balance_gradient(theta: ArrayLike, gas: GasCycle) -> dict[str, Array]:
    cy = _cycle(theta, gas, 0)
    _, _, _, V0, kap, Ps, Pd = cy.fields
    flows, delta = cy.flows, cy.delta[0]
    u_e, V_e, p_e, u_c, V_c, p_c, V_ref = (j[0] for j in (cy.u_e, cy.V_e, cy.p_e, cy.u_c, cy.V_c, cy.p_c, cy.V_ref))
    excess_e = -delta * u_e / V_e  # V0/V − 1
    excess_c = np.where(flows, delta * (2.0 - u_c) / V_c, -delta * u_c / V_c)  # V_ref/V − 1
    xs, xd = cy.x_s[0], cy.x_d[0]
    on_suction = np.where(flows, np.pi - xs + np.sin(xs), 0.0) / TWO_PI
    on_discharge = np.where(flows, TWO_PI - xd + np.sin(xd), 0.0) / TWO_PI
    scaled_c = p_c / np.where(flows, Ps, Pd)
    zero = 0.0 * p_c
    return {
        "suction": _polytropic_mean(cy, zero * p_e, np.where(flows, scaled_c, 0.0)) + on_suction,
        "discharge": _polytropic_mean(cy, p_e / Pd, np.where(flows, 0.0, scaled_c)) + on_discharge,
        "kappa": _polytropic_mean(cy, p_e * np.log1p(excess_e), p_c * np.log1p(excess_c)),
        "clearance": _polytropic_mean(cy, -kap * p_e * excess_e / V0, -kap * p_c * excess_c / V_ref),
    }


def _sec2_derivatives(theta: ArrayLike, order: int) -> list[Array]:
    """sec²θ and its θ-derivatives up to ``order`` (≤ 3), from t = tanθ, s = 1 + t²."""
    t = np.tan(theta)
    s = 1.0 + t * t
    return [s, 2.0 * t * s, 2.0 * s * (1.0 + 3.0 * t * t), 8.0 * t * s * (2.0 + 3.0 * t * t)][: order + 1]


def crankcase_slope(theta: ArrayLike, gas: GasCycle, order: int = 0) -> Array:
    """∂M_gas/∂Pc = −n a r sec²θ (exact: Pc enters linearly) and its θ-derivatives, (order+1, ...)."""
    n, a, r, *_ = _fields(gas)
    return np.stack(np.broadcast_arrays(*(-n * a * r * s for s in _sec2_derivatives(theta, order))))


def gas_moment(theta: ArrayLike, gas: GasCycle, crankcase: ArrayLike, order: int = 1) -> Array:
    """M_gas(θ; Pc) = n a r sec²θ [P*(θ) − Pc], the cycle-averaged Fθ, and its θ-derivatives.

    Shape (order+1, ...); raising Pc reduces the stroke (the model notes, gas section).
    """
    if order <= 1 and np.size(theta) <= CHUNK:  # the hot path: a few angles at a time
        n, a, r, *_ = _fields(gas)
        nar = n * a * r
        t = np.tan(theta)
        sec2 = 1.0 + t * t
        ps = _balance_pressure_lean(theta, gas, order)
        excess = ps[0] - np.asarray(crankcase, dtype=float)
        if order == 0:
            return (nar * sec2 * excess)[None]
        return np.stack(np.broadcast_arrays(nar * sec2 * excess, nar * (2.0 * t * sec2 * excess + sec2 * ps[1])))
    coefficient = -crankcase_slope(theta, gas, order)
    excess = balance_pressure(theta, gas, order)
    excess = np.concatenate([excess[:1] - np.asarray(crankcase, dtype=float), excess[1:]])
    terms = [sum(math.comb(m, j) * coefficient[j] * excess[m - j] for j in range(m + 1)) for m in range(order + 1)]
    return np.stack(np.broadcast_arrays(*terms))


def _indicated_work(theta: ArrayLike, gas: GasCycle) -> Array:
    """W = κ/(κ−1) Ps (V1 − V4) [(Pd/Ps)^((κ−1)/κ) − 1] per cylinder and cycle, written as
    Ps (V1 − V4) L expm1(z)/z with L = ln(Pd/Ps), z = L (κ−1)/κ: exact at κ = 1; 0 without flow."""
    *_, V0, kap, Ps, Pd = _fields(gas)
    _, flows, delta = _suction_fraction(theta, gas)
    swept, _ = _re_expansion_swept(V0, kap, Ps, Pd)
    log_ratio = np.log(Pd / Ps)
    z = log_ratio * (kap - 1.0) / kap
    growth = np.where(z > 0.0, np.expm1(z) / np.where(z > 0.0, z, 1.0), 1.0)
    return np.where(flows, Ps * (2.0 * delta - swept) * log_ratio * growth, 0.0)


def mean_torque(theta: ArrayLike, gas: GasCycle) -> Array:
    """⟨T⟩ = n W / (2π): the indicated work of the n cylinders per radian of shaft."""
    n = np.asarray(gas.n, dtype=float)
    return n * _indicated_work(theta, gas) / TWO_PI


def volumetric_efficiency(theta: ArrayLike, gas: GasCycle) -> Array:
    """Ideal (V1 − V4)/(V1 − V0) = 1 − u_s/2, 0 without flow (also at θ = 0)."""
    u_s, flows, delta = _suction_fraction(theta, gas)
    flows = flows & (delta > 0.0)
    return np.where(flows, 1.0 - np.where(flows, u_s, 0.0) / 2.0, 0.0)


def indicated_power(theta: ArrayLike, gas: GasCycle, omega: ArrayLike) -> Array:
    """Indicated power ⟨T⟩ ω [W] at shaft speed ω [rad/s]."""
    return mean_torque(theta, gas) * np.asarray(omega, dtype=float)
