"""Uniform, time-series, sheared and gridded wind fields: values, continuity, gradients,
out-of-grid behaviour and input validation."""

import jax
import jax.numpy as jnp
import numpy as np
import pytest

import jaxrotor  # noqa: F401  (float64)
from helpers import central_difference, run_python
from jaxrotor._validate import InputError
from jaxrotor.wind import (
    AbstractWindField,
    PowerLawShear,
    ShiftedWind,
    SteadyWind,
    TurbulentField,
    WindTimeSeries,
)


@jax.jit
def _u(field, t, y, z, x=0.0):
    """``field.velocity`` compiled once per shape (eager JAX compiles every primitive)."""
    if isinstance(field, TurbulentField):
        return field.velocity(t, y, z, x=x)
    return field.velocity(t, y, z)


@jax.jit
def _uvw(field, t, y, z):
    return field.velocity_uvw(t, y, z)


# --------------------------------------------------------------------------- steady


def test_steady_broadcasts_and_is_constant():
    w = SteadyWind(11.4)
    u = _u(w, 3.0, jnp.linspace(-40, 40, 5)[:, None], jnp.linspace(50, 120, 3)[None, :])
    assert u.shape == (5, 3)
    np.testing.assert_array_equal(u, 11.4)
    u, v, ww = _uvw(w, jnp.zeros(4), 0.0, 84.0)
    assert u.shape == v.shape == ww.shape == (4,)
    np.testing.assert_array_equal(v, 0.0)
    np.testing.assert_array_equal(ww, 0.0)
    assert isinstance(w, AbstractWindField)


def test_steady_grad_wrt_speed():
    g = jax.grad(lambda s: SteadyWind(s).velocity(1.0, 0.0, 84.0))(9.0)
    assert g == 1.0


# --------------------------------------------------------------------------- time series


def test_time_series_exact_at_nodes_and_linear_between():
    times = jnp.array([0.0, 2.0, 5.0, 9.0])
    speeds = jnp.array([8.0, 10.0, 7.0, 12.0])
    ts = WindTimeSeries(times, speeds)
    np.testing.assert_allclose(_u(ts, times, 0.0, 84.0), speeds, rtol=0, atol=1e-14)
    # midpoints
    np.testing.assert_allclose(_u(ts, jnp.array([1.0, 3.5, 7.0]), 0.0, 84.0), [9.0, 8.5, 9.5])
    # held outside
    np.testing.assert_allclose(_u(ts, jnp.array([-5.0, 100.0]), 0.0, 84.0), [8.0, 12.0])
    # uniform in space
    u = _u(ts, 1.0, jnp.array([-30.0, 0.0, 30.0]), jnp.array([60.0, 84.0, 110.0]))
    np.testing.assert_allclose(u, 9.0)


def test_time_series_gradients():
    ts = WindTimeSeries([0.0, 10.0], [8.0, 12.0])
    du_dt = jax.jit(jax.grad(lambda t: _u(ts, t, 0.0, 84.0)))(3.0)
    np.testing.assert_allclose(du_dt, 0.4)
    g = jax.jit(jax.grad(lambda s: WindTimeSeries([0.0, 10.0], s).velocity(2.5, 0.0, 84.0)))(jnp.array([8.0, 12.0]))
    np.testing.assert_allclose(g, [0.75, 0.25])


def test_exact_step_is_right_continuous():
    ts = WindTimeSeries.step(5.0, 8.0, 12.0)
    u = _u(ts, jnp.array([0.0, 4.999999, 5.0, 5.000001, 50.0]), 0.0, 84.0)
    np.testing.assert_array_equal(u, [8.0, 8.0, 12.0, 12.0, 12.0])


def test_step_inside_series_and_at_start():
    ts = WindTimeSeries([0.0, 4.0, 4.0, 8.0], [6.0, 6.0, 9.0, 9.0])
    np.testing.assert_array_equal(_u(ts, jnp.array([3.9, 4.0, 4.1]), 0, 84), [6.0, 9.0, 9.0])
    ts = WindTimeSeries([1.0, 1.0, 3.0], [5.0, 7.0, 9.0])
    np.testing.assert_allclose(_u(ts, jnp.array([0.5, 1.0, 2.0, 4.0]), 0, 84), [5.0, 7.0, 8.0, 9.0])


