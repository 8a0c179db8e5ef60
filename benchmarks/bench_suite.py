"""The whole test suite's wall time (issue: one shape for every analysis).

Goal: under 60 s on the project's 2-core machine, as `python -m pytest` runs it (two workers
there, from pyproject.toml). Run: python benchmarks/bench_suite.py
"""

from __future__ import annotations

import subprocess
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
GOAL_S = 60.0


def main() -> None:
    t0 = time.perf_counter()
    done = subprocess.run([sys.executable, "-m", "pytest", "-p", "no:cacheprovider", "--durations=5"],
                          cwd=ROOT, capture_output=True, text=True)
    wall = time.perf_counter() - t0
    tail = [line for line in done.stdout.splitlines() if line.strip()][-7:]
    print("\n".join(tail))
    print(f"test suite: {wall:.1f} s wall (goal < {GOAL_S:.0f} s): {'met' if wall < GOAL_S else 'MISSED'}; "
          f"exit code {done.returncode}")


if __name__ == "__main__":
    main()
