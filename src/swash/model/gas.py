"""Gas forces on the pistons: the ideal compressor cycle (the model notes, gas section).

Conventions: piston i sits at α_i = 2π(i−1)/n, ψ_i = φ − α_i, TDC at ψ = −π/2 is held
fixed and V = V0 + a r tanθ (1 + sin ψ). Internally x = ψ + π/2 (angle past TDC) and
1 + sin ψ = 2 sin²(x/2), which keeps full relative accuracy near TDC. Valid for
0 ≤ θ < π/2 only; inputs are assumed valid (validation happens elsewhere). SI units,
absolute pressures. Every function broadcasts over θ and the fields of :class:`GasCycle`.

API (this module, on the kernel of ``gas_cycle``: the cycle of one cylinder, its constants,
valve events and pressure, each written once; the ripple over a revolution is in ``gas_ripple``):

- ``GasCycle(n, bore, r, clearance, kappa, suction, discharge)``, ``.area`` (from ``gas_cycle``)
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

from . import gas_cycle
from . import gas_taylor as tj
from .gas_cycle import (
    TWO_PI,
    Constants,
    GasCycle,
    Stroke,
    constants,
    polytrope,
    polytropic,
    pressure,
    pressure_slope,
    stroke,
    travel,
    valve_pieces,
)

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


def cylinder_volume(psi: ArrayLike, theta: ArrayLike, gas: GasCycle) -> Array:
    """V = V0 + a r tanθ (1 + sin ψ): TDC at ψ = −π/2 holds V0 at every stroke."""
    c = constants(gas)
    return c.V0 + c.ar * np.tan(theta) * travel(np.asarray(psi, dtype=float) + np.pi / 2.0)


def displacement(theta: ArrayLike, gas: GasCycle) -> Array:
    """Swept volume per revolution n a 2 r tanθ (stroke s = 2 r tanθ)."""
    return gas_cycle.displacement(theta, *(np.asarray(v, dtype=float) for v in (gas.n, gas.bore, gas.r)))


def no_flow_angle(gas: GasCycle) -> Array:
    """The θ below which no valve opens: V1 = V4, i.e. tanθ = (V4 − V0)/(2 a r) (:func:`gas_cycle.no_flow_angle`)."""
    return gas_cycle.no_flow_angle(constants(gas))


def valve_events(theta: ArrayLike, gas: GasCycle) -> ValveEvents:
    """V1, V4, p_b, V2, flow and the ψ of suction and discharge opening, all closed form
    (:func:`swash.model.gas_cycle.stroke`)."""
    c = constants(gas)
    st = stroke(theta, c)
    return ValveEvents(
        V1=st.V1,
        V4=c.V0 + c.swept + 0.0 * st.V1,  # broadcast like the others
        p_b=np.where(st.flows, c.Ps, polytropic(st.V1, c.Pd, c.V0, c.kappa)),
        V2=np.where(st.flows, st.V1 * c.rho, c.V0),
        flows=st.flows,
        psi_suction=st.x_s - np.pi / 2.0,
        psi_discharge=st.x_d - np.pi / 2.0,
    )


def cylinder_pressure(psi: ArrayLike, theta: ArrayLike, gas: GasCycle) -> Array:
    """p of one cylinder at any ψ (wrapped into one cycle): re-expansion and suction while
    the volume grows, compression and discharge while it shrinks (the model notes, gas section;
    :func:`swash.model.gas_cycle.pressure`)."""
    c = constants(gas)
    x = np.mod(np.asarray(psi, dtype=float) + np.pi / 2.0, TWO_PI)
    return pressure(polytrope(travel(x), x <= np.pi, c, stroke(theta, c))[1], c)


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

    c: Constants
    st: Stroke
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
    ddelta: list


def _cycle(theta: ArrayLike, gas: GasCycle, K: int) -> _Cycle:
    """The valve events and the integrand's parts as jets of order K in θ: the closed forms of
    :mod:`swash.model.gas_cycle` (their values) carried to their θ-derivatives."""
    c = constants(gas)
    shape = np.broadcast_shapes(np.shape(theta), *(np.shape(v) for v in c))
    th = np.broadcast_to(np.asarray(theta, dtype=float), shape)
    st = stroke(th, c)
    s, co = tj.sin_cos(tj.variable(th, K))
    tan = tj.div(s, co)
    sec2 = tj.mul(tan, tan)
    sec2[0] = sec2[0] + 1.0
    delta, ddelta = [c.ar * t for t in tan], [c.ar * t for t in sec2]
    one = tj.const(1.0, delta)
    stroked = st.flows & (delta[0] > 0.0)
    half_us = tj.div(tj.const(c.swept / 2.0, delta), tj.where(stroked, delta, one))
    half_us = tj.where(stroked, half_us, tj.const(0.0, delta))
    half_us[0] = st.half  # the flow test's own u_s: 1 − u_s/2 > 0 exactly
    gap = tj.where(st.flows, [o - h for o, h in zip(one, half_us)], one)  # 1 − u_s/2
    x_s = [2.0 * y for y in tj.arcsin(tj.sqrt(half_us), gap)]
    rho_gap = [c.rho * g for g in gap]
    x_d = [2.0 * y for y in tj.arcsin(tj.sqrt([o - g for o, g in zip(one, rho_gap)]), rho_gap)]
    x_s = tj.where(st.flows, x_s, tj.const(np.pi, delta))
    x_d = tj.where(st.flows, x_d, tj.const(TWO_PI, delta))
    x_s[0], x_d[0] = st.x_s, st.x_d  # the values are the stroke's closed forms (opening_angles)
    tau, w = _graded_rule()
    tau = tau.reshape((-1,) + (1,) * len(shape))
    x_e = [xk * tau for xk in x_s]
    length_c = [x_d[0] - np.pi] + x_d[1:]
    x_c = [xk - lk * tau for xk, lk in zip(x_d, length_c)]
    V1 = [2.0 * d for d in delta]
    V1[0] = V1[0] + c.V0
    V_ref = tj.where(st.flows, V1, tj.const(c.V0, delta))  # the stroke's V_ref, as a jet
    u_e, V_e = _node_volumes(x_e, delta, c.V0)
    u_c, V_c = _node_volumes(x_c, delta, c.V0)
    p_e = [c.Pd * pk for pk in tj.power(tj.div(V_e, tj.const(c.V0, V_e)), -c.kappa)]  # polytropic, as jets
    p_c = [st.p_ref * pk for pk in tj.power(tj.div(V_c, V_ref), -c.kappa)]
    return _Cycle(c, st, x_s, x_d, w, x_s, length_c, u_e, V_e, p_e, u_c, V_c, p_c, V_ref, ddelta)


def _node_volumes(x: list, delta: list, V0: Array) -> tuple[list, list]:
    """u = 1 + sin ψ = 2 sin²(x/2) and V = V0 + Δ u at the nodes, as jets."""
    s = [np.sin(x[0] / 2.0)] if len(x) == 1 else tj.sin_cos([xk / 2.0 for xk in x])[0]
    u = [2.0 * v for v in tj.mul(s, s)]
    V = tj.mul(delta, u)
    V[0] = V[0] + V0
    return u, V


def _node_sum(w: Array, f: Array) -> Array:
    """Σ_j w_j f_j over the leading (node) axis, as one matrix-vector product (no temporaries)."""
    return (w @ f.reshape(len(w), -1)).reshape(f.shape[1:])


def _piece_sum(length: list, w: Array, f: list) -> list:
    return tj.mul(length, [_node_sum(w, fk) for fk in f])


def _polytropic_mean(length_e, u_e, length_c, u_c, w: Array, f_e: Array, f_c: Array) -> Array:
    """(1/2π) ∫ f (1 + sin ψ) dψ over the two polytropic pieces, f given at their nodes."""
    return (length_e * _node_sum(w, f_e * u_e) + length_c * _node_sum(w, f_c * u_c)) / TWO_PI


def _constant_pieces(c: Constants, x_s: Array, x_d: Array) -> Array:
    """(1/2π) ∫ p (1 + sin ψ) dψ over suction (Ps from x_s to π) and discharge (Pd from x_d to 2π)."""
    on_suction, on_discharge = valve_pieces(x_s, x_d, np.sin)
    return c.Ps * on_suction + c.Pd * on_discharge


def _in_chunks(fn, theta: ArrayLike, gas: GasCycle):
    """fn(theta, gas) on flat chunks of the broadcast inputs; fn's leading axes are kept."""
    values = (theta, *gas.values())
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


