"""The cycle means of the crankcase loop: P*, ⟨p²⟩ and their partials, each formula written once for one
state in plain floats and for arrays (docs/model.md#blow-by, the model notes' gas section).

The loop's right-hand side needs, at each (θ, Ps), the balance pressure P* = ⟨p (1 + sin ψ)⟩ of the
plate's moment with ∂P*/∂θ and ∂P*/∂Ps, and the mean square pressure ⟨p²⟩ of the blow-by with its
partials in θ, Ps and Pd. All are means over the ideal cycle of one cylinder, with x = ψ + π/2 past TDC
and u = 1 + sin ψ = 2 sin²(x/2):

- the valve events in closed form: V4 − V0 = V0 expm1(ln(Pd/Ps)/κ), ρ = V0/V4, u_s = (V4 − V0)/Δ
  with Δ = a r tanθ; gas flows iff u_s < 2, and then x_s = 2 atan2(√(u_s/2), √(1 − u_s/2)) and
  x_d = π + 2 atan2(√(1 − ρ g), √(ρ g)), g = 1 − u_s/2 (without flow x_s = π, x_d = 2π);
- the two polytropic pieces, re-expansion x ∈ [0, x_s] on p = Pd (V0/V)^κ and compression
  x ∈ [π, x_d] on p = p_ref (V_ref/V)^κ ((Ps, V1) with flow, (Pd, V0) without), by the graded Gauss
  rule of P* (``gas._graded_rule``) on one array of the nodes of both pieces; ∂p/∂θ at fixed x is
  κ p Δ' (rate − u/V), rate = 2/V1 on the compression with flow and 0 otherwise;
- the constant pieces in closed form: Ps from x_s to π, Pd from x_d to 2π.

The valve terms of Leibniz's rule cancel (p is continuous), so every partial is the mean of ∂(·)/∂q
at fixed events. A float θ with a design of floats (the loop's one-state hot path: Newton, the
continuation and the stiff integrator) takes ``math`` for the events and numpy on the 64 nodes; arrays
broadcast over θ and the design's fields, the nodes on a leading axis.
"""

from __future__ import annotations

import math
from typing import Any, NamedTuple

import numpy as np

from .gas import GasCycle, _graded_rule

TWO_PI = 2.0 * math.pi


_PLAIN = (float, int)
_TRUTH = (bool, np.bool_)


def is_float(*values) -> bool:
    """Whether every value is one plain number (a float path), not an array."""
    for v in values:
        if type(v) is not float and not isinstance(v, _PLAIN):
            return False
    return True


def pick(condition, a, b):
    """a where ``condition``, else b: Python's choice for one value, numpy's ``where`` for arrays."""
    if type(condition) is bool or isinstance(condition, _TRUTH):
        return a if condition else b
    return np.where(condition, a, b)


class CycleMeans(NamedTuple):
    """The means of the cycle at (θ, Ps) (module doc) and the stroke's figures the loop needs (floats or arrays)."""

    balance: Any
    """P* [Pa]; with ``partials=False`` it and ``square`` alone (the others None)."""
    balance_theta: Any
    balance_suction: Any
    square: Any
    """⟨p²⟩ [Pa²]."""
    square_theta: Any
    square_suction: Any
    square_discharge: Any
    tan: Any
    sec2: Any
    flows: Any
    """Whether gas flows (and the stroke is not zero)."""
    efficiency: Any
    """The ideal volumetric efficiency 1 − u_s/2 where gas flows."""
    delta: Any
    ddelta: Any
    V4: Any


def _design(gas: GasCycle, *extra) -> tuple[bool, tuple]:
    """(one, (θ-like extras..., bore, r, V0, κ, Ps, Pd)): plain numbers as they are, else float arrays."""
    values = (*extra, gas.bore, gas.r, gas.clearance, gas.kappa, gas.suction, gas.discharge)
    one = is_float(*values)
    return one, values if one else tuple(np.asarray(v, dtype=float) for v in values)


def re_expansion(V0, kap, Ps, Pd, xp) -> tuple:
    """(V4 − V0, ρ = V0/V4) with V4 = V0 (Pd/Ps)^(1/κ): expm1 keeps Pd ≈ Ps accurate (``xp``: math or numpy)."""
    if xp is math:  # a trial state with Ps ≤ 0 gives NaN, as the arrays do, for the stepper to reject
        log_ratio = math.log(Pd / Ps) if Pd / Ps > 0.0 else math.nan
    else:
        log_ratio = xp.log(Pd / Ps)
    return V0 * xp.expm1(log_ratio / kap), xp.exp(-log_ratio / kap)


def no_flow_angle(gas: GasCycle):
    """θ_nf = atan((V4 − V0)/(2 a r)): below it no valve opens (floats for a design of floats, else arrays)."""
    one, (bore, r, V0, kap, Ps, Pd) = _design(gas)
    xp = math if one else np
    return xp.atan(re_expansion(V0, kap, Ps, Pd, xp)[0] / (2.0 * math.pi * bore * bore / 4.0 * r))


