"""Drawing and checking the samples of a tolerance study, one block at a time (see the package doc)."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ...model import Coefficients, Design
from ...model.coefficients import design_columns
from ...model.dal import dal_of
from ...model.domain import physical as physical_fields
from ...model.parameters import VARIABLE, theta_limit
from ..check import check_arrays
from ..envelope import Envelope
from ..reasons import CHECK, NON_PHYSICAL_SAMPLE
from .stats import FINE_BINS, BlockStats

DISTRIBUTIONS = ("normal", "uniform")
STANDARD_DEVIATION = {"normal": 1.0, "uniform": 1.0 / math.sqrt(3.0)}
"""Standard deviation of the standard variate u of each distribution."""
TERCILE = {"normal": 0.4307272992954576, "uniform": 1.0 / 3.0}
"""u beyond ±this lies in the lowest / highest third of the distribution."""
BLOCK = 65_536
"""Samples per block: the unit of random streams, of work and of reduction."""
PILOT = 4096
"""Samples of block 0 that fix the histogram's range before the run."""
EDGE_PAD = 0.25
"""The histogram range is the pilot's range widened by this fraction on each side."""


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
        d = self.design
        return float(dal_of(d.mG, d.rho, d.r, d.l, d.delta))

    @property
    def blocks(self) -> int:
        return -(-self.samples // self.block_size)

    def block_length(self, b: int) -> int:
        return min(self.block_size, self.samples - b * self.block_size)


def draw(plan: Plan, b: int, size: int) -> dict[str, np.ndarray]:
    """The standard variates u of every varied field in block b (first ``size`` samples)."""
    out = {}
    for v in plan.variations:
        rng = np.random.default_rng(np.random.SeedSequence(plan.seed, spawn_key=(b, VARIABLE.index(v.field))))
        out[v.field] = rng.standard_normal(size) if v.distribution == "normal" else rng.uniform(-1.0, 1.0, size)
    return out


def sample_columns(design: Design, variations: tuple[Variation, ...], u: dict[str, np.ndarray], size: int) -> dict:
    """The design fields of ``size`` samples (SI), each an array: λ varies l = λ r at the sampled r."""
    values = {v.field: v.nominal + v.spread * u[v.field] for v in variations}
    cols = design_columns(design, values)
    return {name: np.broadcast_to(np.asarray(cols[name], dtype=float), (size,)) for name in cols}


def physical(cols: dict) -> np.ndarray:
    """True where a sample lies in every field's physical domain, has a spring (k > 0) and rests
    inside the model's range (|θ̄ + M/k| below 180°, 89.9° with followers), the fields together in the
    domain of :func:`swash.model.domain.physical` (with a gas cycle Ps < Pd and the bores on the pitch
    circle; its rest angle is then the check's to find)."""
    ok = (cols["k"] > 0.0) & physical_fields(cols)  # with the rules between fields: Ps < Pd, the bores fit, l = λ r
    if "suction" in cols:
        return ok
    with np.errstate(divide="ignore", invalid="ignore"):
        rest = np.abs(cols["theta_bar"] + cols["moment"] / cols["k"])
    return ok & (rest < np.where(cols["n"] > 0, theta_limit(True), theta_limit(False)))


def _check(plan: Plan, cols: dict, ok: np.ndarray):
    """Failures (non-physical ones included) and their reasons."""
    failed = ~ok
    reasons = {NON_PHYSICAL_SAMPLE: int(failed.sum())} | dict.fromkeys(CHECK, 0)
    if ok.any():
        res = check_arrays(Coefficients.from_columns(**{k: v[ok] for k, v in cols.items()}), plan.envelope)
        failed[ok] = ~res["passed"]
        reasons |= {name: int(np.count_nonzero(res["reason"] == name)) for name in CHECK}
    return failed, reasons


def evaluate_block(plan: Plan, b: int) -> BlockStats:
    """Draw, check and reduce block b."""
    size = plan.block_length(b)
    u = draw(plan, b, size)
    cols = sample_columns(plan.design, plan.variations, u, size)
    ok = physical(cols)
    failed, reasons = _check(plan, cols, ok)
    dal = dal_of(*(cols[k][ok] for k in ("mG", "rho", "r", "l", "delta")))
    lo, hi = plan.edges
    idx = np.clip(np.floor((dal - lo) / (hi - lo) * FINE_BINS).astype(np.int64) + 1, 0, FINE_BINS + 1)
    fail_ok = failed[ok]
    raw = np.array([u[v.field] for v in plan.variations]).reshape(-1, size)
    z = raw / np.array([[STANDARD_DEVIATION[v.distribution]] for v in plan.variations])
    third = np.array([[TERCILE[v.distribution]] for v in plan.variations])
    low, high = raw < -third, raw > third
    shifted = dal - plan.nominal_dal
    return BlockStats(
        n=size,
        failures=int(failed.sum()),
        reasons=reasons,
        dal_count=len(dal),
        dal_sum=float(shifted.sum()),
        dal_sumsq=float((shifted**2).sum()),
        dal_min=float(dal.min()) if len(dal) else math.inf,
        dal_max=float(dal.max()) if len(dal) else -math.inf,
        hist_pass=np.bincount(idx[~fail_ok], minlength=FINE_BINS + 2),
        hist_fail=np.bincount(idx[fail_ok], minlength=FINE_BINS + 2),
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
    """The fixed histogram range: the Λδ range of a pilot of block 0, widened (see the package doc)."""
    pilot = Plan(design, variations, Envelope(0.0, 1.0, 0.0, 1.0), PILOT, seed)
    cols = sample_columns(design, variations, draw(pilot, 0, PILOT), PILOT)
    ok = physical(cols)
    d0 = pilot.nominal_dal
    dal = dal_of(*(cols[k][ok] for k in ("mG", "rho", "r", "l", "delta")))
    lo, hi = min(d0, float(dal.min(initial=d0))), max(d0, float(dal.max(initial=d0)))
    pad = max(EDGE_PAD * (hi - lo), 1e-9 * abs(d0), 1e-300)
    return lo - pad, hi + pad