def test_smoothed_step_is_continuous_monotone_and_centred():
    before, after, t_step, rise = 8.0, 12.0, 5.0, 0.4
    ts = WindTimeSeries.step(t_step, before, after, rise_time=rise)
    t = jnp.linspace(4.0, 6.0, 4001)
    u = _u(ts, t, 0.0, 84.0)
    assert float(u[0]) == before and float(u[-1]) == after
    assert np.all(np.diff(np.asarray(u)) >= -1e-12)  # monotone
    # continuous: largest jump between neighbours ~ slope * h, no discontinuity
    h = float(t[1] - t[0])
    max_slope = 1.5 * (after - before) / rise  # smoothstep peak slope
    assert np.max(np.abs(np.diff(np.asarray(u)))) <= max_slope * h * 1.01
    np.testing.assert_allclose(_u(ts, t_step, 0.0, 84.0), 0.5 * (before + after))
    np.testing.assert_allclose(_u(ts, t_step - rise / 2, 0.0, 84.0), before)
    np.testing.assert_allclose(_u(ts, t_step + rise / 2, 0.0, 84.0), after)
    # same integral as the exact step (centred smoothing)
    tt = jnp.linspace(0.0, 10.0, 200001)
    exact = WindTimeSeries.step(t_step, before, after)
    diff = jnp.trapezoid(_u(ts, tt, 0, 84) - _u(exact, tt, 0, 84), tt)
    assert abs(float(diff)) < 1e-4


def test_ramp_values_and_continuity():
    ts = WindTimeSeries.ramp(2.0, 6.0, 5.0, 13.0)
    t = jnp.array([0.0, 2.0, 3.0, 4.0, 6.0, 9.0])
    np.testing.assert_allclose(_u(ts, t, 0.0, 84.0), [5.0, 5.0, 7.0, 9.0, 13.0, 13.0])
    eps = 1e-9
    for tc in (2.0, 6.0):
        lo, hi = _u(ts, jnp.array([tc - eps, tc + eps]), 0.0, 84.0)
        assert abs(float(hi - lo)) < 1e-7


def test_time_series_under_jit_and_vmap():
    ts = WindTimeSeries.ramp(0.0, 10.0, 5.0, 15.0)
    f = jax.jit(lambda field, t: field.velocity(t, 0.0, 84.0))
    np.testing.assert_allclose(f(ts, 5.0), 10.0)
    batch = jax.vmap(lambda a: WindTimeSeries.ramp(0.0, 10.0, 5.0, a).velocity(10.0, 0.0, 84.0))(
        jnp.array([10.0, 20.0])
    )
    np.testing.assert_allclose(batch, [10.0, 20.0])


# --------------------------------------------------------------------------- shear


@pytest.mark.parametrize("alpha", [0.0, 0.14, 0.2, 0.5, 1.0])
def test_power_law_profile(alpha):
    zh = 84.0
    sh = PowerLawShear(SteadyWind(10.0), hub_height=zh, exponent=alpha)
    np.testing.assert_allclose(_u(sh, 0.0, 0.0, zh), 10.0, rtol=1e-14)
    np.testing.assert_allclose(_u(sh, 0.0, 0.0, 2 * zh) / _u(sh, 0.0, 0.0, zh), 2.0**alpha, rtol=1e-13)
    z = jnp.array([10.0, 50.0, 120.0])
    np.testing.assert_allclose(_u(sh, 0.0, 0.0, z), 10.0 * (z / zh) ** alpha, rtol=1e-13)


def test_zero_exponent_is_uniform():
    sh = PowerLawShear(SteadyWind(7.0), hub_height=90.0, exponent=0.0)
    np.testing.assert_array_equal(_u(sh, 0.0, 0.0, jnp.array([1.0, 30.0, 90.0, 150.0])), 7.0)


def test_shear_gradient_wrt_exponent_matches_finite_differences():
    @jax.jit
    def u(alpha, z):
        return PowerLawShear(SteadyWind(10.0), hub_height=84.0, exponent=alpha).velocity(0.0, 0.0, z)

    for z in (30.0, 84.0, 130.0):
        g = jax.grad(u)(0.2, z)
        fd = central_difference(lambda a: u(a, z), 0.2, 1e-6)
        np.testing.assert_allclose(g, fd, rtol=1e-7, atol=1e-10)
        np.testing.assert_allclose(g, 10.0 * (z / 84.0) ** 0.2 * np.log(z / 84.0), rtol=1e-10, atol=1e-12)


