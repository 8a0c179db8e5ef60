"""The statistics of a tolerance study: block reductions, the Wilson interval, percentiles,
sensitivities and the result (see the package doc)."""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from ..envelope import Envelope
from ..results import Source, Table, blank

FINE_BINS = 16_384
"""Histogram bins for the percentiles (plus an under- and an overflow bin)."""
CI_Z = 1.959963984540054
"""The normal quantile of a two-sided 95 % interval."""
CSV_COLUMNS = ["field", "nominal", "spread", "relative", "distribution", "sensitivity", "fail_fraction_low",
               "fail_fraction_high"]


@dataclass
class BlockStats:
    """The reduction of one block (or of all blocks so far): counts and sums only."""

    n: int
    failures: int
    reasons: dict[str, int]
    dal_count: int
    dal_sum: float  # of Λδ − Λδ(nominal)
    dal_sumsq: float
    dal_min: float
    dal_max: float
    hist_pass: np.ndarray  # FINE_BINS + 2 counts: under, bins, over
    hist_fail: np.ndarray
    z_sum: np.ndarray  # per variation, in plan order
    z_sumsq: np.ndarray
    zf_sum: np.ndarray
    low: np.ndarray  # counts and failures in the lowest / highest third
    low_fail: np.ndarray
    high: np.ndarray
    high_fail: np.ndarray

    def add(self, other: BlockStats) -> None:
        """Merge a later block into this one (always in block order: sums are order-sensitive)."""
        self.n += other.n
        self.failures += other.failures
        for key, count in other.reasons.items():
            self.reasons[key] = self.reasons.get(key, 0) + count
        self.dal_count += other.dal_count
        self.dal_sum += other.dal_sum
        self.dal_sumsq += other.dal_sumsq
        self.dal_min = min(self.dal_min, other.dal_min)
        self.dal_max = max(self.dal_max, other.dal_max)
        for name in ("hist_pass", "hist_fail", "z_sum", "z_sumsq", "zf_sum", "low", "low_fail", "high", "high_fail"):
            setattr(self, name, getattr(self, name) + getattr(other, name))


def wilson_interval(k: int, n: int, z: float = CI_Z) -> tuple[float, float]:
    """The Wilson score interval of a binomial proportion k/n."""
    p, z2 = k / n, z * z
    centre = (p + z2 / (2 * n)) / (1 + z2 / n)
    half = z / (1 + z2 / n) * math.sqrt(p * (1 - p) / n + z2 / (4 * n * n))
    lo = 0.0 if k == 0 else max(0.0, centre - half)  # exact ends: no roundoff above 0 or below 1
    hi = 1.0 if k == n else min(1.0, centre + half)
    return lo, hi


@dataclass(frozen=True)
class FieldSensitivity:
    """How one varied field drives the failures (see module doc)."""

    field: str
    nominal: float
    spread: float
    relative: float | None
    distribution: str
    sensitivity: float
    fail_fraction_low: float | None
    fail_fraction_high: float | None

    def as_dict(self) -> dict:
        return dict(self.__dict__)


@dataclass(frozen=True)
class ToleranceResult:
    """The statistics of a tolerance run (SI units); see the module doc."""

    samples: int
    seed: int
    block_size: int
    envelope: Envelope
    variations: tuple
    nominal_dal: float
    nominal_passed: bool
    nominal_reason: str | None
    dal: dict[str, float | None]
    failures: int
    fail_ci: tuple[float, float]
    reasons: dict[str, int]
    sensitivity: list[FieldSensitivity]
    edges: tuple[float, float]
    hist_pass: np.ndarray = field(repr=False)
    hist_fail: np.ndarray = field(repr=False)
    source: Source = field(default_factory=Source)

    @property
    def fail_fraction(self) -> float:
        return self.failures / self.samples

    def as_dict(self) -> dict:
        """The JSON document of ``swash tolerance --json``."""
        return self.source.as_dict() | {
            "samples": self.samples,
            "seed": self.seed,
            "block_size": self.block_size,
            "envelope": self.envelope.as_dict(),
            "nominal": {"dal": self.nominal_dal, "passed": self.nominal_passed, "reason": self.nominal_reason},
            "dal": dict(self.dal),
            "failures": self.failures,
            "fail_fraction": self.fail_fraction,
            "fail_ci": list(self.fail_ci),
            "reasons": dict(self.reasons),
            "sensitivity": [s.as_dict() for s in self.sensitivity],
        }

    def tables(self) -> dict[str, Table]:
        """tolerance.csv: one row per varied field in ranking order (columns: CSV_COLUMNS)."""
        return {"tolerance.csv": Table(CSV_COLUMNS, [tuple(blank(s.as_dict()[c]) for c in CSV_COLUMNS)
                                                     for s in self.sensitivity])}


def percentile(q: float, counts: np.ndarray, edges: tuple[float, float], lo: float, hi: float) -> float:
    """The q-quantile interpolated in the fine histogram (under/overflow bounded by min/max)."""
    total = int(counts.sum())
    target = q * total
    cum = np.cumsum(counts)
    i = int(np.searchsorted(cum, target, side="left"))
    i = min(i, len(counts) - 1)
    width = (edges[1] - edges[0]) / FINE_BINS
    if i == 0:
        a, b = lo, edges[0]
    elif i == FINE_BINS + 1:
        a, b = edges[1], hi
    else:
        a = edges[0] + (i - 1) * width
        b = a + width
    before = cum[i] - counts[i]
    frac = (target - before) / counts[i] if counts[i] else 0.0
    return float(min(max(a + frac * (b - a), lo), hi))
