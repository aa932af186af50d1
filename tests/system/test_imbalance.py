"""Aerodynamic and mass imbalance in the coupled system: a pitch offset of one blade
(``PitchSchedule.blade_offset``) and a point mass (``PointMass``).

The pitch offset tests share one evaluation set-up (12 m/s, 5 deg, 20 rpm, the default
reduced structure, a deflected and moving blade state, the same on every blade); the
simulations share one compilation (every system carries a point mass per blade and a pitch
offset per blade, zeros where intact)."""

import equinox as eqx
import jax
import jax.numpy as jnp
import numpy as np
import pytest

import jaxrotor as jr
from helpers import central_difference
from jaxrotor import structure as st
from jaxrotor import system as sy
from jaxrotor.control import PitchOffset, PitchSchedule

PITCH, D = np.radians(5.0), np.radians(2.0)


@pytest.fixture(scope="module")
def setup(windpact):
    system = sy.build_system(windpact, wind=12.0, pitch=PITCH)
    y0 = sy.initial_state(system, jr.units.rpm_to_rad_s(20.0), azimuth=0.3)
    k = system.n_dof
    q = jnp.tile(0.05 * jnp.arange(1, k + 1, dtype=float), (3, 1))  # the same deflection on every blade
    y = eqx.tree_at(lambda s: (s.q, s.qdot), y0, (q, -0.4 * q))
    return system, y, sy.evaluate


def _with_offset(system, offset):
    return eqx.tree_at(lambda s: s.pitch, system, system.pitch.with_blade_offset(offset))


def test_zero_offset_is_todays_evaluation_exactly(setup):
    system, y, ev = setup
    d0, l0 = ev(system, jnp.asarray(0.0), y)
    d1, l1 = ev(_with_offset(system, jnp.zeros(3)), jnp.asarray(0.0), y)
    for a, b in zip(jax.tree_util.tree_leaves(d0), jax.tree_util.tree_leaves(d1)):
        np.testing.assert_array_equal(a, b)
    for name in ("normal_load", "tangential_load", "blade_torque", "blade_thrust", "tip_oop", "tip_ip"):
        np.testing.assert_array_equal(getattr(l0, name), getattr(l1, name))
    np.testing.assert_array_equal(l1.pitch, np.full(3, PITCH))


def test_offset_blade_sees_the_collective_pitch_plus_offset(setup):
    """Blade 2 (index 1) at 5 + 2 deg has, to rounding, the loads (BEM with the FSI inflow
    of its motion, load and tip-deflection projections) of every blade of an intact rotor at
    7 deg; the other blades those of the intact rotor at 5 deg."""
    system, y, ev = setup
    t = jnp.asarray(0.0)
    _, lo = ev(_with_offset(system, jnp.array([0.0, D, 0.0])), t, y)
    _, l5 = ev(system, t, y)
    _, l7 = ev(eqx.tree_at(lambda s: s.pitch, system, PitchSchedule.constant(PITCH + D)), t, y)
    for name in ("normal_load", "tangential_load", "blade_torque", "blade_thrust", "tip_oop", "tip_ip",
                 "angle_of_attack"):
        a, r5, r7 = (np.asarray(getattr(x, name)) for x in (lo, l5, l7))
        np.testing.assert_allclose(a[1], r7[1], rtol=1e-12, atol=1e-12)
        np.testing.assert_allclose(a[[0, 2]], r5[[0, 2]], rtol=1e-12, atol=1e-12)
    assert float(lo.blade_torque[1]) < 0.95 * float(lo.blade_torque[0])  # feathered: less torque and thrust
    assert float(lo.blade_thrust[1]) < 0.95 * float(lo.blade_thrust[0])


def test_blade_loads_are_differentiable_in_the_offsets(setup):
    """d(blade torque, blade thrust)/d(offsets) against central differences: a diagonal
    Jacobian (each blade's loads depend on its own pitch only)."""
    system, y, _ = setup

    def loads(off):
        _, ld = sy.evaluate(_with_offset(system, off), jnp.asarray(0.0), y)
        return jnp.concatenate([ld.blade_torque / 1e5, ld.blade_thrust / 1e4])

    both = jax.jit(lambda x: (loads(x), jax.jacfwd(loads)(x)))
    x = jnp.array([0.01, -0.02, 0.0])
    jac = np.asarray(both(x)[1])
    fd = np.asarray(central_difference(lambda v: both(v)[0], x, 1e-5))
    np.testing.assert_allclose(jac, fd, rtol=1e-5, atol=1e-6 * np.abs(jac).max())
    off_diagonal = jac.reshape(2, 3, 3) * (1 - np.eye(3))
    assert np.abs(off_diagonal).max() == 0.0
    assert np.all(np.diagonal(jac.reshape(2, 3, 3), axis1=1, axis2=2) < 0)


