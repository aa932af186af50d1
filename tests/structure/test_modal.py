"""Rotating-blade modal analysis: published rotating-beam values, the WindPACT blade vs the
MODEL_NOTES probe and thesis Tables 4.2/4.3, gradients, Campbell data and plot."""

import equinox as eqx
import jax
import jax.numpy as jnp
import numpy as np
import pytest

from jaxrotor import structure as S

from helpers import central_difference, uniform_ops

RPM = np.pi / 30.0

# Hodges & Rutkowski (1981) / Wright et al. (1982): uniform cantilever, zero hub radius,
# flapwise, nondimensional omega / sqrt(EI / (m L^4)) at lambda = Omega sqrt(m L^4 / EI).
ROTATING_BEAM = {0.0: (3.5160, 22.0345), 12.0: (13.1702, 37.6031)}


@pytest.mark.parametrize("lam", sorted(ROTATING_BEAM))
def test_uniform_rotating_beam_vs_published(modes_fn, lam):
    length, rho, ei = 10.0, 5.0, 1.0e4
    scale = np.sqrt(ei / (rho * length**4))
    ops = uniform_ops(15, length=length, mass_density=rho, stiffness=ei)
    res = modes_fn(ops, S.StructureOptions(), lam * scale, 0.0)
    f, e = res.first_flap_edge(2)
    nondim = 2 * np.pi * np.asarray(f) / scale
    np.testing.assert_allclose(nondim, ROTATING_BEAM[lam], rtol=5e-3)
    np.testing.assert_allclose(nondim, ROTATING_BEAM[lam], rtol=2e-4)  # in fact much closer
    # lead-lag: the in-plane softening -Omega^2 M gives exactly omega_lag^2 = omega_flap^2 - Omega^2
    lag = 2 * np.pi * np.asarray(e) / scale
    np.testing.assert_allclose(lag**2, nondim**2 - lam**2, rtol=1e-8, atol=1e-8)


def test_pitch_turns_softening_from_edge_to_flap(modes_fn):
    # isotropic section: at pitch 90 deg the flap direction lies in the rotor plane
    ops = uniform_ops(15, stiffness=1e4, edge_stiffness=1e4 * 1.5**2)
    w = 3.0
    r0 = modes_fn(ops, S.StructureOptions(), w, 0.0)
    r90 = modes_fn(ops, S.StructureOptions(), w, np.pi / 2)
    f0, e0 = r0.first_flap_edge(2)
    f90, e90 = r90.first_flap_edge(2)
    # at 90 deg the flap modes soften by exactly Omega^2 and the edge modes no longer do
    np.testing.assert_allclose((2 * np.pi * f90) ** 2, (2 * np.pi * f0) ** 2 - w**2, rtol=1e-9)
    np.testing.assert_allclose((2 * np.pi * e90) ** 2, (2 * np.pi * e0) ** 2 + w**2, rtol=1e-9)


def test_windpact_nonrotating_reproduces_probe(windpact, modes_fn):
    # the MODEL_NOTES probe: 15 elements, properties sampled at element midpoints, no twist
    model = S.build_rotor_model(windpact, 15, S.StructureOptions(twist_coupling=False),
                                sampling="midpoint", damping=None)
    res = modes_fn(model.blade(0), model.options, 0.0, 0.0)
    f, e = res.first_flap_edge(3)
    np.testing.assert_allclose(f, [1.213, 3.593, 7.833], rtol=1e-3)
    np.testing.assert_allclose(e, [1.833, 6.195, 14.30], rtol=1e-3)
    # uncoupled, non-rotating: every mode is purely flap or purely edge
    frac = np.asarray(res.flap_fraction)
    assert np.all((frac < 1e-12) | (frac > 1 - 1e-12))


THESIS = {  # rpm: (flap Hz x3, edge Hz x3), Tables 4.2/4.3 at 10, 12, 15 m/s
    13.44: ((1.2781, 3.6455, 7.8970), (1.8601, 6.2125, 14.3051)),
    16.24: ((1.3006, 3.6621, 7.9152), (1.8752, 6.2237, 14.3167)),
    20.30: ((1.3411, 3.6921, 7.9484), (1.9027, 6.2442, 14.3381)),
}


