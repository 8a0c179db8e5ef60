"""Start-up of `swash dal` against the bare import of the stack it uses.

Goal (issue: foundation): the ratio of median wall times is at most 1.3.
Run: python benchmarks/bench_startup.py
"""

from __future__ import annotations

import shutil
import statistics
import subprocess
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
SPEC = ROOT / "configs" / "table1_delta0.toml"
BASELINE = "import numpy, typer, rich.table, tomllib; from pydantic import BaseModel"
REPEATS = 15
GOAL = 1.3


def median_time(cmd: list[str]) -> float:
    times = []
    for _ in range(REPEATS + 1):
        t0 = time.perf_counter()
        subprocess.run(cmd, check=True, stdout=subprocess.DEVNULL)
        times.append(time.perf_counter() - t0)
    return statistics.median(times[1:])  # the first run warms the file cache


def main() -> None:
    import compileall

    import swash as package

    # as `pip install` does: byte-compile the package, so an editable checkout is measured fairly
    compileall.compile_dir(Path(package.__file__).parent, quiet=1)
    swash = shutil.which("swash") or str(Path(sys.executable).with_name("swash"))
    base = median_time([sys.executable, "-c", BASELINE])
    dal = median_time([swash, "dal", str(SPEC)])
    ratio = dal / base
    print(f"bare import of numpy, typer, rich.table, tomllib, pydantic: {base * 1e3:.0f} ms")
    print(f"swash dal {SPEC.relative_to(ROOT)}: {dal * 1e3:.0f} ms")
    print(f"startup ratio: {ratio:.2f} (goal <= {GOAL})")


if __name__ == "__main__":
    main()
