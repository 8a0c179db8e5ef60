"""`swash report` on the three reference specs: the whole command, one fresh interpreter per run.

Prints the wall time of `swash report` on the 7-piston compressor (its control curves, cycle and
ripple: the periodic orbit of `swash periodic`) and the two Table 1 TOML designs, every page and the
index, the median of a few runs after one to warm the file cache, and its ratio to the goal of 10 s.
Then the crankcase loop's page against the compressor's alone: the loop section's extra seconds
(aim: at most 5 s). The time of each section of the three, from the progress lines, follows.
Run: python benchmarks/bench_report.py
"""

from __future__ import annotations

import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
SPECS = [str(ROOT / "configs" / name) for name in ("compressor.toml", "table1_delta0.toml", "table1_followers.toml")]
LOOP, ALONE = str(ROOT / "configs" / "compressor_loop.toml"), SPECS[0]
GOAL = 10.0
LOOP_AIM = 5.0
RUNS = 3


def run(out: Path, specs=SPECS) -> float:
    t0 = time.perf_counter()
    subprocess.run([sys.executable, "-m", "swash", "report", *specs, "--out", str(out)], cwd=ROOT,
                   stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)  # exit 1 when a design fails: still timed
    return time.perf_counter() - t0


def sections() -> None:
    """The time of each section, in-process (the progress callback marks where each starts)."""
    from swash import api, load_spec

    marks: list[tuple[str, float]] = []
    specs = [load_spec(p) for p in SPECS]
    t0 = time.perf_counter()
    api.report(specs, progress=lambda text: marks.append((text, time.perf_counter())))
    end = time.perf_counter()
    print(f"in-process, all sections of {len(specs)} specs: {end - t0:.2f} s")
    for (text, t), (_, nxt) in zip(marks, marks[1:] + [("", end)]):
        print(f"  {nxt - t:6.2f} s  {text}")


def main() -> None:
    with tempfile.TemporaryDirectory() as tmp:
        run(Path(tmp) / "warm")
        times = [run(Path(tmp) / f"run{i}") for i in range(RUNS)]
        pages = sorted(p.name for p in (Path(tmp) / "run0").glob("*.html"))
        alone = min(run(Path(tmp) / f"alone{i}", [ALONE]) for i in range(2))
        loop = min(run(Path(tmp) / f"loop{i}", [LOOP]) for i in range(2))
    t = statistics.median(times)
    print(f"swash report on {len(SPECS)} specs --out <tmp> (pages: {', '.join(pages)}): "
          f"{t:.2f} s (median of {RUNS}); goal < {GOAL:g} s, ratio {t / GOAL:.2f}")
    print(f"compressor_loop.toml {loop:.2f} s against compressor.toml {alone:.2f} s: the loop section adds "
          f"{loop - alone:.2f} s (aim <= {LOOP_AIM:g} s, ratio {(loop - alone) / LOOP_AIM:.2f})")
    sections()


if __name__ == "__main__":
    main()
