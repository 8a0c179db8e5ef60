"""The crankcase loop: Pc (and optionally Ps) as states (docs/model.md#the-crankcase-loop).

The crankcase gas is fed by the blow-by past the pistons and by the control valve from
discharge, and drained by the bleed orifice to suction. Flows are signed: blow-by and valve
positive into the crankcase, bleed positive from the crankcase to suction. SI units,
absolute pressures; every function broadcasts over its arguments and the fields of
:class:`CrankcaseLoop` and :class:`~swash.model.gas.GasCycle`.

API:

- ``CrankcaseLoop(...)``, ``loop_of(design)``, ``command_of(design)``
- ``orifice_flow(p_from, p_to, area, cd, kappa, gas_constant, temperature, laminar=LAMINAR)``
  and ``orifice_flow_derivatives(...) -> (flow, d_from, d_to)``, ``critical_ratio(kappa)``
- ``mean_square_pressure(theta, gas) -> dict``: ⟨p²⟩ ("value") and its partials in theta,
  suction, discharge
- ``blow_by(theta, crankcase, gas, loop) -> dict``: ṁ_bb and its partials in theta, crankcase,
  suction, discharge; ``blow_by_coefficient(gas, loop)``
- ``valve_area(command, suction, loop) -> (area, d_command, d_suction)``
- ``crankcase_volume(theta, gas, loop)``, ``suction_draw(theta, suction, omega, gas, loop) -> dict``
- ``crankcase_rate(theta, theta_dot, crankcase, suction, command, gas, loop) -> (rate, partials)``
- ``suction_rate(theta, crankcase, suction, omega, inflow, gas, loop) -> (rate, partials)``

The partials of both rates are dicts with the keys of ``STATE_KEYS``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .design import Design
from .gas import GasCycle, _graded_rule, valve_events, volumetric_efficiency

Array = NDArray[np.float64]
TWO_PI = 2.0 * math.pi
LAMINAR = 1e-6
"""Below this relative pressure difference x = (p_up − p_down)/p_up the orifice flow is
regularised: the isentropic formula's √x is replaced by the odd cubic that meets it with
value and slope at x = LAMINAR, so ṁ is linear in Δp near Δp = 0 and ∂ṁ/∂p stays finite."""
MAX_LAMINAR = 1e-3
"""The largest regularisation allowed (the series used inside it hold to ~1e-16 there)."""
VALVES = ("orifice", "ecv")
STATE_KEYS = ("theta", "theta_dot", "crankcase", "suction", "command", "omega", "inflow")
"""The variables the rates' partial derivatives are taken in."""


@dataclass(frozen=True)
class CrankcaseLoop:
    """The constants of the crankcase loop (docs/model.md#the-crankcase-loop), SI.

    Crankcase: ``volume`` Vc0 at zero stroke, gas ``temperature`` Tc, ``gas_constant`` R,
    ``viscosity`` μ; blow-by gap: radial clearance ``gap`` g over the ``seal_length`` L;
    ``bleed_area`` A_b; one ``discharge_coefficient`` Cd for the bleed and the valve.
    Valve law ``valve``: "orifice" (the command is the area) or "ecv" (the command is the
    current I; ``set_point`` P0, ``set_point_per_ampere`` G, ``band`` ΔP, ``max_area``).
    Suction line (optional, None without one): ``suction_volume`` Vs at ``suction_temperature`` Ts.
    """

    volume: float | ArrayLike
    temperature: float | ArrayLike
    gas_constant: float | ArrayLike
    viscosity: float | ArrayLike
    gap: float | ArrayLike
    seal_length: float | ArrayLike
    bleed_area: float | ArrayLike
    discharge_coefficient: float | ArrayLike = 0.7
    valve: str = "orifice"
    set_point: float | ArrayLike = 0.0
    set_point_per_ampere: float | ArrayLike = 0.0
    band: float | ArrayLike = 1.0
    max_area: float | ArrayLike = 0.0
    suction_volume: float | ArrayLike | None = None
    suction_temperature: float | ArrayLike | None = None

    @property
    def has_suction_line(self) -> bool:
        return self.suction_volume is not None


