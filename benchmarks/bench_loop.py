"""The crankcase loop (`swash loop`): a steady state, a characteristic, and a stiff step, against their goals.

Goals (the loop's analysis, docs/model.md#the-crankcase-loop):
- a steady state with its eigenvalues (the scan over the whole stroke, refinement, Newton, the modes) of
  configs/compressor_loop.toml at 3,000 rpm in under 5 ms in-process;
- a characteristic of 200 commands (the continuation's longest step is the range over 199) at five speeds
  (1,200 to 6,000 rpm) in under 1 s;
- a 60 s step of configs/compressor_loop_orifice.toml (crankcase time constant ~2.6 s, plate poles
  ~−96 ± 397i 1/s: a stiff pair) in under 0.5 s by RODAS, with at least 5x fewer steps than DOP853 at the
  same tolerance on the same run (DOP853's steps are bound to ~8 ms by the plate's poles).
Each figure is the best of a few runs; the machine's load is printed beside them.
Run: python benchmarks/bench_loop.py
"""

from __future__ import annotations

import math
import os
import time
from pathlib import Path

import numpy as np

from swash.analyses.loop.steady import choose, steady_states
from swash.analyses.loop.step import RTOL, ATOL_SCALE, step_response
from swash.analyses.loop.sweep import characteristic
from swash.io.spec_files import load_spec
from swash.model.loop import LoopSystem
from swash.numerics.integrate import integrate_batch

ROOT = Path(__file__).resolve().parents[1]
RPM = math.pi / 30.0
WINDOW = (math.radians(3.0), math.radians(26.5))


CPU = []
"""The process time of the last :func:`best` (on a loaded machine the wall time counts the waits for a core)."""


def best(fn, repeat: int = 3):
    times, cpu, out = [], [], None
    for _ in range(repeat):
        t0, c0 = time.perf_counter(), time.process_time()
        out = fn()
        times.append(time.perf_counter() - t0)
        cpu.append(time.process_time() - c0)
    CPU[:] = [min(cpu)]
    return min(times), out


def line(what: str, figure: float, goal: float, unit: str = "s") -> None:
    scale = 1e3 if unit == "ms" else 1.0
    verdict = "meets" if figure <= goal else "MISSES"
    print(f"{what}: {figure * scale:.4g} {unit} wall, {CPU[0] * scale:.4g} {unit} of processor time (goal "
          f"{goal * scale:.4g} {unit}, {goal / figure:.2f}x on the wall clock: {verdict})")


def steady() -> None:
    d = load_spec(ROOT / "configs" / "compressor_loop.toml").to_design()
    system = LoopSystem(d, 3000 * RPM)
    steady_states(system, WINDOW)  # warm the caches of the cycle's rule
    t, (states, _) = best(lambda: steady_states(system, WINDOW), 7)
    s = choose(states)
    print(f"steady state at 3000 rpm, 0.8 A: θ = {math.degrees(s.theta):.6g}°, Pc = {s.crankcase / 1e5:.6g} bar, "
          f"eigenvalues {', '.join(f'{v:.4g}' for v in s.eigenvalues)}")
    line("a steady state with eigenvalues", t, 5e-3, "ms")


def sweep() -> None:
    d = load_spec(ROOT / "configs" / "compressor_loop.toml").to_design()
    speeds = [w * RPM for w in (1200, 2400, 3600, 4800, 6000)]
    system = LoopSystem(d, speeds[0])
    t, got = best(lambda: characteristic(system, "current", (0.0, 1.2), speeds, WINDOW), 2)
    points = sum(len(b.param) for sp in got.speeds for b in sp.branches)
    print(f"characteristic 0 A to 1.2 A at {len(speeds)} speeds: {points} points, {len(got.folds)} folds, "
          f"{len(got.hopf)} Hopf points")
    line("a characteristic of 200 commands at five speeds", t, 1.0)


def step() -> None:
    d = load_spec(ROOT / "configs" / "compressor_loop_orifice.toml").to_design()
    system = LoopSystem(d, 3000 * RPM)
    t, got = best(lambda: step_response(system, "area", 0.2e-6, 0.3e-6, WINDOW, t_end=60.0), 2)
    s = got.initial
    taus = ", ".join(f"{m.eigenvalue:.4g}" for m in s.modes)
    print(f"60 s step of the orifice 0.2 → 0.3 mm² (eigenvalues at the start {taus}): rise {got.rise_time:.4g} s, "
          f"settling {got.settling_time:.4g} s, {got.steps} RODAS steps")
    line("a 60 s stiff step", t, 0.5)
    scale = np.array([1.0, max(abs(m.eigenvalue) for m in s.modes), d.discharge])
    after = system.with_inputs(area=0.3e-6)
    t0 = time.perf_counter()
    explicit = integrate_batch(after, (0.0, 60.0), s.y[None, :], np.array([0.0, 60.0]), rtol=RTOL,
                               atol=RTOL * ATOL_SCALE * scale)
    t_explicit = time.perf_counter() - t0
    ratio = int(explicit.nsteps[0]) / got.steps
    print(f"DOP853 at the same tolerance: {int(explicit.nsteps[0])} steps in {t_explicit:.3g} s; RODAS {got.steps}: "
          f"{ratio:.1f}x fewer (goal 5x: {'meets' if ratio >= 5 else 'MISSES'}); final θ differ by "
          f"{math.degrees(abs(explicit.y_final[0, 0] - got.final[0])):.2g}°")


def main() -> None:
    print(f"load average {os.getloadavg()[0]:.2f} on {os.cpu_count()} cores")
    steady()
    sweep()
    step()


if __name__ == "__main__":
    main()
