"""The Python API: every analysis as one function, and the one place where defaults are resolved.

Each function takes loaded specs (:func:`load_spec`) or model Designs, and values in SI or
as strings with units (``omega="3000rpm"``, ``theta="0deg:30deg"``). It fills what is not
given from the spec's own tables ([operating], [sweep], [stops]) and then from the
defaults, checks every value against the parameter registry, and returns a result whose
``as_dict()`` is exactly the document the matching command prints with ``--json``.
Bad input raises :class:`swash.errors.InputError` naming the option (``--omega``) or the
spec table it came from (``[sweep] range``).
"""

from __future__ import annotations

import contextlib
import functools
import math
from dataclasses import replace
from pathlib import Path

from ..analyses.results import Source
from ..errors import InputError
from ..io.spec import Spec
from ..io.spec_files import load_spec
from ..model import Design
from ..model.parameters import DEFAULT_OMEGA_MAX, PARAMETERS, SWEEPABLE, default_range, theta_limit
from .control import control  # the modules and their functions share names: bind the functions
from .cycle import cycle
from .loop import loop
from .periodic import periodic
from .report import report

__all__ = ["bifurcate", "check", "control", "convert", "cycle", "dal", "envelope", "load_spec", "loop", "periodic", "report",
           "simulate", "stability_map", "tolerance"]

NEEDS_SPRING = "`k` must be positive for {command}: the envelope check follows the branch the bias spring sets; got k = {k:g}"


# -- inputs ------------------------------------------------------------------------------

@contextlib.contextmanager
def _about(spec):
    """Errors about one spec name its file."""
    try:
        yield
    except InputError as exc:
        where = spec.source if isinstance(spec, Spec) else None
        if where and not str(exc).startswith(where):
            raise InputError(f"{where}: {exc}") from None
        raise


def _one_spec(function):
    """The analysis of one spec: its input errors name the spec's file."""

    @functools.wraps(function)
    def run(spec, *args, **kwargs):
        with _about(spec):
            return function(spec, *args, **kwargs)

    return run


def _design(item: Spec | Design) -> Design:
    return item.to_design() if isinstance(item, Spec) else item


def _source(item: Spec | Design) -> Source:
    return Source(item.source, item.name) if isinstance(item, Spec) else Source()


def _value(value, option: str, dimension: str) -> float | None:
    """An option's value in SI: None, a number, or a string with a unit."""
    if value is None:
        return None
    if isinstance(value, str):
        from ..io import options

        return options.quantity(option, value, dimension)
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
        raise InputError(f"{option} must be a finite number; got {value!r}")
    return float(value)


def _span(value, option: str, dimension: str) -> tuple[float, float] | None:
    """A range ``LO:HI`` in SI: None, a string, or a pair of numbers or strings."""
    if value is None:
        return None
    if isinstance(value, str):
        from ..io import options

        return options.span(option, value, dimension)
    lo, hi = value
    return _value(lo, option, dimension), _value(hi, option, dimension)


def _in_domain(option: str, name: str, lo: float, hi: float) -> tuple[float, float]:
    """A range of parameter ``name`` that lies in its physical domain (registry), LO < HI."""
    if not (math.isfinite(lo) and math.isfinite(hi) and lo < hi):
        raise InputError(f"{option} must be finite with START < STOP; got {lo:.6g}:{hi:.6g}")
    for end, v in (("START", lo), ("STOP", hi)):
        problem = PARAMETERS[name].problem(v)
        if problem is not None:
            raise InputError(f"{option}: {name} {problem} ({end})")
    return lo, hi


def _speed(value, option: str) -> float | None:
    w = _value(value, option, "angular_speed")
    if w is not None:
        problem = PARAMETERS["omega"].problem(w)
        if problem is not None:
            raise InputError(f"{option} {problem}")
    return w


def _gas_design(item, needs_gas: str) -> Design:
    """The Design of a loaded spec or Design that has a [gas] table (else ``needs_gas`` is the error)."""
    if not isinstance(item, (Spec, Design)):
        raise InputError(f"expected a loaded spec or a Design; got {type(item).__name__}")
    d = _design(item)
    if not d.has_gas:
        raise InputError(needs_gas)
    return d


