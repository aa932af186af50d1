"""Whitening of a coloured residual: an autoregressive model of each signal's residual and
the filter that whitens it (the prediction-error method; Ljung, *System Identification*,
2nd ed., 1999, ch. 7.2 and 10.1), for an identification on an estimated inflow."""

from __future__ import annotations

import jax.numpy as jnp
import numpy as np

#: the order of the autoregressive model of an estimated inflow's residual (at the fitted
#: samples: 1 s of memory at the default 10 Hz), at most a quarter of the samples
WHITENING_ORDER = 10


def whitening_filter(e: np.ndarray, order: int = WHITENING_ORDER) -> tuple[np.ndarray, np.ndarray]:
    r"""An autoregressive model of each column of a residual and the filter that whitens it:
    $e_i = \sum_{j=1}^{p} a_j e_{i-j} + w_i$ with $w$ white of variance $s^2$ (Yule-Walker
    on the biased autocorrelation, which gives a stable model; Ljung, *System
    Identification*, 2nd ed., 1999, ch. 7.2 and 10.1: the prediction-error method for
    coloured noise). Least squares on the filtered residual $w_i = e_i - \sum_j a_j
    e_{i-j}$, weighted by $1/s$, is the maximum-likelihood fit under that noise, and its
    $J^\top J$ the Fisher information.

    Args:
        e: residuals, shape (n, k) (each column's mean is removed).
        order: $p$, at most n / 4.

    Returns:
        ``(coefficients, s)``: shape (k, p + 1), each row $[1, -a_1, \dots, -a_p]$, and the
        innovation standard deviations $s$, shape (k,), in the residual's units.
    """
    from scipy.linalg import solve_toeplitz

    e = np.asarray(e, float) - np.mean(e, axis=0)
    n, k = e.shape
    p = int(min(order, n // 4))
    coefficients, s = np.zeros((k, p + 1)), np.zeros(k)
    for c in range(k):
        z = e[:, c]
        acf = np.array([z[: n - lag] @ z[lag:] for lag in range(p + 1)]) / n
        if acf[0] <= 0.0:
            coefficients[c, 0] = 1.0
            continue
        a = solve_toeplitz(acf[:p], acf[1:]) if p > 0 else np.zeros(0)
        coefficients[c] = np.r_[1.0, -a]
        s[c] = np.sqrt(max(acf[0] - a @ acf[1:], 1e-12 * acf[0]))
    return coefficients, s


def whiten(r, coefficients):
    """The residual (n, k) through each column's whitening filter (:func:`whitening_filter`),
    the history before the first sample taken as zero."""
    p = coefficients.shape[1] - 1
    n = r.shape[0]
    padded = jnp.concatenate([jnp.zeros((p, r.shape[1])), r])
    return sum(coefficients[:, j] * padded[p - j: p - j + n] for j in range(p + 1))
