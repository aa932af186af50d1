r"""Linearly implicit Rosenbrock-W methods as ``diffrax`` solvers.

A Rosenbrock-W method replaces the Newton iterations of an implicit Runge-Kutta method by
one linear solve per stage with a *fixed* matrix $W = I - \gamma h J$, where $J$ may be
any approximation of the Jacobian $\partial f/\partial y$ (the "W" property: the order
conditions hold for every $J$; only stability needs $J$ to capture the stiff part).
Stage $i$ of an $s$-stage method (Hairer & Wanner, ch. IV.7, Eq. 7.4 with $J$ free):

$$W k_i = h f\Big(t_0 + c_i h,\; y_0 + \sum_{j<i} a_{ij} k_j\Big) + h J \sum_{j<i} g_{ij} k_j,$$

$$y_1 = y_0 + \sum_i b_i k_i, \qquad \text{error estimate } \sum_i (b_i - \hat b_i) k_i,$$

with $c_i = \sum_j a_{ij}$. A non-autonomous $f$ is handled as the autonomous system
$(y, t)$ with the $t$ column of $J$ set to zero, which a W-method allows: no
$\partial f/\partial t$ term is needed.

That is what makes these methods fit the aeroelastic full FEM: $J$ is the *linear
structural* part (mass, damping, stiffness of each blade: the kHz element modes that make
the system stiff), cheap to factor blade by blade, while the expensive and non-stiff
aerodynamic loads enter only through $f$, explicitly, four times per step (no
Jacobian of the BEM, no Newton loop, no convergence failures).

:class:`RosenbrockW` takes the tableau (default :data:`ROS34PW2`) and an
:class:`AbstractWJacobian` that says how to build and solve with $W$; the generic
:class:`DenseJacobian` (exact ``jax.jacfwd`` Jacobian, LU) makes it a plain Rosenbrock
method for any small system. ROS34PW2 (Rang & Angermann): 4 stages, order 3 for any $J$,
embedded order 2, L-stable, stiffly accurate.

??? cite "References"

    - E. Hairer, G. Wanner, "Solving Ordinary Differential Equations II: Stiff and
      Differential-Algebraic Problems", 2nd ed., Springer, 1996.
    - J. Rang, L. Angermann, "New Rosenbrock W-methods of order 3 for partial
      differential algebraic equations of index 1", BIT Numerical Mathematics 45 (2005)
      761-787.
"""

from __future__ import annotations

import abc
from collections.abc import Callable
from typing import ClassVar

import diffrax
import equinox as eqx
import jax
import jax.flatten_util
import jax.numpy as jnp
import jax.tree_util as jtu
import numpy as np
from jaxtyping import PyTree


class RosenbrockTableau(eqx.Module):
    r"""Coefficients of an $s$-stage Rosenbrock-W method (Hairer-Wanner form, module
    docstring).

    Attributes:
        gamma: the diagonal $\gamma$ ($W = I - \gamma h J$).
        a: the stage arguments $a_{ij}$, strictly lower triangular, shape (s, s).
        g: the off-diagonal $\gamma_{ij}$ (``g_ij``), strictly lower triangular, shape (s, s).
        b: the solution weights $b_i$, shape (s,).
        b_hat: the embedded solution weights $\hat b_i$, shape (s,).
        order: the order of ``b``.
        embedded_order: the order of ``b_hat``.
    """

    gamma: float = eqx.field(static=True)
    a: tuple = eqx.field(static=True)
    g: tuple = eqx.field(static=True)
    b: tuple = eqx.field(static=True)
    b_hat: tuple = eqx.field(static=True)
    order: int = eqx.field(static=True)
    embedded_order: int = eqx.field(static=True)

    @property
    def stages(self) -> int:
        """Number of stages $s$."""
        return len(self.b)

    @property
    def c(self) -> np.ndarray:
        r"""Stage times $c_i = \sum_j a_{ij}$ (fractions of the step), shape (s,)."""
        return np.sum(np.asarray(self.a), axis=1)

    def stability_function(self, z: complex) -> complex:
        r"""The stability function $R(z)$.

        The step's growth factor on $y' = \lambda y$ with $J = \lambda$, $z = h\lambda$:

        $$R(z) = 1 + z\, b^T \big(I - z (a + g + \gamma I)\big)^{-1} \mathbf{1}.$$

        Args:
            z: $h\lambda$.

        Returns:
            $R(z)$.
        """
        s = self.stages
        beta = np.asarray(self.a) + np.asarray(self.g) + self.gamma * np.eye(s)
        return complex(1 + z * np.asarray(self.b) @ np.linalg.solve(np.eye(s) - z * beta, np.ones(s)))


