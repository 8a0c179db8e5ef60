"""One revolution of the ideal compressor cycle at a fixed swash angle (docs/model.md#gas-forces).

At swash angle θ and crankcase pressure Pc: the pressure and volume of cylinder 1 over a
revolution, the total gas moment on the plate Fθ(φ) and the shaft torque T(φ), their means
(closed form: M_gas = n a r sec²θ (P* − Pc), ⟨T⟩ = n W / 2π), their exact extremes over the
revolution (:func:`extrema`: the valve-event kinks are candidates, where the extremes often
sit, and so are the stationary points between them) and their harmonics
(``gas_ripple.harmonics``: the Fourier coefficients by Gauss quadrature on the smooth
pieces of one cylinder's cycle, times Σ_i e^{−ikα_i}, which is n for the orders k that are
multiples of n and exactly 0 for the others). The sampled curves are for the CSV and the
figure only; no reported number comes from them.

At θ = 0 (zero stroke) V ≡ V0 and the gas trapped in every cylinder stays at Pd: Fθ is
the constant n a r (Pd − Pc), T ≡ 0, no gas flows (volumetric efficiency, mean torque,
power and displacement 0); the ripple and every harmonic are reported as exactly 0.
Inputs are resolved and checked by :func:`swash.api.cycle.cycle`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from ..model import Design
from ..model import gas as gm
from ..model import gas_ripple as gr
from ..model.gas_cycle import piston_stroke
from ..model.gas_load import cycle_of
from ..numerics.roots import bracketed_roots
from .records import Harmonic
from .results import Source, Table

SAMPLES = 3600
"""Points per revolution of the CSV and the figure, rounded up to a multiple of n (so that an
FFT of the first N rows sees the period 2π/n exactly); the CSV repeats φ = 2π as a last row."""
HARMONIC_MULTIPLES = 4
"""The harmonics reported: every order from 1 to this many times n (1 … 28 for 7 pistons)."""
CRANKCASE_SOURCES = ("option", "spec", "balance")
"""Where Pc came from: --crankcase, the spec's [gas] crankcase, or the balance pressure P*(θ)."""
OMEGA_SOURCES = ("option", "spec", "default")
"""Where ω came from: --omega, the spec's [operating] omega_max, or the 1,500 rpm default."""
EXTREMA_SAMPLES = 16
"""Extrema: sign changes of dF/dφ are bracketed on this many cells per smooth interval."""


