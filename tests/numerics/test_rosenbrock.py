"""The Rosenbrock-W solver (ROS34PW2, Rang & Angermann 2005): its order with the exact
Jacobian and with an arbitrary one (the W property), L-stability, a very stiff problem
under adaptive step control, and gradients through it."""

import diffrax
import jax
import jax.numpy as jnp
import numpy as np
import pytest

from helpers import central_difference
from jaxrotor.numerics import ROS34PW2, AbstractWJacobian, AbstractWOperator, DenseJacobian, RosenbrockW


class _IdentityW(AbstractWOperator):
    def solve(self, rhs):
        return rhs

    def jacobian_product(self, v):
        return jax.tree_util.tree_map(jnp.zeros_like, v)


class ZeroJacobian(AbstractWJacobian):
    """J = 0: the W-method then is an explicit Runge-Kutta method, still of order 3."""

    def linearise(self, vector_field, t, y, args, gamma_h):
        return _IdentityW()


def forced_van_der_pol(t, y, args):
    return jnp.stack([y[1], -y[0] + 0.5 * (1 - y[0] ** 2) * y[1] + jnp.sin(3 * t)])


@pytest.fixture(scope="module")
def reference():
    sol = diffrax.diffeqsolve(diffrax.ODETerm(forced_van_der_pol), diffrax.Dopri8(), 0.0, 2.0, 1e-3,
                              jnp.array([1.0, 0.0]), stepsize_controller=diffrax.PIDController(rtol=1e-13, atol=1e-13),
                              max_steps=100_000)
    return sol.ys[-1]


@pytest.mark.parametrize("jacobian", [DenseJacobian(), ZeroJacobian()], ids=["exact-J", "zero-J"])
def test_third_order_for_any_jacobian(reference, jacobian):
    errs = []
    for n in (20, 40, 80, 160):
        sol = diffrax.diffeqsolve(diffrax.ODETerm(forced_van_der_pol), RosenbrockW(jacobian=jacobian), 0.0, 2.0,
                                  2.0 / n, jnp.array([1.0, 0.0]), max_steps=1000)
        errs.append(float(jnp.linalg.norm(sol.ys[-1] - reference)))
    slopes = np.log2(np.array(errs[:-1]) / np.array(errs[1:]))
    assert np.all((slopes > 2.8) & (slopes < 3.3)), slopes


def test_stability_function_is_l_stable_and_third_order():
    assert abs(ROS34PW2.stability_function(-1e10)) < 1e-9  # L-stable: R(-inf) = 0
    assert max(abs(ROS34PW2.stability_function(1j * y)) for y in np.logspace(-3, 5, 400)) <= 1 + 1e-12
    assert all(abs(ROS34PW2.stability_function(x)) < 1 for x in -np.logspace(-3, 8, 200))
    # R(z) = exp(z) + O(z^4)
    for z in (1e-2, -1e-2, 1e-2j):
        assert abs(ROS34PW2.stability_function(z) - np.exp(z)) < 0.1 * abs(z) ** 4


def test_very_stiff_problem_adaptive():
    """Prothero-Robinson y' = lam (y - cos t) - sin t, lam = -1e7, exact y = cos t: steps
    set by accuracy on cos t, not by |lam|."""
    lam = -1e7

    def f(t, y, args):
        return lam * (y - jnp.cos(t)) - jnp.sin(t)

    sol = diffrax.diffeqsolve(diffrax.ODETerm(f), RosenbrockW(), 0.0, 10.0, 1e-3, jnp.array([1.0]),
                              saveat=diffrax.SaveAt(ts=jnp.linspace(0, 10, 11)),
                              stepsize_controller=diffrax.PIDController(rtol=1e-7, atol=1e-9))
    assert int(sol.stats["num_steps"]) < 500
    np.testing.assert_allclose(sol.ys[:, 0], np.cos(np.linspace(0, 10, 11)), atol=1e-6)


def test_gradient_through_the_solver_matches_finite_differences():
    def final(k):
        f = lambda t, y, args: jnp.stack([y[1], -k * y[0] - 0.1 * y[1] + jnp.cos(t)])  # noqa: E731
        sol = diffrax.diffeqsolve(diffrax.ODETerm(f), RosenbrockW(), 0.0, 3.0, 0.01, jnp.array([1.0, 0.0]),
                                  stepsize_controller=diffrax.ConstantStepSize(), max_steps=400)
        return sol.ys[-1, 0]

    g = jax.grad(final)(4.0)
    fd = central_difference(final, 4.0, 1e-5)
    assert float(g) == pytest.approx(float(fd), rel=1e-7)
