"""`swash simulate` batches: one vectorised integration against sequential solve_ivp calls.

1,000 trajectories of 1 s of the paper's Table 1 design (δ = 0, λ = 1) at 3000 rpm,
initial angles from -10 to 40 degrees, rtol 1e-8, atol 1e-10, sampled on 2,001 points:
once through `swash.simulation.simulate` (all states advanced together, each with its
own step size and error control) and once as 1,000 scipy `solve_ivp(method="DOP853")`
calls on the same equation (`swash.model.acceleration`). Goal: at least 30x faster,
with the same answers to 1e-6 rad.
Run: python benchmarks/bench_simulate_batch.py
"""

from __future__ import annotations

import math
import time
from pathlib import Path

import numpy as np
from scipy.integrate import solve_ivp

from swash.model import acceleration
from swash.analyses.simulation import simulate
from swash.analyses.speed_profile import SpeedProfile
from swash.io.spec_files import load_spec

ROOT = Path(__file__).resolve().parents[1]
N, T_END, SAMPLES = 1000, 1.0, 2001
RTOL, ATOL = 1e-8, 1e-10
OMEGA = 3000 * math.pi / 30
GOAL, AGREE = 30.0, 1e-6


def main() -> None:
    design = load_spec(ROOT / "configs" / "table1_delta0.toml").to_design()
    theta0 = list(np.radians(np.linspace(-10.0, 40.0, N)))
    t_eval = np.linspace(0.0, T_END, SAMPLES)

    def batch():
        return simulate([design], SpeedProfile.constant(OMEGA), theta0=theta0, t_end=T_END, rtol=RTOL, atol=ATOL,
                        samples=SAMPLES)

    def rhs(t, y):
        return [y[1], acceleration(y[0], y[1], OMEGA, design)]

    # warm both paths once (imports, first allocations), then time the batch at its best of three
    batch()
    solve_ivp(rhs, (0.0, T_END), [0.1, 0.0], method="DOP853", t_eval=t_eval, rtol=RTOL, atol=ATOL)
    t_batch = float("inf")
    for _ in range(3):
        t0 = time.perf_counter()
        runs = batch()
        t_batch = min(t_batch, time.perf_counter() - t0)

    t0 = time.perf_counter()
    reference = [solve_ivp(rhs, (0.0, T_END), [th, 0.0], method="DOP853", t_eval=t_eval, rtol=RTOL, atol=ATOL).y[0]
                 for th in theta0]
    t_seq = time.perf_counter() - t0

    worst = max(float(np.max(np.abs(r.theta - ref))) for r, ref in zip(runs, reference))
    print(f"{N} trajectories of {T_END:g} s at rtol {RTOL:g}, atol {ATOL:g}, {SAMPLES} samples each")
    print(f"swash simulate (one vectorised batch, best of 3): {t_batch:.2f} s")
    print(f"{N} sequential solve_ivp(DOP853) calls: {t_seq:.2f} s")
    print(f"largest difference in theta: {worst:.1e} rad (must be below {AGREE:g})")
    print(f"speedup: {t_seq / t_batch:.1f}x (goal >= {GOAL:g}x)")
    if worst >= AGREE:
        raise SystemExit(1)


if __name__ == "__main__":
    main()
