"""Faults as element parameter changes: ice, stiffness loss, bilinear crack; differentiable
in their magnitude; bad input is named."""

import equinox as eqx
import jax
import jax.numpy as jnp
import numpy as np
import pytest

from jaxrotor import structure as S
from jaxrotor._validate import InputError

RPM = np.pi / 30.0


def test_ice_mass_and_frequency(windpact, wp_model):
    iced = S.build_rotor_model(windpact, 15, faults=(S.IceAccretion(2, (5,), 2.0),))
    b = iced.blades
    e = iced.elements
    added = float(jnp.mean(e.mass_density[2, 5]) * e.element_length[2] / 2.0)  # doubled: + rho l
    assert float(b.blade_mass[2] - b.blade_mass[0]) == pytest.approx(added, rel=1e-12)
    np.testing.assert_allclose(b.mass[0], wp_model.blades.mass[0], rtol=1e-14)
    f_ice = S.rotor_blade_modes(iced, 16.24 * RPM, blade=2).first_flap_edge(1)[0]
    f_ok = S.rotor_blade_modes(iced, 16.24 * RPM, blade=0).first_flap_edge(1)[0]
    assert float(f_ice[0]) < float(f_ok[0])
    # the iced blade unbalances the rotor: a 1P gravity torque
    _, rhs = S.rotor_dynamics(iced, jnp.zeros((3, iced.n_dof)), jnp.zeros((3, iced.n_dof)), 0.0, 2.0, 0.0)
    phi2 = 4 * np.pi / 3
    assert float(rhs[0]) == pytest.approx(9.80665 * np.sin(phi2) * float(b.first_moment[2] - b.first_moment[0]), rel=1e-9)


def test_fault_magnitudes_are_differentiable(windpact):
    sb = windpact.structural_blade

    def f1(mag):
        base = S.element_properties(sb, 1.75, 35.0, 15)
        props, _ = S.faults.apply_faults(base, 3, (S.IceAccretion(0, (5, 6), mag[0]),
                                                  S.StiffnessLoss(0, (3,), mag[1], mag[1])))
        ops = S.fem_operators(jax.tree_util.tree_map(lambda a: a[0], props))
        return S.blade_modes(ops, S.StructureOptions(), 2.0, 0.0).frequencies_hz[:2]

    x = jnp.array([1.5, 0.3])
    jac = jax.jit(jax.jacfwd(f1))(x)
    fj = jax.jit(f1)
    h = 1e-4
    fd = jnp.stack([(fj(x.at[i].add(h)) - fj(x.at[i].add(-h))) / (2 * h) for i in range(2)], -1)
    np.testing.assert_allclose(jac, fd, rtol=1e-6)
    assert np.all(np.asarray(jac) < 0)  # more ice, more stiffness loss: lower frequencies


def test_bilinear_crack_switches_with_curvature(windpact):
    model = S.build_rotor_model(windpact, 15, faults=(S.BilinearCrack(2, 5, 0.5),), damping=None)
    ops = model.blade(2)
    kc = np.asarray(ops.crack_stiffness)
    assert np.linalg.eigvalsh(kc).max() < 1e-6 * np.abs(kc).max()  # a softening, NSD
    # open crack: lower first flap frequency; closed: intact
    f_open = S.rotor_blade_modes(model, 0.0, blade=2).frequencies_hz
    f_closed = S.blade_modes(ops, model.options, 0.0, 0.0, crack_open=False).frequencies_hz
    f_open = S.blade_modes(ops, model.options, 0.0, 0.0, crack_open=True).frequencies_hz
    f_intact = S.rotor_blade_modes(model, 0.0, blade=0).frequencies_hz
    np.testing.assert_allclose(f_closed, f_intact, rtol=1e-12)
    assert float(f_open[0]) < float(f_intact[0])
    # in the dynamics, bending downwind (positive flap curvature) opens it, upwind closes it
    q = jnp.zeros((3, model.n_dof)).at[2].set(ops.stiffness.shape[0] and jnp.linalg.solve(
        ops.stiffness, ops.weight_f))  # a downwind-bent shape
    _, rhs_pos = S.rotor_dynamics(model, q, 0 * q, 0.0, 0.0, 0.0)
    _, rhs_neg = S.rotor_dynamics(model, -q, 0 * q, 0.0, 0.0, 0.0)
    k = model.n_dof
    el_pos = -rhs_pos[1 + 2 * k:]
    el_neg = rhs_neg[1 + 2 * k:]
    assert float(ops.crack_curvature @ q[2]) > 0
    assert float(jnp.linalg.norm(el_pos)) < float(jnp.linalg.norm(el_neg))  # softer in tension


def test_bad_input_is_named(windpact):
    with pytest.raises(InputError, match="elements"):
        S.build_rotor_model(windpact, 15, faults=(S.IceAccretion(0, (15,)),))
    with pytest.raises(InputError, match="blade"):
        S.build_rotor_model(windpact, 15, faults=(S.StiffnessLoss(3, (1,), 0.2),))
    with pytest.raises(InputError, match="fraction"):
        S.StiffnessLoss(0, (1,), 1.5)
    with pytest.raises(InputError, match="n_elements"):
        S.build_rotor_model(windpact, 0)
    with pytest.raises(InputError, match="sampling"):
        S.build_rotor_model(windpact, 15, sampling="spline")
