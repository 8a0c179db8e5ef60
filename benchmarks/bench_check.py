"""`swash check` over 10,000 designs: one vectorised call against a Python loop of single checks.

Designs: the paper's Table 1 compressor with λ, δ and k spread (about half of them fail).
Goals: the vectorised check under 0.7 s, at least 50x faster than the loop, with identical verdicts.
Run: python benchmarks/bench_check.py
"""

from __future__ import annotations

import math
import time
from pathlib import Path

import numpy as np

from swash.analyses.check import check
from swash.api import envelope as resolve_envelope
from swash.io.spec_files import load_spec

ROOT = Path(__file__).resolve().parents[1]
N = 10_000
GOAL = 50.0
GOAL_S = 0.7  # seconds for the vectorised check of the N designs


def main() -> None:
    spec = load_spec(ROOT / "configs" / "table1_delta0.toml")
    base = spec.to_design()
    env = resolve_envelope(spec, None, (0.0, math.radians(60)))
    rng = np.random.default_rng(2026)
    designs = [
        base.with_values(**{"lambda": lam}, delta=int(dl), k=k)
        for lam, dl, k in zip(rng.uniform(0.8, 1.3, N), rng.integers(0, 2, N), rng.uniform(0.5, 4.0, N))
    ]
    check(designs[:100], env)  # warm up

    t_vec = float("inf")
    for _ in range(3):  # best of three
        t0 = time.perf_counter()
        together = check(designs, env)
        t_vec = min(t_vec, time.perf_counter() - t0)

    t0 = time.perf_counter()
    alone = [check([d], env)[0] for d in designs]
    t_loop = time.perf_counter() - t0

    same = together == alone
    print(f"{N} designs, envelope 0-1500 rpm, 0-60 deg: {sum(r.passed for r in together)} pass")
    print(f"vectorised check: {t_vec:.2f} s ({t_vec / N * 1e6:.0f} us per design; goal < {GOAL_S:g} s, "
          f"ratio {t_vec / GOAL_S:.2f})")
    print(f"Python loop of single-design checks: {t_loop:.1f} s")
    print(f"identical results: {same}")
    print(f"speedup: {t_loop / t_vec:.0f}x (goal >= {GOAL:g}x)")
    if not same:
        raise SystemExit(1)


if __name__ == "__main__":
    main()
