"""The crankcase loop as one system of the numerics (docs/model.md#the-loop-as-a-system).

States y = (θ, θ', Pc) and, with a suction line, Ps: the plate of eq. 10 under the averaged gas
moment, with the crankcase pressure (and the suction pressure) taken from the state, and the two
mass balances of :mod:`swash.model.crankcase`:

    θ''  = eq. 10 with M = M_ext + M_gas(θ; Pc, Ps),  M_gas = n a r sec²θ [P*(θ; Ps) − Pc]
    Pc'  = crankcase_rate(θ, θ', Pc, Ps, u)
    Ps'  = suction_rate(θ, Pc, Ps, ω, ṁ_e)                                 (with a suction line)

Inputs (constant values; ``with_inputs`` makes the system at others): the valve command u, named
``current`` for an ECV [A] or ``area`` for an orifice [m²], the shaft speed ``omega``, and
``suction`` (the given Ps) or, with a suction line, ``inflow`` (the evaporator's ṁ_e). Outputs:
``theta``, ``crankcase``, ``suction``, ``displacement`` (2 n a r tanθ per revolution) and
``torque`` (the indicated mean shaft torque ⟨T⟩), each with its exact partials.

θ'' and its partials come from the one kernel :func:`swash.model.equations.eq10`, the rates and
theirs from :func:`~swash.model.crankcase.crankcase_rate` and :func:`~swash.model.crankcase.suction_rate`;
∂M_gas/∂Ps = n a r sec²θ ∂P*/∂Ps (:func:`~swash.model.gas.balance_pressure_gradient`). The
valve's corners and the no-flow angle are kinks of f: ``switches`` gives values whose sign
changes there. Every row of a batch is the same design at the same inputs.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

import numpy as np

from .coefficients import inertia_terms
from .crankcase import (
    STATE_KEYS, blow_by, command_of, crankcase_rate, loop_of, orifice_flow, suction_draw, suction_rate, valve_area,
)
from .design import Design
from .equations import eq10
from .gas import balance_pressure_gradient, displacement, gas_moment, mean_torque, no_flow_angle, valve_events
from .gas_load import cycle_of
from .loop_row import LoopRow

OUTPUTS = ("theta", "crankcase", "suction", "displacement", "torque")
COMMANDS = {"ecv": "current", "orifice": "area"}
"""The name of the valve command of each valve kind."""


@dataclass(frozen=True)
class Evaluation:
    """f (j, d) and, when asked, ∂f/∂y (j, d, d) and ∂f/∂u (j, d, m) of a batch of states."""

    f: np.ndarray
    jac: np.ndarray | None = None
    dfdu: np.ndarray | None = None


def mean_torque_partials(theta, gas) -> tuple[np.ndarray, np.ndarray]:
    """(∂⟨T⟩/∂θ, ∂⟨T⟩/∂Ps) of :func:`swash.model.gas.mean_torque`.

    ⟨T⟩ = n W/(2π), W = Ps (V1 − V4) L E(z), L = ln(Pd/Ps), z = L (κ−1)/κ, E = expm1(z)/z, so with
    w = W/(V1 − V4) = Ps L E: ∂W/∂θ = w · 2 a r sec²θ and ∂W/∂Ps = V1 w/(κ Ps) − (V1 − V4)
    (V4 = V0 (Pd/Ps)^(1/κ) falls like −V4/(κ Ps)); both 0 without flow.
    """
    ev = valve_events(theta, gas)
    n, kap, ps = (np.asarray(v, dtype=float) for v in (gas.n, gas.kappa, gas.suction))
    swept = ev.V1 - ev.V4
    flows = ev.flows & (swept > 0.0)
    per_volume = np.where(flows, 2.0 * math.pi * mean_torque(theta, gas) / (n * np.where(flows, swept, 1.0)), 0.0)
    sec2 = 1.0 / np.cos(np.asarray(theta, dtype=float)) ** 2
    ar = gas.area * np.asarray(gas.r, dtype=float)
    d_theta = per_volume * 2.0 * ar * sec2
    d_suction = np.where(flows, ev.V1 * per_volume / (kap * ps) - swept, 0.0)
    return n * d_theta / (2.0 * math.pi), n * d_suction / (2.0 * math.pi)


class LoopSystem:
    """The plate and its crankcase loop of one design (module doc) at constant inputs."""

    mechanical = (0, 1)
    outputs = OUTPUTS
    autonomous = True

    def __init__(self, design: Design, omega: float, command: float | None = None, suction: float | None = None,
                 inflow: float | None = None):
        if not design.has_loop:
            raise ValueError("the design has no crankcase loop ([crankcase] and [valve] tables)")
        self.design, self.loop, self.gas = design, loop_of(design), cycle_of(design)
        self.command_name = COMMANDS[design.valve]
        self.suction_line = design.has_suction_line
        self.states = ("theta", "theta_dot", "crankcase") + (("suction",) if self.suction_line else ())
        self.inputs = (self.command_name, "omega", "inflow" if self.suction_line else "suction")
        A, Bd, P0 = inertia_terms(design.mG, design.rho, design.r, design.l, design.delta, design.n, design.mP)
        self.A, self.Bd, self.P0 = float(A), float(Bd), float(P0)
        self.nar = design.n * float(self.gas.area) * design.r
        given = {self.command_name: command_of(design) if command is None else command, "omega": omega,
                 "suction": design.suction if suction is None else suction,
                 "inflow": design.inflow if inflow is None else inflow}
        self.values = {name: float(given[name]) for name in self.inputs}
        self._cache: tuple | None = None
        self._row = LoopRow(self)
        cols = {name: i for i, name in enumerate(self.states)}
        self._state_cols = [(key, cols[key]) for key in STATE_KEYS if key in cols]
        inputs = dict(zip(("command", "omega", self.inputs[2]), range(3)))
        self._input_cols = [(key, inputs[key]) for key in STATE_KEYS if key in inputs]

    # -- inputs -------------------------------------------------------------------------------------
    @property
    def command(self) -> float:
        return self.values[self.command_name]

    @property
    def omega(self) -> float:
        return self.values["omega"]

    def with_inputs(self, **values) -> LoopSystem:
        """The same design at other constant inputs (any of ``inputs``)."""
        unknown = set(values) - set(self.inputs)
        if unknown:
            raise ValueError(f"unknown inputs {sorted(unknown)}; the loop has {', '.join(self.inputs)}")
        out = LoopSystem.__new__(LoopSystem)  # the same design: its constants (and its float row) shared
        out.__dict__.update(self.__dict__)
        out.values = dict(self.values, **{k: float(v) for k, v in values.items()})
        out._cache = None
        return out

    # -- the pieces ---------------------------------------------------------------------------------
    def suction_of(self, y: np.ndarray) -> np.ndarray:
        """Ps of each row: the state with a suction line, else the input."""
        return y[:, 3] if self.suction_line else np.full(len(y), self.values["suction"])

    def cycle_at(self, ps) -> object:
        """The design's gas cycle at suction pressure(s) ``ps``."""
        return replace(self.gas, suction=ps)

    def flows(self, y: np.ndarray) -> dict[str, np.ndarray]:
        """The signed mass flows [kg/s] of each row (docs/model.md#the-crankcase-loop): ``blow_by``, ``valve``
        (into the crankcase), ``bleed`` (to suction), ``draw`` and ``inflow`` (with a suction line, else None),
        ``residual`` = blow-by + valve − bleed (dm_c/dt) and ``suction_residual`` = inflow + bleed − draw."""
        y = np.atleast_2d(np.asarray(y, dtype=float))
        if len(y) == 1 and np.all(np.isfinite(y)):
            row = self._row.flows(y[0], tuple(self.values[name] for name in self.inputs))
            return {key: None if v is None else np.array([v]) for key, v in row.items()}
        theta, pc = y[:, 0], y[:, 2]
        ps = self.suction_of(y)
        gas, lp = self.cycle_at(ps), self.loop
        bb = blow_by(theta, pc, gas, lp)["value"]
        area = valve_area(self.command, ps, lp)[0]
        kap = gas.kappa
        valve = orifice_flow(gas.discharge, pc, area, lp.discharge_coefficient, kap, lp.gas_constant, lp.temperature)
        bleed = orifice_flow(pc, ps, lp.bleed_area, lp.discharge_coefficient, kap, lp.gas_constant, lp.temperature)
        out = {"blow_by": bb, "valve": valve, "bleed": bleed, "residual": bb + valve - bleed,
               "draw": None, "inflow": None, "suction_residual": None}
        if self.suction_line:
            draw = suction_draw(theta, ps, self.omega, gas, lp)["value"]
            inflow = np.full(len(y), self.values["inflow"])
            out |= {"draw": draw, "inflow": inflow, "suction_residual": inflow + bleed - draw}
        return out

    def crankcase_volume(self, theta) -> np.ndarray:
        """Vc(θ) = Vc0 − n a r tanθ."""
        return self.design.crankcase_volume - self.nar * np.tan(np.asarray(theta, dtype=float))

    def top(self, margin: float = 1e-3) -> float:
        """The largest θ of the loop's model: Vc(θ) = margin · Vc0, or the followers' 89.9° if lower."""
        from .parameters import FOLLOWER_THETA_LIMIT

        return min(math.atan((1.0 - margin) * self.design.crankcase_volume / self.nar), FOLLOWER_THETA_LIMIT)

    def balance_crankcase(self, theta, ps) -> np.ndarray:
        """The Pc at which the plate rests at θ (θ' = 0, θ'' = 0) with suction pressure Ps: the control curve
        (docs/model.md#the-control-curve). Eq. 10 is affine in Pc, ∂θ''/∂Pc = −n a r sec²θ/M2, so
        Pc = θ''(Pc = 0) M2/(n a r sec²θ)."""
        d = self.design
        theta, ps = np.broadcast_arrays(np.asarray(theta, dtype=float), np.asarray(ps, dtype=float))
        moment = gas_moment(theta, self.cycle_at(ps), 0.0, 0)[0]
        e = eq10(theta, 0.0 * theta, self.omega, self.A, self.Bd, self.P0, d.c, d.k, d.theta_bar, d.moment + moment,
                 0.0, False)
        sec2 = 1.0 / np.cos(theta) ** 2
        return e.acceleration * (self.A + 3.0 * self.P0 * sec2 * sec2) / (self.nar * sec2)

    def no_flow_angle(self, ps) -> float:
        """θ_nf at suction pressure Ps: below it no valve opens (a kink of P* and ⟨p²⟩)."""
        return float(no_flow_angle(self.cycle_at(float(ps))))

    def switches(self, t, y, idx) -> np.ndarray:
        """(j, s): values whose sign changes mark kinks of f: θ − θ_nf(Ps) (the no-flow angle) and, for an
        ECV, the two corners of its band, σ and 1 − σ with σ = (P0 − G I − Ps)/ΔP."""
        y = np.atleast_2d(np.asarray(y, dtype=float))
        lp = self.loop
        if len(y) == 1:  # one state: in floats
            ps = float(y[0, 3]) if self.suction_line else self.values["suction"]
            out = [float(y[0, 0]) - self._row.no_flow_angle(ps)]
            if lp.valve == "ecv":
                s = (lp.set_point - lp.set_point_per_ampere * self.command - ps) / lp.band
                out += [s, 1.0 - s]
            return np.array([out])
        ps = self.suction_of(y)
        cols = [y[:, 0] - no_flow_angle(self.cycle_at(ps))]
        if lp.valve == "ecv":
            s = (lp.set_point - lp.set_point_per_ampere * self.command - ps) / lp.band
            cols += [s, 1.0 - s]
        return np.stack(cols, axis=1)

    # -- the protocol -------------------------------------------------------------------------------
    def rhs(self, t, y, idx):
        return self._evaluate(y, False).f

    def jac(self, t, y, idx):
        return self._evaluate(y, True).jac

    def dfdu(self, t, y, idx):
        return self._evaluate(y, True).dfdu

    def dfdt(self, t, y, idx):
        return np.zeros_like(np.asarray(y, dtype=float))

    def _evaluate(self, y, partials: bool) -> Evaluation:
        y = np.asarray(y, dtype=float)
        key = (y.tobytes(), y.shape)
        if self._cache is not None and self._cache[0] == key and (self._cache[1].jac is not None or not partials):
            return self._cache[1]
        e = self._compute(y, partials)
        self._cache = (key, e)
        return e

    def _compute(self, y: np.ndarray, partials: bool) -> Evaluation:
        """f and its partials: one state by :class:`~swash.model.loop_row.LoopRow`, a batch by the array kernels."""
        if len(y) == 1:  # the partials cost little beside the cycle's integrals: always, for the jac that follows
            f, J, B = self._row.evaluate(y[0], tuple(self.values[name] for name in self.inputs))
            return Evaluation(f[None, :], J[None], B[None])
        return self._compute_batch(y, partials)

    def _compute_batch(self, y: np.ndarray, partials: bool) -> Evaluation:
        """f and its partials, each row of f from its kernel, the partials in the kernels' STATE_KEYS."""
        d, j = self.design, len(y)
        theta, theta_dot, pc = y[:, 0], y[:, 1], y[:, 2]
        ps = self.suction_of(y)
        gas, w, u = self.cycle_at(ps), self.omega, self.command
        moment = gas_moment(theta, gas, pc, 1)
        e = eq10(theta, theta_dot, w, self.A, self.Bd, self.P0, d.c, d.k, d.theta_bar, d.moment + moment[0],
                 moment[1], partials)
        pc_rate, pc_partials = crankcase_rate(theta, theta_dot, pc, ps, u, gas, self.loop)
        rows = [(theta_dot, None), (e.acceleration, None), (pc_rate, pc_partials)]
        if self.suction_line:
            rows.append(suction_rate(theta, pc, ps, w, self.values["inflow"], gas, self.loop))
        f = np.stack([np.broadcast_to(r, (j,)) for r, _ in rows], axis=1)
        if not partials:
            return Evaluation(f)
        sec2 = 1.0 / np.cos(theta) ** 2
        m2 = self.A + 3.0 * self.P0 * sec2 * sec2
        slope = self.nar * sec2 / m2  # ∂θ''/∂M_gas · n a r sec²θ
        zero = np.zeros(j)
        plate = dict.fromkeys(STATE_KEYS, zero) | {
            "theta": e.d_theta, "theta_dot": e.d_theta_dot, "crankcase": -slope,
            "suction": slope * balance_pressure_gradient(theta, gas)["suction"], "omega": e.d_omega}
        position = dict.fromkeys(STATE_KEYS, zero) | {"theta_dot": np.ones(j)}
        tables = [position, plate] + [p for _, p in rows[2:]]
        J = np.zeros((j, len(self.states), len(self.states)))
        B = np.zeros((j, len(self.states), len(self.inputs)))
        for i, table in enumerate(tables):
            for key, col in self._state_cols:
                J[:, i, col] = table[key]
            for key, col in self._input_cols:
                B[:, i, col] = table[key]
        return Evaluation(f, J, B)

    # -- outputs ------------------------------------------------------------------------------------
    def output(self, t, y, idx):
        """(j, 5): θ, Pc, Ps, displacement [m³/rev], ⟨T⟩ [N·m]."""
        y = np.atleast_2d(np.asarray(y, dtype=float))
        ps = self.suction_of(y)
        gas = self.cycle_at(ps)
        return np.stack([y[:, 0], y[:, 2], ps, displacement(y[:, 0], gas), mean_torque(y[:, 0], gas)], axis=1)

    def _output_partials(self, y):
        y = np.atleast_2d(np.asarray(y, dtype=float))
        ps = self.suction_of(y)
        gas = self.cycle_at(ps)
        torque_theta, torque_ps = mean_torque_partials(y[:, 0], gas)
        return y, torque_theta, torque_ps

    def output_jac(self, t, y, idx):
        y, torque_theta, torque_ps = self._output_partials(y)
        C = np.zeros((len(y), len(OUTPUTS), len(self.states)))
        C[:, 0, 0] = 1.0
        C[:, 1, 2] = 1.0
        C[:, 3, 0] = 2.0 * self.nar / np.cos(y[:, 0]) ** 2
        C[:, 4, 0] = torque_theta
        if self.suction_line:
            C[:, 2, 3] = 1.0
            C[:, 4, 3] = torque_ps
        return C

    def output_dfdu(self, t, y, idx):
        y, _, torque_ps = self._output_partials(y)
        D = np.zeros((len(y), len(OUTPUTS), len(self.inputs)))
        if not self.suction_line:
            D[:, 2, 2] = 1.0
            D[:, 4, 2] = torque_ps
        return D
