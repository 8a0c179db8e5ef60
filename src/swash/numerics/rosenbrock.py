"""Vectorised RODAS4 Rosenbrock stepper for batches of small stiff systems.

RODAS (Hairer & Wanner, Solving ODEs II, 2nd ed., Sect. IV.7 and Chap. VI): six
stages, order 4 with an embedded order-3 solution, L-stable and stiffly
accurate, with an order-3 continuous extension.  It is written in the
transformed form of the book's code ``rodas.f`` (no products with the
Jacobian): for each stage i, with W = I / (h GAMMA) - J,

    W u_i = f(t + ALPHA_i h, y + sum_j A_ij u_j) + sum_j C_ij u_j / h + GAMMA_I_i h f_t,

    y_new = y + sum_j M_j u_j,  err = u_6 (y_new minus the embedded solution).

Every trajectory (row) is independent, as in :mod:`swash.numerics.integrate`:

- ``fun(t, y, idx)`` gets times (j,), states (j, d) and trajectory indices
  (j,) of active rows and returns (j, d); ``jac(t, y, idx)`` returns
  (j, d, d); the optional ``dfdt(t, y, idx)`` returns (j, d) (non-autonomous
  problems, such as a speed ramp).
- :func:`step` takes one step of every row from arrays f, J (and f_t) that the
  caller evaluated at (t, y). :func:`error_norm` gives scipy's per-row norm
  (accept when below 1). :func:`interpolate` evaluates the dense output.
  :class:`Rodas` is the stepper the one batch driver,
  :func:`swash.numerics.integrate.integrate_batch`, takes with ``method="rodas"``.
- :func:`explicit_steps` and :func:`is_stiff` tell from the Jacobians at the
  start whether an explicit DOP853 would be stability-limited.

Only numpy and the standard library are used.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

Array = np.ndarray
Fun = Callable[[Array, Array, Array], Array]  # (t, y, idx) of the active rows

# Transformed coefficients of rodas.f (subroutine ROCOE, METH = 1), as printed.
GAMMA = 0.25
ALPHA = np.array([0.0, 0.386, 0.21, 0.63, 1.0, 1.0])  # stage times alpha_i
GAMMA_I = np.array([0.25, -0.1043, 0.1035, -0.03620000000000023, 0.0, 0.0])
_A5 = [1.221224509226641, 6.019134481288629, 12.53708332932087, -0.6878860361058950]
A = np.array([
    [0.0, 0.0, 0.0, 0.0, 0.0, 0.0],
    [1.544, 0.0, 0.0, 0.0, 0.0, 0.0],
    [0.9466785280815826, 0.2557011698983284, 0.0, 0.0, 0.0, 0.0],
    [3.314825187068521, 2.896124015972201, 0.9986419139977817, 0.0, 0.0, 0.0],
    [*_A5, 0.0, 0.0],
    [*_A5, 1.0, 0.0],  # stiffly accurate: stage 6 is the embedded solution
])
C = np.array([
    [0.0, 0.0, 0.0, 0.0, 0.0, 0.0],
    [-5.6688, 0.0, 0.0, 0.0, 0.0, 0.0],
    [-2.430093356833875, -0.2063599157091915, 0.0, 0.0, 0.0, 0.0],
    [-0.1073529058151375, -9.594562251023355, -20.47028614809616, 0.0, 0.0, 0.0],
    [7.496443313967647, -10.24680431464352, -33.99990352819905, 11.70890893206160, 0.0, 0.0],
    [8.083246795921522, -7.981132988064893, -31.52159432874371, 16.31930543123136,
     -6.058818238834054, 0.0],
])
M = np.array([*_A5, 1.0, 1.0])  # y_new = y + sum M_j u_j
D = np.array([  # dense output: rodas.f's D2j, D3j (CONTRO)
    [10.12623508344586, -7.487995877610167, -34.80091861555747, -7.992771707568823,
     1.025137723295662, 0.0],
    [-0.6762803392801253, 6.087714651680015, 16.43084320892478, 24.76722511418386,
     -6.594389125716872, 0.0],
])
N_STAGES = 6
ORDER = 4
ERROR_ORDER = 3

MAX_FACTOR = 6.0  # the largest growth of the step, as rodas.f
ERROR_EXPONENT = -1.0 / (ERROR_ORDER + 1)

# Stiffness indicator.  DOP853's stability region reaches |h lambda| = 6.39 on
# the negative real axis (6.4 to 6.8 for arguments of 120 to 180 degrees), so a
# mode decaying at rate r = -Re(lambda) forces at least r * span / 6.39 steps.
# Oscillatory modes are left out: any method must resolve them (an undamped
# swash plate takes 13x more RODAS steps than DOP853 steps).  On the swash
# equation at rtol 1e-8 this bound matches DOP853's step count within 6 % once
# it exceeds ~1,000. In the batch driver, Table 1 at 1,000 rpm over five settling
# times costs the same with either method near 300 such steps (c = 0.5); at 1,300
# (c = 1) RODAS is 3x faster, at 5,200 (c = 2) 11x. Past STIFF_STEPS the switch is
# a clear win; rows near it lose little either way.
DOP853_STABILITY = 6.39
STIFF_STEPS = 500.0



def _combine(u: Array, coefficients: Array) -> Array:
    """sum_j c_j u_j over the nonzero c_j, in a fixed order (rows never interact)."""
    out = np.zeros(u.shape[1:])
    for j, c in enumerate(coefficients):
        if c != 0.0:
            out += c * u[j]
    return out


def _solver(J: Array, h: Array) -> Callable[[Array], Array]:
    """Solve (I / (h GAMMA) - J) u = r for every row: closed form for d = 2."""
    g = 1.0 / (h * GAMMA)
    d = J.shape[-1]
    if d == 2:
        m00, m01 = g - J[:, 0, 0], -J[:, 0, 1]
        m10, m11 = -J[:, 1, 0], g - J[:, 1, 1]
        det = m00 * m11 - m01 * m10

        def solve2(r: Array) -> Array:
            u = np.stack([m11 * r[:, 0] - m01 * r[:, 1], m00 * r[:, 1] - m10 * r[:, 0]], axis=1)
            with np.errstate(divide="ignore", invalid="ignore"):  # det = 0: nan, the step is rejected
                return np.asarray(u / det[:, None])

        return solve2
    matrix = g[:, None, None] * np.eye(d) - J

    def solve(r: Array) -> Array:
        try:
            return np.linalg.solve(matrix, r[..., None])[..., 0]
        except np.linalg.LinAlgError:  # a singular row fails alone (nan), not the batch
            out = np.full_like(r, np.nan)
            for i in range(r.shape[0]):
                try:
                    out[i] = np.linalg.solve(matrix[i], r[i])
                except np.linalg.LinAlgError:
                    pass
            return out

    return solve


def step(fun: Fun, t: Array, y: Array, f: Array, J: Array, h: Array, idx: Array,
         ft: Array | None = None) -> tuple[Array, Array, Array]:
    """One RODAS step of every row from (t, y) with step h (m,).

    ``f``, ``J`` and ``ft`` are f(t, y) (m, d), the Jacobian (m, d, d) and
    df/dt (m, d) at (t, y), or ``ft=None`` for an autonomous problem.
    Returns ``y_new`` (m, d), the error estimate ``err`` (m, d) and ``dense``
    (2, m, d) for :func:`interpolate`.
    """
    solve = _solver(J, h)
    hc = h[:, None]
    u = np.empty((N_STAGES,) + y.shape)
    for i in range(N_STAGES):
        if i == 0:
            rhs = f
        else:  # never in place: fun may return an array it keeps
            rhs = np.asarray(fun(t + ALPHA[i] * h, y + _combine(u[:i], A[i, :i]), idx), float)
            rhs = rhs + _combine(u[:i], C[i, :i]) / hc
        if ft is not None and GAMMA_I[i] != 0.0:
            rhs = rhs + GAMMA_I[i] * hc * ft
        u[i] = solve(rhs)
    y_new = y + _combine(u, M)
    return y_new, u[-1], np.stack([_combine(u, D[0]), _combine(u, D[1])])


def interpolate(dense: Array, y_old: Array, y_new: Array, x: Array) -> Array:
    """Dense output (rodas.f's CONTRO) at x in [0, 1] of each row's step.

    x is (m,), giving (m, d), or (m, n) for n points per row, giving (m, n, d).
    """
    x = np.asarray(x, dtype=float)[..., None]
    if x.ndim == 3:
        dense, y_old, y_new = dense[:, :, None], y_old[:, None], y_new[:, None]
    x1 = 1.0 - x
    return np.asarray(x1 * y_old + x * (y_new + x1 * (dense[0] + x * dense[1])))


def error_norm(err: Array, y: Array, y_new: Array, rtol: float, atol: float | Array) -> Array:
    """RMS norm of err in units of atol + rtol * max(|y|, |y_new|), per row, as scipy."""
    scale = atol + rtol * np.maximum(np.abs(y), np.abs(y_new))
    return np.asarray(np.sqrt(np.mean((err / scale) ** 2, axis=1)))


def decay_rate(J: Array) -> Array:
    """Largest -Re(eigenvalue), at least 0, of each matrix (m, d, d); closed form for d = 2."""
    if J.shape[-1] != 2:
        return np.asarray(np.maximum(np.max(-np.linalg.eigvals(J).real, axis=-1), 0.0))
    half_trace = 0.5 * (J[:, 0, 0] + J[:, 1, 1])
    det = J[:, 0, 0] * J[:, 1, 1] - J[:, 0, 1] * J[:, 1, 0]
    root = np.sqrt(np.maximum(half_trace**2 - det, 0.0))  # 0 for a complex pair
    return np.asarray(np.maximum(root - half_trace, 0.0))


def explicit_steps(J: Array, t_span: tuple[float, float]) -> Array:
    """Fewest steps DOP853 needs for stability over t_span, per row of J (m, d, d)."""
    return decay_rate(J) * abs(t_span[1] - t_span[0]) / DOP853_STABILITY


def is_stiff(J: Array, t_span: tuple[float, float], threshold: float = STIFF_STEPS) -> Array:
    """True for rows that DOP853 would need more than threshold steps for, for stability."""
    return explicit_steps(J, t_span) > threshold


class Rodas:
    """The RODAS stepper of :func:`swash.numerics.integrate.integrate_batch` (``method="rodas"``).

    ``jac(t, y, idx)`` gives the Jacobians (j, d, d) of the active rows and the optional
    ``dfdt(t, y, idx)`` their ∂f/∂t (j, d); the Jacobian is evaluated at the start of each
    attempted step. Its interface is that of :class:`swash.numerics.dop853.Dop853`.
    """

    error_exponent = ERROR_EXPONENT
    max_factor = MAX_FACTOR

    def __init__(self, jac: Fun, dfdt: Fun | None = None):
        self.jac, self.dfdt = jac, dfdt
        self.njev = 0

    def initial_step(self, call, idx, t0, y0, f0, t_end, rtol, atol, max_step):
        from .dop853 import select_initial_step

        return select_initial_step(call, idx, t0, y0, f0, t_end, rtol, atol, max_step, ERROR_EXPONENT)

    def attempt(self, call, idx, t, y, f, h, rtol, atol):
        """One trial step: (y_new, f(t + h, y_new), error norm, what ``dense`` needs)."""
        self.njev += 1
        J = np.asarray(self.jac(t, y, idx), dtype=float)
        ft = None if self.dfdt is None else np.asarray(self.dfdt(t, y, idx), dtype=float)
        y_new, err, dense = step(call, t, y, f, J, h, idx, ft)
        norm = error_norm(err, y, y_new, rtol, atol)
        f_new = np.full_like(y_new, np.nan)
        finite = np.isfinite(norm) & np.isfinite(y_new).all(axis=1)
        if finite.any():
            f_new[finite] = call(t[finite] + h[finite], y_new[finite], idx[finite])
        return y_new, f_new, np.where(finite, norm, np.inf), (y_new - y, dense)

    @staticmethod
    def select(work, mask):
        delta, dense = work
        return delta[mask], dense[:, mask]

    @staticmethod
    def dense(call, work, idx, t, y, y_new, h):
        """Coefficients F (3, d, j): y(x) = y_old + x (F0 + (1 − x)(F1 + x F2))."""
        delta, dense = work
        return np.stack([delta.T, dense[0].T, dense[1].T])

    @staticmethod
    def interpolate(F: Array, y_old: Array, x: Array) -> Array:
        """The dense output of :meth:`dense` at x in [0, 1] (broadcast like the DOP853 one)."""
        return y_old + x * (F[0] + (1.0 - x) * (F[1] + x * F[2]))
