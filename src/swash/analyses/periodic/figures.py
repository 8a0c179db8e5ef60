"""The figures of a converged orbit (:mod:`swash.analyses.periodic`): its mean, extremes and multipliers, and the
shaft torque along it (mean, extremes, harmonics), all from the orbit's dense output; one period sampled for
orbit.csv and the figure."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ...model import gas_ripple as gr
from ...model.gas_load import cycle_of
from ...numerics.periodic import PeriodicOrbit, stability_verdict
from ..records import Harmonic
from .problem import Plate, natural_frequency

HARMONIC_MULTIPLES = 4
"""Harmonics reported: orders n, 2n, …, 4n of the shaft frequency (the orbit has no others)."""
GAUSS_NODES = 16
SUBPIECES = 6
"""Each smooth piece of T(t) between kinks is cut into SUBPIECES parts of GAUSS_NODES nodes."""
REFINE_ROUNDS, REFINE_POINTS = 3, 9
"""The extremes of T: rounds of grids between the neighbours of the best sample (each 4 times finer)."""
CURVE_SAMPLES = 721
"""Samples of one period for orbit.csv and the figure (no reported number comes from them)."""


@dataclass(frozen=True)
class OrbitPoint:
    """One periodic orbit at (ω, Pc), SI: angles in rad, times in s, torques in N·m."""

    omega: float
    crankcase: float
    period: float
    iterations: int
    theta0: float
    theta_dot0: float
    theta_mean: float
    theta_min: float
    theta_max: float
    theta_min_phi: float
    theta_max_phi: float
    multipliers: np.ndarray
    trace_integral: float
    averaged_equilibrium: float | None
    natural_frequency: float | None
    mean_torque: float
    torque_min: float
    torque_max: float
    torque_harmonics: tuple[Harmonic, ...]
    theta_harmonics: tuple[Harmonic, ...]
    multiplier_accuracy: float = 0.0
    """How far a multiplier may lie from the computed one (:func:`swash.numerics.periodic.multiplier_accuracy`)."""

    @property
    def ripple(self) -> float:
        return self.theta_max - self.theta_min

    @property
    def torque_peak_to_peak(self) -> float:
        return self.torque_max - self.torque_min

    @property
    def max_abs_multiplier(self) -> float:
        return float(np.max(np.abs(self.multipliers)))

    @property
    def verdict(self) -> str:
        """stable (every |μ| inside the unit circle by more than the accuracy), unstable (one outside by
        more), or neutral (the multipliers cannot tell: an undamped plate, det M = 1)."""
        return stability_verdict(self.multipliers, self.multiplier_accuracy)

    @property
    def stable(self) -> bool:
        return self.verdict == "stable"

    @property
    def averaging_error(self) -> float | None:
        """θ_mean − the averaged equilibrium [rad]."""
        return None if self.averaged_equilibrium is None else self.theta_mean - self.averaged_equilibrium

    @property
    def indicated_power(self) -> float:
        return self.mean_torque * self.omega

    def as_dict(self) -> dict:
        return {
            "omega": self.omega, "crankcase": self.crankcase, "period": self.period,
            "theta0": self.theta0, "theta_dot0": self.theta_dot0,
            "theta_mean": self.theta_mean, "theta_min": self.theta_min, "theta_max": self.theta_max,
            "theta_min_phi": self.theta_min_phi, "theta_max_phi": self.theta_max_phi, "ripple": self.ripple,
            "multipliers": [[float(m.real), float(m.imag)] for m in self.multipliers],
            "max_abs_multiplier": self.max_abs_multiplier, "multiplier_accuracy": self.multiplier_accuracy,
            "stable": self.stable,
            "trace_integral": self.trace_integral,
            "averaged_equilibrium": self.averaged_equilibrium, "averaging_error": self.averaging_error,
            "natural_frequency": self.natural_frequency,
            "mean_torque": self.mean_torque, "torque_min": self.torque_min, "torque_max": self.torque_max,
            "torque_peak_to_peak": self.torque_peak_to_peak, "indicated_power": self.indicated_power,
            "torque_harmonics": [h.as_dict() for h in self.torque_harmonics],
            "theta_harmonics": [h.as_dict() for h in self.theta_harmonics],
            "newton_iterations": self.iterations,
        }


@dataclass(frozen=True)
class OrbitCurve:
    """One period of the orbit sampled for orbit.csv and the figure: t, φ = ω t, θ, θ', Fθ, T."""

    t: np.ndarray
    phi: np.ndarray
    theta: np.ndarray
    theta_dot: np.ndarray
    moment: np.ndarray
    torque: np.ndarray


