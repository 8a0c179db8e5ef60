"""Running a tolerance study: blocks on this process, local worker processes or a Dask cluster.

Tasks are made lazily and at most a few per worker are in flight, so memory stays flat
for any sample count; results are merged strictly in block order (see the package doc).
"""

from __future__ import annotations

import itertools
import math
from collections import deque
from collections.abc import Callable, Iterator

from ...errors import InputError
from ...model import Coefficients, Design
from ...model.parameters import VARIABLE
from ..check import check_arrays
from ..envelope import Envelope
from ..reasons import SAMPLE
from .sampling import BLOCK, Plan, Variation, evaluate_blocks, histogram_edges
from .stats import BlockStats, FieldSensitivity, ToleranceResult, percentile, wilson_interval

AHEAD = 2
"""Tasks per worker submitted ahead of the one being reduced."""
DASK_TIMEOUT = 10.0
"""Seconds to wait for a Dask scheduler."""


def _tasks(plan: Plan, blocks_per_task: int) -> Iterator[tuple[int, ...]]:
    """Consecutive blocks in groups, made one at a time (never a list of all of them)."""
    blocks = iter(range(plan.blocks))
    while task := tuple(itertools.islice(blocks, blocks_per_task)):
        yield task


def _bounded(submit, tasks: Iterator, in_flight: int) -> Iterator:
    """Submit tasks lazily with at most ``in_flight`` pending; yield results in order."""
    pending: deque = deque()
    for task in tasks:
        pending.append(submit(task))
        if len(pending) >= in_flight:
            yield pending.popleft()
    while pending:
        yield pending.popleft()


def _local(plan: Plan, tasks: Iterator, workers: int) -> Iterator[list[BlockStats]]:
    if workers == 1:
        for task in tasks:
            yield evaluate_blocks(plan, task)
        return
    import multiprocessing
    from concurrent.futures import ProcessPoolExecutor

    # spawn: a fresh interpreter per worker, safe beside threads (progress bars, Dask clients)
    with ProcessPoolExecutor(max_workers=workers, mp_context=multiprocessing.get_context("spawn")) as pool:
        for future in _bounded(lambda task: pool.submit(evaluate_blocks, plan, task), tasks, AHEAD * workers):
            yield future.result()


def _dask(plan: Plan, tasks: Iterator, address: str) -> Iterator[list[BlockStats]]:
    try:
        from dask.distributed import Client
    except ImportError:
        raise InputError("--scheduler needs Dask, which is not installed: pip install 'swash[dask]'") from None
    try:
        client = Client(address, timeout=DASK_TIMEOUT)
    except (OSError, TimeoutError, ValueError) as exc:
        raise InputError(f"--scheduler: cannot connect to the Dask scheduler at {address!r} ({exc})") from None
    with client:
        workers = max(1, len(client.scheduler_info().get("workers", {})))
        submit = lambda task: client.submit(evaluate_blocks, plan, task, pure=False)  # noqa: E731
        for future in _bounded(submit, tasks, AHEAD * workers):  # in block order
            yield future.result()
            future.release()


def summarise(plan: Plan, acc: BlockStats, nominal: dict) -> ToleranceResult:
    d0 = plan.nominal_dal
    n_dal = acc.dal_count
    counts = acc.hist_pass + acc.hist_fail
    dal: dict[str, float | None]
    if n_dal:
        mean = acc.dal_sum / n_dal
        var = max(acc.dal_sumsq - n_dal * mean * mean, 0.0) / (n_dal - 1) if n_dal > 1 else 0.0
        pct = {f"p{round(100 * q):02d}": percentile(q, counts, plan.edges, acc.dal_min, acc.dal_max)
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
        failures=acc.failures, fail_ci=wilson_interval(acc.failures, n), reasons={k: acc.reasons.get(k, 0) for k in SAMPLE},
        sensitivity=sens, edges=plan.edges, hist_pass=acc.hist_pass, hist_fail=acc.hist_fail,
    )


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
    """Run the Monte Carlo (see the package doc) and return its statistics.

    ``workers`` local processes, or the Dask cluster at ``scheduler``, evaluate tasks of
    ``blocks_per_task`` blocks; the result depends only on the design, variations,
    envelope, samples, seed and ``block_size``. ``progress(done, total)`` is called in
    samples after each block. Local workers are spawned interpreters: a script that calls
    this with ``workers > 1`` needs the usual ``if __name__ == "__main__":`` guard.
    Inputs are checked by :func:`swash.api.tolerance`.
    """
    variations = tuple(sorted(variations, key=lambda v: VARIABLE.index(v.field)))
    plan = Plan(design, variations, envelope, samples, seed, block_size, histogram_edges(design, variations, seed))
    nominal_res = check_arrays(Coefficients.of([design]), envelope)
    nominal = {"passed": bool(nominal_res["passed"][0]), "reason": nominal_res["reason"][0]}
    tasks = _tasks(plan, blocks_per_task)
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
    if acc is None:
        raise ValueError(f"samples must be at least 1; got {samples}")
    return summarise(plan, acc, nominal)
