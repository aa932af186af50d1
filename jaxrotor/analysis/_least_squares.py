"""Levenberg-Marquardt with Marquardt's diagonal scaling and Nielsen's damping update,
written out in Python around one compiled residual-and-Jacobian solve
(:func:`jaxrotor.analysis._forward.value_and_jacobian`).

??? cite "References"

    - K. Levenberg, "A method for the solution of certain non-linear problems in least
      squares", Quarterly of Applied Mathematics 2(2), 164-168, 1944; D. W. Marquardt,
      "An algorithm for least-squares estimation of nonlinear parameters", Journal of the
      Society for Industrial and Applied Mathematics 11(2), 431-441, 1963.
    - H. B. Nielsen, "Damping parameter in Marquardt's method", IMM-REP-1999-05, DTU, 1999.
"""

from __future__ import annotations

import dataclasses

import numpy as np

from ..errors import SimulationError
from ._forward import value_and_jacobian


@dataclasses.dataclass
class Fit:
    r"""A fit's end: the flat parameters, the residual and Jacobian there and at the start,
    the cost $\tfrac12 \lVert r \rVert^2$, the iterations and residual-and-Jacobian solves
    used, whether it converged, and the cost after each accepted step."""

    theta: np.ndarray
    r: np.ndarray
    jac: np.ndarray
    r0: np.ndarray
    jac0: np.ndarray
    cost: float
    iterations: int
    evaluations: int
    converged: bool
    history: list


def levenberg_marquardt(args, theta0, free, max_iterations, xtol=1e-6, ftol=1e-6, gtol=1e-9,
                         columns=None) -> Fit:
    r"""Levenberg-Marquardt with Marquardt's diagonal scaling and Nielsen's damping update
    on the parameters ``free`` (indices) of the flat ``theta``.

    Each trial point costs one :func:`value_and_jacobian` (with the tangents of ``columns``,
    default ``free``, where the problem has ``sparse_tangents``); the step solves
    $(J^\top J + \mu\, \mathrm{diag}(J^\top J)) \delta = -J^\top r$.
    """
    theta = np.array(theta0, float).ravel()
    free = np.asarray(free, int)
    columns = free if columns is None else np.union1d(free, columns)
    r, jac = value_and_jacobian(theta, args, columns=columns)
    if not np.all(np.isfinite(r)):
        raise SimulationError("identify: the model's signals are not finite at the start of a fit (the case, the "
                              "record's onset state or the noise level): nothing to fit from")
    r0, jac0 = r, jac
    evaluations, cost = 1, 0.5 * float(r @ r)
    history = [cost]
    mu, nu, converged, it, rejected = 1e-3, 2.0, False, 0, 0
    for it in range(1, max_iterations + 1):
        j = jac[:, free]
        a, g = j.T @ j, j.T @ r
        d = np.maximum(np.diag(a), 1e-12 * max(np.max(np.diag(a)), 1e-300))
        if np.max(np.abs(g)) <= gtol * max(1.0, cost):
            converged = True
            break
        step = np.linalg.solve(a + mu * np.diag(d), -g)
        trial = theta.copy()
        trial[free] += step
        r_t, jac_t = value_and_jacobian(trial, args, columns=columns)
        evaluations += 1
        cost_t = 0.5 * float(r_t @ r_t) if np.all(np.isfinite(r_t)) else np.inf
        predicted = -(step @ g) - 0.5 * step @ a @ step
        rho = (cost - cost_t) / predicted if predicted > 0 else -1.0
        if rho > 0:
            rejected = 0
            small = np.linalg.norm(step) <= xtol * (np.linalg.norm(theta[free]) + xtol)
            flat = cost - cost_t <= ftol * cost
            theta, r, jac, cost = trial, r_t, jac_t, cost_t
            history.append(cost)
            mu *= max(1.0 / 3.0, 1.0 - (2.0 * rho - 1.0) ** 3)
            nu = 2.0
            if small or flat:
                converged = True
                break
        else:
            mu *= nu
            nu *= 2.0
            rejected += 1
            if rejected >= 4 and predicted <= 1e-6 * max(cost, 1e-300):
                converged = True  # no step the local model trusts improves the cost
                break
    return Fit(theta, r, jac, r0, jac0, cost, it, evaluations, converged, history)
