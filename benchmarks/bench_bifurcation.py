"""The ω-diagrams of the paper's Figs. 6 and 7: continuation against a brute-force sweep.

Both find every fold of θ over -180..180 deg, ω from 0 to 1,500 rpm, to 1e-12 relative.
The brute force is written as a user would: a 1-rpm grid of ω, all roots in θ at each
point (a scan and brentq), and each fold located by bisection in ω on the sign of the
extremum of f(θ) where two roots merge.

Goals: ratio >= 10x; continuation in about 0.12 s in-process for both diagrams; and
`swash bifurcate` on a bundled config well under a second beyond start-up.
Run: python benchmarks/bench_bifurcation.py
"""

from __future__ import annotations

import math
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np
from scipy.optimize import brentq, minimize_scalar

from swash.api import bifurcate
from swash.model import static_moment
from swash.io.spec_files import load_spec

ROOT = Path(__file__).resolve().parents[1]
FIGS = [ROOT / "configs" / "paper" / f"fig{n}.toml" for n in (6, 7)]
RPM = math.pi / 30.0
W_MAX = 1500 * RPM
REL = 1e-12


def all_roots(d, w: float, grid: np.ndarray) -> list[float]:
    v = static_moment(grid, w, d)
    idx = np.flatnonzero(np.sign(v[1:]) != np.sign(v[:-1]))
    return [brentq(lambda t: static_moment(t, w, d), grid[i], grid[i + 1], xtol=1e-14) for i in idx]


def fold_by_bisection(d, w_two: float, w_none: float, t_lo: float, t_hi: float) -> tuple[float, float]:
    """Bisection in ω between a speed with two roots in [t_lo, t_hi] and one with none, on the
    sign of the extremum of f between them (the roots merge where it touches zero)."""
    inside = 1.0 if static_moment(0.5 * (t_lo + t_hi), w_two, d) > 0 else -1.0

    def extremum(w: float) -> tuple[float, float]:
        res = minimize_scalar(lambda t: -inside * static_moment(t, w, d), bounds=(t_lo, t_hi), method="bounded",
                              options={"xatol": 1e-12})
        return float(res.x), float(static_moment(res.x, w, d))

    while abs(w_two - w_none) > REL * max(w_two, w_none):
        mid = 0.5 * (w_two + w_none)
        if inside * extremum(mid)[1] > 0:
            w_two = mid
        else:
            w_none = mid
    w = 0.5 * (w_two + w_none)
    return w, extremum(w)[0]


def brute_force(d) -> list[tuple[float, float]]:
    ws = np.linspace(0.0, W_MAX, 1501)
    grid = np.linspace(-math.pi, math.pi, 3601)
    roots = [all_roots(d, w, grid) for w in ws]
    folds = []
    for i in range(len(ws) - 1):
        a, b = roots[i], roots[i + 1]
        if len(a) == len(b):
            continue
        (few, many), (w_none, w_two) = ((a, b), (ws[i], ws[i + 1])) if len(a) < len(b) else ((b, a), (ws[i + 1], ws[i]))
        # the new pair: the two roots of `many` with no partner in `few`
        fresh = sorted(many, key=lambda t: min((abs(t - u) for u in few), default=math.inf))[-2:]
        lo, hi = min(fresh), max(fresh)
        folds.append(fold_by_bisection(d, w_two, w_none, lo, hi))
    return sorted(folds)


def continuation(d) -> list[tuple[float, float]]:
    diagram = bifurcate(d, "omega", (0.0, W_MAX))
    return sorted((s.param, float(s.y[0])) for s in diagram.special_points if s.type == "fold")


def best_of(fn, repeats: int) -> float:
    times = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t0)
    return min(times)


def cli_seconds(args: list[str]) -> float:
    exe = shutil.which("swash") or str(Path(sys.executable).with_name("swash"))
    times = []
    for _ in range(5):
        t0 = time.perf_counter()
        subprocess.run([exe, *args], check=True, stdout=subprocess.DEVNULL)
        times.append(time.perf_counter() - t0)
    return statistics.median(times)


def main() -> None:
    designs = [load_spec(p).to_design() for p in FIGS]
    ours = [continuation(d) for d in designs]
    t_cont = best_of(lambda: [continuation(d) for d in designs], 10)
    t0 = time.perf_counter()
    theirs = [brute_force(d) for d in designs]
    t_brute = time.perf_counter() - t0
    worst = 0.0
    for a, b in zip(ours, theirs):
        assert len(a) == len(b), (a, b)
        worst = max([worst] + [abs(x[0] - y[0]) / y[0] for x, y in zip(a, b)])
    n = sum(map(len, ours))
    print(f"folds found: {n} (continuation) = {sum(map(len, theirs))} (brute force); "
          f"largest relative difference in ω: {worst:.1e}")
    print(f"continuation, Figs. 6 and 7: {t_cont * 1e3:.1f} ms in-process (aim 120 ms)")
    print(f"brute force, Figs. 6 and 7: {t_brute:.2f} s")
    print(f"speedup: {t_brute / t_cont:.0f}x (goal >= 10x)")
    with tempfile.TemporaryDirectory() as tmp:
        start = cli_seconds(["dal", str(FIGS[1])])
        whole = cli_seconds(["bifurcate", str(FIGS[1]), "--out", tmp])
    print(f"swash bifurcate {FIGS[1].relative_to(ROOT)} (CSV + PNG): {whole:.2f} s wall, "
          f"{whole - start:.2f} s beyond the start-up of `swash dal` (goal: well under 1 s)")


if __name__ == "__main__":
    main()
