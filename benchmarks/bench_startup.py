"""Start-up of `swash dal` against the bare import of the stack it uses.

Goal (issues: foundation, one shape for every analysis): the ratio of median wall times is
at most 1.3. The two commands are run alternately, so that a change in the machine's load
touches both alike, and each median is over many runs.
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
PAIRS = 41
GOAL = 1.3


def timed(cmd: list[str]) -> float:
    t0 = time.perf_counter()
    subprocess.run(cmd, check=True, stdout=subprocess.DEVNULL)
    return time.perf_counter() - t0


def main() -> None:
    import compileall

    import swash as package

    # as `pip install` does: byte-compile the package, so an editable checkout is measured fairly
    compileall.compile_dir(Path(package.__file__).parent, quiet=1)
    swash = shutil.which("swash") or str(Path(sys.executable).with_name("swash"))
    base_cmd, dal_cmd = [sys.executable, "-c", BASELINE], [swash, "dal", str(SPEC)]
    timed(base_cmd), timed(dal_cmd)  # warm the file cache
    base, dal = [], []
    for _ in range(PAIRS):
        base.append(timed(base_cmd))
        dal.append(timed(dal_cmd))
    b, d = statistics.median(base), statistics.median(dal)
    print(f"bare import of numpy, typer, rich.table, tomllib, pydantic: {b * 1e3:.0f} ms (median of {PAIRS})")
    print(f"swash dal {SPEC.relative_to(ROOT)}: {d * 1e3:.0f} ms (median of {PAIRS})")
    print(f"startup ratio: {d / b:.2f} (goal <= {GOAL}); {d - b:.3f} s beyond the bare import")


if __name__ == "__main__":
    main()