def _operating_speed(item, omega: float | None) -> tuple[float, str]:
    """The speed of one operating point and where it came from: the option, else the spec's
    [operating] omega_max, else 1,500 rpm."""
    operating = item.operating if isinstance(item, Spec) else None
    if omega is not None:
        return omega, "option"
    if operating is not None and operating.omega_max is not None:
        return operating.omega_max, "spec"
    return DEFAULT_OMEGA_MAX, "default"


def _pressure(value, option: str) -> float | None:
    """A crankcase pressure in SI, checked against the registry: None, a number, or a string with a unit."""
    pc = _value(value, option, "pressure")
    if pc is not None:
        problem = PARAMETERS["crankcase"].problem(pc)
        if problem is not None:
            raise InputError(f"{option} {problem} (an absolute pressure, e.g. 6.5bar)")
    return pc


def _needs_crankcase(design: Design, command: str, swept: tuple[str, ...] = ()) -> None:
    """Every equilibrium with a gas cycle needs the crankcase pressure, unless it is swept."""
    if design.has_gas and design.crankcase is None and "crankcase" not in swept:
        raise InputError(f"`gas.crankcase` is needed for {command}: the crankcase pressure sets the gas moment on the "
                         "plate; give it in the spec's [gas] table" + (" or sweep it" if command in ("bifurcate", "map")
                                                                     else ""))


def _in_model(design: Design, option: str, lo: float, hi: float) -> None:
    """An angle window inside the design's range (0 to 89.9° with a gas cycle)."""
    low, high = design.theta_range
    if design.has_gas and lo < low:
        raise InputError(f"{option} must not go below 0 deg with [gas]: the cycle holds for 0 <= theta < 90 deg "
                         f"(the pistons never pass top dead centre); got {math.degrees(lo):.6g} deg")


def _needs_spring(design: Design, command: str, swept: tuple[str, ...] = ()) -> None:
    """The envelope check follows the branch from rest at θs: it needs a spring, and θs = θ̄ + M/k in the model
    (with a gas cycle θs solves N(θs) = 0, and a design without one fails the check with ``no_rest``)."""
    if not design.k > 0:
        raise InputError(NEEDS_SPRING.format(command=command, k=design.k))
    _needs_crankcase(design, command, swept)
    if design.has_gas:
        return
    rest, limit = design.theta_bar + design.moment / design.k, theta_limit(design.has_followers)
    if not abs(rest) < limit:
        raise InputError(f"the moment M = {design.moment:g} N*m over the spring k = {design.k:g} N*m/rad puts the "
                         f"plate at rest at θ̄ + M/k = {math.degrees(rest):.4g} deg, beyond the model's "
                         f"±{math.degrees(limit):.4g} deg: no operating branch for {command} to follow")


def _bounds(option, operating, name: str, default: tuple[float, float]):
    """One pair of bounds: the option's, else the spec table's (each end falling back), else the default."""
    if option is not None:
        return tuple(option), "options"
    lo, hi = (getattr(operating, f"{name}_{end}", None) for end in ("min", "max"))
    if lo is None and hi is None:
        return default, "default"
    return (default[0] if lo is None else lo, default[1] if hi is None else hi), "spec"


