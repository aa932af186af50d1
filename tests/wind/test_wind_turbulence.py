"""IEC Kaimal turbulence generator: statistics against the analytic model (mean profile,
variance, Kaimal spectrum, IEC coherence), seeding, jit/vmap/grad, validation."""

import equinox as eqx
import jax
import jax.numpy as jnp
import numpy as np
import pytest

import jaxrotor  # noqa: F401  (float64)
from jaxrotor._validate import InputError
from jaxrotor.wind import TurbulenceParams, generate_turbulence, iec_coherence, kaimal_spectrum

U, ZHUB, DT = 12.0, 84.0, 0.1
N_SEEDS = 32

generate = jax.jit(generate_turbulence)
generate_many = jax.jit(jax.vmap(generate_turbulence, in_axes=(None, 0)))


@pytest.fixture(scope="module")
def params():
    # the WindPACT 1.5 MW case: class A, 12 m/s at 84 m, 7 x 7 grid of 84 m; 10 min at 0.1 s
    return TurbulenceParams(U, hub_height=ZHUB, width=84.0, height=84.0, ny=7, nz=7, dt=DT, duration=600.0)


@pytest.fixture(scope="module")
def keys():
    return jax.random.split(jax.random.key(2026), N_SEEDS)


@pytest.fixture(scope="module")
def fields(params, keys):
    return generate_many(params, keys)  # one vmapped call for all seeds


@pytest.fixture(scope="module")
def ensemble(fields):
    return np.asarray(fields.data[:, 0])  # u: (seed, nt, ny, nz)


@jax.jit
def _discrete_variances(p):
    return jnp.sum(p.discrete_spectra(), axis=1) / (p.n_steps * p.dt)


def _expected_variance(p, comp=0):
    """Expected variance of the synthesised record, sum_k S(f_k) df, (m/s)^2."""
    return float(_discrete_variances(p)[comp])


def test_sigma1_iec_classes():
    for cls, iref in (("A", 0.16), ("B", 0.14), ("C", 0.12)):
        p = TurbulenceParams(10.0, turbulence_class=cls, duration=10.0)
        np.testing.assert_allclose(p.sigma1(), iref * (0.75 * 10.0 + 5.6))
    np.testing.assert_allclose(TurbulenceParams(10.0, turbulence_intensity=0.1, duration=10.0).sigma1(), 1.0)
    p = TurbulenceParams(10.0, hub_height=84.0, duration=10.0)
    np.testing.assert_allclose(p.scale_parameter(), 42.0)  # 0.7 * min(84, 60)
    np.testing.assert_allclose(TurbulenceParams(10.0, hub_height=50.0, height=40.0, duration=10.0).scale_parameter(), 35.0)


def test_kaimal_spectrum_integrates_to_variance():
    f = np.logspace(-7, 5, 400001)
    s = kaimal_spectrum(f, 2.0, 340.2, 12.0)
    np.testing.assert_allclose(np.trapezoid(s, f), 4.0, rtol=2e-3)


def test_mean_profile_is_power_law(params, ensemble):
    z = np.asarray(params.grid()[1])
    mean = ensemble.mean(axis=1)  # (seed, ny, nz): exact, the record has no DC turbulence
    np.testing.assert_allclose(mean, np.broadcast_to(U * (z / ZHUB) ** 0.2, mean.shape), rtol=1e-12)
    np.testing.assert_allclose(ensemble[:, :, 3, 3].mean(), U, rtol=1e-12)  # hub point


def test_variance_matches_kaimal_and_sigma1(params, ensemble):
    sigma1 = float(params.sigma1())
    expected = _expected_variance(params)
    # the discrete record resolves a little less than sigma1^2 (periods > 10 min, f > 5 Hz)
    assert 0.85 * sigma1**2 < expected < sigma1**2
    var = ensemble.var(axis=1)  # (seed, ny, nz)
    np.testing.assert_allclose(var.mean(), expected, rtol=0.03)  # all points, all seeds
    np.testing.assert_allclose(np.sqrt(var[:, 3, 3].mean()), np.sqrt(expected), rtol=0.05)  # hub
    np.testing.assert_allclose(np.sqrt(var[:, 3, 3].mean()), sigma1, rtol=0.08)


def _small(**kw):
    """A cheap 3 x 3, 1-minute, three-component field (one compile per static config)."""
    base = dict(ny=3, nz=3, width=40.0, height=40.0, dt=0.2, duration=60.0, components=3)
    base.update(kw)
    return TurbulenceParams(10.0, **base)


def test_first_point_amplitude_is_exact():
    # Veers' first point (Cholesky row 1) has deterministic amplitudes: its variance is
    # exactly sum_k S(f_k) df in every realisation; with variance_correction, sigma_k^2.
    p = _small()
    d = np.asarray(generate(p, jax.random.key(3)).data)
    for k in range(3):
        np.testing.assert_allclose(d[k, :, 0, 0].var(), _expected_variance(p, k), rtol=1e-10)
    p = _small(variance_correction=True)
    d = np.asarray(generate(p, jax.random.key(3)).data)
    np.testing.assert_allclose(d[:, :, 0, 0].var(axis=1), np.asarray(p.sigmas()) ** 2, rtol=1e-10)


@pytest.fixture(scope="module")
def ensemble_fft(ensemble):
    return np.fft.rfft(ensemble, axis=1), np.fft.rfftfreq(ensemble.shape[1], DT)


