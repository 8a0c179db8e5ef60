"""The loop's linear model about a steady state (docs/model.md#the-linear-model).

x' = A x + B u, y = C x + D u in deviations from the steady state, from the system's exact partials
(:func:`swash.numerics.linear.linearize`): states theta, theta_dot, crankcase (and suction), inputs
the valve command, omega and suction (or inflow), outputs theta, crankcase, suction, displacement and
torque, all SI. The frequency response of the displacement per command, G(iω) = C (iωI − A)⁻¹ B + D,
is sampled over the loop's own frequencies (a decade below its slowest mode to a decade above its
fastest) for the Bode plot; MATLAB and numpy users get the matrices with their names.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ...model.loop import LoopSystem
from ...numerics.linear import StateSpace, linearize
from .steady import LoopState

BODE_POINTS = 400
DECADES = 1.0
"""The Bode plot reaches this many decades beyond the slowest and the fastest mode."""


@dataclass(frozen=True)
class LinearModel:
    """The state-space model at ``state``, and G(iω) of the displacement per command at ``frequency`` [rad/s]."""

    state_space: StateSpace
    state: LoopState
    outputs: np.ndarray
    frequency: np.ndarray
    response: np.ndarray

    @property
    def dc_gain(self) -> float:
        """d(displacement)/d(command) at ω = 0 [m³/rev per A or per m²]."""
        return float(self.state_space.dc_gain()[3, 0])

    def matrices(self) -> dict:
        """What loop.mat and loop.npz hold: A, B, C, D, the names, and the operating point (x0, u0, y0)."""
        ss = self.state_space
        return {"A": ss.A, "B": ss.B, "C": ss.C, "D": ss.D, "states": np.array(ss.states, dtype=object),
                "inputs": np.array(ss.inputs, dtype=object), "outputs": np.array(ss.outputs, dtype=object),
                "x0": np.asarray(self.state.y, dtype=float),
                "u0": np.array([float(self.state.inputs[name]) for name in ss.inputs]), "y0": self.outputs}

    def as_dict(self) -> dict:
        return self.state_space.as_dict() | {"x0": self.state.y.tolist(),
                                             "u0": [float(self.state.inputs[n]) for n in self.state_space.inputs],
                                             "y0": self.outputs.tolist(), "dc_gain": self.dc_gain}


def linear_model(system: LoopSystem, state: LoopState) -> LinearModel:
    """The linear model of the loop at the steady state (module doc)."""
    at = system.with_inputs(**{name: state.inputs[name] for name in system.inputs})
    ss = linearize(at, state.y)
    rates = np.abs(np.linalg.eigvals(ss.A))
    rates = rates[rates > 0.0]
    lo, hi = (np.log10(rates.min()) - DECADES, np.log10(rates.max()) + DECADES) if rates.size else (-2.0, 3.0)
    frequency = np.logspace(lo, hi, BODE_POINTS)
    response = ss.frequency_response(frequency)[:, ss.outputs.index("displacement"), 0]
    outputs = at.output(0.0, state.y[None, :], None)[0]
    return LinearModel(ss, state, outputs, frequency, response)
