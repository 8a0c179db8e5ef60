"""The figure of a tolerance study (tolerance.png): the histogram of Λδ, passing and failing stacked."""

from __future__ import annotations

import math

import numpy as np

from ..analyses.reasons import NON_PHYSICAL_SAMPLE
from ..analyses.tolerance import ToleranceResult
from ..analyses.tolerance.stats import FINE_BINS
from .common import figure, plain

PLOT_BARS = 60
"""At most this many bars in tolerance.png."""


def plot_histogram(result: ToleranceResult, title: str):
    """tolerance.png: Λδ of passing and failing samples stacked, the nominal design marked."""
    fig = figure(figsize=(8.0, 5.0), layout="constrained")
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
    non_phys = result.reasons.get(NON_PHYSICAL_SAMPLE, 0)
    note += f"; {non_phys} non-physical not shown" if non_phys else ""
    ax.set_title(f"{plain(title)}: {result.samples:,} samples, {100 * result.fail_fraction:.3g} % fail{note}", fontsize=10)
    ax.legend(fontsize=8, loc="best")
    return fig