def test_spectrum_follows_kaimal(params, ensemble, ensemble_fft):
    nt = ensemble.shape[1]
    x, f = ensemble_fft
    psd = (2.0 * np.abs(x[:, 1:]) ** 2 * DT / nt).mean(axis=(0, 2, 3))  # one-sided, averaged
    f = f[1:]
    s = np.asarray(kaimal_spectrum(f, params.sigma1(), params.length_scales()[0], U))
    edges = np.logspace(np.log10(0.005), np.log10(4.0), 9)
    for lo, hi in zip(edges[:-1], edges[1:]):
        band = (f >= lo) & (f < hi)
        ratio = psd[band].mean() / s[band].mean()
        assert abs(ratio - 1.0) < 0.2, (lo, hi, ratio)
    # the Kaimal shape: -5/3 slope in the inertial range
    hi_band = (f > 0.5) & (f < 4.0)
    slope = np.polyfit(np.log(f[hi_band]), np.log(psd[hi_band]), 1)[0]
    assert abs(slope + 5.0 / 3.0) < 0.1


@pytest.mark.parametrize("axis, steps", [("y", 1), ("y", 2), ("z", 1)])
def test_coherence_follows_iec(params, ensemble_fft, axis, steps):
    x, f = ensemble_fft
    if axis == "y":
        a, b = x[:, :, :-steps, :], x[:, :, steps:, :]
    else:
        a, b = x[:, :, :, :-steps], x[:, :, :, steps:]
    r = 14.0 * steps
    lc = params.coherence_length()
    for lo, hi in ((0.005, 0.02), (0.02, 0.05), (0.05, 0.1)):
        band = (f >= lo) & (f < hi)
        xa, xb = a[:, band], b[:, band]
        co = np.real(xa * np.conj(xb)).mean() / np.sqrt((np.abs(xa) ** 2).mean() * (np.abs(xb) ** 2).mean())
        # weight the analytic coherence like the estimate (by the spectrum over the band)
        sb = np.asarray(kaimal_spectrum(f[band], 1.0, params.length_scales()[0], U))
        coh = np.sum(sb * np.asarray(iec_coherence(f[band], r, U, lc))) / np.sum(sb)
        assert abs(co - coh) < 0.06, (axis, r, lo, hi, co, coh)


def test_seeding_and_vmap(params, keys, fields, ensemble):
    assert fields.data.shape == (N_SEEDS, 3, 6000, 7, 7)  # u, v, w (the default)
    one = generate(params, keys[5])
    np.testing.assert_allclose(one.data[0], ensemble[5], rtol=1e-12, atol=1e-12)  # vmap == single
    np.testing.assert_array_equal(generate(params, keys[5]).data, one.data)  # same seed, same field
    diff = np.abs(ensemble[0] - ensemble[1]).max()
    assert diff > 1.0  # different seeds differ (by several sigma somewhere)
    # each field of the batch evaluates like any other
    u = jax.jit(jax.vmap(lambda fld: fld.velocity(1.0, 0.0, ZHUB)))(fields)
    assert u.shape == (N_SEEDS,)
    np.testing.assert_allclose(u, ensemble[:, 10, 3, 3], rtol=1e-12)  # t = 1 s is slice 10, hub


def test_three_components():
    p = _small()
    fld = generate(p, jax.random.key(11))
    assert fld.n_components == 3
    d = np.asarray(fld.data)
    np.testing.assert_allclose(d[1:].mean(axis=1), 0.0, atol=1e-12)  # v, w: no mean
    assert np.all(d[1:].std(axis=1) > 0.1)
    u, v, w = jax.jit(lambda f: f.velocity_uvw(3.0, 0.0, 84.0))(fld)
    assert np.isfinite(u) and np.isfinite(v) and np.isfinite(w)


def test_gradients_wrt_parameters():
    # d(mean hub speed)/dU = 1 exactly; corner-point variance is proportional to TI^2
    def stats(x):
        p = _small(turbulence_intensity=x[1])
        p = eqx.tree_at(lambda q: q.mean_speed, p, x[0])
        d = generate_turbulence(p, jax.random.key(0)).data
        return jnp.stack([d[0, :, 1, 1].mean(), d[0, :, 0, 0].var()])

    x = jnp.array([10.0, 0.15])
    value, jac = jax.jit(lambda x: (stats(x), jax.jacrev(stats)(x)))(x)
    assert np.all(np.isfinite(jac))
    np.testing.assert_allclose(jac[0, 0], 1.0, rtol=1e-10)
    np.testing.assert_allclose(jac[1, 1], 2 * value[1] / 0.15, rtol=1e-9)


@pytest.mark.parametrize(
    "kwargs, field",
    [
        (dict(mean_speed=0.0), "TurbulenceParams.mean_speed"),
        (dict(mean_speed=float("nan")), "TurbulenceParams.mean_speed"),
        (dict(shear_exponent=1.5), "TurbulenceParams.shear_exponent"),
        (dict(turbulence_class="D"), "TurbulenceParams.turbulence_class"),
        (dict(turbulence_intensity=0.0), "TurbulenceParams.turbulence_intensity"),
        (dict(turbulence_intensity=1.5), "TurbulenceParams.turbulence_intensity"),
        (dict(ny=1), "TurbulenceParams.ny"),
        (dict(nz=2.5), "TurbulenceParams.nz"),
        (dict(components=2), "TurbulenceParams.components"),
        (dict(dt=0.0), "TurbulenceParams.dt"),
        (dict(duration=0.1), "TurbulenceParams.duration"),
        (dict(height=200.0), "TurbulenceParams.height"),
        (dict(width=-1.0), "TurbulenceParams.width"),
    ],
)
def test_bad_parameters_name_the_field(kwargs, field):
    base = dict(mean_speed=10.0, duration=60.0)
    base.update(kwargs)
    speed = base.pop("mean_speed")
    with pytest.raises(InputError, match=field.replace(".", r"\.")):
        TurbulenceParams(speed, **base)
