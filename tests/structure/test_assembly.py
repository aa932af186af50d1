"""Rotor/blade assembly (thesis Eqs. 3.12-3.35): mass properties vs station integrals, the
equations of motion vs Lagrange's equations of the energy functions (autodiff), the power
balance, load projection (Eq. 3.31) and gravity."""

import equinox as eqx
import jax
import jax.numpy as jnp
import numpy as np
import pytest

from jaxrotor import structure as S

from helpers import run_python


@pytest.fixture(scope="module")
def state(small):
    nb, k = small.n_blades, small.n_dof
    q = 0.02 * jax.random.normal(jax.random.PRNGKey(0), (nb, k))
    qd = 0.05 * jax.random.normal(jax.random.PRNGKey(1), (nb, k))
    return q, qd, 0.7, 2.1, 0.25  # azimuth, rotor speed, pitch


def test_blade_mass_and_moments_vs_station_trapezoid(windpact, wp_model):
    sb = windpact.structural_blade
    r = 1.75 + np.asarray(sb.span_fraction) * 33.25
    rho = np.asarray(sb.mass_density)
    ops = wp_model.blade(0)
    mass = np.trapezoid(rho, r)
    assert mass == pytest.approx(4355.90, abs=0.01)
    assert float(ops.blade_mass) == pytest.approx(mass, rel=1e-12)  # "mean" sampling conserves it
    # first and second moments about the rotor apex: constant density per element moves
    # part of the heavy root station (1448 kg/m over 0.7 m) to the middle of element 1
    assert float(ops.first_moment) == pytest.approx(np.trapezoid(rho * r, r), rel=0.015)
    assert float(ops.inertia) == pytest.approx(np.trapezoid(rho * r**2, r), rel=0.015)
    # the finer the mesh, the closer (the elements converge to the station interpolation)
    fine = S.blade_fem_operators(sb, 1.75, 35.0, 60)
    exact1 = np.trapezoid(rho * r, r)
    assert abs(float(fine.first_moment) / exact1 - 1) < abs(float(ops.first_moment) / exact1 - 1)


def test_mass_matrix_is_hessian_of_kinetic_energy(small, state, dyn_fn):
    q, qd, az, om, th = state
    nb, k = q.shape
    v = jnp.concatenate([jnp.array([om]), qd.reshape(-1)])
    hess = jax.jit(jax.hessian(lambda v: S.energies(small, q, v[1:].reshape(nb, k), az, v[0], th)["kinetic"]))(v)
    m, _ = dyn_fn(small, q, qd, az, om, th)
    np.testing.assert_allclose(m, hess, rtol=1e-12, atol=1e-9)
    np.testing.assert_allclose(m, m.T, atol=0)
    assert np.linalg.eigvalsh(np.asarray(m)).min() > 0


def test_equations_of_motion_are_lagranges(small, state, dyn_fn):
    q, qd, az, om, th = state
    nb, k = q.shape
    forces = 100.0 * jax.random.normal(jax.random.PRNGKey(2), (nb, k))
    torque = 3.0e4

    def lagrangian(x, v):
        e = S.energies(small, x[1:].reshape(nb, k), v[1:].reshape(nb, k), x[0], v[0], th)
        return e["kinetic"] - e["strain"] - e["gravity"]

    x = jnp.concatenate([jnp.array([az]), q.reshape(-1)])
    v = jnp.concatenate([jnp.array([om]), qd.reshape(-1)])
    rhs_lagrange = jax.jit(lambda x, v: jax.grad(lagrangian, 0)(x, v)
                           - jax.jacfwd(jax.grad(lagrangian, 1), 0)(x, v) @ v)(x, v)
    damping = jax.scipy.linalg.block_diag(*[small.blades.damping[j] for j in range(nb)])
    rhs_lagrange = rhs_lagrange + jnp.concatenate([jnp.array([torque]), forces.reshape(-1) - damping @ qd.reshape(-1)])
    _, rhs = dyn_fn(small, q, qd, az, om, th, forces, torque)
    np.testing.assert_allclose(rhs, rhs_lagrange, rtol=1e-9, atol=1e-9 * float(jnp.abs(rhs).max()))


@pytest.mark.parametrize("variant", ["default", "thesis"])
def test_power_balance(small, windpact, state, dyn_fn, variant):
    """dE/dt = Omega tau + sum qd.F - sum qd.C qd along the motion of Eq. 3.35; also with the
    thesis' variant (twist in the coupling and gravity projections, no in-plane softening)."""
    q, qd, az, om, th = state
    if variant == "thesis":
        b0 = small.blades
        small = S.build_rotor_model(windpact, 4, S.StructureOptions.thesis(),
                                    faults=(S.IceAccretion(1, (2,), 3.0),))
        assert not np.allclose(small.blades.coupling_f, b0.coupling_f)  # the twist is in
    forces = 50.0 * jax.random.normal(jax.random.PRNGKey(3), q.shape)
    torque = -2.0e4
    acc_r, qdd = eqx.filter_jit(S.accelerations)(small, q, qd, az, om, th, forces, torque)
    m, rhs = dyn_fn(small, q, qd, az, om, th, forces, torque)
    np.testing.assert_allclose(jnp.concatenate([acc_r[None], qdd.reshape(-1)]), jnp.linalg.solve(m, rhs),
                               rtol=1e-8, atol=1e-10)
    total = lambda q, qd, az, om: S.energies(small, q, qd, az, om, th)["total"]
    _, de_dt = jax.jit(lambda *a: jax.jvp(total, a[:4], a[4:]))(q, qd, az, om, qd, qdd, om, acc_r)
    dissipated = jnp.sum(jnp.einsum("bi,bij,bj->b", qd, small.blades.damping, qd))
    power = om * torque + jnp.sum(qd * forces) - dissipated
    assert float(de_dt) == pytest.approx(float(power), rel=1e-8, abs=1e-6)
    assert float(dissipated) > 0


