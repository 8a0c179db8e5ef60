"""`swash simulate --forcing cycle` batches against sequential solve_ivp calls on the same equation.

200 runs of the bundled compressor (configs/compressor.toml) at 3000 rpm for 0.05 s (about
17 pulses of the 7 cylinders), initial angles from 10 to 20 degrees, rtol 1e-8, atol 1e-10:
once through `swash.analyses.simulation.simulate` (all runs in one vectorised batch, each
step ending on the next kink of the forcing) and once as 200 scipy `solve_ivp(method="DOP853")`
calls with the same forcing Fθ(ω t, θ) of `swash.model.gas_ripple.instantaneous` (its
scalar path). Goal: at least 20x faster, with the same answers to 1e-5 rad (solve_ivp steps
across the valve kinks; both are compared with a tight reference on the first run). Also
prints the time of one run alone, per pulse.
Run: python benchmarks/bench_cycle_forcing.py
"""

from __future__ import annotations

import math
import time
from pathlib import Path

import numpy as np
from scipy.integrate import solve_ivp

from swash.analyses.simulation import simulate
from swash.analyses.speed_profile import SpeedProfile
from swash.io.spec_files import load_spec
from swash.model import acceleration_terms, inertia_terms
from swash.model.gas_load import cycle_of
from swash.model.gas_ripple import instantaneous

ROOT = Path(__file__).resolve().parents[1]
N, T_END, SAMPLES = 200, 0.05, 501
RTOL, ATOL = 1e-8, 1e-10
OMEGA = 3000 * math.pi / 30
GOAL, AGREE = 20.0, 1e-5


def main() -> None:
    d = load_spec(ROOT / "configs" / "compressor.toml").to_design()
    theta0 = list(np.radians(np.linspace(10.0, 20.0, N)))
    profile = SpeedProfile.constant(OMEGA)
    A, Bd, P0 = inertia_terms(d.mG, d.rho, d.r, d.l, d.delta, d.n, d.mP)
    gas = cycle_of(d)

    def rhs(t, y):
        moment = instantaneous(OMEGA * t, y[0], gas, d.crankcase).moment
        return [y[1], acceleration_terms(y[0], y[1], OMEGA, A, Bd, P0, d.c, d.k, d.theta_bar, d.moment + moment)]

    def batch():
        return simulate([d], profile, theta0=theta0, t_end=T_END, rtol=RTOL, atol=ATOL, samples=SAMPLES,
                        forcing="cycle")

    batch()  # warm up
    t0 = time.perf_counter()
    runs = batch()
    t_batch = time.perf_counter() - t0

    t0 = time.perf_counter()
    alone = simulate([d], profile, theta0=theta0[:1], t_end=T_END, rtol=RTOL, atol=ATOL, samples=SAMPLES,
                     forcing="cycle")
    t_one = time.perf_counter() - t0

    t_eval = runs[0].t
    t0 = time.perf_counter()
    reference = [solve_ivp(rhs, (0.0, T_END), [th, 0.0], method="DOP853", t_eval=t_eval, rtol=RTOL, atol=ATOL).y[0]
                 for th in theta0]
    t_seq = time.perf_counter() - t0

    worst = max(float(np.max(np.abs(r.theta - ref))) for r, ref in zip(runs, reference))
    y = [theta0[0], 0.0]  # a tight reference for the first run, split at every dead centre
    cuts = np.r_[np.arange(0.0, T_END, math.pi / OMEGA / d.n), T_END]
    for a, b in zip(cuts[:-1], cuts[1:]):
        y = solve_ivp(rhs, (a, b), y, method="DOP853", rtol=1e-12, atol=1e-14).y[:, -1]
    print(f"first run against a tight reference: swash {abs(runs[0].theta[-1] - y[0]):.1e} rad, "
          f"solve_ivp {abs(reference[0][-1] - y[0]):.1e} rad")
    pulses = T_END * OMEGA * d.n / (2 * math.pi)
    print(f"{N} runs of {T_END:g} s ({pulses:.1f} pulses) at 3000 rpm under the cycle forcing, rtol {RTOL:g}")
    print(f"swash simulate (one vectorised batch): {t_batch:.2f} s")
    print(f"one run alone: {t_one:.2f} s ({t_one / pulses * 1e3:.1f} ms per pulse); averaged agreement "
          f"{abs(alone[0].theta[-1] - runs[0].theta[-1]):.1e} rad")
    print(f"{N} sequential solve_ivp(DOP853) calls with the same forcing: {t_seq:.2f} s")
    print(f"largest difference in theta: {worst:.1e} rad (must be below {AGREE:g})")
    print(f"speedup: {t_seq / t_batch:.1f}x (goal >= {GOAL:g}x)")
    if worst >= AGREE:
        raise SystemExit(1)


if __name__ == "__main__":
    main()
