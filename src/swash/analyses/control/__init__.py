"""The control curve: the crankcase pressure that holds each swash angle, and its verdict.

With the averaged gas moment (docs/model.md#gas-forces) the equilibrium is linear in the
crankcase pressure Pc, so the pressure that holds θ at speed ω is explicit:

    Pc(θ; ω) = P*(θ) − q(θ) [ω² G(θ) + k (θ − θ̄) − M],   q(θ) = cos²θ / (n a r)

with P* the balance pressure and G the centrifugal term (``centrifugal_G``). Write it
Pc = c(θ) + w e(θ) with w = ω², c = P* − q (k (θ − θ̄) − M) and e = −q G; then the slope
dPc/dθ = a(θ) + w b(θ), a = c', b = e', is affine in w as well. The equilibrium is stable
under constant Pc where dPc/dθ < 0 (f_θ = −n a r sec²θ dPc/dθ); an extremum of Pc(θ) is a
fold (the stroke jumps, a hysteresis band opens); a Pc outside [Ps, Pd] is unreachable.

The verdict over the speeds [ω_min, ω_max] and the window [θ_lo, θ_hi]. For each θ the
conditions a + w b < 0, c + w e ≤ Pd and c + w e ≥ Ps are affine in w, so the worst of
them over the window (a maximum of affine functions) is convex in w and the speeds at which
all hold form one interval. Hence: the design is controllable iff it is good at ω_min
(checked exactly: the largest slope over the window sits at an end, at the corner or where
d²Pc/dθ² = 0; the extreme Pc at an end, the corner or a fold) and the first speed at which it
fails lies above ω_max. Starting from a good ω_min, at each θ the condition that breaks first
breaks at a closed-form w:

    fold:        w_f(θ) = −a/b  where b > 0      (dPc/dθ reaches 0)
    above Pd:    w_d(θ) = (Pd − c)/e  where e > 0
    below Ps:    w_s(θ) = (Ps − c)/e  where e < 0

and the first failing speed is ω* = sqrt(min over θ of those), a one-dimensional minimum:
at a window edge, at the corner θ_nf (the no-flow angle, where the slope of P* jumps and the
one-sided values count), or at an interior stationary point, where for the fold
(w_f)' ∝ a'b − ab' = 0 (there dPc/dθ = d²Pc/dθ² = 0: a fold pair is born) and for the
bounds c'e + (P − c)e' = 0. The stationary points are bracketed on a grid of each smooth
piece and refined by bracketed Newton (``numerics.roots.bracketed_roots``) with exact θ-derivatives (P* up
to the third from ``balance_pressure``), so ω* is located to rounding, far inside 1e-9 relative. On the flow
side of θ_nf the second derivative of P* grows like (θ − θ_nf)^(−1/2); the one-sided slope
there is extrapolated from three points (Richardson in √ε, to about 1e-11 relative).
"""

from .curve import CURVE, GRID, Curve, Fold, Plant, Span, curve_at
from .verdict import ControlResult, Failure, control_curve, failure_words

__all__ = ["CURVE", "GRID", "ControlResult", "Curve", "Failure", "Fold", "Plant", "Span", "control_curve",
           "curve_at", "failure_words"]
