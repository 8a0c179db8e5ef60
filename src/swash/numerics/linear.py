"""Linear models of a system (:mod:`.system`) about a steady state, and their modes.

x' = A x + B u, y = C x + D u in deviations from the steady state: A = ∂f/∂y, B = ∂f/∂u of the
system's inputs; C, D from its named outputs (``output_jac``, ``output_dfdu``) or, without them,
the states themselves (C = I, D = 0). The modes of A: eigenvalues with their damping ratio
ζ = −Re λ / |λ|, natural frequency |λ| and time constant 1/|Re λ|.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from .system import derivative_in_inputs, evaluate, inputs_of


@dataclass(frozen=True)
class StateSpace:
    """A, B, C, D with the names of their states, inputs and outputs (SI)."""

    A: np.ndarray
    B: np.ndarray
    C: np.ndarray
    D: np.ndarray
    states: tuple[str, ...]
    inputs: tuple[str, ...]
    outputs: tuple[str, ...]

    def as_dict(self) -> dict:
        return {"states": list(self.states), "inputs": list(self.inputs), "outputs": list(self.outputs),
                "A": self.A.tolist(), "B": self.B.tolist(), "C": self.C.tolist(), "D": self.D.tolist()}

    def frequency_response(self, omega: np.ndarray) -> np.ndarray:
        """G(iω) = C (iω I − A)⁻¹ B + D, shape (len(ω), outputs, inputs)."""
        n = self.A.shape[0]
        eye = np.eye(n)
        return np.array([self.C @ np.linalg.solve(1j * w * eye - self.A, self.B) + self.D for w in np.atleast_1d(omega)])

    def dc_gain(self) -> np.ndarray:
        """G(0) = D − C A⁻¹ B (outputs, inputs)."""
        return self.D - self.C @ np.linalg.solve(self.A, self.B)


@dataclass(frozen=True)
class Mode:
    """One eigenvalue λ of A with its damping ratio, natural frequency [rad/s] and time constant [s]."""

    eigenvalue: complex
    damping_ratio: float
    natural_frequency: float
    time_constant: float | None

    def as_dict(self) -> dict:
        return {"eigenvalue": [self.eigenvalue.real, self.eigenvalue.imag], "damping_ratio": self.damping_ratio,
                "natural_frequency": self.natural_frequency, "time_constant": self.time_constant}


def modes(A: np.ndarray) -> list[Mode]:
    """The eigenvalues of A, slowest (largest real part) first, each with ζ, |λ| and 1/|Re λ|."""
    out = []
    for lam in sorted(np.linalg.eigvals(np.asarray(A, dtype=float)).astype(complex), key=lambda v: (-v.real, v.imag)):
        size = abs(lam)
        zeta = -lam.real / size if size > 0.0 else 1.0
        out.append(Mode(complex(lam), float(zeta), float(size), 1.0 / abs(lam.real) if lam.real != 0.0 else None))
    return out


def linearize(system: Any, y: np.ndarray, row: int = 0, t: float = 0.0) -> StateSpace:
    """The state-space model of one row about the state y (module doc)."""
    y = np.asarray(y, dtype=float)
    _, A = evaluate(system, y, row, t)
    B = derivative_in_inputs(system, y, row, t)
    tt, yy, idx = np.array([t]), y[None, :], np.array([row])
    names = tuple(getattr(system, "outputs", ()))
    if names:
        C = np.asarray(system.output_jac(tt, yy, idx), dtype=float)[0]
        D = np.asarray(system.output_dfdu(tt, yy, idx), dtype=float)[0]
    else:
        names, C, D = tuple(system.states), np.eye(len(y)), np.zeros((len(y), B.shape[1]))
    return StateSpace(A, B, C, D, tuple(system.states), inputs_of(system), names)