def loop_of(d: Design) -> CrankcaseLoop:
    """The loop constants of a design with [crankcase] and [valve] tables."""
    if not d.has_loop:
        raise ValueError("the design has no crankcase loop")
    ecv = d.valve == "ecv"
    return CrankcaseLoop(
        d.crankcase_volume, d.crankcase_temperature, d.gas_constant, d.viscosity, d.piston_gap, d.seal_length,
        d.bleed_area, d.discharge_coefficient, d.valve,
        *((d.set_point, d.set_point_per_ampere, d.band, d.max_area) if ecv else (0.0, 0.0, 1.0, 0.0)),
        d.suction_volume, d.suction_temperature)


def command_of(d: Design) -> float:
    """The design's valve command: the orifice's area [m²] or the ECV's current [A]."""
    return d.current if d.valve == "ecv" else d.valve_area


# -- orifice ---------------------------------------------------------------------------------

def _log1p_ratio(y: Array) -> Array:
    """log1p(y)/y, 1 at y = 0."""
    zero = y == 0.0
    return np.where(zero, 1.0, np.log1p(y) / np.where(zero, 1.0, y))


def _expm1_ratio(z: Array) -> Array:
    """expm1(z)/z, 1 at z = 0."""
    zero = z == 0.0
    return np.where(zero, 1.0, np.expm1(z) / np.where(zero, 1.0, z))


def critical_ratio(kappa: ArrayLike) -> Array:
    """r* = (2/(κ+1))^(κ/(κ−1)), e^(−1/2) at κ = 1 (exact, no cancellation)."""
    kap = np.asarray(kappa, dtype=float)
    return np.exp(-kap / 2.0 * _log1p_ratio((kap - 1.0) / 2.0))


def _choked(kap: Array) -> Array:
    """√κ (2/(κ+1))^((κ+1)/(2(κ−1))): Ψ at and below r*, e^(−1/2) at κ = 1."""
    return np.sqrt(kap) * np.exp(-(kap + 1.0) / 4.0 * _log1p_ratio((kap - 1.0) / 2.0))


def _psi(x: Array, kap: Array, laminar: float) -> tuple[Array, Array]:
    """(Ψ, dΨ/dx) of the forward flow ṁ = Cd A p_up Ψ/√(RT), x = 1 − r ∈ [0, 1).

    Ψ² = F(r) = 2κ/(κ−1) (r^(2/κ) − r^((κ+1)/κ)) = −2 r^(2/κ) ln r E(z), z = (κ−1)/κ ln r,
    E(z) = expm1(z)/z; F'(r) = −2 r^(1/κ) (1 + (2/κ) ln r E(−z)). Choked (x ≥ 1 − r*): Ψ
    constant. Below x0 = ``laminar``, Ψ = √H(x) f(x) with H = F/x and f the cubic that meets √x.
    """
    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
        return _psi_unguarded(x, kap, laminar)


def _psi_unguarded(x: Array, kap: Array, laminar: float) -> tuple[Array, Array]:
    r = 1.0 - x
    log_r = np.log1p(-x)
    c = (kap - 1.0) / kap
    z = c * log_r
    F = -2.0 * r ** (2.0 / kap) * log_r * _expm1_ratio(z)
    dF = -2.0 * r ** (1.0 / kap) * (1.0 + 2.0 / kap * log_r * _expm1_ratio(-z))
    psi_sub = np.sqrt(F)
    dpsi_sub = -dF / (2.0 * np.where(psi_sub > 0.0, psi_sub, 1.0))
    choked = x >= 1.0 - critical_ratio(kap)
    inside = x < laminar
    if np.any(inside):
        psi_lam, dpsi_lam = _laminar(x, kap, z, laminar)
        psi_sub, dpsi_sub = np.where(inside, psi_lam, psi_sub), np.where(inside, dpsi_lam, dpsi_sub)
    return np.where(choked, _choked(kap), psi_sub), np.where(choked, 0.0, dpsi_sub)


