"""Modal (Ritz) reduction and the assumed-mode model vs the full FEM."""

import equinox as eqx
import jax
import jax.numpy as jnp
import numpy as np
import pytest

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


def test_reduced_model_runs_the_same_dynamics(wp_model, reduced):
    # a state in the span of the kept modes: reduced accelerations = projected full ones
    k = reduced.n_dof
    p = 0.1 * jax.random.normal(jax.random.PRNGKey(0), (3, k))
    pd = 0.1 * jax.random.normal(jax.random.PRNGKey(1), (3, k))
    basis = reduced.blades.basis  # (3, 60, 8)
    q, qd = jnp.einsum("bnk,bk->bn", basis, p), jnp.einsum("bnk,bk->bn", basis, pd)
    acc = eqx.filter_jit(S.accelerations)
    ar, _ = acc(reduced, p, pd, 0.5, 2.0, 0.1)
    af, _ = acc(wp_model, q, qd, 0.5, 2.0, 0.1)
    # the rotor acceleration only sees the blades through b, M_rr and N_r: close, not equal
    assert float(ar) == pytest.approx(float(af), rel=2e-2)
    # the reduced mass matrix is the identity (mass-normalised basis)
    np.testing.assert_allclose(reduced.blades.mass[0], np.eye(k), atol=1e-10)


def test_cutoff_selection(wp_model):
    red = S.modal_reduction(wp_model, cutoff_hz=10.0)
    f = S.rotor_blade_modes(wp_model, 0.0).frequencies_hz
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