def envelope(spec: Spec | Design, omega=None, theta=None):
    """The operating envelope: each bound from the options, else the spec's [operating] table, else
    the defaults (0 to 1,500 rpm, 0° to 30°); ``source`` says which were used."""
    from ..analyses.envelope import DEFAULT_ENVELOPE, Envelope

    operating = spec.operating if isinstance(spec, Spec) else None
    w_lo, w_hi, t_lo, t_hi = DEFAULT_ENVELOPE
    (w_lo, w_hi), src_w = _bounds(_span(omega, "--omega", "angular_speed"), operating, "omega", (w_lo, w_hi))
    (t_lo, t_hi), src_t = _bounds(_span(theta, "--theta", "angle"), operating, "theta", (t_lo, t_hi))
    where = {"options": "--omega", "spec": "[operating] omega_min/omega_max"}.get(src_w, "the default speeds")
    if not (0.0 <= w_lo < w_hi and PARAMETERS["omega"].contains(w_hi)):
        raise InputError(f"{where}: the speed range must satisfy 0 <= omega_min < omega_max <= 1e6 rad/s; "
                         f"got {w_lo:.6g}:{w_hi:.6g} rad/s")
    where = {"options": "--theta", "spec": "[operating] theta_min/theta_max"}.get(src_t, "the default angles")
    if not (-math.pi / 2 < t_lo < t_hi < math.pi / 2):
        raise InputError(f"{where}: the angle window must lie strictly inside ±90 deg with theta_min < theta_max; "
                         f"got {math.degrees(t_lo):.6g}:{math.degrees(t_hi):.6g} deg")
    _in_model(_design(spec), where, t_lo, t_hi)
    return Envelope(w_lo, w_hi, t_lo, t_hi, f"omega: {src_w}, theta: {src_t}")


# -- the analyses ------------------------------------------------------------------------

@_one_spec
def dal(spec: Spec | Design, lambdas: list[float] | None = None) -> list:
    """Λ0, Λ1, Λδ, Cδ, Kδ, ν (eqs. 12-13) at the design's λ, or at each of ``lambdas`` (DalRow results)."""
    from ..analyses.dal import dal_rows

    if lambdas is not None:
        for lam in lambdas:
            problem = PARAMETERS["lambda"].problem(lam)
            if problem is not None:
                raise InputError(f"--lambda: λ {problem}")
    return dal_rows(_design(spec), lambdas, _source(spec), spec.lam if isinstance(spec, Spec) else None)


@_one_spec
def convert(spec: Spec | Design, to_delta: int, target_dal: float | None = None):
    """Equivalent designs under constraint ``to_delta`` (eq. 18), c, k and M scaled by A_new/A_old."""
    from ..analyses.convert import equivalent_designs

    if to_delta not in (0, 1):
        raise InputError(f"--to-delta must be 0 or 1; got {to_delta}")
    if target_dal is not None and not (isinstance(target_dal, (int, float)) and math.isfinite(target_dal)
                                       and 0.0 < target_dal <= 1e6):
        raise InputError(f"--target-dal must be positive and at most 1e6; got {target_dal}")
    return equivalent_designs(_design(spec), to_delta, target_dal, _source(spec))


@_one_spec
def bifurcate(spec: Spec | Design, param: str | None = None, range=None, theta=None, omega=None):
    """The bifurcation diagram in ``param``: options first, then the spec's [sweep] table, then defaults.

    Defaults: ω from 0 to the spec's omega_max (1,500 rpm without one); θ̄ over ±89°; other
    parameters from 0 to twice the design's value; θ over ±180° (±89.9° with followers).
    """
    from ..analyses.bifurcation import trace_equilibria

    d = _design(spec)
    sweep = spec.sweep if isinstance(spec, Spec) else None
    name = param or (sweep.param if sweep else None)
    if name is None:
        raise InputError("give --param (the spec has no [sweep] table)")
    if name not in SWEEPABLE:
        raise InputError(f"--param must be one of {', '.join(SWEEPABLE)}; got {name!r}")
    if not d.provides(PARAMETERS[name].needs):
        raise InputError(f"--param {name} needs a spec with a [{PARAMETERS[name].needs}] table")
    same = sweep is not None and sweep.param == name
    p_where, p_range = ("--range", _span(range, "--range", PARAMETERS[name].dimension)) if range is not None else (
        "[sweep] range", sweep.range if same else None)
    t_where, t_range = ("--theta", _span(theta, "--theta", "angle")) if theta is not None else (
        "[sweep] theta_range", sweep.theta if sweep else None)
    w = _speed(omega, "--omega") if omega is not None else (sweep.omega if sweep else None)
    if name != "omega" and w is None:
        raise InputError(f"--omega is needed to sweep {name} (the fixed shaft speed; or `omega` in the spec's "
                         "[sweep] table)")
    if name == "omega" and omega is not None:
        raise InputError("--omega is the fixed speed of a non-omega sweep; give the speed range with --range")
    if p_range is None:
        omega_max = spec.operating.omega_max if isinstance(spec, Spec) and spec.operating else None
        try:
            p_range = default_range(name, _parameter_value(d, name), omega_max)
        except ValueError as exc:
            raise InputError(f"--range is needed to sweep {name}: {exc}") from None
    p_range = _in_domain(p_where, name, *p_range)
    _needs_crankcase(d, "bifurcate", (name,))
    low, high = d.theta_range
    t_range = t_range or (low, high)
    _in_model(d, t_where, *t_range)
    if not (t_range[0] < t_range[1] and low - 1e-12 <= t_range[0] and t_range[1] <= high + 1e-12):
        allowed = (f"{math.degrees(low):.3g} deg..{math.degrees(high):.3g} deg"
                   + (" with [gas]" if d.has_gas else " with followers" if d.has_followers else ""))
        raise InputError(f"{t_where} must lie within {allowed} with START < STOP; "
                         f"got {math.degrees(t_range[0]):.6g}:{math.degrees(t_range[1]):.6g} deg")
    return replace(trace_equilibria(d, name, p_range, t_range, w), source=_source(spec))


