"""Stiff designs: heavy damping finishes in about the time light damping takes.

Table 1 (δ = 0, λ = 1, k = 2) at a constant 1,000 rpm from θ(0) = 0.1 rad to the default
end (five 2 % settling times of the slow mode), as `swash simulate` runs it. With c = 20
N·m·s/rad the fast mode decays at about c/A = 26,000 1/s while the run lasts two minutes:
an explicit method would take millions of stability-limited steps (timed here over a
slice of the run and scaled up). The goal (issue: hardening) is c = 20 in about the time
of c = 0.2. Also: a batch of 1,000 stiff runs against a loop of scipy Radau.
Run: python benchmarks/bench_stiff.py
"""

from __future__ import annotations

import math
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests"))

from support import table1  # noqa: E402

from swash.analyses.simulation import simulate  # noqa: E402
from swash.model.plate import PlateSystem  # noqa: E402
from swash.analyses.speed_profile import SpeedProfile  # noqa: E402
from swash.numerics.integrate import integrate_batch  # noqa: E402

RPM = math.pi / 30.0
OMEGA = 1000 * RPM
SLICE = 0.5
"""Seconds of the stiff run that the explicit method is timed over (then scaled to the run)."""


def run(c: float):
    d = table1(1.0, 0, c=c)
    t0 = time.perf_counter()
    (r,) = simulate([d], SpeedProfile.constant(OMEGA), theta0=[0.1])
    return time.perf_counter() - t0, r


def explicit_estimate(c: float, t_end: float) -> float:
    """DOP853 on the same run, timed over SLICE seconds and scaled to t_end."""
    d = table1(1.0, 0, c=c)
    batch = PlateSystem([d], np.array([0]), SpeedProfile.constant(OMEGA))
    t0 = time.perf_counter()
    integrate_batch(batch, (0.0, SLICE), np.array([[0.1, 0.0]]), np.array([0.0, SLICE]), rtol=1e-8, atol=1e-10)
    return (time.perf_counter() - t0) * t_end / SLICE


def batch_against_radau(n: int = 1000) -> None:
    from scipy.integrate import solve_ivp

    cs = np.geomspace(2.0, 200.0, n)
    designs = [table1(1.0, 0, c=float(c)) for c in cs]
    t0 = time.perf_counter()
    runs = simulate(designs, SpeedProfile.constant(OMEGA), theta0=[0.1], t_end=20.0, samples=201)
    t_batch = time.perf_counter() - t0
    assert all(r.integrator == "rodas" for r in runs)
    sample = designs[:: n // 50]
    t0 = time.perf_counter()
    for d in sample:
        b = PlateSystem([d], np.array([0]), SpeedProfile.constant(OMEGA))
        zero = np.zeros(1, dtype=int)
        solve_ivp(lambda t, y: b.rhs(np.array([t]), y[None], zero)[0], (0.0, 20.0), [0.1, 0.0], method="Radau",
                  rtol=1e-8, atol=1e-10, jac=lambda t, y: b.jac(np.array([t]), y[None], zero)[0],
                  t_eval=np.linspace(0.0, 20.0, 201))
    t_loop = (time.perf_counter() - t0) * n / len(sample)
    print(f"{n} stiff runs (c = 2..200) in one batch: {t_batch:.2f} s; a loop of scipy Radau: {t_loop:.1f} s "
          f"(timed on {len(sample)}, scaled): {t_loop / t_batch:.0f}x")


def main() -> None:
    light_time, light = run(0.2)
    print(f"c = 0.2: {light_time:.3f} s ({light.integrator}, t_end = {light.run.t_end:.3g} s, "
          f"settled at {math.degrees(light.summary.final_theta):.6g} deg)")
    for c in (2.0, 5.0, 20.0):
        t, r = run(c)
        print(f"c = {c:g}: {t:.3f} s ({r.integrator}, t_end = {r.run.t_end:.3g} s, settled at "
              f"{math.degrees(r.summary.final_theta):.6g} deg): {t / light_time:.2f} x the time of c = 0.2")
    heavy_time, heavy = run(20.0)
    estimate = explicit_estimate(20.0, heavy.run.t_end)
    print(f"c = 20 with the explicit DOP853 throughout (estimated): {estimate:.0f} s, {estimate / heavy_time:.0f}x slower")
    print(f"goal: c = 20 in about the time of c = 0.2: ratio {heavy_time / light_time:.2f}")
    batch_against_radau()


if __name__ == "__main__":
    main()