def _laminar(x: Array, kap: Array, z: Array, laminar: float) -> tuple[Array, Array]:
    """(Ψ, dΨ/dx) = (√H f, √H f' + f H'/(2√H)) below x0: H = 2 r^(2/κ) E(z) L(−x), L(y) = log1p(y)/y,
    H' from the series of E and L (x ≤ x0 ≤ MAX_LAMINAR), f the cubic x (5 − x²/x0²)/(4√x0)."""
    r, c = 1.0 - x, (kap - 1.0) / kap
    H = 2.0 * r ** (2.0 / kap) * _expm1_ratio(z) * _log1p_ratio(-x)
    E = 1.0 + z / 2.0 + z**2 / 6.0 + z**3 / 24.0 + z**4 / 120.0  # Σ z^k/(k+1)!
    dE = 0.5 + z / 3.0 + z**2 / 8.0 + z**3 / 30.0 + z**4 / 144.0
    y = -x
    L = 1.0 - y / 2.0 + y**2 / 3.0 - y**3 / 4.0 + y**4 / 5.0  # Σ (−y)^k/(k+1)
    dL = -0.5 + 2.0 * y / 3.0 - 0.75 * y**2 + 0.8 * y**3 - 5.0 * y**4 / 6.0
    dH = H * (-(2.0 / kap + c * dE / E) / r - dL / L)  # d/dx of ln L(−x) is −L'(−x)/L(−x)
    s = x / laminar
    root = math.sqrt(laminar)
    f, df = x * (5.0 - s * s) / (4.0 * root), (5.0 - 3.0 * s * s) / (4.0 * root)
    sqrt_H = np.sqrt(H)
    return sqrt_H * f, sqrt_H * df + f * dH / (2.0 * sqrt_H)


def orifice_flow_derivatives(p_from: ArrayLike, p_to: ArrayLike, area: ArrayLike, cd: ArrayLike, kappa: ArrayLike,
                             gas_constant: ArrayLike, temperature: ArrayLike,
                             laminar: float = LAMINAR) -> tuple[Array, Array, Array]:
    """(ṁ, ∂ṁ/∂p_from, ∂ṁ/∂p_to) of the isentropic orifice, ṁ signed: positive from p_from to p_to.

    The upstream side is the higher pressure, at ``temperature``; subcritical and choked regimes
    and κ = 1 in closed form (docs/model.md#the-crankcase-loop). ṁ is C¹ in both pressures:
    at r* the subcritical slope vanishes, and near Δp = 0 the √Δp of the formula is replaced by
    a linear (laminar) flow below Δp/p_up = ``laminar``, where the exact slope would be infinite.
    """
    if not 0.0 < laminar <= MAX_LAMINAR:
        raise ValueError(f"`laminar` must be positive and at most {MAX_LAMINAR:g}; got {laminar!r}")
    pa, pb = np.asarray(p_from, dtype=float), np.asarray(p_to, dtype=float)
    kap = np.asarray(kappa, dtype=float)
    forward = pa >= pb
    p_up, p_down = np.where(forward, pa, pb), np.where(forward, pb, pa)
    x = (p_up - p_down) / p_up
    psi, dpsi = _psi(x, kap, laminar)
    scale = np.asarray(cd, dtype=float) * np.asarray(area, dtype=float) / np.sqrt(
        np.asarray(gas_constant, dtype=float) * np.asarray(temperature, dtype=float))
    flow = scale * p_up * psi
    d_up, d_down = scale * (psi + (1.0 - x) * dpsi), -scale * dpsi
    sign = np.where(forward, 1.0, -1.0)
    return sign * flow, sign * np.where(forward, d_up, d_down), sign * np.where(forward, d_down, d_up)


def orifice_flow(p_from: ArrayLike, p_to: ArrayLike, area: ArrayLike, cd: ArrayLike, kappa: ArrayLike,
                 gas_constant: ArrayLike, temperature: ArrayLike, laminar: float = LAMINAR) -> Array:
    """ṁ of the isentropic orifice, positive from p_from to p_to (see :func:`orifice_flow_derivatives`)."""
    return orifice_flow_derivatives(p_from, p_to, area, cd, kappa, gas_constant, temperature, laminar)[0]


# -- blow-by ---------------------------------------------------------------------------------

