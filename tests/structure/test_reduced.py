"""Modal (Ritz) reduction and the assumed-mode model vs the full FEM."""

import equinox as eqx
import jax
import jax.numpy as jnp
import numpy as np
import pytest

import jaxrotor as jr
from jaxrotor import structure as S

RPM = np.pi / 30.0


@pytest.fixture(scope="module")
def reduced(wp_model):
    return S.modal_reduction(wp_model, 4, 4)


def test_reduction_keeps_rotor_speed_dependence_exact(wp_model, modes_fn):
    # with all 60 modes kept (basis at Omega = 0), K(Omega) = K0 + Omega^2 (Kc - M_yy) is exact
    full = S.modal_reduction(wp_model, 30, 30)
    w, th = 20.3 * RPM, 0.2
    a = modes_fn(wp_model.blade(0), wp_model.options, w, th).frequencies_hz
    b = modes_fn(full.blade(0), full.options, w, th).frequencies_hz
    np.testing.assert_allclose(b[:12], a[:12], rtol=1e-9)


def test_reduced_frequencies_and_tip_deflection_converge(wp_model):
    out = S.compare_reduction(wp_model, (1, 4), rotor_speed=20.3 * RPM)
    r1, r4 = out["reduced"]
    # four flap and four edge modes per blade: the first three of each within 0.01 %
    assert np.nanmax(np.abs(r4["flap_err"])) < 1e-4 and np.nanmax(np.abs(r4["edge_err"])) < 1e-4
    assert abs(r4["tip_err"]) < 2e-3 and abs(r4["tip_err"]) < abs(r1["tip_err"])
    assert 0.3 < out["full"]["tip"] < 1.0  # 1 kN/m on the 33 m blade, m


def test_reduced_model_runs_the_same_dynamics(wp_model, reduced, dyn_fn):
    # the reduced (M, rhs) are the Galerkin projection of the full ones: T^T M T, T^T rhs
    k = reduced.n_dof
    p = 0.1 * jax.random.normal(jax.random.PRNGKey(0), (3, k))
    pd = 0.1 * jax.random.normal(jax.random.PRNGKey(1), (3, k))
    basis = reduced.blades.basis  # (3, 60, 8)
    q, qd = jnp.einsum("bnk,bk->bn", basis, p), jnp.einsum("bnk,bk->bn", basis, pd)
    dyn = dyn_fn
    mr, rr = dyn(reduced, p, pd, 0.5, 2.0, 0.1, rotor_torque=1e4)
    mf, rf = dyn(wp_model, q, qd, 0.5, 2.0, 0.1, rotor_torque=1e4)
    t = jax.scipy.linalg.block_diag(jnp.ones((1, 1)), *basis)
    np.testing.assert_allclose(mr, t.T @ mf @ t, rtol=1e-9, atol=1e-9 * float(jnp.abs(mr).max()))
    np.testing.assert_allclose(rr, t.T @ rf, rtol=1e-9, atol=1e-9 * float(jnp.abs(rr).max()))
    # the reduced blade mass matrix is the identity (mass-normalised basis)
    np.testing.assert_allclose(reduced.blades.mass[0], np.eye(k), atol=1e-10)


def test_cutoff_selection(wp_model, modes_fn):
    red = S.modal_reduction(wp_model, cutoff_hz=10.0)
    f = modes_fn(wp_model.blade(0), wp_model.options).frequencies_hz
    assert red.n_dof == int(np.sum(np.asarray(f) < 10.0))


def test_assumed_mode_model(windpact, wp_model, modes_fn):
    am = S.assumed_mode_model(wp_model, windpact.structural_blade)
    assert am.n_dof == 2
    for rpm in (0.0, 20.3):
        ra = modes_fn(am.blade(0), am.options, rpm * RPM, 0.0)
        rf = modes_fn(wp_model.blade(0), wp_model.options, rpm * RPM, 0.0)
        fa, ea = ra.first_flap_edge(1)
        ff, ef = rf.first_flap_edge(1)
        # Ritz: an upper bound, within 2 % with the ElastoDyn polynomial shapes
        assert 1.0 - 1e-9 < float(fa[0] / ff[0]) < 1.02
        assert 1.0 - 1e-9 < float(ea[0] / ef[0]) < 1.02


