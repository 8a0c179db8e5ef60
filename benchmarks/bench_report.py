"""`swash report` on every bundled TOML spec: the whole command, one fresh interpreter per run.

Prints the wall time of `swash report configs/*.toml --out <tmp>` (three specs: the 7-piston
compressor with its control curves, cycle and ripple (the periodic orbit of `swash periodic`),
and the two Table 1 designs; every page and the index), the median of a few runs after one to
warm the file cache, and its ratio to the goal of 10 s. The time of each section, from the
progress lines, follows.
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
SPECS = sorted(str(p) for p in (ROOT / "configs").glob("*.toml"))
GOAL = 10.0
RUNS = 3


def run(out: Path) -> float:
    t0 = time.perf_counter()
    subprocess.run([sys.executable, "-m", "swash", "report", *SPECS, "--out", str(out)], cwd=ROOT,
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
    t = statistics.median(times)
    print(f"swash report configs/*.toml --out <tmp> ({len(SPECS)} specs, pages: {', '.join(pages)}): "
          f"{t:.2f} s (median of {RUNS}); goal < {GOAL:g} s, ratio {t / GOAL:.2f}")
    sections()


if __name__ == "__main__":
    main()
