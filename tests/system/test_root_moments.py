"""Blade root bending moments by force summation (``RootMxb1..3``, ``RootMyb1..3``,
:func:`jaxrotor.structure.root_moments`).

Checks: the channels and their units; at steady operation (12 m/s, pitch 15 deg, default
reduced model) the mean flapwise moment is the aerodynamic moment less the centrifugal
relief, computed here independently from the section loads, the deflected shape and the
station mass density; gravity on a parked rotor gives the blade's first mass moment about
its root (station data) times ``g sin(azimuth)``, projected on the pitched axes; the
reduced model's mean against the full FEM's; the FEM's force summation against its
bending moment ``EI w''`` at the root in quasi-static states (blades at rest relative to
the rotor, every acceleration zero).

The quasi-static states are solved directly (chord iterations on the blade
accelerations, the loads at rest relative to the rotor not depending on the deflection)
instead of integrated, so the FEM is compiled once and not through a solver."""

import equinox as eqx
import jax
import jax.numpy as jnp
import numpy as np
import pytest

from jaxrotor import structure as st
from jaxrotor import system as sy
from jaxrotor.structure import elements as el

WIND, PITCH, OMEGA = 12.0, np.radians(15.0), 1.684  # rad/s: the steady speed at 12 m/s, 15 deg
T_FINAL = 14.0
G = 9.80665
AZIMUTHS = jnp.radians(jnp.arange(0.0, 120.0, 30.0))  # x 3 blades: every 30 deg
OVERSHOOT = 1.5


@eqx.filter_jit
def equilibria(system, azimuths, rotor_speed):
    """States with the blades at rest relative to the rotor (``qdot = 0``) where the blade
    accelerations vanish, at fixed azimuths and rotor speed, with their loads.

    At ``qdot = 0`` the aerodynamic loads do not depend on ``q`` (the sections do not move
    in the wind, the FSI sees ``qdot`` only), so the Jacobian of ``qdd(q)`` is the
    structure's; chord iterations with it converge in a few steps."""
    p = sy.prepare(system)
    nb, k = system.n_blades, system.n_dof
    theta = system.pitch.blade_pitch(0.0)

    def one(az):
        base = sy.SystemState.at_rest(nb, k, rotor_speed, az)
        jac = jax.jacfwd(lambda qf: st.accelerations(p.structure, qf.reshape(nb, k), base.qdot, az, rotor_speed,
                                                     theta, mass_inverse=p.mass_inverse)[1].reshape(-1))(
            jnp.zeros(nb * k))

        def step(q, _):
            y = eqx.tree_at(lambda s: s.q, base, q)
            d, loads = sy.evaluate(p, jnp.asarray(0.0), y)
            return q - jnp.linalg.solve(jac, d.qdot.reshape(-1)).reshape(nb, k), (y, d, loads)

        _, out = jax.lax.scan(step, base.q, None, length=4)
        y, d, loads = jax.tree_util.tree_map(lambda a: a[-1], out)
        # out of equilibrium: the deflection OVERSHOOT times the equilibrium one, at rest
        over = eqx.tree_at(lambda s: s.q, y, OVERSHOOT * y.q)
        d_over, loads_over = sy.evaluate(p, jnp.asarray(0.0), over)
        return y, d, loads, (over, d_over, loads_over)

    return jax.vmap(one)(azimuths)


@eqx.filter_jit
def parked_gravity_moments(model, azimuths, pitch, radii):
    """Structure alone, parked (Omega = 0), no load but gravity: the root moments where
    every blade acceleration vanishes, at each azimuth, each shape (n, B)."""
    nb, k = model.n_blades, model.n_dof

    def one(az):
        acc = lambda q: st.accelerations(model, q.reshape(nb, k), jnp.zeros((nb, k)), az, 0.0, pitch)
        q = jnp.zeros(nb * k)
        jac = jax.jacfwd(lambda x: acc(x)[1].reshape(-1))(q)
        for _ in range(3):
            q = q - jnp.linalg.solve(jac, acc(q)[1].reshape(-1))
        acc_r, qdd = acc(q)
        zero = jnp.zeros((nb, radii.shape[0]))
        return st.root_moments(model, radii, zero, zero, pitch, q.reshape(nb, k), qdd, az, 0.0, acc_r)

    return jax.vmap(one)(azimuths)