def _balance_pressure_lean(theta: ArrayLike, c: Constants, order: int, st: Stroke | None = None) -> Array:
    """P* and dP*/dθ (order ≤ 1) by the kernels of :mod:`swash.model.gas_cycle` and the graded
    Gauss rule of :func:`_cycle`, without jets: the hot path of simulations and checks, where a
    few angles are asked for at a time (the jet form costs several times more there). ``st``:
    the stroke at θ, when the caller has it."""
    shape = np.broadcast_shapes(np.shape(theta), *(np.shape(v) for v in c[1:]))
    st = stroke(theta, c) if st is None else st
    tau, w = _graded_rule()
    tau = tau.reshape((-1,) + (1,) * len(shape))
    length_c = st.x_d - np.pi
    u_e, u_c = travel(st.x_s * tau), travel(st.x_d - length_c * tau)
    V_e, p_e, rate_e = polytrope(u_e, True, c, st)
    V_c, p_c, rate_c = polytrope(u_c, False, c, st)
    out = [_polytropic_mean(st.x_s, u_e, length_c, u_c, w, p_e, p_c) + _constant_pieces(c, st.x_s, st.x_d)]
    if order >= 1:
        h_e = pressure_slope(p_e, u_e, V_e, rate_e, c.kappa, st.ddelta)
        h_c = pressure_slope(p_c, u_c, V_c, rate_c, c.kappa, st.ddelta)
        out.append(_polytropic_mean(st.x_s, u_e, length_c, u_c, w, h_e, h_c))
    return np.stack([np.broadcast_to(o, shape) for o in out])