def mean_square_pressure(theta: ArrayLike, gas: GasCycle) -> dict[str, Array]:
    """⟨p²⟩ = (1/2π)∫p(ψ)² dψ over the ideal cycle, with its partials in theta, suction, discharge.

    The valve events in closed form, the graded Gauss rule of P* on the two polytropic pieces,
    exact integrals of the constant ones; the valve terms of Leibniz's rule cancel (p is
    continuous), so each partial is the mean of 2 p ∂p/∂q at fixed events. ⟨p²⟩(0) = Pd².
    """
    ev = valve_events(theta, gas)
    kap, Ps, Pd, V0 = (np.asarray(v, dtype=float) for v in (gas.kappa, gas.suction, gas.discharge, gas.clearance))
    th = np.asarray(theta, dtype=float)
    ar = gas.area * np.asarray(gas.r, dtype=float)
    delta, ddelta = ar * np.tan(th), ar / np.cos(th) ** 2
    x_s, x_d = ev.psi_suction + np.pi / 2.0, ev.psi_discharge + np.pi / 2.0
    flows = ev.flows
    shape = np.broadcast_shapes(x_s.shape, kap.shape, Ps.shape, Pd.shape, V0.shape)
    tau, w = _graded_rule()
    tau, w = (v.reshape((-1,) + (1,) * len(shape)) for v in (tau, w))
    length_c = x_d - np.pi
    u_e = 2.0 * np.sin(x_s * tau / 2.0) ** 2
    u_c = 2.0 * np.sin((x_d - length_c * tau) / 2.0) ** 2
    V_e, V_c = V0 + delta * u_e, V0 + delta * u_c
    V_ref = np.where(flows, ev.V1, V0)
    p_e = Pd * (V_e / V0) ** -kap
    p_c = np.where(flows, Ps, Pd) * (V_c / V_ref) ** -kap

    def mean(f_e, f_c, suction_part, discharge_part):
        total = x_s * np.sum(w * f_e, axis=0) + length_c * np.sum(w * f_c, axis=0) + suction_part + discharge_part
        return np.broadcast_to(total / TWO_PI, shape)

    on_suction, on_discharge = np.pi - x_s, TWO_PI - x_d
    dp_e = -kap * p_e * ddelta * u_e / V_e
    dp_c = kap * p_c * ddelta * (np.where(flows, 2.0 / V_ref, 0.0) - u_c / V_c)
    zero = 0.0 * p_e
    return {
        "value": mean(p_e**2, p_c**2, Ps**2 * on_suction, Pd**2 * on_discharge),
        "theta": mean(2.0 * p_e * dp_e, 2.0 * p_c * dp_c, 0.0, 0.0),
        "suction": mean(zero, np.where(flows, 2.0 * p_c**2 / Ps, 0.0), 2.0 * Ps * on_suction, 0.0),
        "discharge": mean(2.0 * p_e**2 / Pd, np.where(flows, 0.0, 2.0 * p_c**2 / Pd), 0.0, 2.0 * Pd * on_discharge),
    }


def blow_by_coefficient(gas: GasCycle, loop: CrankcaseLoop) -> Array:
    """β = n π d g³ / (24 μ R Tc L): ṁ_bb = β (⟨p²⟩ − Pc²), laminar isothermal flow in the n gaps."""
    n, d = np.asarray(gas.n, dtype=float), np.asarray(gas.bore, dtype=float)
    g, mu, R, T, L = (np.asarray(v, dtype=float) for v in (loop.gap, loop.viscosity, loop.gas_constant,
                                                            loop.temperature, loop.seal_length))
    return n * np.pi * d * g**3 / (24.0 * mu * R * T * L)


def blow_by(theta: ArrayLike, crankcase: ArrayLike, gas: GasCycle, loop: CrankcaseLoop) -> dict[str, Array]:
    """ṁ_bb(θ, Pc) = β (⟨p²⟩(θ) − Pc²), positive into the crankcase, with its partials in theta,
    crankcase, suction and discharge (docs/model.md#the-crankcase-loop)."""
    beta = blow_by_coefficient(gas, loop)
    pc = np.asarray(crankcase, dtype=float)
    sq = mean_square_pressure(theta, gas)
    return {"value": beta * (sq["value"] - pc**2), "theta": beta * sq["theta"], "crankcase": -2.0 * beta * pc,
            "suction": beta * sq["suction"], "discharge": beta * sq["discharge"]}


