"""`swash loop`'s result: the steady state at the spec's command, and with it the characteristic, a step
response or the linear model; its --json document and its CSV tables (README, "The crankcase loop")."""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from ...model import Design
from ...model.loop import LoopSystem
from ..results import Source, Table
from .linear import LinearModel, linear_model
from .steady import LoopState, Scan, choose, steady_states
from .step import StepResponse, step_response
from .sweep import LoopSweep, characteristic, edge_system

STATUSES = ("stable", "unstable", "outside_window", "none")
FLOW_KEYS = ("blow_by", "valve", "bleed", "draw", "inflow", "residual", "suction_residual")


@dataclass(frozen=True)
class SweepRequest:
    param: str
    span: tuple[float, float]
    speeds: list[float]


@dataclass(frozen=True)
class StepRequest:
    param: str
    start: float
    stop: float
    t_end: float | None
    plate: str


@dataclass(frozen=True)
class LoopResult:
    """The loop of one design at ``omega`` and its ``inputs`` (module doc), SI. ``states``: every steady state
    found over the model's range; ``state`` the one reported (a stable one in the window when there is one)."""

    design: Design
    source: Source
    omega: float
    inputs: dict
    window: tuple[float, float]
    states: list[LoopState]
    message: str
    notes: tuple[str, ...] = ()
    sources: dict = field(default_factory=dict)
    sweep: LoopSweep | None = None
    step: StepResponse | None = None
    linear: LinearModel | None = None
    scan: Scan | None = None
    band: dict[int, LoopState | None] | None = None
    """With [friction]: the band's edge states at the command (σ = +1 destroke, −1 upstroke; None where an edge
    has no steady state), the strokes the plate may rest at; None without friction."""

    @property
    def command_name(self) -> str:
        return "current" if self.design.valve == "ecv" else "area"

    @property
    def state(self) -> LoopState | None:
        return choose(self.states)

    @property
    def status(self) -> str:
        s = self.state
        if s is None:
            return "none"
        if not s.in_window:
            return "outside_window"
        return "stable" if s.stable else "unstable"

    @property
    def stable(self) -> bool:
        """What the exit code says: the steady state (or every one on the characteristic within the window,
        or the one a step ends at) exists and is stable."""
        if self.sweep is not None:
            inside = [b.stable[(b.y[:, 0] >= self.window[0]) & (b.y[:, 0] <= self.window[1])]
                      for sp in self.sweep.speeds for b in sp.branches]
            return any(v.size for v in inside) and all(bool(np.all(v)) for v in inside)
        if self.step is not None:
            return self.step.stable
        return self.status == "stable"

    # -- --json -------------------------------------------------------------------------------------
    def as_dict(self) -> dict:
        s, d = self.state, self.design
        doc = self.source.as_dict() | {
            "omega": self.omega, "command_name": self.command_name, "command": self.inputs[self.command_name],
            "inputs": dict(self.inputs), "sources": dict(self.sources), "discharge": d.discharge,
            "window": {"theta_min": self.window[0], "theta_max": self.window[1]},
            "status": self.status, "message": self.message, "notes": list(self.notes)}
        state = s.as_dict() if s is not None else {}
        for key in ("theta", "crankcase", "suction", "displacement", "mean_torque", "power", "in_window", "modes"):
            doc[key] = state.get(key)
        if s is None:
            doc["suction"] = self.inputs.get("suction")
        doc["flows"] = state.get("flows", dict.fromkeys(FLOW_KEYS))
        doc["eigenvalues"] = state.get("eigenvalues", [])
        doc["stable"] = self.stable
        doc["friction_band"] = None if self.band is None else _band_doc(self.band)
        doc["steady_states"] = [x.as_dict() for x in self.states]
        if self.sweep is not None:
            doc |= _sweep_doc(self.sweep)
        if self.step is not None:
            doc |= _step_doc(self.step)
        if self.linear is not None:
            doc["state_space"] = self.linear.as_dict()
        return doc

    # -- CSV ------------------------------------------------------------------------------------------
    def tables(self) -> dict[str, Table]:
        """loop.csv: the characteristic's points with a sweep, the step's samples with a step, else every
        steady state found (columns in the README)."""
        if self.sweep is not None:
            return {"loop.csv": _sweep_table(self.sweep)}
        if self.step is not None:
            return {"loop.csv": _step_table(self.step)}
        columns = ["theta", "crankcase", "suction", "displacement", "mean_torque", "stable", "in_window",
                   "blow_by", "valve", "bleed", "draw", "inflow", "residual", "slowest_eigenvalue_re"]
        rows = [[x.theta, x.crankcase, x.suction, x.displacement, x.mean_torque, int(x.stable), int(x.in_window),
                 *("" if x.flows[k] is None else x.flows[k] for k in FLOW_KEYS[:6]), x.modes[0].eigenvalue.real]
                for x in self.states]
        return {"loop.csv": Table(columns, rows)}


