"""The stroke stops in the steady analyses: where the plate rests on a stop instead of an equilibrium.

Along the operating branch θ moves monotonically with ω up to its first event (docs/model.md#envelope-check),
and at a stop θ_s there is one speed at which an equilibrium sits on it (ω² = N(θ_s)/G(θ_s)): so once
the branch passes a stop the net moment presses the plate onto it at every higher speed, and where
the branch starts beyond a stop the plate rests there until the branch comes inside. The plate's
angle is the branch's clipped to [θ_min, θ_max] of the stops, and an event of the branch (a fold, a
loss of stability, a window edge) beyond a stop is never felt: the plate is resting on the stop then.
"""

from __future__ import annotations

import math
from dataclasses import replace

from .check import CheckResult

Stops = tuple[float, float]
"""(θ_min, θ_max) of the spec's [stops], ±inf for a missing one."""


def _beyond(theta: float | None, stops: Stops) -> bool:
    return theta is not None and not stops[0] <= theta <= stops[1]


def _clip(theta: float | None, stops: Stops) -> float | None:
    return None if theta is None else min(max(theta, stops[0]), stops[1])


def on_stops(result: CheckResult, stops: Stops | None, window: tuple[float, float]) -> CheckResult:
    """The check's result with the plate resting on the stops (module doc); unchanged without stops."""
    if stops is None or not (math.isfinite(stops[0]) or math.isfinite(stops[1])):
        return result
    r = replace(result, theta_at_min=_clip(result.theta_at_min, stops), theta_at_max=_clip(result.theta_at_max, stops))
    if _beyond(r.critical_theta, stops):  # the branch's end is never felt: the plate is on a stop by then
        r = replace(r, critical_type=None, critical_speed=None, critical_theta=None, margin=None, return_speed=None)
    if r.reason in ("fold", "loses_stability", "leaves_window") and _beyond(r.fail_theta, stops):
        r = replace(r, passed=True, reason=None, fail_speed=None, fail_theta=None)
    elif r.reason == "outside_window" and r.theta_at_min is not None and window[0] <= r.theta_at_min <= window[1] \
            and r.theta_at_max is not None and window[0] <= r.theta_at_max <= window[1] and r.critical_speed is None:
        r = replace(r, passed=True, reason=None, fail_speed=None, fail_theta=None)  # held inside by a stop
    return r


def resting_stop(theta: float, stops: Stops | None) -> float | None:
    """The stop the plate rests on when the equilibrium θ lies beyond it, else None."""
    if stops is None or not _beyond(theta, stops):
        return None
    return _clip(theta, stops)