def test_shear_ground_is_zero_with_finite_gradients():
    sh = PowerLawShear(SteadyWind(10.0), hub_height=84.0, exponent=0.2)
    np.testing.assert_array_equal(_u(sh, 0.0, 0.0, jnp.array([-5.0, 0.0])), 0.0)
    ga = jax.grad(lambda a: PowerLawShear(SteadyWind(10.0), 84.0, a).velocity(0.0, 0.0, 0.0))(0.2)
    gz = jax.grad(lambda z: _u(sh, 0.0, 0.0, z))(0.0)
    assert np.isfinite(ga) and np.isfinite(gz)


def test_shear_on_time_series_uses_hub_speed():
    sh = PowerLawShear(WindTimeSeries.ramp(0.0, 10.0, 6.0, 12.0), hub_height=80.0, exponent=0.2)
    np.testing.assert_allclose(_u(sh, 5.0, 0.0, 160.0), 9.0 * 2.0**0.2)
    u, v, w = _uvw(sh, 5.0, 0.0, 160.0)
    np.testing.assert_allclose(u, 9.0 * 2.0**0.2)
    assert v == 0 and w == 0


def test_mean_hub_speed_of_every_field():
    """``mean_hub_speed()`` (the run-level mean the dynamic wake's fallback tests): the
    stated speed, the shift added, a series' exact time average (a symmetric smoothed
    step: the mean of its two levels; an exact jump: the mean of its two values), the
    base's under shear; traced (jit) and differentiable."""
    steady = SteadyWind(9.0)
    series = WindTimeSeries(jnp.array([0.0, 10.0, 20.0]), jnp.array([10.0, 10.0, 16.0]))
    cases = [
        (steady, 9.0),
        (ShiftedWind(steady, -0.5), 8.5),
        (series, (100.0 + 130.0) / 20.0),  # trapezoids: 10 x 10 + 10 x 13
        (WindTimeSeries.ramp(0.0, 10.0, 8.0, 12.0), 10.0),
        (WindTimeSeries.step(5.0, 10.0, 18.0, rise_time=2.0), 14.0),
        (WindTimeSeries.step(5.0, 10.0, 18.0), 14.0),
        (PowerLawShear(series, hub_height=80.0, exponent=0.3), 11.5),
        (_linear_field(), 10.0),  # its advection speed (TurbSim's uhub), not the grid's sample mean
    ]
    for field, want in cases:
        assert float(jax.jit(lambda f: f.mean_hub_speed())(field)) == pytest.approx(want, rel=1e-12), field
    g = jax.grad(lambda s: WindTimeSeries(jnp.array([0.0, 10.0, 20.0]), s).mean_hub_speed())(series.speeds)
    np.testing.assert_allclose(g, [0.25, 0.5, 0.25])


# --------------------------------------------------------------------------- gridded field


def _linear_field(periodic=False, outside="clamp"):
    """u = a + b t + c y + d z exactly representable by trilinear interpolation."""
    nt, ny, nz = 11, 5, 4
    dt, dy, dz, y0, z0 = 0.5, 10.0, 8.0, -20.0, 60.0
    t = dt * np.arange(nt)[:, None, None]
    y = (y0 + dy * np.arange(ny))[None, :, None]
    z = (z0 + dz * np.arange(nz))[None, None, :]
    u = 10.0 + 0.3 * t + 0.02 * y + 0.05 * z
    v = 1.0 + 0.0 * u
    w = -0.5 + 0.01 * z + 0.0 * u
    data = np.stack([u, v, w])
    return TurbulentField(data, dt, y0, dy, z0, dz, 10.0, periodic=periodic, outside=outside, x_start=0.0)


def test_turbulent_field_trilinear_exact_for_linear_data():
    f = _linear_field()
    rng = np.random.default_rng(0)
    t = rng.uniform(0, 5.0, 50)
    y = rng.uniform(-20, 20, 50)
    z = rng.uniform(60, 84, 50)
    np.testing.assert_allclose(_u(f, t, y, z), 10 + 0.3 * t + 0.02 * y + 0.05 * z, rtol=1e-13)
    u, v, w = _uvw(f, t, y, z)
    np.testing.assert_allclose(v, 1.0)
    np.testing.assert_allclose(w, -0.5 + 0.01 * z, rtol=1e-13)
    # nodes reproduce the data exactly
    tt, yy, zz = np.meshgrid(f.times, f.y, f.z, indexing="ij")
    np.testing.assert_allclose(_u(f, tt, yy, zz), f.data[0], rtol=1e-14)