def _lower(rows):
    return tuple(tuple(float(v) for v in r) for r in rows)


ROS34PW2 = RosenbrockTableau(
    gamma=4.3586652150845900e-01,
    a=_lower([
        [0.0, 0.0, 0.0, 0.0],
        [8.7173304301691801e-01, 0.0, 0.0, 0.0],
        [8.4457060015369423e-01, -1.1299064236397981e-01, 0.0, 0.0],
        [0.0, 0.0, 1.0, 0.0],
    ]),
    g=_lower([
        [0.0, 0.0, 0.0, 0.0],
        [-8.7173304301691801e-01, 0.0, 0.0, 0.0],
        [-9.0338057013044082e-01, 5.4180672388095326e-02, 0.0, 0.0],
        [2.4212380706095346e-01, -1.2232505839045147e00, 5.4526025533510214e-01, 0.0],
    ]),
    b=(2.4212380706095346e-01, -1.2232505839045147e00, 1.5452602553351023e00, 4.3586652150845900e-01),
    b_hat=(3.7810903145819369e-01, -9.6042292212423178e-02, 5.0000000000000000e-01, 2.1793326075422950e-01),
    order=3,
    embedded_order=2,
)
"""Rang & Angermann (2005) ROS34PW2: order 3(2), L-stable, stiffly accurate W-method,
4 stages."""


class AbstractWOperator(eqx.Module):
    r"""$W = I - \gamma h J$ at one step, ready to solve with."""

    @abc.abstractmethod
    def solve(self, rhs: PyTree) -> PyTree:
        r"""Solve with $W$.

        Args:
            rhs: a pytree of the state's structure.

        Returns:
            $W^{-1}\,\mathrm{rhs}$, same structure.
        """

    @abc.abstractmethod
    def jacobian_product(self, v: PyTree) -> PyTree:
        """The Jacobian approximation times a vector.

        Args:
            v: a pytree of the state's structure.

        Returns:
            $J v$, same structure.
        """


class AbstractWJacobian(eqx.Module):
    """How a :class:`RosenbrockW` solver approximates $J$ and factors $W$."""

    @abc.abstractmethod
    def linearise(self, vector_field: Callable, t, y: PyTree, args, gamma_h) -> AbstractWOperator:
        r"""Build $W = I - \gamma h J$ at one step.

        Args:
            vector_field: ``f(t, y, args)``.
            t: the time, s.
            y: the state (a pytree).
            args: passed to ``vector_field``.
            gamma_h: $\gamma h$, $\gamma$ times the step, s.

        Returns:
            The operator, with $J \approx \partial f(t, y, \mathrm{args})/\partial y$.
        """


class _DenseW(AbstractWOperator):
    lu: tuple
    jac: jax.Array
    unravel: Callable = eqx.field(static=True)
    ravel: Callable = eqx.field(static=True)

    def solve(self, rhs):
        return self.unravel(jax.scipy.linalg.lu_solve(self.lu, self.ravel(rhs)))

    def jacobian_product(self, v):
        return self.unravel(self.jac @ self.ravel(v))


class DenseJacobian(AbstractWJacobian):
    """The exact Jacobian (``jax.jacfwd`` on the flattened state) and a dense LU of $W$:
    a classical Rosenbrock method.

    For small systems and tests; its cost grows as $n^3$ for $n$ state entries.
    """

    def linearise(self, vector_field, t, y, args, gamma_h):
        flat, unravel = jax.flatten_util.ravel_pytree(y)
        ravel = lambda tree: jax.flatten_util.ravel_pytree(tree)[0]  # noqa: E731
        jac = jax.jacfwd(lambda x: ravel(vector_field(t, unravel(x), args)))(flat)
        w = jnp.eye(flat.shape[0], dtype=flat.dtype) - gamma_h * jac
        return _DenseW(jax.scipy.linalg.lu_factor(w), jac, unravel, ravel)


