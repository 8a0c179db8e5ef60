"""`swash periodic` in-process: one periodic orbit with its multipliers, and a 200-point sweep.

Goals: one orbit of the bundled compressor under the cycle forcing, shot to 1e-12 with its
Floquet multipliers, in under 50 ms (the bare shooting, and the whole analysis with its
figures: extremes on the dense output, torque mean and harmonics by Gauss-Legendre, the
averaged equilibrium); a `--sweep omega:600rpm:6000rpm` of at least 200 orbits with every
figure in under 3 s. Each figure is the median of several runs; the ratio is goal / time.
The batch simulator's lead over a solve_ivp loop with the cycle forcing on is measured by
benchmarks/bench_cycle_forcing.py.
Run: python benchmarks/bench_periodic.py
"""

from __future__ import annotations

import math
import statistics
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
SPEC = ROOT / "configs" / "compressor.toml"
ORBIT_GOAL = 0.050
SWEEP_GOAL = 3.0
RPM = math.pi / 30.0
SPEEDS_RPM = (600.0, 3000.0, 6000.0)


def median_time(fn, repeats: int) -> float:
    times = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t0)
    return statistics.median(times)


def main() -> None:
    from swash.analyses.periodic import Plate, periodic_at, periodic_sweep
    from swash.io.spec_files import load_spec
    from swash.numerics.periodic import periodic_orbit

    d = load_spec(SPEC).to_design()
    plate = Plate.of(d)
    print(f"{SPEC.name}: n = {d.n}, Pc = {d.crankcase / 1e5:.4g} bar")
    for rpm in SPEEDS_RPM:
        w = rpm * RPM
        result = periodic_at(d, w, d.crankcase)
        start = result.orbit.averaged_equilibrium
        problem = plate.problem(w, d.crankcase)
        orbit = periodic_orbit(problem, (start, 0.0))
        bare = median_time(lambda: periodic_orbit(plate.problem(w, d.crankcase), (start, 0.0)), 15)
        whole = median_time(lambda: periodic_at(d, w, d.crankcase), 15)
        print(f"  {rpm:6.0f} rpm: {orbit.iterations} Newton iterations, {orbit.nfev} evaluations, "
              f"|mu| = {max(abs(orbit.multipliers)):.4f}, ripple {math.degrees(result.orbit.ripple):.4g} deg")
        print(f"    shooting with multipliers {bare * 1e3:7.1f} ms   goal {ORBIT_GOAL * 1e3:.0f} ms   "
              f"ratio {ORBIT_GOAL / bare:5.2f}")
        print(f"    the whole analysis        {whole * 1e3:7.1f} ms   goal {ORBIT_GOAL * 1e3:.0f} ms   "
              f"ratio {ORBIT_GOAL / whole:5.2f}")
    span = (600.0 * RPM, 6000.0 * RPM)
    sweeps = []

    def sweep():
        sweeps.append(periodic_sweep(d, "omega", span, span[0], d.crankcase))

    t = median_time(sweep, 3)
    r = sweeps[-1]
    print(f"  sweep 600-6000 rpm: {len(r.sweep.points)} orbits, {len(r.sweep.special_points)} special points, "
          f"{'complete' if r.sweep.complete else 'stopped'}")
    print(f"    {t:.2f} s   goal {SWEEP_GOAL:.0f} s   ratio {SWEEP_GOAL / t:5.2f}   "
          f"({t / len(r.sweep.points) * 1e3:.1f} ms per orbit)")


if __name__ == "__main__":
    main()
