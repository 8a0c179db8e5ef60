"""Monte Carlo over manufacturing tolerances: how often does a built design fail its envelope?

Each varied field x of the design is drawn as x = x0 + s·u, with x0 the nominal value,
s the spread (absolute, in the field's SI unit; a relative spread is s = |x0|·fraction)
and u a standard variate: normal (s is one standard deviation) or uniform on [-1, 1]
(s is the half-width). Nothing is clipped: a sample with mG <= 0, rho < 0, r <= 0,
l <= 0, c < 0, k <= 0, mP < 0, |theta_bar| >= 90 deg (or any non-finite value) is a
failure with the reason ``"non-physical"``. Every other sample is judged by the
vectorised envelope check (:func:`swash.check.check_arrays`). ``lambda`` varies l = λ r
(at the sampled r); varying ``r`` alone keeps l.

Streaming and reproducibility: samples are drawn and checked in blocks of ``block_size``
(:data:`BLOCK`, fixed; it never depends on the workers). Block b draws field f from
``np.random.default_rng(np.random.SeedSequence(seed, spawn_key=(b, FIELDS.index(f))))``,
so a sample depends only on the seed, its index and the block size, not on the order of
the ``--vary`` options, on how blocks are grouped into tasks or on how many workers run
them. Each block is reduced to counts and sums (failures and their reasons, sums of Λδ,
histogram counts on fixed bins, the sensitivity sums below) and the blocks are merged
strictly in block order, so memory stays flat and the numbers are bit-identical for any
number of local processes or Dask workers.

Λδ = (ρ + m_G l²)/(2δρ + m_G r l) (eq. 12) is summarised over the physical samples:
mean, standard deviation (n − 1), exact min and max, and the 1 %, 50 % and 99 %
percentiles interpolated in a histogram of :data:`FINE_BINS` bins whose edges are fixed
before the run from a pilot of :data:`PILOT` samples of block 0 (its range widened by
:data:`EDGE_PAD` on each side; samples beyond it fall in an under- or overflow bin
bounded by the exact min and max). The failure fraction comes with a 95 % Wilson interval.

Sensitivity: for each varied field, with z its standardised deviation (u divided by the
standard deviation of its distribution) and F the failure indicator (1 fails, 0 passes),

* ``sensitivity`` is the correlation coefficient corr(z, F) in [-1, 1] (point-biserial):
  positive when samples with a larger value of the field fail more often, negative when
  smaller values fail more, near 0 when the field does not matter (0 when no sample or
  every sample fails). Fields are ranked by |sensitivity|, the largest first.
* ``fail_fraction_low`` / ``fail_fraction_high`` are the failure fractions among the
  samples whose value lies in the lowest / highest third of the field's own distribution
  (u below / above the distribution's 1/3 and 2/3 quantiles); ``None`` when empty. A field
  that does not matter has both near the overall failure fraction.

Outputs (:func:`write_csv`, :func:`plot_histogram`, :meth:`ToleranceResult.as_dict`):
``tolerance.csv`` has one row per varied field, in ranking order, with the columns
:data:`CSV_COLUMNS`: ``field``, ``nominal`` (SI), ``spread`` (absolute, SI), ``relative``
(spread / |nominal|, empty when the nominal is 0), ``distribution``, ``sensitivity``,
``fail_fraction_low``, ``fail_fraction_high``. ``tolerance.png`` is a histogram of Λδ with
passing and failing samples stacked and the nominal Λδ marked. The JSON object
(``swash tolerance --json`` adds ``file`` and ``name``) has the keys ``samples``, ``seed``,
``block_size``, ``envelope`` {omega_min, omega_max, theta_min, theta_max, source},
``nominal`` {dal, passed, reason}, ``dal`` {mean, std, p01, p50, p99, min, max, count},
``failures``, ``fail_fraction``, ``fail_ci`` [lo, hi], ``reasons`` {reason: count} (every
reason of :data:`REASONS`, zeros included) and ``sensitivity`` (the CSV rows as objects, in
ranking order), all in SI units.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Iterator
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from .check import REASONS as CHECK_REASONS
from .check import DesignArrays, Envelope, check_arrays
from .model import Design
from .units import QuantityError, to_si

FIELD_DIMENSIONS = {
    "mG": "mass",
    "rho": "inertia",
    "r": "length",
    "l": "length",
    "lambda": "dimensionless",
    "c": "damping",
    "k": "stiffness",
    "theta_bar": "angle",
    "mP": "mass",
    "moment": "moment",
}
"""The fields that may vary and their dimensions; the order fixes each field's random stream."""
FIELDS = tuple(FIELD_DIMENSIONS)
DISTRIBUTIONS = ("normal", "uniform")
STANDARD_DEVIATION = {"normal": 1.0, "uniform": 1.0 / math.sqrt(3.0)}
"""Standard deviation of the standard variate u of each distribution."""
TERCILE = {"normal": 0.4307272992954576, "uniform": 1.0 / 3.0}
"""u beyond ±this lies in the lowest / highest third of the distribution."""
NON_PHYSICAL = "non-physical"
REASONS = (*CHECK_REASONS, NON_PHYSICAL)
BLOCK = 65_536
"""Samples per block: the unit of random streams, of work and of reduction."""
PILOT = 4096
"""Samples of block 0 that fix the histogram's range before the run."""
FINE_BINS = 16_384
"""Histogram bins for the percentiles (plus an under- and an overflow bin)."""
EDGE_PAD = 0.25
"""The histogram range is the pilot's range widened by this fraction on each side."""
PLOT_BARS = 60
"""At most this many bars in tolerance.png."""
CI_Z = 1.959963984540054
"""The normal quantile of a two-sided 95 % interval."""
AHEAD = 2
"""Tasks per local worker submitted ahead of the one being reduced."""
DASK_TIMEOUT = 10.0
"""Seconds to wait for a Dask scheduler."""
CHECK_COLUMNS = ("mG", "rho", "r", "l", "delta", "k", "theta_bar", "n", "mP", "moment")
"""The Design fields that DesignArrays.from_columns takes."""
CSV_COLUMNS = ["field", "nominal", "spread", "relative", "distribution", "sensitivity", "fail_fraction_low",
               "fail_fraction_high"]


