"""One state of the crankcase loop in plain floats: the hot path of :class:`~swash.model.loop.LoopSystem`.

Newton, the continuation and the stiff integrator ask for f, ∂f/∂y and ∂f/∂u of one state at a time,
thousands of times; the array kernels (:mod:`swash.model.gas`, :mod:`swash.model.crankcase`) spend
most of that on numpy's per-call cost. This module computes the same numbers in one pass: the valve
events in ``math``, the nodes of the graded Gauss rule of the two polytropic pieces once for all six
cycle integrals (P*, ∂P*/∂θ, ∂P*/∂Ps, ⟨p²⟩, ∂⟨p²⟩/∂θ, ∂⟨p²⟩/∂Ps), the orifices and the valve law in
``math`` (the laminar region of an orifice, Δp/p_up below ``LAMINAR``, by the array kernel), and
eq. 10 by its float path. The formulas are those of the array kernels (docs/model.md#the-crankcase-loop),
term by term; the tests hold the two forms to 1e-13 (tests/test_loop_system.py).
"""

from __future__ import annotations

import math

import numpy as np

from .crankcase import LAMINAR, _choked, blow_by_coefficient, critical_ratio, orifice_flow_derivatives
from .equations import eq10
from .gas import _graded_rule

TWO_PI = 2.0 * math.pi


def _growth(z: float) -> float:
    """E(z) = expm1(z)/z, 1 at z = 0."""
    return math.expm1(z) / z if z != 0.0 else 1.0