@dataclass(frozen=True)
class CycleResult:
    """One revolution of one design at (θ, Pc, ω), SI units (module notes).

    ``phi``, ``pressure``, ``volume``, ``moment`` and ``torque`` are the sampled curves
    (cylinder 1 for pressure and volume, all n cylinders for moment and torque) at
    φ = 2π j/N, j = 0 … N. Valve events are shaft angles φ of cylinder 1 in [0, 2π) (TDC
    at 270°, BDC at 90°), None when no gas flows.
    """

    design: Design
    theta: float
    crankcase: float
    crankcase_source: str
    omega: float
    omega_source: str
    balance_pressure: float
    mean_moment: float
    moment_per_crankcase: float
    mean_torque: float
    indicated_power: float
    volumetric_efficiency: float
    displacement: float
    flows: bool
    no_flow_angle: float
    suction_opens: float | None
    discharge_opens: float | None
    volume_bdc: float
    moment_min: float
    moment_max: float
    moment_min_phi: float
    moment_max_phi: float
    torque_min: float
    torque_max: float
    torque_min_phi: float
    torque_max_phi: float
    moment_harmonics: tuple[Harmonic, ...]
    """A_k cos(kφ + φ_k) in Fθ [N·m], orders 1 … HARMONIC_MULTIPLES n."""
    torque_harmonics: tuple[Harmonic, ...]
    """The same in T."""
    phi: np.ndarray
    pressure: np.ndarray
    volume: np.ndarray
    moment: np.ndarray
    torque: np.ndarray
    source: Source = field(default_factory=Source)
    notes: tuple[str, ...] = ()
    """Notes on the inputs (a Pc outside [Ps, Pd], no flow at θ): computed all the same."""

    @property
    def moment_peak_to_peak(self) -> float:
        return self.moment_max - self.moment_min

    @property
    def torque_peak_to_peak(self) -> float:
        return self.torque_max - self.torque_min

    @property
    def n(self) -> int:
        return int(self.design.n)

    def harmonic(self, order: int) -> tuple[Harmonic, Harmonic]:
        """The harmonics of one order in Fθ and in T."""
        return self.moment_harmonics[order - 1], self.torque_harmonics[order - 1]

    def as_dict(self) -> dict:
        d = self.design
        return self.source.as_dict() | {
            "theta": self.theta,
            "crankcase": self.crankcase,
            "crankcase_source": self.crankcase_source,
            "omega": self.omega,
            "omega_source": self.omega_source,
            "n": self.n,
            "bore": d.bore,
            "r": d.r,
            "suction": d.suction,
            "discharge": d.discharge,
            "kappa": d.kappa,
            "clearance": d.clearance,
            "balance_pressure": self.balance_pressure,
            "mean_moment": self.mean_moment,
            "moment_per_crankcase": self.moment_per_crankcase,
            "mean_torque": self.mean_torque,
            "indicated_power": self.indicated_power,
            "volumetric_efficiency": self.volumetric_efficiency,
            "displacement": self.displacement,
            "stroke": float(piston_stroke(self.theta, d.r)),
            "flows": self.flows,
            "no_flow_angle": self.no_flow_angle,
            "suction_opens": self.suction_opens,
            "discharge_opens": self.discharge_opens,
            "volume_tdc": d.clearance,
            "volume_bdc": self.volume_bdc,
            "moment_min": self.moment_min,
            "moment_max": self.moment_max,
            "moment_peak_to_peak": self.moment_peak_to_peak,
            "moment_min_phi": self.moment_min_phi,
            "moment_max_phi": self.moment_max_phi,
            "torque_min": self.torque_min,
            "torque_max": self.torque_max,
            "torque_peak_to_peak": self.torque_peak_to_peak,
            "torque_min_phi": self.torque_min_phi,
            "torque_max_phi": self.torque_max_phi,
            "harmonics": [{"order": m.order, "moment": m.amplitude, "moment_phase": m.phase, "torque": t.amplitude,
                           "torque_phase": t.phase} for m, t in zip(self.moment_harmonics, self.torque_harmonics)],
            "notes": list(self.notes),
        }

    def tables(self) -> dict[str, Table]:
        """cycle.csv: phi [rad], pressure [Pa] and volume [m³] of cylinder 1, moment and torque [N·m]."""
        columns = (self.phi, self.pressure, self.volume, self.moment, self.torque)
        rows = zip(*(c.tolist() for c in columns))
        return {"cycle.csv": Table(["phi", "pressure", "volume", "moment", "torque"], rows)}


@dataclass(frozen=True)
class GasExtrema:
    """Minimum and maximum over a revolution of Fθ(φ) and T(φ) [N·m], with a φ in
    [0, 2π/n) where each occurs (it recurs every 2π/n)."""

    moment_min: float | np.ndarray
    moment_min_phi: float | np.ndarray
    moment_max: float | np.ndarray
    moment_max_phi: float | np.ndarray
    torque_min: float | np.ndarray
    torque_min_phi: float | np.ndarray
    torque_max: float | np.ndarray
    torque_max_phi: float | np.ndarray


def extrema(theta, gas: gm.GasCycle, crankcase) -> GasExtrema:
    """Exact extremes of Fθ(φ) and T(φ) over a revolution (designs broadcast): the kinks are
    candidates, and so are the stationary points, the roots of the analytic dφ-slope
    (``gas_ripple.phi_slopes``) bracketed on EXTREMA_SAMPLES cells of every smooth interval."""
    kinks, _, period = gr.period_kinks(theta, gas)
    shape = np.broadcast_shapes(kinks.shape[1:], np.shape(crankcase), *(np.shape(v) for v in gas.values()))
    lead = (1,) * (len(shape) - kinks.ndim + 1)
    kinks = np.broadcast_to(kinks.reshape((4,) + lead + kinks.shape[1:]), (4,) + shape)
    period = np.broadcast_to(period, shape)
    ends = np.concatenate([kinks[1:], kinks[:1] + period[None]])
    s = np.arange(EXTREMA_SAMPLES + 1).reshape((-1,) + (1,) * (len(shape) + 1)) / EXTREMA_SAMPLES
    grid = kinks[None] + (ends - kinks)[None] * s  # (cells + 1, 4 intervals, ...)
    ref = np.broadcast_to(0.5 * (kinks + ends), grid[:-1].shape)
    out = {}
    for name, which in (("moment", 0), ("torque", 1)):
        def slope(phi, which: int = which):
            return gr.phi_slopes(phi, ref, theta, gas, crankcase)[which]

        roots = bracketed_roots(slope, grid[:-1], grid[1:])
        candidates = np.concatenate([kinks, roots.reshape((-1,) + roots.shape[2:])])
        values = getattr(gr.instantaneous(candidates, theta, gas, crankcase), name)
        for label, pick in (("min", np.argmin), ("max", np.argmax)):
            at = pick(values, axis=0)[None]
            out[f"{name}_{label}"] = np.take_along_axis(values, at, axis=0)[0]
            out[f"{name}_{label}_phi"] = np.mod(np.take_along_axis(candidates, at, axis=0)[0], period)
    return GasExtrema(**out)


