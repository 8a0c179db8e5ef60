"""Monte Carlo over manufacturing tolerances: how often does a built design fail its envelope?

Each varied field x of the design is drawn as x = x0 + s·u, with x0 the nominal value,
s the spread (absolute, in the field's SI unit; a relative spread is s = |x0|·fraction)
and u a standard variate: normal (s is one standard deviation) or uniform on [-1, 1]
(s is the half-width). Nothing is clipped: a sample outside the physical domain of the
parameter registry (mG <= 0, rho < 0, r <= 0, l <= 0, c < 0, mP < 0, |theta_bar| >= 90 deg,
a non-finite value, and so on), or without a spring (k <= 0: the check needs one), is a
failure with the reason ``"non-physical"``. Every other sample is judged by the
vectorised envelope check (:func:`swash.analyses.check.check_arrays`). ``lambda`` varies
l = λ r (at the sampled r); varying ``r`` alone keeps l.

Streaming and reproducibility: samples are drawn and checked in blocks of ``block_size``
(:data:`BLOCK`, fixed; it never depends on the workers). Block b draws field f from
``np.random.default_rng(np.random.SeedSequence(seed, spawn_key=(b, FIELDS.index(f))))``,
so a sample depends only on the seed, its index and the block size, not on the order of
the ``--vary`` options, on how blocks are grouped into tasks or on how many workers run
them. Tasks are made and submitted lazily, a few ahead of the one being reduced, so
memory stays flat for any number of samples. Each block is reduced to counts and sums (failures and their reasons, sums of Λδ,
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

Outputs (:meth:`ToleranceResult.tables`, :meth:`ToleranceResult.as_dict`, and the
histogram of :mod:`swash.plots.tolerance`):
``tolerance.csv`` has one row per varied field, in ranking order, with the columns
:data:`CSV_COLUMNS`: ``field``, ``nominal`` (SI), ``spread`` (absolute, SI), ``relative``
(spread / |nominal|, empty when the nominal is 0), ``distribution``, ``sensitivity``,
``fail_fraction_low``, ``fail_fraction_high``. ``tolerance.png`` is a histogram of Λδ with
passing and failing samples stacked and the nominal Λδ marked. The JSON object
has the keys ``file``, ``name``, ``samples``, ``seed``,
``block_size``, ``envelope`` {omega_min, omega_max, theta_min, theta_max, source},
``nominal`` {dal, passed, reason}, ``dal`` {mean, std, p01, p50, p99, min, max, count},
``failures``, ``fail_fraction``, ``fail_ci`` [lo, hi], ``reasons`` {reason: count} (every
reason of :data:`swash.analyses.reasons.SAMPLE`, zeros included) and ``sensitivity`` (the CSV rows as objects, in
ranking order), all in SI units.
"""


from .runner import tolerance
from .sampling import BLOCK, DISTRIBUTIONS, Plan, Variation, draw, histogram_edges, sample_columns
from .stats import CSV_COLUMNS, FieldSensitivity, ToleranceResult, wilson_interval

__all__ = [
    "BLOCK", "CSV_COLUMNS", "DISTRIBUTIONS", "FieldSensitivity", "Plan", "ToleranceResult",
    "Variation", "draw", "histogram_edges", "sample_columns", "tolerance", "wilson_interval",
]
