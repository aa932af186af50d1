"""A broken blade (thesis 6.4): the model of the kept part, the state map across the break,
the rotor imbalance it leaves, and its bad input."""

import jax.numpy as jnp
import numpy as np
import pytest

from jaxrotor import structure as S
from jaxrotor._validate import InputError

BREAK = S.BrokenBlade(2, 3, 50.0)  # the thesis: blade 3, node 3 of 15, at 50 s


@pytest.fixture(scope="module")
def broken(wp_model):
    after, t_map = S.break_blade(wp_model, wp_model, BREAK)
    return after, t_map


def test_kept_part_is_the_short_blade(wp_model, broken, modes_fn):
    after, _ = broken
    props = wp_model.elements
    l = float(props.element_length[2])
    # mass and its moments: the first 3 elements' integrals, exactly
    for power, name in ((0, "blade_mass"), (1, "first_moment"), (2, "inertia")):
        kept = S.elements.element_integral(S.ElementProperties(*(getattr(props, f)[2] for f in (
            "hub_radius", "length", "mass_density", "flap_stiffness", "edge_stiffness", "twist"))), power)[:3].sum()
        assert float(getattr(after.blades, name)[2]) == pytest.approx(float(kept), rel=1e-12)
        assert float(getattr(after.blades, name)[0]) == float(getattr(wp_model.blades, name)[0])  # others intact
    assert float(S.break_radius(wp_model, BREAK)) == pytest.approx(1.75 + 3 * l, rel=1e-14)
    # its spectrum: the short blade's own FEM plus the lost DOFs at 0 Hz (unit mass, no
    # stiffness, decoupled), rotating at 17 rpm
    w = jnp.asarray(17.0 * np.pi / 30)
    short = S.fem_operators(S.ElementProperties(
        props.hub_radius[2], props.length[2] * 3 / 15, props.mass_density[2, :3], props.flap_stiffness[2, :3],
        props.edge_stiffness[2, :3], props.twist[2, :3]), wp_model.options)
    f_short = np.sort(np.asarray(modes_fn(short, wp_model.options, w).frequencies_hz))
    f_pad = np.sort(np.asarray(modes_fn(after.blade(2), wp_model.options, w).frequencies_hz))
    assert np.sum(np.abs(f_pad) < 1e-6) == 60 - 12
    np.testing.assert_allclose(f_pad[-12:], f_short, rtol=1e-9)
    assert f_short[0] > 30.0 > float(modes_fn(wp_model.blade(2), wp_model.options, w).frequencies_hz[0]) * 10


def test_state_map(wp_model, broken):
    _, t_map = broken
    kept = np.zeros(60)
    kept[np.r_[0:6, 30:36]] = 1.0
    np.testing.assert_allclose(np.asarray(t_map), np.diag(kept), atol=1e-14)  # FEM: kept DOFs kept, lost at 0
    # reduced: the mass-weighted least-squares fit of the old deflection on the kept part
    red = S.modal_reduction(wp_model, 2, 1, rotor_speed=2.0, pitch=0.26)
    after_r, t_r = S.break_blade(wp_model, red, BREAK, 2, 1, 2.0, 0.26)
    fem_after = S.broken_fem_blade(wp_model, 2, 3)
    m_kept = np.asarray(fem_after.mass) * kept[:, None] * kept[None, :]
    phi_old, phi_new = np.asarray(red.blade(2).basis), np.asarray(after_r.blade(2).basis)
    q = np.array([0.3, -0.02, 0.05])
    resid = phi_new @ (np.asarray(t_r) @ q) - kept * (phi_old @ q)
    assert np.abs(phi_new.T @ m_kept @ resid).max() < 1e-10 * np.abs(phi_new.T @ m_kept @ (kept * (phi_old @ q))).max()
    assert np.all(phi_new[kept == 0] == 0)


def test_gravity_imbalance_of_the_lost_part(wp_model, broken, dyn_fn):
    # at rest the rotor's gravity torque is that of the lost part's first moment: g dS sin(psi_3)
    after, _ = broken
    z = jnp.zeros((3, wp_model.n_dof))
    ds = float(wp_model.blades.first_moment[2] - after.blades.first_moment[2])
    for az in (0.0, 0.7, 2.0):
        _, rhs_intact = dyn_fn(wp_model, z, z, jnp.asarray(az), jnp.asarray(0.0), jnp.asarray(0.0))
        _, rhs = dyn_fn(after, z, z, jnp.asarray(az), jnp.asarray(0.0), jnp.asarray(0.0))
        assert abs(float(rhs_intact[0])) < 1e-9 * 9.81 * ds
        assert float(rhs[0]) == pytest.approx(-9.80665 * np.sin(az + 4 * np.pi / 3) * ds, rel=1e-9)


@pytest.mark.parametrize("node, match", [(0, "node 0 is the root"), (15, "outside 1..14"), (20, "outside 1..14")])
def test_bad_break_node(wp_model, node, match):
    with pytest.raises(InputError, match=match):
        S.break_blade(wp_model, wp_model, S.BrokenBlade(2, node, 1.0))


def test_bad_break_blade_and_time(wp_model):
    with pytest.raises(InputError, match="blade index 3 outside 0..2"):
        S.break_blade(wp_model, wp_model, S.BrokenBlade(3, 3, 1.0))
    with pytest.raises(InputError, match="BrokenBlade.time: must be finite"):
        S.BrokenBlade(2, 3, float("nan"))
