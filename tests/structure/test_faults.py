"""Faults as element parameter changes: ice, stiffness loss, bilinear crack; differentiable
in their magnitude; bad input is named."""

import jax
import jax.numpy as jnp
import numpy as np
import pytest

from helpers import central_difference
from jaxrotor import structure as S
from jaxrotor._validate import InputError

RPM = np.pi / 30.0


def test_ice_mass_and_frequency(small, modes_fn, dyn_fn):
    # blade 1, element 2: density x 3 (the thesis doubles element 6 of blade 3)
    b, e = small.blades, small.elements
    added = float(2.0 * jnp.mean(e.mass_density[0, 2]) * e.element_length[0])
    assert float(b.blade_mass[1] - b.blade_mass[0]) == pytest.approx(added, rel=1e-12)
    np.testing.assert_allclose(b.stiffness[1], b.stiffness[0], rtol=1e-14)
    w = jnp.asarray(16.24 * RPM)
    f_ice = modes_fn(small.blade(1), small.options, w).first_flap_edge(1)[0]
    f_ok = modes_fn(small.blade(0), small.options, w).first_flap_edge(1)[0]
    assert float(f_ice[0]) < float(f_ok[0])
    # the iced blade unbalances the rotor: a 1P gravity torque g sin(phi_1) dS1
    z = jnp.zeros((3, small.n_dof))
    for az in (0.0, 1.0):
        _, rhs = dyn_fn(small, z, z, jnp.asarray(az), jnp.asarray(2.0), jnp.asarray(0.0))
        ds1 = float(b.first_moment[1] - b.first_moment[0])
        assert float(rhs[0]) == pytest.approx(9.80665 * np.sin(az + 2 * np.pi / 3) * ds1, rel=1e-9)


def test_fault_magnitudes_are_differentiable(windpact):
    sb = windpact.structural_blade

    def f1(mag):
        base = S.element_properties(sb, 1.75, 35.0, 15)
        props, _ = S._faults.apply_faults(base, 3, (S.IceAccretion(0, (5, 6), mag[0]),
                                                  S.StiffnessLoss(0, (3,), mag[1], mag[1])))
        ops = S.fem_operators(jax.tree_util.tree_map(lambda a: a[0], props))
        return S.blade_modes(ops, S.StructureOptions(), 2.0, 0.0).frequencies_hz[:2]

    x = jnp.array([1.5, 0.3])
    both = jax.jit(lambda x: (f1(x), jax.jacfwd(f1)(x)))  # one compile for values and Jacobian
    jac = both(x)[1]
    fd = central_difference(lambda v: both(v)[0], x, 1e-4)
    np.testing.assert_allclose(jac, fd, rtol=1e-6)
    assert np.all(np.asarray(jac) < 0)  # more ice, more stiffness loss: lower frequencies


def test_bilinear_crack_switches_with_curvature(windpact, modes_fn, dyn_fn):
    model = S.build_rotor_model(windpact, 15, faults=(S.BilinearCrack(2, 5, 0.5),), damping=None)
    ops = model.blade(2)
    kc = np.asarray(ops.crack_stiffness)
    assert np.linalg.eigvalsh(kc).max() < 1e-6 * np.abs(kc).max()  # a softening, NSD
    # open crack: lower first flap frequency; closed: intact
    z0 = jnp.asarray(0.0)
    f_closed = modes_fn(ops, model.options, z0, z0, crack_open=jnp.asarray(0.0)).frequencies_hz
    f_open = modes_fn(ops, model.options, z0, z0, crack_open=jnp.asarray(1.0)).frequencies_hz
    f_intact = modes_fn(model.blade(0), model.options, z0, z0, crack_open=jnp.asarray(0.0)).frequencies_hz
    np.testing.assert_allclose(f_closed, f_intact, rtol=1e-12)
    assert float(f_open[0]) < float(f_intact[0])
    # in the dynamics, bending downwind (positive flap curvature) opens it, upwind closes it
    q = jnp.zeros((3, model.n_dof)).at[2].set(ops.stiffness.shape[0] and jnp.linalg.solve(
        ops.stiffness, ops.weight_f))  # a downwind-bent shape
    _, rhs_pos = dyn_fn(model, q, 0 * q, 0.0, 0.0, 0.0)
    _, rhs_neg = dyn_fn(model, -q, 0 * q, 0.0, 0.0, 0.0)
    k = model.n_dof
    _, rhs_0 = dyn_fn(model, 0 * q, 0 * q, 0.0, 0.0, 0.0)  # the in-plane weight
    work_pos = -float(q[2] @ (rhs_pos - rhs_0)[1 + 2 * k:])  # q^T K(q) q
    work_neg = float(q[2] @ (rhs_neg - rhs_0)[1 + 2 * k:])  # q^T K(-q) q
    assert float(ops.crack_curvature @ q[2]) > 0
    k_closed = S.effective_stiffness(ops, model.options, 0.0, 0.0, 4 * np.pi / 3, model.gravity)
    assert work_neg == pytest.approx(float(q[2] @ k_closed @ q[2]), rel=1e-12)  # closed
    assert work_pos == pytest.approx(work_neg + float(q[2] @ ops.crack_stiffness @ q[2]), rel=1e-12)
    assert work_pos < work_neg  # softer in tension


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
