"""What a periodic orbit costs before it is shot: the explicit steps of one period of the pulses.

DOP853 on y = (θ, θ') needs about STEPS_PER_RADIAN steps per radian of the plate's oscillation
(tolerance 1e-12), at most one step per 1/STABILITY of its fastest decay time (the stability
boundary of DOP853 on the negative real axis: a heavily damped plate, whose fast root −c/M2 is
far beyond the period's own scale), and KINK_STEPS a pulse for the dead centres and valve
events. Measured on the bundled compressor: 1,161 steps at 10 rpm (ω_n T = 312), 3,038 with
c = 1.2e4 N·m·s/rad at 6,000 rpm (T |λ| = 16,262). A period longer than ORBIT_STEPS steps is
not shot: the shooting would run for minutes to hours (its Newton iterations each integrate a
period), and a higher speed makes the period shorter.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from ..model import Design, inertia_M2, stiffness
from ..model.parameters import RPM

STEPS_PER_RADIAN = 4.0
STABILITY = 5.0
KINK_STEPS = 15.0
ORBIT_STEPS = 20_000
"""The most steps one period of a shot orbit may take (about 10 s per Newton iteration)."""
SWEEP_STEPS = 1_000_000
"""The most steps a sweep's orbits may take together (each point about two periods)."""
PERIODS_PER_POINT = 2.0


@dataclass(frozen=True)
class ShootingCost:
    """Steps of one period at (ω, θ*), and what sets them."""

    omega: float
    period: float
    steps: float
    why: str

    def message(self, budget: float, count: float = 1.0, what: str = "one period of the pulses",
                option: str = "--omega") -> str:
        """Why it is not shot, with the speed that would bring it within ``budget`` (steps go as 1/ω)."""
        faster = self.omega * count * self.steps / budget
        return (f"not shot: {what} at {self.omega / RPM:.6g} rpm ({self.period:.3g} s a period) would take about "
                f"{count * self.steps:.2g} integration steps ({self.why}); at most {budget:.2g} finish in reasonable "
                f"time: a higher {option} (about {faster / RPM:.3g} rpm or more) shortens the period")


def shooting_cost(d: Design, omega: float, theta: float) -> ShootingCost:
    """The steps of one period of the pulses about the averaged equilibrium θ* (module doc)."""
    period = 2.0 * math.pi / (d.n * omega)
    m2, k = inertia_M2(theta, d), max(float(stiffness(theta, omega, d)), 0.0)
    disc = d.c * d.c - 4.0 * m2 * k
    natural = math.sqrt(k / m2)
    fast = (d.c + math.sqrt(disc)) / (2.0 * m2) if disc > 0.0 else 0.0
    oscillation, decay = STEPS_PER_RADIAN * natural * period, fast * period / STABILITY
    if decay > oscillation:
        why = (f"the plate's fast decay of {fast:.3g} 1/s (c = {d.c:.3g} N·m·s/rad) holds each explicit step below "
               f"{STABILITY / fast:.2g} s")
    else:
        why = f"{natural * period / (2.0 * math.pi):.3g} oscillations of the plate at {natural / (2.0 * math.pi):.3g} Hz"
    return ShootingCost(omega, period, KINK_STEPS + max(oscillation, decay), why)