def test_balanced_rotor_has_no_gravity_torque(wp_model, dyn_fn):
    q = jnp.zeros((3, wp_model.n_dof))
    for az in (0.0, 0.4, 2.0):
        _, rhs = dyn_fn(wp_model, q, q, jnp.asarray(az), jnp.asarray(2.0), jnp.asarray(0.1))
        assert abs(float(rhs[0])) < 1e-6 * 9.81 * float(wp_model.blades.first_moment[0])
    # undeformed spinning rotor: T = (J_h + sum A) Omega^2 / 2, gravity potential sums to 0
    e = S.energies(wp_model, q, q, 0.4, 2.0, 0.1)
    j = float(wp_model.hub_inertia + jnp.sum(wp_model.blades.inertia))
    assert float(e["kinetic"]) == pytest.approx(0.5 * j * 4.0, rel=1e-13)
    assert abs(float(e["gravity"])) < 1e-9 * 9.81 * float(wp_model.blades.first_moment[0])


def test_load_radii_must_increase(wp_model):
    from jaxrotor._validate import InputError

    with pytest.raises(InputError, match="radii"):
        S.project_distributed_loads(wp_model, jnp.array([5.0, 3.0]), jnp.ones(2), jnp.ones(2), 0.0)
    # traced radii: equinox's runtime error, raised in a fresh interpreter (helpers.run_python)
    out = run_python("""
import jax, jax.numpy as jnp
import jaxrotor as jr
from jaxrotor import structure as S
model = S.build_rotor_model(jr.windpact15(), 15)
try:
    jax.jit(lambda r: S.project_distributed_loads(model, r, jnp.ones(2), jnp.ones(2), 0.0))(jnp.array([5.0, 3.0]))
except Exception as err:
    print("raised:", "radii: must be strictly increasing" in str(err))
""")
    assert out.stdout.strip() == "raised: True", out.stdout


def test_gravity_load_and_torque_of_an_iced_blade(small, dyn_fn):
    q = jnp.zeros((3, small.n_dof))
    az = 0.3
    _, rhs = dyn_fn(small, q, q, jnp.asarray(az), jnp.asarray(0.0), jnp.asarray(0.0))
    s1 = np.asarray(small.blades.first_moment)
    phis = az + 2 * np.pi * np.arange(3) / 3
    assert float(rhs[0]) == pytest.approx(9.80665 * np.sum(np.sin(phis) * s1), rel=1e-10)
    # blade load: in-plane weight g sin(phi) int rho N on the edge DOFs at zero pitch
    k = small.n_dof
    np.testing.assert_allclose(rhs[1:1 + k], 9.80665 * np.sin(az) * small.blades.weight_e[0], rtol=1e-12)


def test_load_projection_virtual_work(wp_model):
    """F . q_virtual = int p . u_virtual for u = (x^2) (exact in Hermite cubics)."""
    radii = jnp.array([1.75, 1.75 + 33.25 * 3 / 15, 1.75 + 33.25 * 9 / 15, 35.0])  # kinks at nodes
    p_oop = jnp.array([100.0, 800.0, 1500.0, 2000.0])
    p_ip = jnp.array([50.0, 300.0, 200.0, 100.0])
    th = 0.3
    forces, torque = eqx.filter_jit(S.project_distributed_loads)(wp_model, radii, p_oop, p_ip, th)
    x = np.linspace(0, 33.25, 16)[1:]
    nodal = np.stack([x**2, 2 * x], -1).reshape(-1)
    z = np.zeros_like(nodal)
    r = np.linspace(1.75, 35.0, 200001)
    px, py = np.interp(r, radii, p_oop), np.interp(r, radii, p_ip)
    xx = (r - 1.75) ** 2
    # flap virtual displacement: u_x = cos(th) x^2, u_y = sin(th) x^2
    work_f = np.trapezoid((np.cos(th) * px + np.sin(th) * py) * xx, r)
    work_e = np.trapezoid((-np.sin(th) * px + np.cos(th) * py) * xx, r)
    assert float(forces[0] @ np.concatenate([nodal, z])) == pytest.approx(work_f, rel=1e-6)
    assert float(forces[2] @ np.concatenate([z, nodal])) == pytest.approx(work_e, rel=1e-6)
    np.testing.assert_allclose(torque, np.trapezoid(py * r, r), rtol=1e-6)


def test_tip_deflection_under_uniform_load(wp_model):
    """Static out-of-plane tip deflection is positive downwind and larger when parked."""
    radii = jnp.array([1.75, 35.0])
    f, _ = eqx.filter_jit(S.project_distributed_loads)(wp_model, radii, jnp.array([1e3, 1e3]), jnp.zeros(2), 0.0)
    sd = eqx.filter_jit(S.static_deflection)
    q0 = sd(wp_model, f[0], jnp.asarray(0.0))
    q1 = sd(wp_model, f[0], jnp.asarray(20.0 * np.pi / 30))
    tip = lambda q: S.tip_deflection(wp_model, jnp.stack([q] * 3), 0.0)[0][0]
    assert 0 < float(tip(q1)) < float(tip(q0))