# -- valve, volumes and the suction draw -------------------------------------------------------

def valve_area(command: ArrayLike, suction: ArrayLike, loop: CrankcaseLoop) -> tuple[Array, Array, Array]:
    """(A_v, ∂A_v/∂u, ∂A_v/∂Ps): ``orifice`` A_v = u; ``ecv`` A_v = A_max clamp((P0 − G I − Ps)/ΔP, 0, 1).

    The ECV's derivatives are those of the open band, 0 where the valve is shut or wide open
    (at the two corners too: there the one-sided derivatives differ).
    """
    u = np.asarray(command, dtype=float)
    ps = np.asarray(suction, dtype=float)
    if loop.valve == "orifice":
        return u + 0.0 * ps, np.ones_like(u + ps), np.zeros_like(u + ps)
    if loop.valve != "ecv":
        raise ValueError(f"unknown valve {loop.valve!r}; one of {', '.join(VALVES)}")
    a_max, p0, gain, band = (np.asarray(v, dtype=float) for v in (loop.max_area, loop.set_point,
                                                                   loop.set_point_per_ampere, loop.band))
    s = (p0 - gain * u - ps) / band
    inside = (s > 0.0) & (s < 1.0)
    area = a_max * np.clip(s, 0.0, 1.0)
    return area, np.where(inside, -a_max * gain / band, 0.0), np.where(inside, -a_max / band, 0.0)


def _swept_rate(theta: ArrayLike, gas: GasCycle) -> tuple[Array, Array, Array]:
    """(n a r tanθ, n a r sec²θ, n a r): the volume the pistons take from the crankcase, its θ-rate."""
    nar = np.asarray(gas.n, dtype=float) * gas.area * np.asarray(gas.r, dtype=float)
    th = np.asarray(theta, dtype=float)
    return nar * np.tan(th), nar / np.cos(th) ** 2, nar


def crankcase_volume(theta: ArrayLike, gas: GasCycle, loop: CrankcaseLoop) -> Array:
    """Vc(θ) = Vc0 − n a r tanθ: cylinders and crankcase hold a fixed total."""
    return np.asarray(loop.volume, dtype=float) - _swept_rate(theta, gas)[0]


def suction_draw(theta: ArrayLike, suction: ArrayLike, omega: ArrayLike, gas: GasCycle,
                 loop: CrankcaseLoop) -> dict[str, Array]:
    """ṁ_s = ω/(2π) n (V1 − V4) Ps/(R Ts), the gas the cylinders draw, with its partials in theta,
    suction and omega; 0 without flow. V1 − V4 = η_v (V1 − V0), V4 = V0 (Pd/Ps)^(1/κ)."""
    gas = replace(gas, suction=suction)
    ps, w = np.asarray(suction, dtype=float), np.asarray(omega, dtype=float)
    n, kap, V0, Pd = (np.asarray(v, dtype=float) for v in (gas.n, gas.kappa, gas.clearance, gas.discharge))
    swept_rate = _swept_rate(theta, gas)[1]
    tan = np.tan(np.asarray(theta, dtype=float))
    drawn = n * volumetric_efficiency(theta, gas) * 2.0 * gas.area * np.asarray(gas.r, dtype=float) * tan
    flows = drawn > 0.0
    V4 = V0 * (Pd / ps) ** (1.0 / kap)
    per_omega = 1.0 / (TWO_PI * np.asarray(loop.gas_constant, dtype=float)
                       * np.asarray(loop.suction_temperature, dtype=float))
    return {"value": w * per_omega * drawn * ps,
            "theta": w * per_omega * ps * np.where(flows, 2.0 * swept_rate, 0.0),
            "suction": w * per_omega * np.where(flows, drawn + n * V4 / kap, 0.0),
            "omega": per_omega * drawn * ps}


# -- the right-hand sides ----------------------------------------------------------------------