def _nodes():
    """The graded rule's nodes τ and weights w for the two pieces as one array of 2m: (τ_e, τ_c, w_e, w_c, on_e,
    on_c), each piece's entries zero on the other's half (on_*: 1 on its own)."""
    tau, w = _graded_rule()
    zero = np.zeros_like(tau)
    one = np.ones_like(tau)
    return np.r_[tau, zero], np.r_[zero, tau], np.r_[w, zero], np.r_[zero, w], np.r_[one, zero], np.r_[zero, one]


_NODES = _nodes()
_WEIGHTS = np.stack([_NODES[2], _NODES[3]], axis=1)
"""(2m, 2): the unit weights of the re-expansion's nodes and of the compression's."""

def _piece_means(values: list, x_s, length_c) -> list[tuple]:
    """(1/2π) ∫ f over each polytropic piece, (re-expansion, compression), for each f in ``values`` (at the
    nodes: (2m,) for one state, (2m, ...) for arrays)."""
    if values[0].ndim == 1:
        sums = (np.array(values) @ _WEIGHTS).tolist()  # one product for all, (k, 2), as floats
        return [(x_s * e / TWO_PI, length_c * c / TWO_PI) for e, c in sums]
    w = _WEIGHTS.reshape(_WEIGHTS.shape[:1] + (1,) * (values[0].ndim - 1) + (2,))
    return [(x_s * np.sum(w[..., 0] * f, axis=0) / TWO_PI, length_c * np.sum(w[..., 1] * f, axis=0) / TWO_PI)
            for f in values]


def cycle_means(theta, gas: GasCycle, partials: bool = True) -> CycleMeans:
    """P*, ⟨p²⟩ and their partials at θ (module doc): floats for a float θ and a design of floats, else arrays;
    ``partials=False`` gives P* and ⟨p²⟩ alone."""
    one, (theta, bore, r, V0, kap, Ps, Pd) = _design(gas, theta)
    xp = math if one else np
    ar = math.pi * bore * bore / 4.0 * r
    swept, rho = re_expansion(V0, kap, Ps, Pd, xp)
    tan = xp.tan(theta)
    sec2 = 1.0 + tan * tan
    delta, ddelta = ar * tan, ar * sec2
    stroked = delta > 0.0
    u_s = pick(stroked, swept / pick(stroked, delta, 1.0), pick(swept > 0.0, math.inf, 0.0))
    flows = u_s < 2.0
    gap = 1.0 - pick(flows, u_s / 2.0, 0.0)
    rho_gap = rho * gap
    x_s = pick(flows, 2.0 * xp.atan2(xp.sqrt(1.0 - gap), xp.sqrt(gap)), math.pi)
    x_d = pick(flows, math.pi + 2.0 * xp.atan2(xp.sqrt(pick(rho_gap < 1.0, 1.0 - rho_gap, 0.0)), xp.sqrt(rho_gap)),
               TWO_PI)
    V1 = V0 + 2.0 * delta
    p_ref, V_ref, rate = pick(flows, Ps, Pd), pick(flows, V1, V0), pick(flows, 2.0 / V1, 0.0)
    length_c = x_d - math.pi
    t_e, t_c, _, _, on_e, on_c = (n if one else n.reshape((-1,) + (1,) * np.ndim(x_s)) for n in _NODES)
    x = x_s * t_e + x_d * on_c - length_c * t_c  # re-expansion x_s τ, compression x_d − (x_d − π) τ
    u = 1.0 - np.cos(x)
    V = V0 + delta * u
    ref = V_ref / V0
    if one and not ref > 0.0:  # a trial state far outside the cycle (θ past 90°, Ps < 0): NaN, as arrays give
        ref = math.nan
    p = (Pd * on_e + p_ref * ref ** kap * on_c) * (V / V0) ** -kap
    if partials:
        dp = kap * ddelta * p * (rate * on_c - u / V)
        (pu_e, pu_c), (pp_e, pp_c), dpu, pdp = _piece_means([p * u, p * p, dp * u, p * dp], x_s, length_c)
    else:
        (pu_e, pu_c), (pp_e, pp_c) = _piece_means([p * u, p * p], x_s, length_c)
    on_suction, on_discharge = (math.pi - x_s) / TWO_PI, (TWO_PI - x_d) / TWO_PI
    sin_s, sin_d = xp.sin(x_s) / TWO_PI, xp.sin(x_d) / TWO_PI
    flowing = flows & stroked
    partial = (None,) * 5 if not partials else (
        dpu[0] + dpu[1], pick(flows, pu_c / Ps + on_suction + sin_s, 0.0), 2.0 * (pdp[0] + pdp[1]),
        pick(flows, 2.0 * pp_c / Ps, 0.0) + 2.0 * Ps * on_suction,
        2.0 * pp_e / Pd + pick(flows, 0.0, 2.0 * pp_c / Pd) + 2.0 * Pd * on_discharge)
    return CycleMeans(pu_e + pu_c + Ps * (on_suction + sin_s) + Pd * (on_discharge + sin_d), partial[0], partial[1],
                      pp_e + pp_c + Ps * Ps * on_suction + Pd * Pd * on_discharge, *partial[2:], tan, sec2, flowing,
                      pick(flowing, gap, 0.0), delta, ddelta, V0 + swept)
