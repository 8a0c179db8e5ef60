"""Every reason swash gives why a design fails, in one table: the code scripts read in JSON and CSV, and
what it means.

A check (:mod:`.check`) and each sample of a tolerance study judge the plate's equilibria over the
envelope; a control curve (:mod:`.control`) judges the crankcase pressure the valve must hold; a map cell
or a tolerance sample whose fields together leave the physical domain is non-physical.
"""

from __future__ import annotations

REASONS: dict[str, str] = {
    "fold": "the branch folds: the plate's equilibrium (check) or the control curve's stroke (control) jumps",
    "loses_stability": "the operating equilibrium meets a branch point and loses stability",
    "leaves_window": "the operating equilibrium leaves the θ window on the way up in speed",
    "outside_window": "the operating equilibrium starts outside the θ window at the lowest speed",
    "no_rest": "the gas and the spring hold the plate at no angle of the model's range at rest (it would sit "
               "on a stroke limit)",
    "unreachable": "the crankcase pressure the curve needs lies outside [Ps, Pd]",
    "band_unreachable": "with dry friction an edge of the band Pc ± ΔPc lies outside [Ps, Pd]",
    "non-physical": "a tolerance sample whose fields together leave the physical domain",
    "non_physical": "a map cell whose fields together leave the physical domain",
}
"""Code → meaning. The map's cells spell non-physical ``non_physical`` and the tolerance study's counts
``non-physical``; both are documented and kept for the scripts that read them."""

CHECK = ("fold", "loses_stability", "leaves_window", "outside_window", "no_rest")
"""Why a design fails the envelope check."""
CONTROL = ("fold", "unreachable", "band_unreachable")
"""Why a design is not controllable."""
SAMPLE = (*CHECK, "non-physical")
"""Why a tolerance sample fails."""
CELL = (*CHECK, "non_physical")
"""Why a map cell fails."""
NON_PHYSICAL_SAMPLE, NON_PHYSICAL_CELL = SAMPLE[-1], CELL[-1]