class ToleranceError(ValueError):
    """Bad tolerance input: the message names the option and what is allowed."""


@dataclass(frozen=True)
class Variation:
    """One varied field: x = nominal + spread·u, u standard normal or uniform on [-1, 1]."""

    field: str
    nominal: float
    spread: float
    distribution: str = "normal"

    @property
    def relative(self) -> float | None:
        return self.spread / abs(self.nominal) if self.nominal else None


def nominal_value(design: Design, name: str) -> float:
    return design.lam if name == "lambda" else float(getattr(design, name))


def parse_variation(text: str, design: Design, distribution: str = "normal") -> Variation:
    """Read ``FIELD=SPREAD[:DISTRIBUTION]``: ``l=0.1mm``, ``mG=2%``, ``k=0.05 N*m/rad:uniform``."""
    where = f"--vary {text!r}"
    name, sep, rest = text.partition("=")
    name, rest = name.strip(), rest.strip()
    if not sep or not name or not rest:
        raise ToleranceError(f"{where}: expected FIELD=SPREAD[:{'|'.join(DISTRIBUTIONS)}], e.g. mG=2% or l=0.1mm")
    if name not in FIELD_DIMENSIONS:
        raise ToleranceError(f"{where}: unknown field {name!r}; allowed: {', '.join(FIELDS)}")
    if name == "mP" and design.n == 0:
        raise ToleranceError(f"{where}: mP varies only in a spec with a [followers] table")
    head, colon, tail = rest.rpartition(":")
    if colon:
        if tail.strip() not in DISTRIBUTIONS:
            raise ToleranceError(f"{where}: unknown distribution {tail.strip()!r}; allowed: {', '.join(DISTRIBUTIONS)}")
        rest, distribution = head.strip(), tail.strip()
    nominal = nominal_value(design, name)
    if rest.endswith("%"):
        try:
            fraction = float(rest[:-1]) / 100.0
        except ValueError:
            raise ToleranceError(f"{where}: {rest!r} is not a percentage such as 2%") from None
        if not nominal and fraction:
            raise ToleranceError(f"{where}: a relative spread needs a nonzero nominal {name} (it is 0); "
                                     f"give an absolute spread with units")
        spread = abs(nominal) * fraction
    else:
        try:
            spread = to_si(rest, FIELD_DIMENSIONS[name])
        except QuantityError as exc:
            raise ToleranceError(f"{where}: {exc}") from None
    if not (math.isfinite(spread) and spread >= 0.0):
        raise ToleranceError(f"{where}: the spread must be finite and >= 0; got {rest!r}")
    return Variation(name, nominal, spread, distribution)