def _parameter_value(d: Design, name: str) -> float:
    return d.lam if name == "lambda" else float(getattr(d, name, 0.0))


def check(specs, omega=None, theta=None, suggest: bool = False, suggest_dir: str | Path | None = None) -> list:
    """The envelope check of each spec (vectorised over specs sharing an envelope).

    With ``suggest``, each failing design gets the smallest k, the nearest λ and θ̄ that pass;
    with ``suggest_dir`` too, they are written there as ready specs carrying the envelope.
    """
    from ..analyses.check import CheckReport
    from ..analyses.check import check as run_check

    items = specs if isinstance(specs, (list, tuple)) else [specs]
    envs = []
    for s in items:
        with _about(s):
            envs.append(envelope(s, omega, theta))
            _needs_spring(_design(s), "check")
    results = [None] * len(items)
    keys = [(e, _design(s).has_gas) for s, e in zip(items, envs)]
    for key in dict.fromkeys(keys):  # one vectorised check per distinct envelope (with or without gas)
        idx = [i for i, k in enumerate(keys) if k == key]
        for i, res in zip(idx, run_check([_design(items[i]) for i in idx], key[0])):
            results[i] = res
    reports = [CheckReport(env, res, None, _source(s)) for s, env, res in zip(items, envs, results)]
    if suggest:
        from .suggest import suggestions

        reports = suggestions(items, reports, suggest_dir)
    return reports


@_one_spec
def stability_map(spec: Spec | Design, x, y, grid: int = 200, fold_speed=None, omega=None, theta=None):
    """The two-parameter map over axes ``x`` and ``y`` ("P:LO:HI" strings or Axis objects)."""
    from ..analyses.stability_map import MAX_GRID, Axis
    from ..analyses.stability_map import stability_map as make_map
    from ..io import options

    d = _design(spec)
    xa = x if isinstance(x, Axis) else options.axis("--x", x)
    ya = y if isinstance(y, Axis) else options.axis("--y", y)
    for a, option in ((xa, "--x"), (ya, "--y")):
        _in_domain(option, a.param, a.lo, a.hi)
        if a.param == "k" and not a.lo > 0.0:
            raise InputError(f"{option}: k must be > 0 (the envelope check needs a bias spring); got LO = {a.lo:g}")
        if not d.provides(PARAMETERS[a.param].needs):
            raise InputError(f"{option}: {a.param} needs a spec with a [{PARAMETERS[a.param].needs}] table")
    if xa.param == ya.param:
        raise InputError(f"--x and --y must name different parameters; both are {xa.param!r}")
    if {xa.param, ya.param} == {"lambda", "l"}:
        raise InputError("--x and --y: lambda and l both set the arm length (l = λ r); pair either of them with r instead")
    if "k" not in (xa.param, ya.param):
        _needs_spring(d, "map", (xa.param, ya.param))
    _needs_crankcase(d, "map", (xa.param, ya.param))
    if isinstance(grid, bool) or not isinstance(grid, int) or not 2 <= grid <= MAX_GRID:
        raise InputError(f"--grid must be an integer from 2 to {MAX_GRID}; got {grid}")
    env = envelope(spec, omega, theta)
    has_omega = "omega" in (xa.param, ya.param)
    w = _speed(fold_speed, "--fold-speed")
    if has_omega and w is not None:
        raise InputError("--fold-speed sets the speed of a map without an omega axis; this map has one")
    if not has_omega:
        w = env.omega_max if w is None else w
        if not w > 0.0:
            raise InputError(f"--fold-speed must be positive (there are no folds at rest); got {w:g}")
    return replace(make_map(d, xa, ya, env, n=grid, omega=None if has_omega else w), source=_source(spec))