def test_reduced_model_explicit_time_integration_conserves_energy(wp_model):
    """Free rotor + 3 reduced blades (2 flap + 2 edge modes), gravity and every coupling term
    on, no damping, no loads: fixed-step RK4 keeps T + V to 1e-8 of the kinetic energy."""
    opts = S.StructureOptions(damping=False)
    model = wp_model.with_options(opts)
    red = S.modal_reduction(model, 2, 2)
    k = red.n_dof

    def f(y):
        az, om, p, pd = y
        a, pdd = S.accelerations(red, p, pd, az, om, 0.1)
        return om, a, pd, pdd

    def rk4(y, _):
        dt = 2e-3
        add = lambda y, d, h: jax.tree_util.tree_map(lambda a, b: a + h * b, y, d)
        k1 = f(y)
        k2 = f(add(y, k1, dt / 2))
        k3 = f(add(y, k2, dt / 2))
        k4 = f(add(y, k3, dt))
        y = jax.tree_util.tree_map(lambda a, b1, b2, b3, b4: a + dt / 6 * (b1 + 2 * b2 + 2 * b3 + b4),
                                   y, k1, k2, k3, k4)
        return y, S.energies(red, y[2], y[3], y[0], y[1], 0.1)["total"]

    y0 = (jnp.asarray(0.0), jnp.asarray(2.0), jnp.zeros((3, k)).at[0, 0].set(0.3), jnp.zeros((3, k)))
    e0 = S.energies(red, y0[2], y0[3], y0[0], y0[1], 0.1)["total"]
    (az, om, p, _), e = jax.jit(lambda y: jax.lax.scan(rk4, y, None, length=1000))(y0)
    drift = float(jnp.max(jnp.abs(e - e0)))
    print(f"energy drift {drift:.3e} J of {float(e0):.6e} J")
    assert drift < 1e-8 * float(e0)
    assert float(az) > 3.0  # the rotor turned ~2 s x 2 rad/s, exchanging energy with gravity
    assert float(jnp.max(jnp.abs(p[1:]))) > 1e-4  # gravity excites the other blades


# --- ElastoDyn's blade model: twisted assumed modes on midpoint-sampled elements
@pytest.fixture(scope="module")
def elastodyn_model(windpact):
    fem = S.build_rotor_model(windpact, options=S.StructureOptions(gravity=False), sampling="midpoint")
    return S.assumed_mode_model(fem, windpact.structural_blade, ("flap1", "flap2", "edge1"), twisted=True)


def test_elastodyn_model_matches_elastodyn_mass_and_frequencies(elastodyn_model, modes_fn):
    """ElastoDyn (OpenFAST v5, ``../shared/validation``): blade mass 3912.590 kg (ED.sum,
    15 midpoint elements); parked free decay, no gravity: flap 1 at 1.225 Hz, edge 1 at
    1.854 Hz, flap 2 at about 3.72 Hz."""
    assert float(elastodyn_model.blades.blade_mass[0]) == pytest.approx(3912.590, abs=1e-3)
    res = modes_fn(elastodyn_model.blade(0), elastodyn_model.options, 0.0, 0.0)
    f = np.sort(np.asarray(res.frequencies_hz))
    np.testing.assert_allclose(f, [1.225, 1.854, 3.72], rtol=0.012)