def _float(x) -> float:
    """A plain float, without the sign of a zero (−0.0 reads as a sign in a table)."""
    return float(x) + 0.0


def sample_count(n: int, samples: int = SAMPLES) -> int:
    """Intervals per revolution: ``samples`` rounded up to a multiple of n."""
    return n * math.ceil(samples / n)


def one_revolution(d: Design, theta: float, crankcase: float | None, omega: float, *, crankcase_source: str,
                   omega_source: str, source: Source | None = None, samples: int = SAMPLES) -> CycleResult:
    """The cycle of design ``d`` over one revolution at θ [rad], Pc [Pa] (None: P*(θ)) and ω [rad/s]."""
    g = cycle_of(d)
    n = int(d.n)
    theta = float(theta)
    p_star = _float(gm.balance_pressure(theta, g, order=0)[0])
    pc = p_star if crankcase is None else float(crankcase)
    mean_moment = _float(gm.gas_moment(theta, g, pc, order=0)[0])  # exactly 0 at Pc = P*
    ev = gm.valve_events(theta, g)
    flows = bool(ev.flows) and theta > 0.0
    orders = np.arange(1, HARMONIC_MULTIPLES * n + 1)
    zero_stroke = theta == 0.0
    if zero_stroke:  # constant signals: no ripple, no harmonic (module notes)
        ex = GasExtrema(mean_moment, 0.0, mean_moment, 0.0, 0.0, 0.0, 0.0, 0.0)
        moment_harmonics = torque_harmonics = tuple(Harmonic(int(k), 0.0, 0.0) for k in orders)
    else:
        ex = extrema(theta, g, pc)
        h = gr.harmonics(theta, g, pc, orders[orders % n == 0])  # the others are exactly 0: Σ_i e^{−ikα_i} = 0
        moments = {int(k): Harmonic(int(k), _float(a), _float(p)) for k, a, p in zip(h.orders, h.moment_amplitude, h.moment_phase)}
        torques = {int(k): Harmonic(int(k), _float(a), _float(p)) for k, a, p in zip(h.orders, h.torque_amplitude, h.torque_phase)}
        moment_harmonics = tuple(moments.get(int(k), Harmonic(int(k), 0.0, 0.0)) for k in orders)
        torque_harmonics = tuple(torques.get(int(k), Harmonic(int(k), 0.0, 0.0)) for k in orders)
    count = sample_count(n, samples)
    phi = np.linspace(0.0, 2.0 * math.pi, count + 1)
    load = gr.instantaneous(phi, theta, g, pc)

    def event(psi) -> float | None:
        return _float(np.mod(psi, 2.0 * math.pi)) if flows else None

    return CycleResult(
        design=d,
        theta=theta,
        crankcase=pc,
        crankcase_source=crankcase_source,
        omega=float(omega),
        omega_source=omega_source,
        balance_pressure=p_star,
        mean_moment=mean_moment,
        moment_per_crankcase=_float(gm.crankcase_slope(theta, g)[0]),
        mean_torque=_float(gm.mean_torque(theta, g)),
        indicated_power=_float(gm.indicated_power(theta, g, omega)),
        volumetric_efficiency=_float(gm.volumetric_efficiency(theta, g)),
        displacement=_float(gm.displacement(theta, g)),
        flows=flows,
        no_flow_angle=_float(gm.no_flow_angle(g)),
        suction_opens=event(ev.psi_suction),
        discharge_opens=event(ev.psi_discharge),
        volume_bdc=_float(ev.V1),
        moment_min=_float(ex.moment_min),
        moment_max=_float(ex.moment_max),
        moment_min_phi=_float(ex.moment_min_phi),
        moment_max_phi=_float(ex.moment_max_phi),
        torque_min=_float(ex.torque_min),
        torque_max=_float(ex.torque_max),
        torque_min_phi=_float(ex.torque_min_phi),
        torque_max_phi=_float(ex.torque_max_phi),
        moment_harmonics=moment_harmonics,
        torque_harmonics=torque_harmonics,
        phi=phi,
        pressure=gm.cylinder_pressure(phi, theta, g),
        volume=gm.cylinder_volume(phi, theta, g),
        moment=np.asarray(load.moment, dtype=float) + 0.0,
        torque=np.asarray(load.torque, dtype=float) + 0.0,
        source=source or Source(),
    )
