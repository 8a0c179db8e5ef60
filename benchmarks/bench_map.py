"""`swash map`: the verdict grid, the fold curves and the whole command, and how each scales.

Two maps of the paper's Table 1 design: λ-ω (δ = 1, 0.5..1.5 × 0..1500 rpm; an ω axis, so
only the designs along λ are checked) and λ-ρ (δ = 0 at 1500 rpm; every grid point is a
design of its own). For each: the time of the 200 x 200 verdict grid, of the fold curves
(continuation), and of the whole command (in-process, CSV and PNG written). Then the grid
goes from 100 x 100 to 400 x 400: the grid's cost grows with the points, the fold curves'
must not (they are traced by continuation, not contoured from the grid), and the curves
must come out the same.

Goals: the whole 200 x 200 command in a few seconds; fold-curve time flat (within noise)
from 100 to 400. Run: python benchmarks/bench_map.py
"""

from __future__ import annotations

import math
import tempfile
import time
from functools import partial
from pathlib import Path

import numpy as np
import typer
from typer.testing import CliRunner

from swash.api import envelope as resolve_envelope
from swash.cli.map import command as map_command
from swash.io.spec_files import load_spec
from swash.analyses.stability_map import Axis, fold_curves, stability_map, verdict_grid

ROOT = Path(__file__).resolve().parents[1]
RPM = math.pi / 30.0
MAPS = [
    ("lambda-omega", ROOT / "configs" / "table1_delta1.yaml", Axis("lambda", 0.5, 1.5), Axis("omega", 0.0, 1500 * RPM),
     None, ["--x", "lambda:0.5:1.5", "--y", "omega:0rpm:1500rpm"]),
    ("lambda-rho", ROOT / "configs" / "table1_delta0.toml", Axis("lambda", 0.3, 1.5), Axis("rho", 0.0, 3e-4),
     1500 * RPM, ["--x", "lambda:0.3:1.5", "--y", "rho:0:3e-4", "--fold-speed", "1500rpm"]),
]
REPEAT = 3


def best(fn, repeat: int = REPEAT) -> tuple[float, object]:
    times, result = [], None
    for _ in range(repeat):
        t = time.perf_counter()
        result = fn()
        times.append(time.perf_counter() - t)
    return min(times), result


def app() -> typer.Typer:
    a = typer.Typer(add_completion=False, pretty_exceptions_enable=False)
    a.command("map")(map_command)
    a.command("noop")(lambda: None)
    return a


def run_command(cli: typer.Typer, args: list[str]) -> None:
    res = CliRunner().invoke(cli, ["map", *args])
    assert res.exit_code == 0, res.output


def main() -> None:
    cli = app()
    for name, path, x, y, omega, args in MAPS:
        spec = load_spec(path)
        d, env = spec.to_design(), resolve_envelope(spec)
        t_grid, grid = best(partial(verdict_grid, d, x, y, env, 200))
        t_fold, folds = best(partial(fold_curves, d, x, y, omega))
        points = sum(len(c.x) for c in folds.curves)
        with tempfile.TemporaryDirectory() as tmp:
            t_cmd, _ = best(partial(run_command, cli, [str(path), *args, "--out", tmp]), 2)
        print(f"{name}: 200 x 200 grid {t_grid:.3f} s ({100 * grid.passed_fraction:.1f} % pass), "
              f"fold curves {t_fold:.3f} s ({len(folds.curves)} curves, {points} points, {len(folds.cusps)} cusps), "
              f"whole command {t_cmd:.2f} s")

        rows = []
        for n in (100, 200, 400):
            reps = 1 if n == 400 else REPEAT
            tg, _ = best(partial(verdict_grid, d, x, y, env, n), reps)
            tf, f = best(partial(fold_curves, d, x, y, omega))
            tm, _ = best(partial(stability_map, d, x, y, env, n=n, omega=omega), reps)
            rows.append((n, tg, tf, tm, f))
        for n, tg, tf, tm, _ in rows:
            print(f"    n = {n:3d}: grid {tg:7.3f} s, fold curves {tf:.3f} s, whole map (no files) {tm:7.3f} s")
        first = rows[0][4]
        same = all(
            len(f.curves) == len(first.curves)
            and all(np.array_equal(a.x, b.x) and np.array_equal(a.y, b.y) for a, b in zip(f.curves, first.curves))
            for *_, f in rows
        )
        print(f"    400 / 100: fold curves x{rows[-1][2] / rows[0][2]:.2f}, grid x{rows[-1][1] / rows[0][1]:.1f}; "
              f"fold curves identical at every n: {same}")
        assert same
    print(f"(best of {REPEAT} runs each)")

if __name__ == "__main__":
    main()