def _gauss_rule(cuts: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Nodes and weights of composite Gauss-Legendre on the pieces between consecutive cuts."""
    x, w = np.polynomial.legendre.leggauss(GAUSS_NODES)
    edges = np.concatenate([np.linspace(a, b, SUBPIECES + 1)[:-1] for a, b in zip(cuts[:-1], cuts[1:])] + [cuts[-1:]])
    lo, hi = edges[:-1, None], edges[1:, None]
    return ((lo + hi) / 2.0 + (hi - lo) / 2.0 * x).ravel(), ((hi - lo) / 2.0 * w).ravel()


def _refine_extremum(fn, grid, values, sign, kinks, rounds=REFINE_ROUNDS) -> float:
    """The largest (sign +1) or least (−1) value of fn over a period from samples on ``grid`` (sorted,
    kinks among them): the best sample, refined on finer grids between its neighbours, a parabola
    at the end; a kink that is the best sample stays (the extreme of a kink is the kink itself)."""
    i = int(np.argmax(sign * values))
    best = float(values[i])
    if float(grid[i]) in kinks:
        return best
    lo, hi = grid[max(i - 1, 0)], grid[min(i + 1, len(grid) - 1)]
    for _ in range(rounds):
        x = np.linspace(lo, hi, REFINE_POINTS)
        v = fn(x)
        j = int(np.argmax(sign * v))
        best = max(best, float(v[j]), key=lambda q: sign * q)
        lo, hi = x[max(j - 1, 0)], x[min(j + 1, len(x) - 1)]
    x = np.array([lo, 0.5 * (lo + hi), hi])
    v = fn(x)
    curvature = v[0] - 2.0 * v[1] + v[2]
    if sign * curvature < 0.0:  # the vertex of the parabola through the three
        vertex = x[1] + 0.5 * (x[2] - x[1]) * (v[0] - v[2]) / curvature
        if lo <= vertex <= hi:
            best = max(best, float(fn(np.array([vertex]))[0]), key=lambda q: sign * q)
    return max(best, *v.tolist(), key=lambda q: sign * q)


def _torque_figures(orbit: PeriodicOrbit, plate: Plate, omega: float, crankcase: float):
    """(mean, min, max, harmonics of T, harmonics of θ) along the orbit (module doc)."""
    d = plate.design
    gas = cycle_of(d)
    T = orbit.period
    # the valve openings are where the integration crossed a switch (module doc)
    kinks = sorted(set(plate.breakpoints(omega)) | {float(v) % T for v in orbit.flow.switch_times})
    cuts = np.array(sorted(set([0.0, *kinks, T])))
    t, w = _gauss_rule(cuts)
    theta = orbit.sol(t)[0]
    torque = np.asarray(gr.instantaneous(omega * t, theta, gas, crankcase).torque, dtype=float)
    mean = float(np.dot(w, torque) / T)
    m = np.arange(1, HARMONIC_MULTIPLES + 1)
    wave = np.exp(-2j * np.pi * m[:, None] * t[None, :] / T) * w[None, :] / T
    harmonics = []
    for values in (torque, theta):
        coeff = wave @ values
        harmonics.append(tuple(Harmonic(int(k * d.n), float(2.0 * abs(ck)), float(np.angle(ck)) if ck != 0 else 0.0)
                               for k, ck in zip(m, coeff)))

    def torque_at(s):
        s = np.asarray(s, dtype=float)
        return np.asarray(gr.instantaneous(omega * s, orbit.sol(s)[0], gas, crankcase).torque, dtype=float)

    # extremes: the best of the kinks and the nodes, refined between its neighbours where it is smooth
    grid = np.concatenate([cuts[:-1], t])
    values = np.concatenate([torque_at(cuts[:-1]), torque])
    order = np.argsort(grid)
    grid, values = grid[order], values[order]
    out = [_refine_extremum(torque_at, grid, values, sign, set(cuts.tolist())) for sign in (-1.0, 1.0)]
    return mean, out[0], out[1], harmonics[0], harmonics[1]


def orbit_point(orbit: PeriodicOrbit, plate: Plate, omega: float, crankcase: float,
                averaged: float | None) -> OrbitPoint:
    """The figures of a converged orbit (module doc)."""
    t_min, th_min, t_max, th_max = orbit.extrema(0)
    mean, tq_min, tq_max, tq_h, th_h = _torque_figures(orbit, plate, omega, crankcase)
    P = 2.0 * math.pi / plate.design.n
    d = plate.design.with_values(crankcase=crankcase)
    wn = None if averaged is None else natural_frequency(d, omega, averaged)
    return OrbitPoint(omega, crankcase, orbit.period, orbit.iterations, float(orbit.y0[0]), float(orbit.y0[1]),
                      float(orbit.mean[0]), th_min, th_max, (omega * t_min) % P, (omega * t_max) % P,
                      np.asarray(orbit.multipliers, dtype=complex), float(orbit.trace_integral), averaged, wn,
                      mean, tq_min, tq_max, tq_h, th_h, float(orbit.accuracy))


def orbit_curve(orbit: PeriodicOrbit, plate: Plate, omega: float, crankcase: float) -> OrbitCurve:
    t = np.linspace(0.0, orbit.period, CURVE_SAMPLES)
    theta, theta_dot = orbit.sol(t)
    load = gr.instantaneous(omega * t, theta, cycle_of(plate.design), crankcase)
    return OrbitCurve(t, omega * t, theta, theta_dot, np.asarray(load.moment, dtype=float),
                      np.asarray(load.torque, dtype=float))