def _first_mass_moment_stations(turbine):
    """int rho x dx about the blade root from the station data (trapezoid), kg m."""
    sb = turbine.structural_blade
    x = np.asarray(sb.span_fraction) * float(turbine.rotor.tip_radius - turbine.rotor.hub_radius)
    return float(np.trapezoid(np.asarray(sb.mass_density) * x, x))


@pytest.fixture(scope="module")
def reduced_run(windpact):
    system = sy.build_system(windpact, wind=WIND, pitch=PITCH)
    return system, sy.simulate(system, T_FINAL, sy.initial_state(system, OMEGA), dt_save=0.02)


@pytest.fixture(scope="module")
def fem(windpact):
    system = sy.build_system(windpact, wind=WIND, pitch=PITCH, structural_model="fem")
    return system, equilibria(system, AZIMUTHS, jnp.asarray(OMEGA))


def _last_revolutions(sim, n=2):
    t, om = np.asarray(sim.ts), np.asarray(sim.states.rotor_speed)
    return t >= t[-1] - n * 2 * np.pi / om[-1]


def test_channels(reduced_run):
    """The channels (their values and units in kN m: tests/system/test_simulate.py)."""
    names = sy.channel_names(reduced_run[0])
    assert {"RootMxb1", "RootMxb2", "RootMxb3", "RootMyb1", "RootMyb2", "RootMyb3", "RotTorq", "RotThrust"} <= set(names)


def test_steady_flap_moment_is_aerodynamic_less_centrifugal_relief(reduced_run, windpact):
    """Mean over the last two revolutions: RootMyb = int x (cos th p_n + sin th p_t) dr
    - Omega^2 int rho r u_f dr + Omega^2 sin th int rho x u_y dr (inertia and gravity
    average out), every integral a trapezoid over the aerodynamic load radii with the
    station mass density; and the centrifugal relief is positive and below its bound
    Omega^2 max|u_tip| int rho r dr."""
    system, sim = reduced_run
    sel = _last_revolutions(sim)
    ld, q = sim.loads, np.asarray(sim.states.q)[sel]
    rh, rt = float(windpact.rotor.hub_radius), float(windpact.rotor.tip_radius)
    r = np.concatenate([[rh], np.asarray(system.radius), [rt]])
    pad = lambda a: np.concatenate([np.zeros(a.shape[:-1] + (1,)), a, np.zeros(a.shape[:-1] + (1,))], -1)
    pn, pt = pad(np.asarray(ld.normal_load)[sel]), pad(np.asarray(ld.tangential_load)[sel])
    c, s = np.cos(PITCH), np.sin(PITCH)
    aero = np.trapezoid((c * pn + s * pt) * (r - rh), r, axis=-1)  # (n, B)
    # flap and edge deflection at the radii (zero at the root, the tip from tip_f / tip_e)
    blades = system.structure.blades
    at = lambda shape, tip: np.concatenate([np.zeros(q.shape[:2] + (1,)), np.einsum("bpk,nbk->nbp", shape, q),
                                             np.einsum("bk,nbk->nb", tip, q)[..., None]], -1)
    shape_flap, shape_edge = sy.section_shapes(system.structure, system.radius)
    uf, ue = at(np.asarray(shape_flap), np.asarray(blades.tip_f)), at(np.asarray(shape_edge), np.asarray(blades.tip_e))
    sb = windpact.structural_blade
    rho = np.interp((r - rh) / (rt - rh), np.asarray(sb.span_fraction), np.asarray(sb.mass_density))
    omega2 = np.asarray(sim.states.rotor_speed)[sel, None] ** 2
    relief = omega2 * np.trapezoid(rho * r * uf, r, axis=-1)
    softening = omega2 * s * np.trapezoid(rho * (r - rh) * (s * uf + c * ue), r, axis=-1)
    myb = np.asarray(ld.root_flap_moment)[sel]
    for j in range(3):
        assert myb[:, j].mean() == pytest.approx((aero - relief + softening)[:, j].mean(), rel=5e-3)
        # the rigid-blade estimate: the aerodynamic moment, less a relief within its bound
        bound = float(np.max(omega2) * np.max(np.abs(uf[:, j, -1])) * np.trapezoid(rho * r, r))
        assert 0.0 < aero[:, j].mean() - myb[:, j].mean() < bound


