"""A concentrated mass on a blade (mass imbalance): the exact point-mass terms against an
analytic tip-mass cantilever and against a thin band of ice, its mass moments and 1P
gravity torque, gradients in mass and radius, one mass per blade, the reduced models, bad
input."""

import equinox as eqx
import jax
import jax.numpy as jnp
import numpy as np
import pytest
import scipy.optimize

from helpers import central_difference
from jaxrotor import structure as S
from jaxrotor._validate import InputError

RPM = np.pi / 30.0


@pytest.fixture(scope="module")
def per_blade(windpact):
    """The 15-element model with one point mass per blade (``blade=None``), masses and radii
    given: every call shares one compilation."""
    return lambda ms, rs: S.build_rotor_model(windpact, 15, faults=(S.PointMass(None, jnp.asarray(rs, float),
                                                                                 jnp.asarray(ms, float)),))


@pytest.fixture(scope="module")
def one(windpact):
    """50 kg at 20 m from the rotor apex on blade 2 (index 1), as the CLI builds it."""
    return S.build_rotor_model(windpact, 15, faults=(S.PointMass(1, 20.0, 50.0),))


def _uniform(m, length=30.0, rho=100.0, ei=1e8, hub=2.0):
    one = jnp.ones((m, 2))
    return S.ElementProperties(hub_radius=jnp.asarray(hub), length=jnp.asarray(length), mass_density=rho * one,
                               flap_stiffness=ei * one, edge_stiffness=3 * ei * one, twist=0 * one)


def test_tip_mass_cantilever_matches_the_exact_frequency(modes_fn):
    """Uniform cantilever with a tip mass mu rho L: 1 + cos b cosh b + mu b (cos b sinh b -
    sin b cosh b) = 0 (Blevins, Formulas for Natural Frequency and Mode Shape, 1979, Table
    8-8); mu = 0.5: beta L = 1.4200. Measured: 1.8e-8 with 15 elements (3.5e-6 with 4)."""
    length, rho, ei, mu = 30.0, 100.0, 1e8, 0.5
    beq = lambda b: 1 + np.cos(b) * np.cosh(b) + mu * b * (np.cos(b) * np.sinh(b) - np.sin(b) * np.cosh(b))
    b1 = scipy.optimize.brentq(beq, 0.5, 3.0)
    exact = b1**2 * np.sqrt(ei / (rho * length**4)) / (2 * np.pi)
    p = _uniform(15, length, rho, ei)
    ops = eqx.filter_jit(lambda p: S.point_mass_operators(S.fem_operators(p), p, mu * rho * length, 2.0 + length))(p)
    f = modes_fn(ops, S.StructureOptions(), 0.0, 0.0).first_flap_edge(1)[0][0]
    assert float(f) / exact - 1 == pytest.approx(0.0, abs=1e-7)


def test_point_mass_is_the_limit_of_a_thin_ice_band(windpact):
    """The same mass as ice on one element, its centre at the mass: rotating (20 rpm,
    centrifugal stiffening and in-plane softening on) first two flap and edge frequencies
    agree to O(l^2): measured 2.5e-4 with 15 elements, 1.6e-5 with 60."""
    rh, rt = float(windpact.rotor.hub_radius), float(windpact.rotor.tip_radius)
    e, l = 10, (rt - rh) / 15

    @jax.jit
    def both(p):
        pm = S.point_mass_operators(S.fem_operators(p), p, 100.0, rh + (e + 0.5) * l)
        ice = S.fem_operators(S.IceAccretion(0, (e,), 1.0, 100.0 / l).apply(p))
        opt = S.StructureOptions()
        f = [jnp.concatenate(S.blade_modes(o, opt, 20 * RPM, 0.1).first_flap_edge(2)) for o in (pm, ice)]
        return f, pm.first_moment, ice.first_moment

    (f_pm, f_ice), s_pm, s_ice = both(S.element_properties(windpact.structural_blade, rh, rt, 15))
    np.testing.assert_allclose(f_pm, f_ice, rtol=4e-4)
    assert float(s_pm) == pytest.approx(float(s_ice), rel=1e-12)