def test_turbulent_field_clamps_outside_grid_and_record():
    f = _linear_field()
    np.testing.assert_allclose(_u(f, 2.0, 100.0, 70.0), _u(f, 2.0, 20.0, 70.0))
    np.testing.assert_allclose(_u(f, 2.0, -100.0, 70.0), _u(f, 2.0, -20.0, 70.0))
    np.testing.assert_allclose(_u(f, 2.0, 0.0, 500.0), _u(f, 2.0, 0.0, 84.0))
    np.testing.assert_allclose(_u(f, 2.0, 0.0, 1.0), _u(f, 2.0, 0.0, 60.0))
    np.testing.assert_allclose(_u(f, -3.0, 0.0, 70.0), _u(f, 0.0, 0.0, 70.0))
    np.testing.assert_allclose(_u(f, 99.0, 0.0, 70.0), _u(f, 5.0, 0.0, 70.0))


_RUNTIME_ERRORS = """
import equinox as eqx, jax.numpy as jnp, numpy as np
import jaxrotor
from jaxrotor.wind import PowerLawShear, SteadyWind, TurbulentField

def report(name, fn, *args):
    try:
        out = fn(*map(jnp.asarray, args))
        print(name, "OK", bool(np.all(np.isfinite(out))))
    except eqx.EquinoxRuntimeError as e:
        print(name, "RAISED", str(e).replace("\\n", " | "))

shear = eqx.filter_jit(lambda a: PowerLawShear(SteadyWind(10.0), 84.0, a).velocity(0.0, 0.0, 50.0))
report("shear_ok", shear, 0.3)
report("shear_bad", shear, 1.5)
nt, ny, nz = 11, 5, 4
field = TurbulentField(np.ones((1, nt, ny, nz)), 0.5, -20.0, 10.0, 60.0, 8.0, 10.0,
                       x_start=0.0, outside="error")
ev = eqx.filter_jit(lambda t, y, z: field.velocity(t, y, z))
report("edge", ev, 2.0, 20.0, 84.0)
report("y", ev, 2.0, 25.0, 70.0)
report("z", ev, 2.0, 0.0, 90.0)
report("t", ev, 6.0, 0.0, 70.0)
"""


def test_runtime_errors_inside_jit():
    """Run in a fresh interpreter (:func:`helpers.run_python`): once an ``eqx.error_if``
    callback has raised inside a jitted computation, JAX's CPU runtime can hang a later
    computation in the same process (seen here about 1 run in 9 with jax 0.10.2)."""
    run = run_python(_RUNTIME_ERRORS)
    lines = dict(line.split(" ", 1) for line in run.stdout.splitlines())
    assert lines["shear_ok"] == "OK True"
    assert lines["edge"] == "OK True"  # on the grid edge is inside
    expected = {
        "shear_bad": "PowerLawShear.exponent: must lie in [0, 1]",
        "y": "TurbulentField: a point lies outside the grid in y",
        "z": "TurbulentField: a point lies outside the grid in z",
        "t": "TurbulentField: time (after advection) lies outside the record",
    }
    for name, msg in expected.items():
        assert lines[name].startswith("RAISED") and msg in lines[name], (name, lines[name][:500])


def test_turbulent_field_periodic_wrap():
    f = _linear_field(periodic=True)
    period = float(f.period)
    assert period == pytest.approx(11 * 0.5)
    np.testing.assert_allclose(_u(f, 1.3 + period, 3.0, 70.0), _u(f, 1.3, 3.0, 70.0), rtol=1e-13)
    np.testing.assert_allclose(_u(f, 1.3 - 2 * period, 3.0, 70.0), _u(f, 1.3, 3.0, 70.0), rtol=1e-13)
    # between the last slice and the first: linear back to the start
    last, first = _u(f, 5.0, 0.0, 70.0), _u(f, 0.0, 0.0, 70.0)
    np.testing.assert_allclose(_u(f, 5.25, 0.0, 70.0), 0.5 * (last + first), rtol=1e-13)