def _band_doc(band: dict[int, LoopState | None]) -> dict:
    """[upstroke edge, destroke edge] of θ, Pc and the displacement at the command (None where one is missing)."""
    def pair(key: str) -> list:
        return [None if band[sign] is None else getattr(band[sign], key) for sign in (-1, 1)]

    return {"theta": pair("theta"), "crankcase": pair("crankcase"), "displacement": pair("displacement")}


POINT_COLUMNS = ("branch", "omega", "param", "theta", "crankcase", "suction", "displacement", "mean_torque", "stable",
                 "edge")
"""loop.csv with a sweep; ``edge`` 0 on the smooth characteristic, ±1 on the friction band's edges (σ)."""


def _point(name: str, sp, b, k: int, i: int) -> dict:
    y, out = b.y[k], b.outputs[k]
    return {"branch": i, "omega": sp.omega, "param": float(b.param[k]),
            "command": float(b.param[k]) if name in ("current", "area") else None,
            "theta": float(y[0]), "crankcase": float(y[2]), "suction": float(out[2]),
            "displacement": float(out[3]), "mean_torque": float(out[4]), "stable": bool(b.stable[k])}


def _points(sweep: LoopSweep, edges: bool = False):
    """Every point of every branch at every speed, branches numbered in turn (``edges``: then those of the
    friction band's edges, each point with its ``edge`` σ; 0 on the smooth characteristic)."""
    i = 0
    for sp in sweep.speeds:
        for sign, branches in [(0, sp.branches)] + ([(e.sign, e.branches) for e in sp.edges] if edges else []):
            for b in branches:
                for k in range(len(b.param)):
                    yield _point(sweep.param, sp, b, k, i) | {"edge": sign}
                i += 1


def _edges_doc(sweep: LoopSweep) -> list[dict]:
    """The friction band's edges: per speed and σ, the motion it carries and its points."""
    out, i = [], sum(len(sp.branches) for sp in sweep.speeds)
    for sp in sweep.speeds:
        for e in sp.edges:
            points: list[dict] = []
            for b in e.branches:
                points.extend(_point(sweep.param, sp, b, k, i) for k in range(len(b.param)))
                i += 1
            out.append({"sign": e.sign, "motion": e.motion, "omega": sp.omega, "points": points})
    return out


def _special_doc(s) -> dict:
    v = s.values
    return {"type": s.type, "omega": v["omega"], "param": s.param, "theta": float(s.y[0]), "crankcase": float(s.y[2]),
            "suction": float(s.y[3]) if len(s.y) > 3 else None, "displacement": v["displacement"],
            "frequency": v["frequency"], "eigenvalues": [[float(e.real), float(e.imag)] for e in s.spectrum]}


def _sweep_doc(sweep: LoopSweep) -> dict:
    points = list(_points(sweep))
    return {"sweep": {"param": sweep.param, "span": list(sweep.span), "speeds": [sp.omega for sp in sweep.speeds],
                      "notes": [n for sp in sweep.speeds for n in sp.notes]},
            "points": points, "folds": [_special_doc(s) for s in sweep.folds],
            "hopf": [_special_doc(s) for s in sweep.hopf], "band_edges": _edges_doc(sweep)}


