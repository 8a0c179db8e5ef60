"""The whole test suite's wall time (issue: one shape for every analysis).

Goal: under 90 s on the project's 2-core machine, idle, as `python -m pytest` runs it (two workers
there, from pyproject.toml), the tests marked slow included. Run: python benchmarks/bench_suite.py
"""

from __future__ import annotations

import os
import subprocess
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
GOAL_S = 90.0


def _load() -> float:
    """The 1-minute load average (the machine is meant to be idle: other work inflates the wall time)."""
    return os.getloadavg()[0] if hasattr(os, "getloadavg") else float("nan")


def main() -> None:
    before = _load()
    t0 = time.perf_counter()
    done = subprocess.run([sys.executable, "-m", "pytest", "-p", "no:cacheprovider", "--durations=5"],
                          cwd=ROOT, capture_output=True, text=True)
    wall = time.perf_counter() - t0
    tail = [line for line in done.stdout.splitlines() if line.strip()][-7:]
    print("\n".join(tail))
    print(f"test suite: {wall:.1f} s wall; goal < {GOAL_S:.0f} s, ratio {wall / GOAL_S:.2f}: "
          f"{'met' if wall < GOAL_S else 'MISSED'}; exit code {done.returncode}; "
          f"load average {before:.2f} before, {_load():.2f} after")


if __name__ == "__main__":
    main()