def _balance_pressure(theta: ArrayLike, gas: GasCycle, order: int, lean: bool = True) -> Array:
    if order <= 1 and lean:
        return _balance_pressure_lean(theta, constants(gas), order)
    cy = _cycle(theta, gas, max(order - 1, 0))
    c = cy.c
    out = [_polytropic_mean(cy.x_s[0], cy.u_e[0], cy.length_c[0], cy.u_c[0], cy.w, cy.p_e[0], cy.p_c[0])
           + _constant_pieces(c, cy.x_s[0], cy.x_d[0])]
    if order >= 1:
        slope = tj.div(cy.u_e, cy.V_e)
        h_e = [-c.kappa * hk for hk in tj.mul(tj.mul(cy.p_e, cy.ddelta), tj.mul(cy.u_e, slope))]
        ref_rate = tj.where(cy.st.flows, tj.div(tj.const(2.0, cy.V_ref), cy.V_ref), tj.const(0.0, cy.V_ref))
        rate_c = [rk - sk for rk, sk in zip(ref_rate, tj.div(cy.u_c, cy.V_c))]
        h_c = [c.kappa * hk for hk in tj.mul(tj.mul(cy.p_c, cy.ddelta), tj.mul(cy.u_c, rate_c))]
        total = [e + k for e, k in zip(_piece_sum(cy.length_e, cy.w, h_e), _piece_sum(cy.length_c, cy.w, h_c))]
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
    c, st = cy.c, cy.st
    flows, delta = st.flows, st.delta
    u_e, V_e, p_e, u_c, V_c, p_c, V_ref = (j[0] for j in (cy.u_e, cy.V_e, cy.p_e, cy.u_c, cy.V_c, cy.p_c, cy.V_ref))
    excess_e = -delta * u_e / V_e  # V0/V − 1
    excess_c = np.where(flows, delta * (2.0 - u_c) / V_c, -delta * u_c / V_c)  # V_ref/V − 1
    xs, xd = st.x_s, st.x_d
    on_suction = np.where(flows, np.pi - xs + np.sin(xs), 0.0) / TWO_PI
    on_discharge = np.where(flows, TWO_PI - xd + np.sin(xd), 0.0) / TWO_PI
    scaled_c = p_c / st.p_ref
    zero = 0.0 * p_c

    def mean(f_e, f_c):
        return _polytropic_mean(xs, u_e, cy.length_c[0], u_c, cy.w, f_e, f_c)

    return {
        "suction": mean(zero * p_e, np.where(flows, scaled_c, 0.0)) + on_suction,
        "discharge": mean(p_e / c.Pd, np.where(flows, 0.0, scaled_c)) + on_discharge,
        "kappa": mean(p_e * np.log1p(excess_e), p_c * np.log1p(excess_c)),
        "clearance": mean(-c.kappa * p_e * excess_e / c.V0, -c.kappa * p_c * excess_c / V_ref),
    }


