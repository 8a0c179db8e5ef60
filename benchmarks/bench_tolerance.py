"""`swash tolerance`: 1,000,000 Monte Carlo samples in under a minute with flat memory.

The paper's Table 1 design (configs/table1_delta0.toml, its [operating] envelope) with
mG = 5 %, rho = 10 %, l = 1 mm, k = 10 % and theta_bar = 4 deg (all normal; about 0.6 % of
the samples fail, mostly outside the 0-30 deg window). Each run is a
fresh process (so its peak RSS is its own): 100,000 and 1,000,000 samples in one process,
and 1,000,000 samples on two local worker processes. Printed per run: wall time,
samples/s, and the peak RSS growth over the process's RSS just before the run (for the
two-worker run, the largest worker's peak). Goal: 1,000,000 samples under 60 s, and the
1,000,000-sample run's RSS growth about that of the 100,000-sample run (memory flat).
Run: python benchmarks/bench_tolerance.py
"""

from __future__ import annotations

import json
import resource
import subprocess
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
SPEC = ROOT / "configs" / "table1_delta0.toml"
SPREADS = ["mG=5%", "rho=10%", "l=1mm", "k=10%", "theta_bar=4deg"]
RUNS = [(100_000, 1), (1_000_000, 1), (1_000_000, 2)]
GOAL_S = 60.0
SEED = 2024


def one(samples: int, workers: int) -> dict:
    """Run once in this process; RSS in MB (ru_maxrss is in kB on Linux)."""
    from swash.api import envelope as resolve_envelope
    from swash.io.spec_files import load_spec
    from swash.analyses.tolerance import tolerance
    from swash.io.options import variations as parse_variations

    spec = load_spec(SPEC)
    design = spec.to_design()
    env = resolve_envelope(spec)
    variations = parse_variations(SPREADS, design)
    tolerance(design, variations, env, 2_000, seed=SEED)  # warm up: imports, first allocations
    before = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
    t0 = time.perf_counter()
    result = tolerance(design, variations, env, samples, seed=SEED, workers=workers)
    wall = time.perf_counter() - t0
    self_peak = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
    child_peak = resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss
    return {
        "samples": samples,
        "workers": workers,
        "wall": wall,
        "rss_before_mb": before / 1024,
        "rss_growth_mb": (self_peak - before) / 1024,
        "worker_peak_mb": child_peak / 1024 if workers > 1 else None,
        "fail_fraction": result.fail_fraction,
        "dal_std": result.dal["std"],
    }


def main() -> None:
    print(f"{SPEC.name}, spreads {', '.join(SPREADS)}, seed {SEED}")
    rows = []
    for samples, workers in RUNS:
        done = subprocess.run([sys.executable, __file__, "--one", str(samples), str(workers)],
                              capture_output=True, text=True, check=True)
        row = json.loads(done.stdout)
        rows.append(row)
        extra = f", largest worker peak RSS {row['worker_peak_mb']:.0f} MB" if row["worker_peak_mb"] else ""
        print(f"{samples:>9,} samples, {workers} worker(s): {row['wall']:6.2f} s, {samples / row['wall']:9,.0f} samples/s, "
              f"peak RSS growth {row['rss_growth_mb']:6.1f} MB over {row['rss_before_mb']:.0f} MB{extra}; "
              f"fail fraction {row['fail_fraction']:.4g}, std(Λδ) {row['dal_std']:.4g}")
    big = min(r["wall"] for r in rows if r["samples"] == 1_000_000)
    small, large = rows[0]["rss_growth_mb"], rows[1]["rss_growth_mb"]
    print(f"1,000,000 samples: best {big:.1f} s (goal < {GOAL_S:.0f} s): {'met' if big < GOAL_S else 'MISSED'}")
    print(f"memory: RSS growth {large:.1f} MB at 1,000,000 samples against {small:.1f} MB at 100,000 "
          f"({'flat' if large < small + 20 else 'GROWS'})")
    same = rows[1]["fail_fraction"] == rows[2]["fail_fraction"] and rows[1]["dal_std"] == rows[2]["dal_std"]
    print(f"1 and 2 workers give identical numbers: {same}")


if __name__ == "__main__":
    if sys.argv[1:2] == ["--one"]:
        print(json.dumps(one(int(sys.argv[2]), int(sys.argv[3]))))
    else:
        main()