def test_mass_moments_and_1p_gravity_torque(one, modes_fn, dyn_fn):
    m, r = 50.0, 20.0
    model = one
    b = model.blades
    assert float(b.blade_mass[1] - b.blade_mass[0]) == pytest.approx(m, rel=1e-12)
    assert float(b.first_moment[1] - b.first_moment[0]) == pytest.approx(m * r, rel=1e-12)
    assert float(b.inertia[1] - b.inertia[0]) == pytest.approx(m * r**2, rel=1e-12)
    np.testing.assert_array_equal(b.stiffness[1], b.stiffness[0])
    # kinetic energy of a deflected shape: + 1/2 m w(r)^2 exactly
    p0 = jax.tree_util.tree_map(lambda a: a[0], model.elements)
    q = jnp.linalg.solve(b.stiffness[0], b.weight_f[0])
    row = S.element_shape_at(p0, jnp.asarray([r - p0.hub_radius]))[0]
    wf, we = row @ q[: row.shape[0]], row @ q[row.shape[0]:]  # flap and edge deflection at r
    assert float(0.5 * q @ (b.mass[1] - b.mass[0]) @ q) == pytest.approx(0.5 * m * float(wf**2 + we**2), rel=1e-10)
    # the centrifugal and gravity axial forces m Omega^2 r and m g inboard stiffen the blade
    f_pm = modes_fn(model.blade(1), model.options, 20 * RPM).first_flap_edge(1)[0]
    f_ok = modes_fn(model.blade(0), model.options, 20 * RPM).first_flap_edge(1)[0]
    assert float(f_pm[0]) < float(f_ok[0])
    # the unbalanced rotor: a 1P gravity torque g sin(phi_1) m r at rest and undeflected (the
    # intact blades' g sin(phi_j) S_1 cancel over the three azimuths)
    z = jnp.zeros((3, model.n_dof))
    for az in (0.0, 1.0, 2.5):
        _, rhs = dyn_fn(model, z, z, jnp.asarray(az), jnp.asarray(0.0), jnp.asarray(0.0))
        assert float(rhs[0]) == pytest.approx(9.80665 * np.sin(az + 2 * np.pi / 3) * m * r, rel=1e-9)


def test_frequency_is_differentiable_in_mass_and_radius(windpact):
    """d(first flap, first edge frequency at 20 rpm)/d(mass, radius) against central
    differences; the radius 23.3 m lies inside an element, as an optimiser's would."""
    base = S.element_properties(windpact.structural_blade, 1.75, 35.0, 15)

    def freqs(x):
        ops = S.point_mass_operators(S.fem_operators(base), base, x[0], x[1])
        return jnp.concatenate(S.blade_modes(ops, S.StructureOptions(), 20 * RPM, 0.0).first_flap_edge(1))

    both = jax.jit(lambda x: (freqs(x), jax.jacfwd(freqs)(x)))  # one compilation for values and Jacobian
    x = jnp.array([80.0, 23.3])
    jac = both(x)[1]
    fd = central_difference(lambda v: both(v)[0], x, 1e-3)
    np.testing.assert_allclose(jac, fd, rtol=1e-6)
    assert np.all(np.asarray(jac) < 0)  # heavier and further out: lower frequencies


def test_one_mass_per_blade_and_the_reduced_model(one, per_blade, modes_fn):
    """``blade=None`` with (B,) arrays equals the single-blade fault; the Ritz reduction (the
    default structural model; the assumed-mode model projects the same way) projects the
    changed FEM operators, so it keeps the mass and its drop in frequency."""
    per = per_blade([0.0, 50.0, 0.0], [1.75, 20.0, 1.75])
    np.testing.assert_allclose(per.blades.mass, one.blades.mass, rtol=1e-14, atol=1e-12)
    np.testing.assert_allclose(per.blades.centrifugal, one.blades.centrifugal, rtol=1e-14, atol=1e-12)
    red = S.modal_reduction(per, 2, 1)
    f = [float(modes_fn(red.blade(j), red.options, 20 * RPM).first_flap_edge(1)[0][0]) for j in (0, 1)]
    assert f[1] < f[0]
    assert float(red.blades.first_moment[1] - red.blades.first_moment[0]) == pytest.approx(1000.0, rel=1e-12)


def test_bad_point_mass_is_named(windpact):
    with pytest.raises(InputError, match=r"PointMass.mass: must be >= 0, got -1"):
        S.PointMass(0, 20.0, -1.0)
    with pytest.raises(InputError, match=r"PointMass.radius: must lie in \[1.75, 35.0\], got 40"):
        S.build_rotor_model(windpact, 15, faults=(S.PointMass(0, 40.0, 10.0),))
    with pytest.raises(InputError, match=r"PointMass.blade: blade index 3 outside 0..2"):
        S.build_rotor_model(windpact, 15, faults=(S.PointMass(3, 20.0, 10.0),))
    with pytest.raises(InputError, match=r"one value per blade"):
        S.build_rotor_model(windpact, 15, faults=(S.PointMass(None, jnp.ones(2) * 20, jnp.ones(2)),))
    assert eqx.is_array(S.PointMass(0, 20.0, 1.0).mass)  # a leaf: differentiable