@pytest.mark.parametrize("model", ["reduced", "elastodyn", "fem"])
def test_gravity_on_a_parked_blade(windpact, model):
    """Parked (Omega = 0), no aerodynamic load, every acceleration zero: blade j's
    RootMxb = cos(pitch) g S sin(psi_j) and RootMyb = sin(pitch) g S sin(psi_j), S the
    blade's first mass moment about its root (station data, within 2 %; the model's
    element-mean mass density has it 1.4 % higher) -- ElastoDyn's signs: a blade going
    down (psi = 90 deg) loads its root edgewise towards the leading edge."""
    model_ = sy.build_system(windpact, wind=WIND, pitch=PITCH, structural_model=model).structure
    nb = model_.n_blades
    rh, rt = float(windpact.rotor.hub_radius), float(windpact.rotor.tip_radius)
    psi = np.radians([0.0, 30.0, 60.0, 90.0, 150.0, 210.0, 270.0])
    flap, edge = (np.asarray(v) for v in parked_gravity_moments(model_, jnp.asarray(psi), jnp.asarray(PITCH),
                                                                  jnp.array([rh, rt])))
    blade_psi = psi[:, None] + 2 * np.pi * np.arange(nb) / nb
    s_root = _first_mass_moment_stations(windpact)
    amp = G * s_root
    np.testing.assert_allclose(edge, np.cos(PITCH) * amp * np.sin(blade_psi), rtol=0, atol=0.02 * amp)
    np.testing.assert_allclose(flap, np.sin(PITCH) * amp * np.sin(blade_psi), rtol=0, atol=0.02 * amp)
    assert edge[3, 0] > 0  # blade 1 horizontal, going down
    # against the model's own mass distribution: exact up to the (tiny) deflection terms
    s_model = float(model_.blades.first_moment[0] - rh * model_.blades.blade_mass[0])
    np.testing.assert_allclose(edge, np.cos(PITCH) * G * s_model * np.sin(blade_psi), rtol=0, atol=2e-3 * amp)


def test_gravity_in_the_coupled_system(fem, windpact):
    """The same through the coupled system's evaluation (FEM, aerodynamics on): a parked
    rotor in 12 m/s wind, gravity on minus gravity off, quasi-static: the sin(psi) part of
    blade 1's RootMxb is cos(pitch) g S."""
    system, _ = fem
    no_g = eqx.tree_at(lambda s: s.structure.gravity, system, jnp.zeros_like(system.structure.gravity))
    on = equilibria(system, AZIMUTHS, jnp.asarray(0.0))[2]
    off = equilibria(no_g, AZIMUTHS, jnp.asarray(0.0))[2]
    psi = (np.asarray(AZIMUTHS)[:, None] + 2 * np.pi * np.arange(3) / 3).ravel()
    basis = np.stack([np.sin(psi), np.cos(psi), np.ones_like(psi)], 1)
    for field, proj in (("root_edge_moment", np.cos(PITCH)), ("root_flap_moment", np.sin(PITCH))):
        diff = (np.asarray(getattr(on, field)) - np.asarray(getattr(off, field))).ravel()
        a_sin, a_cos, _ = np.linalg.lstsq(basis, diff, rcond=None)[0]
        assert a_sin == pytest.approx(proj * G * _first_mass_moment_stations(windpact), rel=0.02)
        assert abs(a_cos) < 0.01 * abs(a_sin)