class LoopRow:
    """f, ∂f/∂y and ∂f/∂u of one state of a :class:`~swash.model.loop.LoopSystem` (module doc)."""

    def __init__(self, system):
        d, gas, lp = system.design, system.gas, system.loop
        self.loop, self.suction_line, self.dim = lp, system.suction_line, len(system.states)
        self.n, self.V0, self.kappa, self.Pd = float(d.n), float(d.clearance), float(d.kappa), float(d.discharge)
        self.ar = float(gas.area) * d.r
        self.nar = system.nar
        tau, w = _graded_rule()
        zero, one = np.zeros_like(tau), np.ones_like(tau)
        self.t_e, self.t_c = np.r_[tau, zero], np.r_[zero, tau]  # the nodes of the two pieces, one array
        self.one_e, self.one_c = np.r_[one, zero], np.r_[zero, one]
        self.w_e, self.w_c = np.r_[w, zero], np.r_[zero, w]
        self.beta = float(blow_by_coefficient(gas, lp))
        self.R, self.T = float(lp.gas_constant), float(lp.temperature)
        self.RT = self.R * self.T
        self.critical, self.choked = float(critical_ratio(self.kappa)), float(_choked(np.asarray(self.kappa)))
        self.Vc0 = float(lp.volume)
        self.cd = float(lp.discharge_coefficient)
        self.area_b = float(lp.bleed_area)
        self.plate = (system.A, system.Bd, system.P0, float(d.c), float(d.k), float(d.theta_bar), float(d.moment))
        if system.suction_line:
            self.RTs = float(lp.gas_constant) * float(lp.suction_temperature)
            self.ks = self.RTs / float(lp.suction_volume)

    def orifice(self, p_from: float, p_to: float, area: float) -> tuple[float, float, float]:
        """(ṁ, ∂ṁ/∂p_from, ∂ṁ/∂p_to) of :func:`~swash.model.crankcase.orifice_flow_derivatives` in floats."""
        forward = p_from >= p_to
        p_up, p_down = (p_from, p_to) if forward else (p_to, p_from)
        x = (p_up - p_down) / p_up
        if x < LAMINAR:
            flow, d_from, d_to = orifice_flow_derivatives(p_from, p_to, area, self.cd, self.kappa, self.R, self.T)
            return float(flow), float(d_from), float(d_to)
        kap = self.kappa
        if x >= 1.0 - self.critical:
            psi, dpsi = self.choked, 0.0
        else:
            r, log_r = 1.0 - x, math.log1p(-x)
            z = (kap - 1.0) / kap * log_r
            F = -2.0 * r ** (2.0 / kap) * log_r * _growth(z)
            dF = -2.0 * r ** (1.0 / kap) * (1.0 + 2.0 / kap * log_r * _growth(-z))
            psi = math.sqrt(F)
            dpsi = -dF / (2.0 * psi)
        scale = self.cd * area / math.sqrt(self.R * self.T)
        d_up, d_down = scale * (psi + (1.0 - x) * dpsi), -scale * dpsi
        if forward:
            return scale * p_up * psi, d_up, d_down
        return -scale * p_up * psi, -d_down, -d_up

    def valve(self, u: float, ps: float) -> tuple[float, float, float]:
        """(A_v, ∂A_v/∂u, ∂A_v/∂Ps) of :func:`~swash.model.crankcase.valve_area` in floats."""
        lp = self.loop
        if lp.valve == "orifice":
            return u, 1.0, 0.0
        a_max, gain, band = float(lp.max_area), float(lp.set_point_per_ampere), float(lp.band)
        s = (float(lp.set_point) - gain * u - ps) / band
        if s <= 0.0 or s >= 1.0:
            return (0.0 if s <= 0.0 else a_max), 0.0, 0.0
        return a_max * s, -a_max * gain / band, -a_max / band

    def no_flow_angle(self, ps: float) -> float:
        """θ_nf = atan((V4 − V0)/(2 a r)) of :func:`~swash.model.gas.no_flow_angle` at Ps, in floats."""
        return math.atan(self.V0 * math.expm1(math.log(self.Pd / ps) / self.kappa) / (2.0 * self.ar))

    def cycle(self, theta: float, ps: float) -> dict:
        """The six cycle integrals at (θ, Ps) and the stroke's figures the draw needs."""
        V0, kap, Pd, ar = self.V0, self.kappa, self.Pd, self.ar
        log_ratio = math.log(Pd / ps)
        swept, rho = V0 * math.expm1(log_ratio / kap), math.exp(-log_ratio / kap)
        tan = math.tan(theta)
        sec2 = 1.0 + tan * tan
        delta, ddelta = ar * tan, ar * sec2
        u_s = swept / delta if delta > 0.0 else (math.inf if swept > 0.0 else 0.0)
        flows = u_s < 2.0
        if flows:
            half = u_s / 2.0
            gap = 1.0 - half
            x_s = 2.0 * math.atan2(math.sqrt(half), math.sqrt(gap))
            x_d = math.pi + 2.0 * math.atan2(math.sqrt(max(1.0 - rho * gap, 0.0)), math.sqrt(rho * gap))
            V_ref, p_ref = V0 + 2.0 * delta, ps
            rate = 2.0 / V_ref
        else:
            gap, x_s, x_d, V_ref, p_ref, rate = 1.0, math.pi, TWO_PI, V0, Pd, 0.0
        length_c = x_d - math.pi
        # both pieces at once: nodes x_s τ (re-expansion) and x_d − (x_d − π) τ (compression)
        x = x_s * self.t_e + x_d * self.one_c - length_c * self.t_c
        u = 1.0 - np.cos(x)  # 1 + sin ψ; V0 > 0 keeps V accurate where u is small
        V = V0 + delta * u
        p = (Pd * self.one_e + p_ref * (V_ref / V0) ** kap * self.one_c) * (V / V0) ** -kap
        dp = kap * ddelta * p * (rate * self.one_c - u / V)
        weight = x_s * self.w_e + length_c * self.w_c
        pu, pp = p * u, p * p
        on_suction, on_discharge = math.pi - x_s, TWO_PI - x_d
        pu_c, pp_c = float(self.w_c @ pu) * length_c, float(self.w_c @ pp) * length_c
        return {
            "balance": (float(weight @ pu) + ps * (on_suction + math.sin(x_s)) + Pd * (on_discharge + math.sin(x_d)))
            / TWO_PI,
            "balance_theta": float(weight @ (dp * u)) / TWO_PI,
            "balance_suction": (pu_c / ps + on_suction + math.sin(x_s)) / TWO_PI if flows else 0.0,
            "square": (float(weight @ pp) + ps * ps * on_suction + Pd * Pd * on_discharge) / TWO_PI,
            "square_theta": 2.0 * float(weight @ (p * dp)) / TWO_PI,
            "square_suction": ((2.0 * pp_c / ps if flows else 0.0) + 2.0 * ps * on_suction) / TWO_PI,
            "tan": tan, "sec2": sec2, "flows": flows and delta > 0.0, "efficiency": gap, "delta": delta,
            "ddelta": ddelta, "V4": V0 + swept,
        }

    def flows(self, y, values: tuple[float, float, float]) -> dict[str, float | None]:
        """The flows of :meth:`swash.model.loop.LoopSystem.flows` at one state, in floats."""
        theta, pc = float(y[0]), float(y[2])
        u, w, third = values
        ps = float(y[3]) if self.suction_line else third
        cy = self.cycle(theta, ps)
        blow = self.beta * (cy["square"] - pc * pc)
        valve = self.valve(u, ps)[0] * self.orifice(self.Pd, pc, 1.0)[0]
        bleed = self.orifice(pc, ps, self.area_b)[0]
        out = {"blow_by": blow, "valve": valve, "bleed": bleed, "residual": blow + valve - bleed,
               "draw": None, "inflow": None, "suction_residual": None}
        if self.suction_line:
            drawn = self.n * cy["efficiency"] * 2.0 * cy["delta"] if cy["flows"] else 0.0
            draw = w / (TWO_PI * self.RTs) * drawn * ps
            out |= {"draw": draw, "inflow": third, "suction_residual": third + bleed - draw}
        return out

    def evaluate(self, y, values: tuple[float, float, float], partials: bool = True):
        """(f, ∂f/∂y, ∂f/∂u) of the state y (d floats) at the inputs ``values`` (command, ω, and Ps or ṁ_e),
        ∂f as (d, d) and (d, 3) arrays (None without partials)."""
        theta, theta_dot, pc = float(y[0]), float(y[1]), float(y[2])
        u, w, third = values
        ps = float(y[3]) if self.suction_line else third
        cy = self.cycle(theta, ps)
        tan, sec2 = cy["tan"], cy["sec2"]
        nar_sec2 = self.nar * sec2
        excess = cy["balance"] - pc
        A, Bd, P0, c, k, theta_bar, M = self.plate
        e = eq10(theta, theta_dot, w, A, Bd, P0, c, k, theta_bar, M + nar_sec2 * excess,
                 self.nar * (2.0 * tan * sec2 * excess + sec2 * cy["balance_theta"]), partials)
        # the crankcase: crankcase_rate's terms
        area, area_u, area_ps = self.valve(u, ps)
        unit_v, _, dv_pc = self.orifice(self.Pd, pc, 1.0)
        bleed, d_bleed_pc, d_bleed_ps = self.orifice(pc, ps, self.area_b)
        blow = self.beta * (cy["square"] - pc * pc)
        vc = self.Vc0 - self.nar * tan
        pc_rate = (self.RT * (blow + area * unit_v - bleed) + pc * nar_sec2 * theta_dot) / vc
        f = [theta_dot, e.acceleration, pc_rate]
        if self.suction_line:
            per = w / (TWO_PI * self.RTs)
            drawn = self.n * cy["efficiency"] * 2.0 * cy["delta"] if cy["flows"] else 0.0
            f.append(self.ks * (third + bleed - per * drawn * ps))
        if not partials:
            return np.array(f), None, None
        m2 = A + 3.0 * P0 * sec2 * sec2
        slope = nar_sec2 / m2
        RT = self.RT
        pc_theta = (RT * self.beta * cy["square_theta"] + pc * theta_dot * 2.0 * nar_sec2 * tan) / vc \
            + pc_rate * nar_sec2 / vc
        pc_pc = (RT * (-2.0 * self.beta * pc + area * dv_pc - d_bleed_pc) + nar_sec2 * theta_dot) / vc
        pc_ps = RT * (self.beta * cy["square_suction"] + area_ps * unit_v - d_bleed_ps) / vc
        plate_ps = slope * cy["balance_suction"]
        dim = self.dim
        J, B = np.zeros((dim, dim)), np.zeros((dim, 3))
        J[0, 1] = 1.0
        J[1, :3] = e.d_theta, e.d_theta_dot, -slope
        J[2, :3] = pc_theta, pc * nar_sec2 / vc, pc_pc
        B[1, 1] = e.d_omega
        B[2, 0] = RT * area_u * unit_v / vc
        if self.suction_line:
            ks = self.ks
            draw_theta = per * ps * 2.0 * self.n * cy["ddelta"] if cy["flows"] else 0.0
            draw_ps = per * (drawn + self.n * cy["V4"] / self.kappa) if cy["flows"] else 0.0
            J[1, 3], J[2, 3] = plate_ps, pc_ps
            J[3, :] = -ks * draw_theta, 0.0, ks * d_bleed_pc, ks * (d_bleed_ps - draw_ps)
            B[3, 1], B[3, 2] = -ks * drawn * ps / (TWO_PI * self.RTs), ks
        else:
            B[1, 2], B[2, 2] = plate_ps, pc_ps
        return np.array(f), J, B
