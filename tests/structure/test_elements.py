"""Hermite elements and element matrices vs textbook closed forms; uniform cantilever vs
analytic Euler-Bernoulli frequencies (thesis Eqs. 3.6-3.11, 3.26-3.28)."""

import jax
import jax.numpy as jnp
import numpy as np
import pytest

from jaxrotor import structure as S
from jaxrotor.structure import elements as E

from helpers import uniform_blade, uniform_ops

BETA_L = np.array([1.8751040687, 4.6940911330, 7.8547574382, 10.9955407349])


def test_shape_functions_interpolate_nodes_and_derivatives():
    l = 2.5
    n0, d0, _ = E.hermite(0.0, l)
    n1, d1, _ = E.hermite(1.0, l)
    np.testing.assert_allclose(n0, [1, 0, 0, 0], atol=1e-15)
    np.testing.assert_allclose(n1, [0, 0, 1, 0], atol=1e-15)
    np.testing.assert_allclose(d0, [0, 1, 0, 0], atol=1e-15)
    np.testing.assert_allclose(d1, [0, 0, 0, 1], atol=1e-15)
    # derivatives are consistent (autodiff of N wrt x = xi * l)
    xi = 0.37
    dn = jax.jacfwd(lambda x: E.hermite(x / l, l)[0])(xi * l)
    ddn = jax.jacfwd(lambda x: E.hermite(x / l, l)[1])(xi * l)
    _, d, dd = E.hermite(xi, l)
    np.testing.assert_allclose(dn, d, rtol=1e-13)
    np.testing.assert_allclose(ddn, dd, rtol=1e-13)
    # Eq. 3.10 erratum: N3 = (-2 x^3 + 3 x^2 l) / l^3
    assert float(E.hermite(xi, l)[0][2]) == pytest.approx(-2 * xi**3 + 3 * xi**2, rel=1e-14)


def _one_element(rho=3.0, ei=7.0, l=2.0):
    sb = uniform_blade(length=l, mass_density=rho, stiffness=ei)
    return E.element_properties(sb, 0.0, l, 1)


def test_element_matrices_match_textbook():
    rho, ei, l = 3.0, 7.0, 2.0
    p = _one_element(rho, ei, l)
    m = np.asarray(E.element_mass(p)[0])
    k = np.asarray(E.element_bending(p, p.at("flap_stiffness", E.GAUSS_XI))[0])
    m_ref = rho * l / 420 * np.array([[156, 22 * l, 54, -13 * l], [22 * l, 4 * l**2, 13 * l, -3 * l**2],
                                      [54, 13 * l, 156, -22 * l], [-13 * l, -3 * l**2, -22 * l, 4 * l**2]])
    k_ref = ei / l**3 * np.array([[12, 6 * l, -12, 6 * l], [6 * l, 4 * l**2, -6 * l, 2 * l**2],
                                  [-12, -6 * l, 12, -6 * l], [6 * l, 2 * l**2, -6 * l, 4 * l**2]])
    np.testing.assert_allclose(m, m_ref, rtol=1e-13)
    np.testing.assert_allclose(k, k_ref, rtol=1e-13, atol=1e-12)
    # constant tension T: T / (30 l) [36, 3l, -36, 3l; 3l, 4l^2, -3l, -l^2; ...]
    kg = np.asarray(E.element_geometric(p, jnp.full((1, 6), 5.0))[0])
    kg_ref = 5.0 / (30 * l) * np.array([[36, 3 * l, -36, 3 * l], [3 * l, 4 * l**2, -3 * l, -l**2],
                                        [-36, -3 * l, 36, -3 * l], [3 * l, -l**2, -3 * l, 4 * l**2]])
    np.testing.assert_allclose(kg, kg_ref, rtol=1e-13, atol=1e-12)


def test_rigid_body_identities_of_element_mass():
    # unclamped: translation u = 1 gives the mass, u = x the second moment about the root
    p = _one_element(3.0, 7.0, 2.0)
    m = np.asarray(E.element_mass(p)[0])
    one = np.array([1.0, 0.0, 1.0, 0.0])
    lin = np.array([0.0, 1.0, 2.0, 1.0])
    assert one @ m @ one == pytest.approx(3.0 * 2.0, rel=1e-14)
    assert lin @ m @ lin == pytest.approx(3.0 * 2.0**3 / 3, rel=1e-14)


def test_uniform_cantilever_frequencies_and_convergence(modes_fn):
    length, rho, ei = 10.0, 5.0, 1.0e4
    exact = BETA_L[:3] ** 2 * np.sqrt(ei / (rho * length**4)) / (2 * np.pi)
    errs = []
    for m in (4, 15):
        res = modes_fn(uniform_ops(m, length=length, mass_density=rho, stiffness=ei,
                                   edge_stiffness=4 * ei), S.StructureOptions())
        f, e = res.first_flap_edge(3)
        errs.append(np.abs(np.asarray(f) / exact - 1))
        np.testing.assert_allclose(e, 2 * np.asarray(f), rtol=1e-9)  # EI x 4 -> f x 2
    errs = np.array(errs)
    assert np.all(errs[-1] < 1e-3), errs[-1]  # 15 elements: < 0.1 %
    assert np.all(np.diff(errs, axis=0) < 0)  # converging
    # Hermite cubic elements converge as h^4 in frequency: 4 -> 15 elements ~ (15/4)^4 = 200x
    assert errs[0, 0] / errs[1, 0] > 100


def test_static_tip_deflection_uniform_load_exact():
    # consistent nodal loads make the Hermite FEM nodally exact: w_tip = p L^4 / (8 EI)
    length, ei, p = 10.0, 1.0e4, 3.0
    ops = uniform_ops(4, length=length, stiffness=ei)
    n = ops.mass.shape[0] // 2
    fe = ops.weight_f[:n] / 5.0 * p  # int N p (rho = 5)
    q = np.linalg.solve(np.asarray(ops.stiffness)[:n, :n], np.asarray(fe))
    assert q[-2] == pytest.approx(p * length**4 / (8 * ei), rel=1e-12)
    assert q[-1] == pytest.approx(p * length**3 / (6 * ei), rel=1e-12)