def test_elastodyn_damping_is_elastodyns_rule(windpact, elastodyn_model):
    """ElastoDyn's CBF = zeta_L KBF(:, L) / (pi f_L) (ElastoDyn.f90 Coeff), written out here
    from ElastoDyn's own midpoint integrals of the deck's polynomials (KBF = sum EI phi''^2
    dx, MBF = sum m phi^2 dx, 15 elements): the model's diagonal damping within 1 % of
    them (3 % for the second flap mode, whose projected stiffness is 2 % below ElastoDyn's
    sum), each mode at the deck's ratio (3.882, 3.882, 5.9 %), no flap-edge damping; the
    FEM's Rayleigh pair projected damps the second flap mode 3 x more."""
    sb = windpact.structural_blade
    fem = S.build_rotor_model(windpact, options=S.StructureOptions(gravity=False), sampling="midpoint")
    ed = S.assumed_mode_model(fem, sb, ("flap1", "flap2", "edge1"), twisted=True, damping="elastodyn")
    c, k, m = (np.asarray(getattr(ed.blades, n)[0]) for n in ("damping", "stiffness", "mass"))
    length = float(fem.elements.length[0])
    xi = (np.arange(15) + 0.5) / 15
    frac = np.asarray(sb.span_fraction)
    pw = np.arange(2, 7)
    for i, (coef, stiff, zeta) in enumerate(((sb.flap_mode_1, sb.flap_stiffness, sb.flap_damping[0]),
                                             (sb.flap_mode_2, sb.flap_stiffness, sb.flap_damping[1]),
                                             (sb.edge_mode_1, sb.edge_stiffness, sb.edge_damping[0]))):
        coef = np.asarray(coef)
        curv = np.sum(coef * pw * (pw - 1) * xi[:, None] ** (pw - 2), 1) / length**2
        shape = np.sum(coef * xi[:, None] ** pw, 1)
        kbf = np.sum(np.interp(xi, frac, np.asarray(stiff)) * curv**2) * length / 15
        mbf = np.sum(np.interp(xi, frac, np.asarray(sb.mass_density)) * shape**2) * length / 15
        cbf = float(zeta) * kbf / (np.pi * np.sqrt(kbf / mbf) / (2 * np.pi))
        # (the FEM-projected second flap mode is 2 % softer than ElastoDyn's midpoint sum)
        assert c[i, i] == pytest.approx(cbf, rel=0.03 if i == 1 else 0.01)
        assert c[i, i] / (2 * np.sqrt(k[i, i] * m[i, i])) == pytest.approx(float(zeta), rel=1e-9)
    assert c[0, 2] == c[2, 0] == c[1, 2] == c[2, 1] == 0.0
    assert c[0, 1] == pytest.approx(float(sb.flap_damping[1]) * k[0, 1] / (np.pi * np.sqrt(k[1, 1] / m[1, 1]) / (2 * np.pi)))
    rayleigh = np.asarray(S.assumed_mode_model(fem, sb, ("flap1", "flap2", "edge1"), twisted=True).blades.damping[0])
    assert rayleigh[1, 1] / (2 * np.sqrt(k[1, 1] * m[1, 1])) > 2.5 * float(sb.flap_damping[1])
    with pytest.raises(jr.InputError, match="assumed_mode_model.damping"):
        S.assumed_mode_model(fem, sb, ("flap1",), damping="rayleigh")


def test_twisted_shapes_without_twist_are_the_plain_shapes(windpact, wp_model):
    sb = windpact.structural_blade
    flat = eqx.tree_at(lambda b: b.structural_twist, sb, jnp.zeros_like(sb.structural_twist))
    modes = ("flap1", "flap2", "edge1")
    a = S.assumed_mode_model(wp_model, flat, modes, twisted=True).blades.basis
    b = S.assumed_mode_model(wp_model, flat, modes, twisted=False).blades.basis
    np.testing.assert_allclose(a, b, atol=1e-6 * float(jnp.max(jnp.abs(b))))


def test_twisted_flap_mode_moves_in_plane(windpact, wp_model):
    """Tip deflection of a twisted shape = int_0^L (L - x) u''(x) dx per direction, with
    u'' = phi'' (cos theta_t, sin theta_t) for a flap mode (independent quadrature)."""
    sb = windpact.structural_blade
    am = S.assumed_mode_model(wp_model, sb, ("flap1",), twisted=True)
    length = float(wp_model.elements.length[0])
    x = np.linspace(0.0, length, 20001)
    s = x / length
    c = np.asarray(sb.flap_mode_1)
    curv = sum(ck * k * (k - 1) * s ** (k - 2) for ck, k in zip(c, range(2, 7))) / length**2
    th = np.interp(s, np.asarray(sb.span_fraction), np.asarray(sb.structural_twist))
    tip_f = np.trapezoid((length - x) * curv * np.cos(th), x)
    tip_e = np.trapezoid((length - x) * curv * np.sin(th), x)
    assert float(am.blades.tip_f[0, 0]) == pytest.approx(tip_f, rel=1e-5)
    assert float(am.blades.tip_e[0, 0]) == pytest.approx(tip_e, rel=1e-4)
    assert tip_e > 0.02 * tip_f  # a twisted flap mode has an edgewise part
