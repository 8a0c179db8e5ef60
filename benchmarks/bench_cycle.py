"""Speed of `swash cycle` on the bundled compressor (configs/compressor.toml, θ = 20°).

Prints, without asserting (no goals are set for cycle):
- ``api.cycle`` in-process (extrema, harmonics to 4n, the sampled curves), best of several runs;
- the figure drawn and both files written, in-process;
- whole command-line runs (a fresh interpreter each), with --json only and with --out (CSV and PNG),
  median of several.
Run: python benchmarks/bench_cycle.py
"""

from __future__ import annotations

import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
SPEC = ROOT / "configs" / "compressor.toml"
ARGS = [str(SPEC), "--theta", "20deg", "--omega", "3000rpm"]
RUNS = 7
SHIM = "import sys; from swash.cli import make_app; sys.argv = ['swash', *sys.argv[1:]]; make_app(('cycle',))()"


def best_of(fn, repeat: int = 7) -> float:
    times = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t0)
    return min(times)


def median_run(cmd: list[str]) -> float:
    times = []
    for _ in range(RUNS):
        t0 = time.perf_counter()
        subprocess.run(cmd, check=True, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        times.append(time.perf_counter() - t0)
    return statistics.median(times)


def main() -> None:
    from swash import load_spec
    from swash.api.cycle import cycle
    from swash.cli import COMMANDS
    from swash.io.writers import csv_writer, png_writer, write_outputs
    from swash.plots.cycle import figure

    spec = load_spec(SPEC)
    cycle(spec, "20deg")  # warm imports and caches
    t_api = best_of(lambda: cycle(spec, "20deg", omega="3000rpm"))
    (result,) = cycle(spec, "20deg", omega="3000rpm")
    print(f"api.cycle, one spec: {t_api * 1e3:.1f} ms (best of 7)")

    with tempfile.TemporaryDirectory() as tmp:
        def files():
            out = Path(tmp)
            write_outputs({out / "cycle.csv": csv_writer(result.tables()["cycle.csv"]),
                           out / "cycle.png": png_writer(figure(result))})

        files()
        print(f"figure drawn, cycle.csv and cycle.png written: {best_of(files, 3) * 1e3:.0f} ms (best of 3)")

        # `python -m swash cycle` once the command is registered; until then the same app built for it alone
        base = [sys.executable, "-m", "swash", "cycle"] if "cycle" in COMMANDS else [sys.executable, "-c", SHIM, "cycle"]
        how = "python -m swash cycle" if "cycle" in COMMANDS else "make_app(('cycle',)) (not yet in COMMANDS)"
        t_json = median_run(base + ARGS + ["--json"])
        t_files = median_run(base + ARGS + ["--out", tmp])
    print(f"command line via {how}, --json: {t_json * 1e3:.0f} ms (median of {RUNS})")
    print(f"command line via {how}, --out (CSV and PNG): {t_files * 1e3:.0f} ms (median of {RUNS})")


if __name__ == "__main__":
    main()
