"""Truncated Taylor series ("jets") in one variable, on numpy arrays, for ``gas``.

A jet of order K is a list [c0, c1, …, cK] of coefficient arrays, f(θ0 + h) = Σ c_k h^k;
the k-th derivative is k! c_k. Propagating jets through the closed-form valve events and
the Gauss quadrature (pieces mapped onto fixed intervals) differentiates the computed P*
exactly, Leibniz terms of the moving pieces included. Recurrences as in Griewank &
Walther, "Evaluating Derivatives" (2008), ch. 13. No physics here.
"""

from __future__ import annotations

import numpy as np

Jet = list


def mul(x: Jet, y: Jet) -> Jet:
    return [sum(x[i] * y[k - i] for i in range(k + 1)) for k in range(len(x))]


def div(x: Jet, y: Jet) -> Jet:
    z: Jet = []
    for k in range(len(x)):
        z.append((x[k] - sum(y[j] * z[k - j] for j in range(1, k + 1))) / y[0])
    return z


def power(x: Jet, e) -> Jet:
    """x^e for a real exponent e (an array allowed) and x0 > 0."""
    y = [x[0] ** e]
    for k in range(1, len(x)):
        y.append(sum((e * j - (k - j)) * x[j] * y[k - j] for j in range(1, k + 1)) / (k * x[0]))
    return y


def sin_cos(x: Jet) -> tuple[Jet, Jet]:
    s, c = [np.sin(x[0])], [np.cos(x[0])]
    for k in range(1, len(x)):
        s.append(sum(j * x[j] * c[k - j] for j in range(1, k + 1)) / k)
        c.append(-sum(j * x[j] * s[k - j] for j in range(1, k + 1)) / k)
    return s, c


def sqrt(x: Jet) -> Jet:
    """√x, and the zero jet wherever x0 = 0 (callers guarantee x is identically zero there)."""
    pos = x[0] > 0.0
    safe = [np.where(pos, x[0], 1.0)] + [np.where(pos, xk, 0.0) for xk in x[1:]]
    return [np.where(pos, yk, 0.0) for yk in power(safe, 0.5)]


def arcsin(y: Jet, one_minus_y2: Jet) -> Jet:
    """arcsin y, with 1 − y² given separately (known without cancellation near |y| = 1)."""
    out = [np.arctan2(y[0], np.sqrt(one_minus_y2[0]))]
    if len(y) > 1:
        g = power(one_minus_y2, -0.5)
        out += [sum(j * y[j] * g[k - j] for j in range(1, k + 1)) / k for k in range(1, len(y))]
    return out


def where(mask, x: Jet, y: Jet) -> Jet:
    return [np.where(mask, xk, yk) for xk, yk in zip(x, y)]


def const(value, like: Jet) -> Jet:
    """The constant ``value`` as a jet of the order and shape of ``like``."""
    return [value + 0.0 * like[0]] + [0.0 * xk for xk in like[1:]]


def variable(x, order: int) -> Jet:
    """The independent variable at x: [x, 1, 0, …]."""
    x = np.asarray(x, dtype=float)
    return ([x, np.ones_like(x)] + [np.zeros_like(x)] * order)[: order + 1]