def test_turbulent_field_frozen_advection():
    f = _linear_field()
    # x metres downstream sees the plane x / U seconds later than the rotor ... earlier
    np.testing.assert_allclose(_u(f, 3.0, 0.0, 70.0, x=10.0), _u(f, 2.0, 0.0, 70.0), rtol=1e-13)
    g = TurbulentField(f.data, f.dt, f.y0, f.dy, f.z0, f.dz, f.mean_speed)  # default x_start
    assert float(g.x_start) == pytest.approx(20.0)  # half the grid width, non-periodic
    np.testing.assert_allclose(_u(g, 0.0, 0.0, 70.0), _u(f, 2.0, 0.0, 70.0), rtol=1e-13)
    p = TurbulentField(f.data, f.dt, f.y0, f.dy, f.z0, f.dz, f.mean_speed, periodic=True)
    assert float(p.x_start) == 0.0


def test_turbulent_field_gradients_in_space_time():
    f = _linear_field()
    gt, gy, gz = jax.grad(lambda t, y, z: _u(f, t, y, z), argnums=(0, 1, 2))(1.1, 3.3, 65.0)
    np.testing.assert_allclose([gt, gy, gz], [0.3, 0.02, 0.05], rtol=1e-12)


def test_turbulent_field_u_only_uvw():
    f = _linear_field()
    g = TurbulentField(f.data[:1], f.dt, f.y0, f.dy, f.z0, f.dz, f.mean_speed)
    u, v, w = _uvw(g, 1.0, 0.0, 70.0)
    assert v == 0 and w == 0 and np.isfinite(u)
    assert g.n_components == 1


# --------------------------------------------------------------------------- validation


@pytest.mark.parametrize(
    "make, field",
    [
        (lambda: SteadyWind(-1.0), "SteadyWind.speed"),
        (lambda: SteadyWind(float("nan")), "SteadyWind.speed"),
        (lambda: SteadyWind([1.0, 2.0]), "SteadyWind.speed"),
        (lambda: WindTimeSeries([0.0, 1.0], [5.0, -1.0]), "WindTimeSeries.speeds"),
        (lambda: WindTimeSeries([0.0, 2.0, 1.0], [5.0, 5.0, 5.0]), "WindTimeSeries.times"),
        (lambda: WindTimeSeries([0.0, 1.0, 1.0, 1.0], [5.0] * 4), "WindTimeSeries.times"),
        (lambda: WindTimeSeries([0.0], [5.0]), "WindTimeSeries.times"),
        (lambda: WindTimeSeries([0.0, 1.0], [5.0, 6.0, 7.0]), "WindTimeSeries"),
        (lambda: WindTimeSeries([0.0, float("inf")], [5.0, 6.0]), "WindTimeSeries.times"),
        (lambda: WindTimeSeries.ramp(3.0, 3.0, 5.0, 6.0), "WindTimeSeries.ramp.t1"),
        (lambda: WindTimeSeries.step(3.0, 5.0, 6.0, rise_time=-1.0), "WindTimeSeries.step.rise_time"),
        (lambda: PowerLawShear(SteadyWind(5.0), 84.0, 1.2), "PowerLawShear.exponent"),
        (lambda: PowerLawShear(SteadyWind(5.0), 84.0, -0.1), "PowerLawShear.exponent"),
        (lambda: PowerLawShear(SteadyWind(5.0), 0.0, 0.2), "PowerLawShear.hub_height"),
        (lambda: PowerLawShear(12.0, 84.0, 0.2), "PowerLawShear.base"),
        (lambda: TurbulentField(np.ones((2, 4, 3, 3)), 0.1, -1, 1, 50, 1, 10), "TurbulentField.data"),
        (lambda: TurbulentField(np.ones((1, 1, 3, 3)), 0.1, -1, 1, 50, 1, 10), "TurbulentField.data"),
        (lambda: TurbulentField(np.ones((1, 4, 3, 3)), 0.0, -1, 1, 50, 1, 10), "TurbulentField.dt"),
        (lambda: TurbulentField(np.ones((1, 4, 3, 3)), 0.1, -1, -1, 50, 1, 10), "TurbulentField.dy"),
        (lambda: TurbulentField(np.ones((1, 4, 3, 3)), 0.1, -1, 1, 50, 1, 0.0), "TurbulentField.mean_speed"),
        (lambda: TurbulentField(np.full((1, 4, 3, 3), np.nan), 0.1, -1, 1, 50, 1, 10), "TurbulentField.data"),
        (
            lambda: TurbulentField(np.ones((1, 4, 3, 3)), 0.1, -1, 1, 50, 1, 10, outside="wrap"),
            "TurbulentField.outside",
        ),
    ],
)
def test_bad_inputs_name_the_field(make, field):
    with pytest.raises(InputError, match=field.replace(".", r"\.")):
        make()
