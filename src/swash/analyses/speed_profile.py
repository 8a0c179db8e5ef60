"""The shaft speed ω(t) of a simulation: constant, a linear ramp, or a table."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..model.units import RPM


@dataclass(frozen=True)
class SpeedProfile:
    """ω(t): constant, a linear ramp, or a table interpolated linearly (held at its ends)."""

    t: np.ndarray
    omega: np.ndarray
    description: str

    @classmethod
    def constant(cls, omega: float) -> SpeedProfile:
        return cls(np.array([0.0]), np.array([float(omega)]), f"constant {omega / RPM:.6g} rpm")

    @classmethod
    def ramp(cls, omega0: float, omega1: float, duration: float) -> SpeedProfile:
        rpm = 1.0 / RPM
        text = f"ramp {omega0 * rpm:.6g} to {omega1 * rpm:.6g} rpm over {duration:.6g} s"
        return cls(np.array([0.0, float(duration)]), np.array([float(omega0), float(omega1)]), text)

    @classmethod
    def table(cls, t, omega, source: str) -> SpeedProfile:
        return cls(np.asarray(t, float), np.asarray(omega, float), f"profile {source}")

    def __call__(self, t):
        return np.interp(t, self.t, self.omega)

    def rate(self, t):
        """dω/dt: the slope of the segment t lies on (0 before the first and after the last point)."""
        t = np.asarray(t, dtype=float)
        if len(self.t) < 2:
            return np.zeros_like(t)
        slopes = np.diff(self.omega) / np.diff(self.t)
        seg = np.searchsorted(self.t, t, side="right") - 1
        inside = (seg >= 0) & (seg < len(slopes))
        return np.where(inside, slopes[np.clip(seg, 0, len(slopes) - 1)], 0.0)

    def angle(self, t):
        """φ(t) − φ(0) = ∫₀ᵗ ω ds: the shaft angle turned since t = 0 (rad), exact for the
        piecewise-linear profile (ω held before its first and after its last point)."""
        t = np.asarray(t, dtype=float)
        if len(self.t) < 2:
            return self.omega[0] * t
        return self._antiderivative(t) - self._antiderivative(np.zeros(()))

    def _antiderivative(self, t):
        """∫ ω from the first knot to t (negative before it)."""
        knots, w = self.t, self.omega
        at_knots = np.concatenate([[0.0], np.cumsum(0.5 * (w[1:] + w[:-1]) * np.diff(knots))])
        seg = np.clip(np.searchsorted(knots, t, side="right") - 1, 0, len(knots) - 1)
        dt = t - knots[seg]
        area = at_knots[seg] + w[seg] * dt + 0.5 * self.rate(t) * dt * dt  # rate is 0 outside the table
        return np.where(t < knots[0], w[0] * (t - knots[0]), area)

    @property
    def constant_speed(self) -> bool:
        return bool(np.all(self.omega == self.omega[0]))

    @property
    def end(self) -> float:
        """Time after which ω no longer changes."""
        return float(self.t[-1])

    @property
    def final(self) -> float:
        return float(self.omega[-1])