def test_point_mass_gives_a_1p_rotor_speed_swing_and_pitch_channels(windpact):
    r"""2 s from 20 rpm, the rotor-blade system in vacuum (no aerodynamic or generator torque:
    the gravity imbalance alone drives the rotor): 200 kg at 30 m on blade 1. Energy
    conservation of the rigid rotor gives $\frac12 J \Omega^2 + g m r \cos\psi_1$ = const:
    the rotor speed rises while the heavy blade descends and falls after it passes the bottom
    (psi = pi at 1.5 s). Measured: the elastic rotor follows it within 8 % of the swing
    (0.016 rad/s; the blades' sag under the added mass), the intact rotor stays within
    6e-5 rad/s of 20 rpm (its blades' own sag). A third run with blade 3 at +2 deg shows it in BldPitch3."""
    m, r = 200.0, 30.0
    vacuum = sy.CouplingOptions(aerodynamics=False, generator=False)

    def run(masses, offsets):  # every run the same pytree structure: one compilation
        system = sy.build_system(windpact, wind=12.0, pitch=PITCH, coupling=vacuum,
                                 faults=(st.PointMass(None, jnp.full(3, r), jnp.asarray(masses)),
                                         PitchOffset(None, jnp.asarray(offsets))))
        return system, sy.simulate(system, 2.0, sy.initial_state(system, jr.units.rpm_to_rad_s(20.0)), dt_save=0.05)

    w0 = jr.units.rpm_to_rad_s(20.0)
    _, intact = run([0.0, 0.0, 0.0], [0.0, 0.0, 0.0])
    system, heavy = run([m, 0.0, 0.0], [0.0, 0.0, 0.0])
    np.testing.assert_allclose(intact.states.rotor_speed, w0, atol=1e-4)
    s = sy.prepare(system).structure
    inertia = float(s.hub_inertia + jnp.sum(s.blades.inertia))
    psi = np.asarray(heavy.states.azimuth)
    rigid = np.sqrt(w0**2 + 2 * 9.80665 * m * r * (np.cos(psi[0]) - np.cos(psi)) / inertia) - w0
    got = np.asarray(heavy.states.rotor_speed) - w0
    assert rigid.max() > 0.015
    np.testing.assert_allclose(got, rigid, atol=0.1 * rigid.max())
    i_top = int(np.argmax(got))
    assert 2.6 < psi[i_top] < 3.7 and got[-1] < got[i_top] - 0.003  # a swing at 1P: the peak at the bottom
    sys3, pitched = run([0.0, 0.0, 0.0], [0.0, 0.0, D])
    ds = sy.to_dataset(sys3, pitched)
    np.testing.assert_allclose(ds["BldPitch1"].values, 5.0, rtol=1e-12)
    np.testing.assert_allclose(ds["BldPitch3"].values, 7.0, rtol=1e-12)


def test_bad_offsets_are_named(windpact):
    with pytest.raises(jr.InputError, match=r"PitchOffset.offset: must lie in \[-30, 30\] deg, got 90 deg"):
        PitchOffset(0, np.radians(90.0))
    with pytest.raises(jr.InputError, match=r"PitchOffset.blade: blade index 3 outside 0..2"):
        sy.build_system(windpact, faults=(PitchOffset(3, 0.01),))
    with pytest.raises(jr.InputError, match=r"PitchSchedule.blade_offset: must lie in \[-30, 30\] deg"):
        PitchSchedule.constant(0.1).with_blade_offset(jnp.array([0.0, 0.6, 0.0]))
    with pytest.raises(jr.InputError, match=r"RotorSystem.pitch.blade_offset: shape \(2,\)"):
        sy.build_system(windpact, pitch=PitchSchedule([0.0], [0.1], blade_offset=jnp.zeros(2)))
