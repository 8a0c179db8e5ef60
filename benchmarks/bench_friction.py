"""Dry friction in a `swash simulate` batch: what the stick-slip events cost.

1,000 runs of 1 s of the paper's Table 1 design (δ = 0, λ = 1) on a speed ramp from 0 to 3000 rpm,
initial angles from -10 to 40 degrees, rtol 1e-8, 2,001 samples: once without friction and once with
`[friction] static = 0.05 N*m, kinetic = 0.03 N*m`, where the ramp keeps moving the equilibrium, so
every run sticks and slips again; and at a constant 3000 rpm with M_s = 0.002 N*m, where every run
slides, reverses on its way and comes to rest in the band. Goal: the time with friction at most 2x the time without.
Run: python benchmarks/bench_friction.py
"""

from __future__ import annotations

import math
import time
from pathlib import Path

import numpy as np

from swash.analyses.simulation import simulate
from swash.analyses.speed_profile import SpeedProfile
from swash.io.spec_files import load_spec

ROOT = Path(__file__).resolve().parents[1]
N, T_END, SAMPLES = 1000, 1.0, 2001
OMEGA = 3000 * math.pi / 30
GOAL = 2.0


def best_of(fn, repeats: int = 3) -> tuple[float, object]:
    best, out = math.inf, None
    for _ in range(repeats):
        t0 = time.perf_counter()
        out = fn()
        best = min(best, time.perf_counter() - t0)
    return best, out


SCENARIOS = (
    ("a ramp from 0 to 3000 rpm (stick and slip)", lambda: SpeedProfile.ramp(0.0, OMEGA, T_END), 0.05, 0.03),
    ("3000 rpm (slide, reverse, rest)", lambda: SpeedProfile.constant(OMEGA), 0.002, 0.0012),
)


def main() -> None:
    plain = load_spec(ROOT / "configs" / "table1_delta0.toml").to_design()
    theta0 = list(np.radians(np.linspace(-10.0, 40.0, N)))
    worst = 0.0
    for label, profile, static, kinetic in SCENARIOS:
        def run(d, profile=profile):
            return lambda: simulate([d], profile(), theta0=theta0, t_end=T_END, samples=SAMPLES)

        t_plain, _ = best_of(run(plain))
        t_friction, runs = best_of(run(plain.with_values(friction_static=static, friction_kinetic=kinetic)))
        holds = sum(len(r.holds) for r in runs)
        reversals = sum(len(r.reversals) for r in runs)
        stuck = np.mean([r.stuck_time for r in runs])
        ratio = t_friction / t_plain
        worst = max(worst, ratio)
        print(f"{N} runs of {T_END:g} s, {label}, M_s = {static:g} N*m: {t_plain:.3f} s without friction, "
              f"{t_friction:.3f} s with it ({holds} holds, {reversals} reversals, stuck {stuck:.3f} s on average): "
              f"{ratio:.2f}x")
    print(f"friction adds at most {worst:.2f}x   goal <= {GOAL:g}x   ratio to goal {GOAL / worst:.2f}")


if __name__ == "__main__":
    main()
