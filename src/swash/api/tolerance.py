"""`tolerance` in the Python API: the Monte Carlo over manufacturing tolerances.

Defaults: 10,000 samples, seed 0, normal spreads (one standard deviation), one local worker;
the envelope is `check`'s (:func:`swash.api.inputs.envelope`).
"""

from __future__ import annotations

from dataclasses import replace

from ..errors import InputError
from ..io import options
from . import budget, defaults
from .inputs import about, count, design_of, envelope, given, listed, needs_spring, source_of


def tolerance(specs, vary, samples: int | None = None, seed: int | None = None, omega=None, theta=None,
              distribution: str | None = None, workers: int | None = None, scheduler: str | None = None,
              progress=None):
    """The Monte Carlo over manufacturing tolerances (``vary``: "FIELD=SPREAD" strings or Variations).

    One spec gives one result; a list of specs gives a list, every input checked before any
    run. ``progress(done, total)`` counts samples over all specs.
    """
    from ..analyses.tolerance import Variation
    from ..analyses.tolerance import tolerance as run

    items = listed(specs)
    samples = count(given(samples, defaults.MONTE_CARLO_SAMPLES), "--samples", 1)
    seed = count(given(seed, defaults.SEED), "--seed", 0)
    workers = count(given(workers, defaults.WORKERS), "--workers", 1)
    distribution = given(distribution, defaults.DISTRIBUTION)
    if scheduler is not None and workers != 1:
        raise InputError("give --workers (local processes) or --scheduler (a Dask cluster), not both")
    texts = [vary] if isinstance(vary, (str, Variation)) else list(vary)
    jobs = []
    for spec in items:
        with about(spec):
            d = design_of(spec)
            env = envelope(spec, omega, theta)
            if texts and all(isinstance(v, Variation) for v in texts):
                found = tuple(texts)
            else:
                found = options.variations([str(v) for v in texts], d, distribution)
            needs_spring(d, "tolerance")
            if scheduler is None:  # a cluster's size is its own
                budget.checks(samples, d.has_gas, "--samples", f"{samples:,} samples", workers)
        jobs.append((spec, d, found, env))
    results = []
    for i, (spec, d, found, env) in enumerate(jobs):
        done = i * samples
        step = None if progress is None else (lambda n, _total, done=done: progress(done + n, samples * len(jobs)))
        result = run(d, found, env, samples, seed, workers=workers, scheduler=scheduler, progress=step)
        results.append(replace(result, source=source_of(spec)))
    return results if isinstance(specs, (list, tuple)) else results[0]