def _sec2_derivatives(theta: ArrayLike, order: int) -> list[Array]:
    """sec²θ and its θ-derivatives up to ``order`` (≤ 3), from t = tanθ, s = 1 + t²."""
    t = np.tan(theta)
    s = 1.0 + t * t
    return [s, 2.0 * t * s, 2.0 * s * (1.0 + 3.0 * t * t), 8.0 * t * s * (2.0 + 3.0 * t * t)][: order + 1]


def crankcase_slope(theta: ArrayLike, gas: GasCycle, order: int = 0) -> Array:
    """∂M_gas/∂Pc = −n a r sec²θ (exact: Pc enters linearly) and its θ-derivatives, (order+1, ...)."""
    c = constants(gas)
    return np.stack(np.broadcast_arrays(*(-c.n * c.ar * s for s in _sec2_derivatives(theta, order))))


def gas_moment(theta: ArrayLike, gas: GasCycle, crankcase: ArrayLike, order: int = 1) -> Array:
    """M_gas(θ; Pc) = n a r sec²θ [P*(θ) − Pc], the cycle-averaged Fθ, and its θ-derivatives.

    Shape (order+1, ...); raising Pc reduces the stroke (the model notes, gas section).
    """
    if order <= 1 and np.size(theta) <= CHUNK:  # the hot path: a few angles at a time
        c = constants(gas)
        st = stroke(theta, c)
        nar = c.n * c.ar
        ps = _balance_pressure_lean(theta, c, order, st)
        excess = ps[0] - np.asarray(crankcase, dtype=float)
        if order == 0:
            return (nar * st.sec2 * excess)[None]
        return np.stack(np.broadcast_arrays(nar * st.sec2 * excess,
                                            nar * (2.0 * st.tan * st.sec2 * excess + st.sec2 * ps[1])))
    coefficient = -crankcase_slope(theta, gas, order)
    excess = balance_pressure(theta, gas, order)
    excess = np.concatenate([excess[:1] - np.asarray(crankcase, dtype=float), excess[1:]])
    terms = [sum(math.comb(m, j) * coefficient[j] * excess[m - j] for j in range(m + 1)) for m in range(order + 1)]
    return np.stack(np.broadcast_arrays(*terms))


def _indicated_work(theta: ArrayLike, gas: GasCycle) -> Array:
    """W = κ/(κ−1) Ps (V1 − V4) [(Pd/Ps)^((κ−1)/κ) − 1] per cylinder and cycle, written as
    Ps (V1 − V4) L expm1(z)/z with L = ln(Pd/Ps), z = L (κ−1)/κ: exact at κ = 1; 0 without flow."""
    c = constants(gas)
    st = stroke(theta, c)
    log_ratio = np.log(c.Pd / c.Ps)
    z = log_ratio * (c.kappa - 1.0) / c.kappa
    growth = np.where(z > 0.0, np.expm1(z) / np.where(z > 0.0, z, 1.0), 1.0)
    return np.where(st.flows, c.Ps * (2.0 * st.delta - c.swept) * log_ratio * growth, 0.0)


def mean_torque(theta: ArrayLike, gas: GasCycle) -> Array:
    """⟨T⟩ = n W / (2π): the indicated work of the n cylinders per radian of shaft."""
    n = np.asarray(gas.n, dtype=float)
    return n * _indicated_work(theta, gas) / TWO_PI


def volumetric_efficiency(theta: ArrayLike, gas: GasCycle) -> Array:
    """Ideal (V1 − V4)/(V1 − V0) = 1 − u_s/2, 0 without flow (also at θ = 0)."""
    st = stroke(theta, constants(gas))
    return np.where(st.flows & (st.delta > 0.0), 1.0 - st.half, 0.0)


def indicated_power(theta: ArrayLike, gas: GasCycle, omega: ArrayLike) -> Array:
    """Indicated power ⟨T⟩ ω [W] at shaft speed ω [rad/s]."""
    return mean_torque(theta, gas) * np.asarray(omega, dtype=float)