def _zeros(*arrays) -> Array:
    return np.zeros(np.broadcast_shapes(*(np.shape(a) for a in arrays)))


def crankcase_rate(theta: ArrayLike, theta_dot: ArrayLike, crankcase: ArrayLike, suction: ArrayLike,
                   command: ArrayLike, gas: GasCycle, loop: CrankcaseLoop) -> tuple[Array, dict[str, Array]]:
    """dPc/dt = (R Tc/Vc)(ṁ_bb + ṁ_v − ṁ_b) + (Pc/Vc) n a r sec²θ θ', and its partials (STATE_KEYS).

    ṁ_v through the valve from Pd, ṁ_b through the bleed to Ps, both at Tc with the cycle's κ.
    """
    gas = replace(gas, suction=suction)
    pc, ps, td = (np.asarray(v, dtype=float) for v in (crankcase, suction, theta_dot))
    R, T, cd = (np.asarray(v, dtype=float) for v in (loop.gas_constant, loop.temperature,
                                                      loop.discharge_coefficient))
    pd, kap = np.asarray(gas.discharge, dtype=float), np.asarray(gas.kappa, dtype=float)
    bb = blow_by(theta, pc, gas, loop)
    area, area_u, area_ps = valve_area(command, ps, loop)
    unit_v, _, dv_pc = orifice_flow_derivatives(pd, pc, 1.0, cd, kap, R, T)  # per unit area
    bleed, db_pc, db_ps = orifice_flow_derivatives(pc, ps, loop.bleed_area, cd, kap, R, T)
    net = bb["value"] + area * unit_v - bleed
    swept, swept_rate, _ = _swept_rate(theta, gas)
    vc = np.asarray(loop.volume, dtype=float) - swept
    rate = (R * T * net + pc * swept_rate * td) / vc
    tan = np.tan(np.asarray(theta, dtype=float))
    partials = {
        "theta": (R * T * bb["theta"] + pc * td * 2.0 * swept_rate * tan) / vc + rate * swept_rate / vc,
        "theta_dot": pc * swept_rate / vc,
        "crankcase": (R * T * (bb["crankcase"] + area * dv_pc - db_pc) + swept_rate * td) / vc,
        "suction": R * T * (bb["suction"] + area_ps * unit_v - db_ps) / vc,
        "command": R * T * area_u * unit_v / vc,
    }
    zero = _zeros(rate, *partials.values())
    partials = {key: partials[key] + zero if key in partials else zero for key in STATE_KEYS}
    return rate + zero, partials


def suction_rate(theta: ArrayLike, crankcase: ArrayLike, suction: ArrayLike, omega: ArrayLike, inflow: ArrayLike,
                 gas: GasCycle, loop: CrankcaseLoop) -> tuple[Array, dict[str, Array]]:
    """dPs/dt = (R Ts/Vs)(ṁ_e + ṁ_b − ṁ_s), and its partials (STATE_KEYS); needs a suction line."""
    if not loop.has_suction_line:
        raise ValueError("the loop has no suction line")
    R, T, cd = (np.asarray(v, dtype=float) for v in (loop.gas_constant, loop.temperature,
                                                      loop.discharge_coefficient))
    kap = np.asarray(gas.kappa, dtype=float)
    pc, ps = np.asarray(crankcase, dtype=float), np.asarray(suction, dtype=float)
    bleed, db_pc, db_ps = orifice_flow_derivatives(pc, ps, loop.bleed_area, cd, kap, R, T)
    draw = suction_draw(theta, ps, omega, gas, loop)
    k = R * np.asarray(loop.suction_temperature, dtype=float) / np.asarray(loop.suction_volume, dtype=float)
    rate = k * (np.asarray(inflow, dtype=float) + bleed - draw["value"])
    partials = {"theta": -k * draw["theta"], "crankcase": k * db_pc, "suction": k * (db_ps - draw["suction"]),
                "omega": -k * draw["omega"], "inflow": k + 0.0 * rate}
    zero = _zeros(rate, *partials.values())
    partials = {key: partials[key] + zero if key in partials else zero for key in STATE_KEYS}
    return rate + zero, partials
