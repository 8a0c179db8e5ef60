"""`stability_map` in the Python API: the two-parameter map of envelope verdicts and fold curves.

The envelope is `check`'s (:func:`swash.api.inputs.envelope`); the grid has 200 points per axis
by default; a map without an ω axis draws its fold curves at the envelope's omega_max unless
``fold_speed`` is given.
"""

from __future__ import annotations

from dataclasses import replace

from ..errors import InputError
from ..io import options
from ..io.spec import Spec
from ..model import Design
from ..model.parameters import PARAMETERS
from . import budget, defaults
from .inputs import (
    cut_note, design_of, envelope, given, in_design, in_domain, needs_crankcase, needs_spring, one_spec, source_of,
    speed,
)
from .notes import noted


@one_spec
def stability_map(spec: Spec | Design, x, y, grid: int | None = None, fold_speed=None, omega=None, theta=None):
    """The two-parameter map over axes ``x`` and ``y`` ("P:LO:HI" strings or Axis objects)."""
    from ..analyses.stability_map import MAX_GRID, Axis
    from ..analyses.stability_map import stability_map as make_map

    d = design_of(spec)
    xa = x if isinstance(x, Axis) else options.axis("--x", x)
    ya = y if isinstance(y, Axis) else options.axis("--y", y)
    cuts = {}
    for a, option, other in ((xa, "--x", ya), (ya, "--y", xa)):
        in_domain(option, a.param, a.lo, a.hi)
        cuts[option] = in_design(d, option, a.param, a.lo, a.hi, free=(other.param,))
        if a.param == "k" and not a.lo > 0.0:
            raise InputError(f"{option}: k must be > 0 (the envelope check needs a bias spring); got LO = {a.lo:g}")
        if not d.provides(PARAMETERS[a.param].needs):
            raise InputError(f"{option}: {a.param} needs a spec with a [{PARAMETERS[a.param].needs}] table")
    if xa.param == ya.param:
        raise InputError(f"--x and --y must name different parameters; both are {xa.param!r}")
    if {xa.param, ya.param} == {"lambda", "l"}:
        raise InputError("--x and --y: lambda and l both set the arm length (l = λ r); pair either of them with r instead")
    if "k" not in (xa.param, ya.param):
        needs_spring(d, "map", (xa.param, ya.param))
    needs_crankcase(d, "map", (xa.param, ya.param))
    grid = given(grid, defaults.MAP_GRID)
    if isinstance(grid, bool) or not isinstance(grid, int) or not 2 <= grid <= MAX_GRID:
        raise InputError(f"--grid must be an integer from 2 to {MAX_GRID}; got {grid}")
    budget.checks(grid * grid, d.has_gas, "--grid", f"a {grid} × {grid} grid of verdicts")
    env = envelope(spec, omega, theta)
    has_omega = "omega" in (xa.param, ya.param)
    w = speed(fold_speed, "--fold-speed")
    if has_omega and w is not None:
        raise InputError("--fold-speed sets the speed of a map without an omega axis; this map has one")
    if not has_omega:
        w = env.omega_max if w is None else w
        if not w > 0.0:
            raise InputError(f"--fold-speed must be positive (there are no folds at rest); got {w:g}")
    xa, ya = (Axis(a.param, cuts[o].lo, cuts[o].hi) for a, o in ((xa, "--x"), (ya, "--y")))
    result = replace(make_map(d, xa, ya, env, n=grid, omega=None if has_omega else w), source=source_of(spec),
                     cuts=(cuts["--x"].as_dict(), cuts["--y"].as_dict()))
    return noted(result, *(cut_note(o, a.param, cuts[o]) for a, o in ((xa, "--x"), (ya, "--y"))))