def parse_variations(texts: list[str], design: Design, distribution: str = "normal") -> tuple[Variation, ...]:
    """Every ``--vary``; each field at most once, and not both l and lambda."""
    if distribution not in DISTRIBUTIONS:
        raise ToleranceError(f"--distribution must be one of {', '.join(DISTRIBUTIONS)}; got {distribution!r}")
    if not texts:
        raise ToleranceError(f"give at least one --vary FIELD=SPREAD; fields: {', '.join(FIELDS)}")
    found = [parse_variation(t, design, distribution) for t in texts]
    names = [v.field for v in found]
    for name in names:
        if names.count(name) > 1:
            raise ToleranceError(f"--vary: {name} is given more than once")
    if {"l", "lambda"} <= set(names):
        raise ToleranceError("--vary: give l or lambda, not both (lambda varies l = lambda r)")
    return tuple(sorted(found, key=lambda v: FIELDS.index(v.field)))


@dataclass(frozen=True)
class Plan:
    """Everything a worker needs to evaluate a block (small and picklable)."""

    design: Design
    variations: tuple[Variation, ...]
    envelope: Envelope
    samples: int
    seed: int
    block_size: int = BLOCK
    edges: tuple[float, float] = (0.0, 1.0)

    @property
    def nominal_dal(self) -> float:
        return float(dal_of(columns(self.design, (), {})))

    @property
    def blocks(self) -> int:
        return -(-self.samples // self.block_size)

    def block_length(self, b: int) -> int:
        return min(self.block_size, self.samples - b * self.block_size)


def draw(plan: Plan, b: int, size: int) -> dict[str, np.ndarray]:
    """The standard variates u of every varied field in block b (first ``size`` samples)."""
    out = {}
    for v in plan.variations:
        rng = np.random.default_rng(np.random.SeedSequence(plan.seed, spawn_key=(b, FIELDS.index(v.field))))
        out[v.field] = rng.standard_normal(size) if v.distribution == "normal" else rng.uniform(-1.0, 1.0, size)
    return out


def columns(design: Design, variations: tuple[Variation, ...], u: dict[str, np.ndarray]) -> dict:
    """The design fields per sample (SI): arrays for the varied fields, scalars for the others."""
    cols = {name: float(getattr(design, name)) for name in (*CHECK_COLUMNS, "c")}
    for v in variations:
        if v.field != "lambda":
            cols[v.field] = v.nominal + v.spread * u[v.field]
    for v in variations:
        if v.field == "lambda":
            cols["l"] = (v.nominal + v.spread * u["lambda"]) * cols["r"]
    return cols


def physical(cols: dict) -> np.ndarray | bool:
    """True where a sample is a physical design (see module doc)."""
    ok = (cols["mG"] > 0) & (cols["rho"] >= 0) & (cols["r"] > 0) & (cols["l"] > 0) & (cols["c"] >= 0)
    return ok & (cols["k"] > 0) & (cols["mP"] >= 0) & (np.abs(cols["theta_bar"]) < math.pi / 2) & np.isfinite(cols["moment"])


def dal_of(cols: dict) -> np.ndarray:
    """Λδ = (ρ + m_G l²)/(2δρ + m_G r l), vectorised (eq. 12)."""
    mG, rho, r, l, delta = (np.asarray(cols[k], dtype=float) for k in ("mG", "rho", "r", "l", "delta"))
    return (rho + mG * l**2) / (2.0 * delta * rho + mG * r * l)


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


def evaluate_block(plan: Plan, b: int) -> BlockStats:
    """Draw, check and reduce block b."""
    size = plan.block_length(b)
    u = draw(plan, b, size)
    cols = columns(plan.design, plan.variations, u)
    ok = np.broadcast_to(physical(cols), (size,))
    sub = {k: (v[ok] if np.ndim(v) else v) for k, v in cols.items()}
    failed = ~ok
    reasons = {NON_PHYSICAL: int(failed.sum())}
    if ok.any():
        res = check_arrays(DesignArrays.from_columns(**{k: sub[k] for k in CHECK_COLUMNS}), plan.envelope)
        failed[ok] = ~res["passed"]
        reasons |= {name: int(np.count_nonzero(res["reason"] == name)) for name in CHECK_REASONS}
    else:
        reasons |= dict.fromkeys(CHECK_REASONS, 0)
    dal = np.broadcast_to(dal_of(sub), (int(ok.sum()),))
    d0 = plan.nominal_dal
    lo, hi = plan.edges
    idx = np.clip(np.floor((dal - lo) / (hi - lo) * FINE_BINS).astype(np.int64) + 1, 0, FINE_BINS + 1)
    fail_ok = failed[ok]
    hist = lambda sel: np.bincount(idx[sel], minlength=FINE_BINS + 2)  # noqa: E731
    raw = np.array([u[v.field] for v in plan.variations]).reshape(-1, size)
    z = raw / np.array([[STANDARD_DEVIATION[v.distribution]] for v in plan.variations])
    third = np.array([[TERCILE[v.distribution]] for v in plan.variations])
    low, high = raw < -third, raw > third
    shifted = dal - d0
    return BlockStats(
        n=size,
        failures=int(failed.sum()),
        reasons=reasons,
        dal_count=len(dal),
        dal_sum=float(shifted.sum()),
        dal_sumsq=float((shifted**2).sum()),
        dal_min=float(dal.min()) if len(dal) else math.inf,
        dal_max=float(dal.max()) if len(dal) else -math.inf,
        hist_pass=hist(~fail_ok),
        hist_fail=hist(fail_ok),
        z_sum=z.sum(axis=1),
        z_sumsq=(z**2).sum(axis=1),
        zf_sum=z @ failed.astype(float),
        low=low.sum(axis=1),
        low_fail=(low & failed).sum(axis=1),
        high=high.sum(axis=1),
        high_fail=(high & failed).sum(axis=1),
    )


def evaluate_blocks(plan: Plan, blocks: tuple[int, ...]) -> list[BlockStats]:
    """One task: several consecutive blocks, each reduced on its own."""
    return [evaluate_block(plan, b) for b in blocks]


def histogram_edges(design: Design, variations: tuple[Variation, ...], seed: int) -> tuple[float, float]:
    """The fixed histogram range: the Λδ range of a pilot of block 0, widened (see module doc)."""
    pilot = Plan(design, variations, Envelope(0.0, 1.0, 0.0, 1.0), PILOT, seed)
    cols = columns(design, variations, draw(pilot, 0, PILOT))
    ok = np.broadcast_to(physical(cols), (PILOT,))
    d0 = pilot.nominal_dal
    dal = np.broadcast_to(dal_of(cols), (PILOT,))[ok]
    lo, hi = min(d0, float(dal.min(initial=d0))), max(d0, float(dal.max(initial=d0)))
    pad = max(EDGE_PAD * (hi - lo), 1e-9 * abs(d0), 1e-300)
    return lo - pad, hi + pad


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
    variations: tuple[Variation, ...]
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

    @property
    def fail_fraction(self) -> float:
        return self.failures / self.samples

    def as_dict(self) -> dict:
        """The JSON object of ``swash tolerance --json`` (without file and name)."""
        e = self.envelope
        return {
            "samples": self.samples,
            "seed": self.seed,
            "block_size": self.block_size,
            "envelope": {"omega_min": e.omega_min, "omega_max": e.omega_max, "theta_min": e.theta_min,
                         "theta_max": e.theta_max, "source": e.source},
            "nominal": {"dal": self.nominal_dal, "passed": self.nominal_passed, "reason": self.nominal_reason},
            "dal": dict(self.dal),
            "failures": self.failures,
            "fail_fraction": self.fail_fraction,
            "fail_ci": list(self.fail_ci),
            "reasons": dict(self.reasons),
            "sensitivity": [s.as_dict() for s in self.sensitivity],
        }


def _percentile(q: float, counts: np.ndarray, edges: tuple[float, float], lo: float, hi: float) -> float:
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


def _summarise(plan: Plan, acc: BlockStats, nominal: dict) -> ToleranceResult:
    d0 = plan.nominal_dal
    n_dal = acc.dal_count
    counts = acc.hist_pass + acc.hist_fail
    if n_dal:
        mean = acc.dal_sum / n_dal
        var = max(acc.dal_sumsq - n_dal * mean * mean, 0.0) / (n_dal - 1) if n_dal > 1 else 0.0
        pct = {f"p{round(100 * q):02d}": _percentile(q, counts, plan.edges, acc.dal_min, acc.dal_max)
               for q in (0.01, 0.5, 0.99)}
        dal = {"mean": d0 + mean, "std": math.sqrt(var), **pct, "min": acc.dal_min, "max": acc.dal_max}
    else:
        dal = dict.fromkeys(("mean", "std", "p01", "p50", "p99", "min", "max"))
    dal["count"] = n_dal
    n, p = acc.n, acc.failures / acc.n
    sens = []
    for i, v in enumerate(plan.variations):
        mz = acc.z_sum[i] / n
        var_z = acc.z_sumsq[i] / n - mz * mz
        cov = acc.zf_sum[i] / n - mz * p
        denom = math.sqrt(max(var_z, 0.0) * p * (1.0 - p))
        frac = lambda f, c: float(f / c) if c else None  # noqa: E731
        sens.append(FieldSensitivity(
            v.field, v.nominal, v.spread, v.relative, v.distribution,
            float(max(-1.0, min(1.0, cov / denom))) if denom > 0 else 0.0,
            frac(acc.low_fail[i], acc.low[i]), frac(acc.high_fail[i], acc.high[i]),
        ))
    sens.sort(key=lambda s: -abs(s.sensitivity))
    return ToleranceResult(
        samples=n, seed=plan.seed, block_size=plan.block_size, envelope=plan.envelope, variations=plan.variations,
        nominal_dal=d0, nominal_passed=nominal["passed"], nominal_reason=nominal["reason"], dal=dal,
        failures=acc.failures, fail_ci=wilson_interval(acc.failures, n), reasons={k: acc.reasons.get(k, 0) for k in REASONS},
        sensitivity=sens, edges=plan.edges, hist_pass=acc.hist_pass, hist_fail=acc.hist_fail,
    )


def _local(plan: Plan, tasks: list[tuple[int, ...]], workers: int) -> Iterator[list[BlockStats]]:
    if workers == 1:
        for task in tasks:
            yield evaluate_blocks(plan, task)
        return
    import multiprocessing
    from collections import deque
    from concurrent.futures import ProcessPoolExecutor

    # spawn: a fresh interpreter per worker, safe beside threads (progress bars, Dask clients);
    # at most AHEAD tasks per worker in flight, so finished blocks never pile up
    with ProcessPoolExecutor(max_workers=workers, mp_context=multiprocessing.get_context("spawn")) as pool:
        pending: deque = deque()
        for task in tasks:
            pending.append(pool.submit(evaluate_blocks, plan, task))
            if len(pending) >= AHEAD * workers:
                yield pending.popleft().result()
        while pending:
            yield pending.popleft().result()


def _dask(plan: Plan, tasks: list[tuple[int, ...]], address: str) -> Iterator[list[BlockStats]]:
    try:
        from dask.distributed import Client
    except ImportError:
        raise ToleranceError("--scheduler needs Dask, which is not installed: pip install 'swash[dask]'") from None
    try:
        client = Client(address, timeout=DASK_TIMEOUT)
    except (OSError, TimeoutError, ValueError) as exc:
        raise ToleranceError(f"--scheduler: cannot connect to the Dask scheduler at {address!r} ({exc})") from None
    with client:
        futures = client.map(evaluate_blocks, [plan] * len(tasks), tasks, pure=False)
        for future in futures:  # in block order; later blocks keep running meanwhile
            yield future.result()
            future.release()


def tolerance(
    design: Design,
    variations: tuple[Variation, ...] | list[Variation],
    envelope: Envelope,
    samples: int,
    seed: int = 0,
    *,
    workers: int = 1,
    scheduler: str | None = None,
    progress: Callable[[int, int], None] | None = None,
    block_size: int = BLOCK,
    blocks_per_task: int = 1,
) -> ToleranceResult:
    """Run the Monte Carlo (see module doc) and return its statistics.

    ``workers`` local processes, or the Dask cluster at ``scheduler``, evaluate tasks of
    ``blocks_per_task`` blocks; the result depends only on the design, variations,
    envelope, samples, seed and ``block_size``. ``progress(done, total)`` is called in
    samples after each block. Local workers are spawned interpreters: a script that calls
    this with ``workers > 1`` needs the usual ``if __name__ == "__main__":`` guard.
    """
    if samples < 1:
        raise ToleranceError(f"--samples must be at least 1; got {samples}")
    if workers < 1:
        raise ToleranceError(f"--workers must be at least 1; got {workers}")
    if seed < 0:
        raise ToleranceError(f"--seed must be >= 0; got {seed}")
    if block_size < 1 or blocks_per_task < 1:
        raise ToleranceError("block_size and blocks_per_task must be at least 1")
    if not design.k > 0:
        raise ToleranceError("`k` must be positive for tolerance: the envelope check needs a bias spring")
    variations = tuple(sorted(variations, key=lambda v: FIELDS.index(v.field)))
    plan = Plan(design, variations, envelope, samples, seed, block_size, histogram_edges(design, variations, seed))
    nominal_res = check_arrays(DesignArrays.of([design]), envelope)
    nominal = {"passed": bool(nominal_res["passed"][0]), "reason": nominal_res["reason"][0]}
    blocks = list(range(plan.blocks))
    tasks = [tuple(blocks[i:i + blocks_per_task]) for i in range(0, len(blocks), blocks_per_task)]
    results = _dask(plan, tasks, scheduler) if scheduler is not None else _local(plan, tasks, workers)
    acc: BlockStats | None = None
    for part in results:
        for stats in part:
            if acc is None:
                acc = stats
            else:
                acc.add(stats)
            if progress is not None:
                progress(acc.n, samples)
    return _summarise(plan, acc, nominal)


def write_csv(result: ToleranceResult, path: str | Path) -> None:
    """tolerance.csv: one row per varied field in ranking order (columns: CSV_COLUMNS)."""
    from .output import write_csv_atomic

    cell = lambda v: "" if v is None else (repr(float(v)) if isinstance(v, float) else str(v))  # noqa: E731
    write_csv_atomic(path, CSV_COLUMNS, ([cell(s.as_dict()[c]) for c in CSV_COLUMNS] for s in result.sensitivity))


def plot_histogram(result: ToleranceResult, path: str | Path, title: str) -> None:
    """tolerance.png: Λδ of passing and failing samples stacked, the nominal design marked."""
    from .plots import _figure, save_figure

    fig = _figure(figsize=(8.0, 5.0), layout="constrained")
    ax = fig.add_subplot()
    lo, hi = result.edges
    width = (hi - lo) / FINE_BINS
    inner = slice(1, FINE_BINS + 1)
    counts = result.hist_pass[inner] + result.hist_fail[inner]
    used = np.flatnonzero(counts)
    if len(used):
        first, last = int(used[0]), int(used[-1]) + 1
        group = max(1, math.ceil((last - first) / PLOT_BARS))
        stop = first + group * math.ceil((last - first) / group)
        pad = lambda h: np.pad(h[inner], (0, max(0, stop - FINE_BINS)))[first:stop].reshape(-1, group).sum(axis=1)  # noqa: E731
        ok, bad = pad(result.hist_pass), pad(result.hist_fail)
        x = lo + (first + group * np.arange(len(ok))) * width
        ax.bar(x, ok, width=group * width, align="edge", color="tab:blue", label="passes")
        ax.bar(x, bad, width=group * width, align="edge", bottom=ok, color="tab:red", label="fails")
    outside = int(result.hist_pass[0] + result.hist_fail[0] + result.hist_pass[-1] + result.hist_fail[-1])
    ax.axvline(result.nominal_dal, color="k", linestyle="--", linewidth=1.2,
               label=f"nominal Λδ = {result.nominal_dal:.5g} ({'passes' if result.nominal_passed else 'fails'})")
    ax.set_xlabel("dimensionless arm length Λδ")
    ax.set_ylabel("samples")
    ax.grid(True, alpha=0.3)
    note = f"; {outside} beyond the plotted range" if outside else ""
    non_phys = result.reasons.get(NON_PHYSICAL, 0)
    note += f"; {non_phys} non-physical not shown" if non_phys else ""
    ax.set_title(f"{title}: {result.samples:,} samples, {100 * result.fail_fraction:.3g} % fail{note}", fontsize=10)
    ax.legend(fontsize=8, loc="best")
    save_figure(fig, path)


__all__ = [
    "BLOCK",
    "CSV_COLUMNS",
    "FIELDS",
    "ToleranceError",
    "ToleranceResult",
    "Variation",
    "parse_variation",
    "parse_variations",
    "plot_histogram",
    "tolerance",
    "wilson_interval",
    "write_csv",
]