def _combine(coeffs, ks):
    """``sum_j coeffs[j] ks[j]`` over the nonzero coefficients (a pytree), or None."""
    terms = [(c, k) for c, k in zip(coeffs, ks) if c != 0.0]
    if not terms:
        return None
    return jtu.tree_map(lambda *leaves: sum(c * leaf for (c, _), leaf in zip(terms, leaves)),
                        *[k for _, k in terms])


def _add(y, dy):
    return y if dy is None else jtu.tree_map(lambda a, b: a + b, y, dy)


class RosenbrockW(diffrax.AbstractAdaptiveSolver):
    r"""A Rosenbrock-W method (module docstring) as a ``diffrax`` solver.

    For ``diffrax.diffeqsolve`` with an ``ODETerm``: adaptive with any ``diffrax``
    step-size controller (the embedded estimate), or fixed-step with ``ConstantStepSize``.

    Dense output is the cubic Hermite interpolant of $y$ and $f$ at both ends of the
    step. $f(t_1, y_1)$ is evaluated at the end of each step and reused as the first
    stage of the next ("first same as last"), so a step costs $s$ evaluations of $f$
    (4 for ROS34PW2) and one factorisation of $W$.

    The embedded method is not L-stable ($|\hat R(-\infty)| = 0.48$): *undamped* stiff
    components (e.g. FEM element modes excited at $t = 0$ with the structural damping
    switched off) keep the error estimate up and the controller then resolves them with
    small steps. With damping (the blades' Rayleigh damping) they decay and do not limit
    the step; a fixed step (``ConstantStepSize``) damps them numerically.

    Attributes:
        jacobian: builds $W$ each step (:class:`DenseJacobian` by default).
        tableau: the method's coefficients (:data:`ROS34PW2` by default).

    ??? cite "References"

        - J. Rang, L. Angermann, "New Rosenbrock W-methods of order 3 for partial
          differential algebraic equations of index 1", BIT Numerical Mathematics 45
          (2005) 761-787.
        - E. Hairer, G. Wanner, "Solving Ordinary Differential Equations II: Stiff and
          Differential-Algebraic Problems", 2nd ed., Springer, 1996.
    """

    jacobian: AbstractWJacobian = DenseJacobian()
    tableau: RosenbrockTableau = ROS34PW2

    term_structure: ClassVar = diffrax.ODETerm
    interpolation_cls: ClassVar = diffrax.ThirdOrderHermitePolynomialInterpolation

    def order(self, terms):
        return self.tableau.order

    def error_order(self, terms):
        return self.tableau.embedded_order + 1

    def init(self, terms, t0, t1, y0, args):
        return terms.vf(t0, y0, args)

    def step(self, terms, t0, t1, y0, args, solver_state, made_jump):
        tab = self.tableau
        h = t1 - t0
        # f(t0, y0): from the previous step unless the vector field jumped at t0
        f0 = jax.lax.cond(made_jump, lambda: terms.vf(t0, y0, args), lambda: solver_state)
        w = self.jacobian.linearise(terms.vf, t0, y0, args, tab.gamma * h)
        ks = []
        for i in range(tab.stages):
            if i == 0:
                rhs = jtu.tree_map(lambda f: h * f, f0)
            else:
                y_i = _add(y0, _combine(tab.a[i][:i], ks))
                rhs = jtu.tree_map(lambda f: h * f, terms.vf(t0 + float(tab.c[i]) * h, y_i, args))
            g_sum = _combine(tab.g[i][:i], ks)
            if g_sum is not None:
                rhs = jtu.tree_map(lambda r, jv: r + h * jv, rhs, w.jacobian_product(g_sum))
            ks.append(w.solve(rhs))
        y1 = _add(y0, _combine(tab.b, ks))
        y_error = _combine(tuple(b - bh for b, bh in zip(tab.b, tab.b_hat)), ks)
        f1 = terms.vf(t1, y1, args)
        dense_info = dict(y0=y0, y1=y1, k0=jtu.tree_map(lambda f: h * f, f0), k1=jtu.tree_map(lambda f: h * f, f1))
        return y1, y_error, dense_info, f1, diffrax.RESULTS.successful

    def func(self, terms, t0, y0, args):
        return terms.vf(t0, y0, args)
