"""Speed of the gas-force model core (swash.model.gas, swash.model.gas_ripple).

Prints, without asserting:
- balance_pressure with dP*/dθ over 1,000 angles (goal well under 10 ms), and a whole
  control curve Pc(θ), dPc/dθ over 1,000 angles (goal under 20 ms);
- one scalar ``instantaneous`` call, as in an ODE right-hand side (goal a few tens of µs);
- check-style P* of 10^4 designs × 50 angles in one vectorised call, against a Python
  loop of scipy quad over the same designs (timed on a subset and scaled; goal ≥ 20x).
Run: python benchmarks/bench_gas_model.py
"""

from __future__ import annotations

import math
import time

import numpy as np
from scipy import integrate

from swash.model.gas import GasCycle, balance_pressure, no_flow_angle
from swash.model.gas_ripple import instantaneous

GAS = GasCycle(n=7, bore=0.028, r=0.035, clearance=0.5e-6, kappa=1.13, suction=3e5, discharge=15e5)
PLATE = {"mG": 0.5, "rho": 1.5e-4, "l": 0.035, "delta": 0, "k": 2.0, "theta_bar": math.pi / 9, "mP": 0.08, "omega": 157.0}
DESIGNS, ANGLES, QUAD_SUBSET = 10_000, 50, 100


def best_of(fn, repeat: int = 7, number: int = 1) -> float:
    times = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        for _ in range(number):
            fn()
        times.append((time.perf_counter() - t0) / number)
    return min(times)


def control_curve(theta: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Pc(θ) and dPc/dθ of the averaged equilibrium (the model notes, gas section), Table 1 plate."""
    p = PLATE
    A, Bd, J3 = p["rho"] + p["mG"] * p["l"] ** 2, p["mG"] * 0.035 * p["l"], 2 * p["rho"]
    MP0 = 7 * p["mP"] * 0.035**2 / 2
    star = balance_pressure(theta, GAS, 1)
    c, s, t = np.cos(theta), np.sin(theta), np.tan(theta)
    w2, nar = p["omega"] ** 2, 7 * math.pi * 0.028**2 / 4 * 0.035
    f = w2 * ((A * c - Bd - p["delta"] * J3) * s - MP0 * (t + t**3)) + p["k"] * (theta - p["theta_bar"])
    df = w2 * (A * np.cos(2 * theta) - (Bd + p["delta"] * J3) * c - MP0 * (1 + t * t) * (1 + 3 * t * t)) + p["k"]
    pc = star[0] - c * c * f / nar
    return pc, star[1] + (2 * c * s * f - c * c * df) / nar


def quad_balance_pressure(gas: GasCycle, theta: float) -> float:
    """P* of one design by adaptive quad over one cylinder's cycle, valve events as break points."""
    a = math.pi * gas.bore**2 / 4
    S, V0, kap, Ps, Pd = a * gas.r * math.tan(theta), gas.clearance, gas.kappa, gas.suction, gas.discharge
    V1, V4 = V0 + 2 * S, V0 * (Pd / Ps) ** (1 / kap)
    pb = max(Ps, Pd * (V0 / V1) ** kap)

    def p(psi):
        V = V0 + S * (1 + math.sin(psi))
        return max(Ps, Pd * (V0 / V) ** kap) if psi <= math.pi / 2 else min(Pd, pb * (V1 / V) ** kap)

    pts = [math.pi / 2]
    if V4 < V1:
        V2 = V1 * (Ps / Pd) ** (1 / kap)
        pts += [math.asin((V4 - V0) / S - 1), math.pi - math.asin((V2 - V0) / S - 1)]
    f = lambda x: p(x) * (1 + math.sin(x))
    value, _ = integrate.quad(f, -math.pi / 2, 3 * math.pi / 2, points=pts, epsrel=1e-12, limit=200)
    return value / (2 * math.pi)


def main() -> None:
    theta = np.linspace(0.0, math.radians(30), 1000)
    balance_pressure(theta, GAS, 1)
    t_star = best_of(lambda: balance_pressure(theta, GAS, 1), number=5)
    t_curve = best_of(lambda: control_curve(theta), number=5)
    print(f"balance_pressure(order=1), 1,000 angles: {t_star * 1e3:.2f} ms (goal well under 10 ms)")
    print(f"control curve Pc(θ), dPc/dθ, 1,000 angles: {t_curve * 1e3:.2f} ms (goal < 20 ms)")

    t_scalar = best_of(lambda: instantaneous(0.4, 0.3, GAS, 4e5), number=2000)
    t_numpy = best_of(lambda: instantaneous(np.array([0.4]), 0.3, GAS, 4e5), number=500)
    print(f"instantaneous, scalar call: {t_scalar * 1e6:.1f} us (numpy path, 1 point: {t_numpy * 1e6:.0f} us)")

    rng = np.random.default_rng(2026)
    Ps = rng.uniform(2.5e5, 3.5e5, DESIGNS)
    V0 = rng.uniform(0.3e-6, 1.0e-6, DESIGNS)
    kap = rng.uniform(1.0, 1.3, DESIGNS)
    designs = GasCycle(7, 0.028, 0.035, V0[:, None], kap[:, None], Ps[:, None], 15e5)
    angles = np.linspace(0.0, math.radians(30), ANGLES)
    together = balance_pressure(angles, designs, 1)
    t_vec = best_of(lambda: balance_pressure(angles, designs, 1), repeat=3)
    t0 = time.perf_counter()
    worst = 0.0
    for i in range(QUAD_SUBSET):
        one = GasCycle(7, 0.028, 0.035, float(V0[i]), float(kap[i]), float(Ps[i]), 15e5)
        for j, th in enumerate(angles):
            worst = max(worst, abs(quad_balance_pressure(one, float(th)) / together[0, i, j] - 1))
    t_loop = (time.perf_counter() - t0) * DESIGNS / QUAD_SUBSET
    nf = no_flow_angle(designs)
    share = np.mean(angles[None] < nf)
    print(f"{DESIGNS} designs x {ANGLES} angles ({share:.0%} without flow): vectorised P*, dP*/dθ {t_vec:.2f} s")
    print(f"loop of scipy quad (P* only; {QUAD_SUBSET} designs timed, scaled): {t_loop:.0f} s; worst Δ {worst:.1e}")
    print(f"speedup: {t_loop / t_vec:.0f}x (goal >= 20x)")


if __name__ == "__main__":
    main()