def test_windpact_rotating_vs_thesis_tables(wp_thesis, modes_fn):
    rows = []
    for rpm, (tf, te) in THESIS.items():
        res = modes_fn(wp_thesis.blade(0), wp_thesis.options, rpm * RPM, 0.0)
        f, e = (np.asarray(x) for x in res.first_flap_edge(3))
        rows.append((f, e))
        # the thesis stiffens more than the exact centrifugal geometric stiffness (see report):
        # first flap within 4 %, the rest within 2 %
        assert abs(f[0] / tf[0] - 1) < 0.04
        np.testing.assert_allclose(f[1:], tf[1:], rtol=0.02)
        np.testing.assert_allclose(e, te, rtol=0.025)
    f = np.array([r[0] for r in rows])
    assert np.all(np.diff(f, axis=0) > 0)  # centrifugal stiffening


def test_frequency_gradients_vs_finite_differences(windpact):
    sb0 = windpact.structural_blade
    opts = S.StructureOptions()

    def freqs(scales):
        sb = eqx.tree_at(lambda b: (b.flap_stiffness, b.edge_stiffness, b.mass_density), sb0,
                         (sb0.flap_stiffness * scales[0], sb0.edge_stiffness * scales[1],
                          sb0.mass_density * scales[2]))
        ops = S.fem_operators(S.element_properties(sb, 1.75, 35.0, 15), opts)
        res = S.blade_modes(ops, opts, 20.3 * RPM, 0.1)
        f, e = res.first_flap_edge(2)
        return jnp.concatenate([f, e])

    x0 = jnp.ones(3)
    both = jax.jit(lambda x: (freqs(x), jax.jacfwd(freqs)(x)))  # one compile
    jac = both(x0)[1]
    fd = central_difference(lambda v: both(v)[0], x0, 1e-4)
    np.testing.assert_allclose(jac, fd, rtol=1e-6, atol=1e-9 * float(jnp.max(jnp.abs(jac))))
    # physics: stiffer -> higher, heavier -> lower (at Omega > 0 not exactly -f/2)
    assert np.all(np.asarray(jac[:2, 0]) > 0) and np.all(np.asarray(jac[:, 2]) < 0)


def test_campbell_vmapped_and_plot(wp_model, tmp_path):
    speeds = jnp.linspace(0.0, 25.0, 11) * RPM
    data = jax.jit(lambda w: S.campbell(wp_model, w, 0.0, 3))(speeds)
    assert data.flap_hz.shape == (11, 3) and data.edge_hz.shape == (11, 3)
    assert np.all(np.diff(np.asarray(data.flap_hz[:, 0])) > 0)
    single = S.rotor_blade_modes(wp_model, speeds[7], 0.0).first_flap_edge(3)
    np.testing.assert_allclose(data.flap_hz[7], single[0], rtol=1e-10)
    path = S.plot_campbell(data, tmp_path / "campbell.png")
    assert path.stat().st_size > 10_000 and path.read_bytes()[:4] == b"\x89PNG"


def test_modes_summary_for_cli(windpact):
    out = S.blade_modes_summary(windpact, 20.3, pitch=np.radians(15.0))
    assert set(out) >= {"rpm", "flap_hz", "edge_hz"} and out["rpm"] == 20.3
    assert len(out["flap_hz"]) == 3 and 1.2 < out["flap_hz"][0] < 1.4 and 1.8 < out["edge_hz"][0] < 2.0


def test_mass_and_stiffness_spd(wp_model):
    ops = wp_model.blade(0)
    for a in (ops.mass, ops.stiffness, S.effective_stiffness(ops, wp_model.options, 2.0, 0.2, 0.0)):
        a = np.asarray(a)
        np.testing.assert_allclose(a, a.T, rtol=0, atol=1e-9 * np.abs(a).max())
        assert np.linalg.eigvalsh(a).min() > 0
    kc = np.asarray(ops.centrifugal)
    assert np.linalg.eigvalsh(kc).min() > -1e-9 * np.abs(kc).max()  # tension: PSD


def test_rayleigh_damping_matches_elastodyn_ratios(windpact, wp_model, modes_fn):
    """alpha, beta are fitted so the first flap and edge modes get the blade file's ratios."""
    ops = wp_model.blade(0)
    res = modes_fn(ops, wp_model.options)
    zeta = np.asarray(S.modal_damping_ratios(ops, res))
    isf = np.asarray(res.is_flap)
    sb = windpact.structural_blade
    assert zeta[np.flatnonzero(isf)[0]] == pytest.approx(float(sb.flap_damping[0]), rel=1e-9)
    assert zeta[np.flatnonzero(~isf)[0]] == pytest.approx(float(sb.edge_damping[0]), rel=1e-9)
    assert np.all(zeta > 0)