def _sweep_table(sweep: LoopSweep) -> Table:
    rows = [[p[c] if c != "stable" else int(p[c]) for c in POINT_COLUMNS] for p in _points(sweep, edges=True)]
    return Table([c if c != "param" else sweep.param for c in POINT_COLUMNS], rows)


def _step_doc(step: StepResponse) -> dict:
    final: dict[str, Any] = {
        "theta": float(step.final[0]), "theta_dot": float(step.final[1]), "crankcase": float(step.final[2]),
        "suction": float(step.outputs[-1, 2]), "displacement": float(step.outputs[-1, 3]),
        "steady": None if step.target is None else step.target.as_dict()}
    if step.target is not None:
        final["difference"] = {"theta": final["theta"] - step.target.theta,
                               "crankcase": final["crankcase"] - step.target.crankcase,
                               "suction": final["suction"] - step.target.suction,
                               "displacement": final["displacement"] - step.target.displacement}
    return {"step": {"param": step.param, "start": step.start, "stop": step.stop, "plate": step.plate,
                     "t_end": step.t_end, "steps": step.steps, "rejected": step.rejected, "status": step.status,
                     "message": step.message},
            "rise_time": step.rise_time, "settling_time": step.settling_time, "overshoot": step.overshoot,
            "overshoot_volume": step.overshoot_volume, "initial": step.initial.as_dict(), "final": final}


def _step_table(step: StepResponse) -> Table:
    columns = ["t", "theta", "theta_dot", "crankcase", "suction", "displacement", "mean_torque"]
    rows = [[float(t), float(y[0]), float(y[1]), float(y[2]), float(o[2]), float(o[3]), float(o[4])]
            for t, y, o in zip(step.t, step.y, step.outputs)]
    return Table(columns, rows)


def loop_analysis(design: Design, omega: float, inputs: dict, window: tuple[float, float], *,
                  sweep: SweepRequest | None = None, step: StepRequest | None = None, linearize: bool = False,
                  source: Source | None = None, notes: list[str] | None = None,
                  sources: dict | None = None) -> LoopResult:
    """The loop of one design (module doc); ``inputs`` holds the system's inputs but omega, in SI."""
    system = LoopSystem(design, omega, **{("command" if k in ("current", "area") else k): v for k, v in inputs.items()})
    kept: list = []
    states, message = steady_states(system, window, kept)
    notes = list(notes or [])
    chosen = choose(states)  # None: no steady state
    if chosen is not None and not chosen.in_window:
        side = "below" if chosen.theta < window[0] else "above"
        message = (f"no steady state in the window {math.degrees(window[0]):.4g}° to {math.degrees(window[1]):.4g}°: "
                   f"the loop settles at {math.degrees(chosen.theta):.4g}°, {side} it")
    elif chosen is not None:
        message = f"{'stable' if chosen.stable else 'unstable'} steady state at {math.degrees(chosen.theta):.6g}°"
    swept = stepped = lin = None
    if sweep is not None:
        swept = characteristic(system, sweep.param, sweep.span, sweep.speeds, window)
        notes.extend(n for sp in swept.speeds for n in sp.notes)
    if step is not None:
        got = step_response(system, step.param, step.start, step.stop, window, step.t_end, step.plate)
        if isinstance(got, str):
            notes.append(got)
        else:
            stepped = got
    if linearize and chosen is not None:
        lin = linear_model(system, chosen)
    band = None
    if design.friction_static:
        band = {sign: choose(steady_states(edge_system(system, sign), window)[0]) for sign in (1, -1)}
        notes.append("with [friction] the eigenvalues are those of the sliding plate: at rest inside the band it "
                     "holds against any disturbance below the static moment")
    return LoopResult(design, source or Source(), omega, dict(system.values) | {"omega": omega}, window, states,
                      message, tuple(notes), dict(sources or {}), swept, stepped, lin, kept[0], band)