def tolerance(specs, vary, samples: int = 10_000, seed: int = 0, omega=None, theta=None,
              distribution: str = "normal", workers: int = 1, scheduler: str | None = None, progress=None):
    """The Monte Carlo over manufacturing tolerances (``vary``: "FIELD=SPREAD" strings or Variations).

    One spec gives one result; a list of specs gives a list, every input checked before any
    run. ``progress(done, total)`` counts samples over all specs.
    """
    from ..analyses.tolerance import Variation
    from ..analyses.tolerance import tolerance as run
    from ..io import options

    items = specs if isinstance(specs, (list, tuple)) else [specs]
    for value, option, low in ((samples, "--samples", 1), (seed, "--seed", 0), (workers, "--workers", 1)):
        if isinstance(value, bool) or not isinstance(value, int) or value < low:
            raise InputError(f"{option} must be an integer >= {low}; got {value!r}")
    if scheduler is not None and workers != 1:
        raise InputError("give --workers (local processes) or --scheduler (a Dask cluster), not both")
    texts = [vary] if isinstance(vary, (str, Variation)) else list(vary)
    jobs = []
    for spec in items:
        with _about(spec):
            d = _design(spec)
            env = envelope(spec, omega, theta)
            if texts and all(isinstance(v, Variation) for v in texts):
                found = tuple(texts)
            else:
                found = options.variations([str(v) for v in texts], d, distribution)
            _needs_spring(d, "tolerance")
        jobs.append((spec, d, found, env))
    results = []
    for i, (spec, d, found, env) in enumerate(jobs):
        done = i * samples
        step = None if progress is None else (lambda n, _total, done=done: progress(done + n, samples * len(jobs)))
        result = run(d, found, env, samples, seed, workers=workers, scheduler=scheduler, progress=step)
        results.append(replace(result, source=_source(spec)))
    return results if isinstance(specs, (list, tuple)) else results[0]


def simulate(specs, omega=None, *, profile=None, ramp_time=None, t_end=None, theta0=None, theta_dot0: float = 0.0,
             rtol: float = 1e-8, atol: float = 1e-10, samples: int = 2001, progress=None, forcing=None, phi0=None):
    """Time simulations (see `swash simulate`): ``omega`` a speed ("3000rpm") or a ramp ("0rpm:6000rpm"),
    or ``profile`` a SpeedProfile or a CSV file of t [s] and rpm. With [gas], ``forcing`` is "cycle"
    (the default: the cylinders' pulses) or "averaged", and ``phi0`` the shaft angle at t = 0."""
    from .simulation import run_simulation

    items = specs if isinstance(specs, (list, tuple)) else [specs]
    return run_simulation(items, [_design(s) for s in items], [_source(s) for s in items], omega=omega,
                          profile=profile, ramp_time=ramp_time, t_end=t_end, theta0=theta0, theta_dot0=theta_dot0,
                          rtol=rtol, atol=atol, samples=samples, progress=progress, forcing=forcing, phi0=phi0)