def test_reduced_and_fem_mean_flap_moment(reduced_run, fem):
    """Steady 12 m/s: the reduced model's mean RootMyb (simulated, last two revolutions)
    against the FEM's quasi-static mean over the azimuth."""
    _, sim = reduced_run
    _, (_, _, loads, _) = fem
    reduced = np.asarray(sim.loads.root_flap_moment)[_last_revolutions(sim)].mean()
    assert reduced == pytest.approx(np.asarray(loads.root_flap_moment).mean(), rel=0.01)


def test_fem_force_summation_against_root_curvature(fem):
    """Quasi-static FEM states at 12 m/s (aerodynamic, gravity and centrifugal loads): the
    force summation against the bending moments at the root from the first element's
    curvature, M = EI kappa with the twist-coupled stiffness (flap within 1 %, edge within
    2 % of its largest value)."""
    system, (y, d, loads, _) = fem
    assert float(jnp.max(jnp.abs(d.qdot))) < 1e-6
    m_flap, m_edge = _root_curvature_moments(system, y.q)
    np.testing.assert_allclose(np.asarray(loads.root_flap_moment), m_flap, rtol=0.01)
    edge = np.asarray(loads.root_edge_moment)
    np.testing.assert_allclose(edge, m_edge, rtol=0, atol=0.02 * np.max(np.abs(edge)))


def test_fem_inertial_loads(fem):
    """Out of equilibrium: the quasi-static deflections times 1.5, at rest relative to the
    rotor, so the blades accelerate back. The force summation with the inertial loads
    (-rho a) still equals EI kappa at the root, 1.5 times the equilibrium moment, where the
    external loads alone (the same as at equilibrium: the sections do not move in the
    wind) would give about the equilibrium one (flap within 1.5 %, edge within 3 % of its
    largest value)."""
    system, (_, _, loads_eq, (over, d, loads)) = fem
    assert float(jnp.max(jnp.abs(d.qdot))) > 1.0  # really accelerating
    m_flap, m_edge = _root_curvature_moments(system, over.q)
    flap = np.asarray(loads.root_flap_moment)
    np.testing.assert_allclose(flap, m_flap, rtol=0.015)
    np.testing.assert_allclose(flap, OVERSHOOT * np.asarray(loads_eq.root_flap_moment), rtol=0.01)
    edge = np.asarray(loads.root_edge_moment)
    np.testing.assert_allclose(edge, m_edge, rtol=0, atol=0.03 * np.max(np.abs(edge)))


def _root_curvature_moments(system, q):
    """Bending moments at the root from the first element's curvature, M = EI kappa with
    the twist-coupled stiffness (FEM nodal coordinates, every blade), N m."""
    props = jax.tree_util.tree_map(lambda a: a[0], system.structure.elements)
    m, l = props.n_elements, float(props.element_length)
    _, _, ddn = el.hermite(jnp.asarray(0.0), l)  # at the root: (w0, theta0) = 0
    q = np.asarray(q)
    kf = ddn[2] * q[..., 0] + ddn[3] * q[..., 1]
    ke = ddn[2] * q[..., 2 * m] + ddn[3] * q[..., 2 * m + 1]
    eif, eie, tw = (float(getattr(props, n)[0, 0]) for n in ("flap_stiffness", "edge_stiffness", "twist"))
    c, s = np.cos(tw), np.sin(tw)
    return ((eif * c**2 + eie * s**2) * kf + (eif - eie) * s * c * ke,
            (eif - eie) * s * c * kf + (eif * s**2 + eie * c**2) * ke)
