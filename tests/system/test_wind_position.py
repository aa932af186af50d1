"""Where the rotor samples a turbulent field (InflowWind's: at the blade nodes' positions):
the rotor apex ``overhang cos(shaft_tilt)`` downwind of the tower axis (WindPACT's is 3.3 m
upwind, ElastoDyn's ``OverHang``), plus each section's out-of-plane deflection.

Frozen turbulence reaches a point $x$ downwind a time $x / U$ after the tower axis, so on a
field that is a ramp in time the wind a section sees is the ramp at $t - x / U$: checked
for the apex, for a deflected blade (``coupling.fsi``), for the hub wind the controller
gets, and for a field uniform in $x$ (no change)."""

import dataclasses

import equinox as eqx
import jax
import jax.numpy as jnp
import numpy as np
import pytest

import jaxrotor as jr
from jaxrotor import system as sy
from jaxrotor import wind as wd

U0, SLOPE = 12.0, 0.5  # m/s, m/s per s of file time
DT = 0.5


def ramp_field():
    """A field uniform in space whose speed rises linearly with file time (an exact ramp
    under the field's linear interpolation in time), advected at 12 m/s."""
    times = DT * np.arange(40)
    data = np.broadcast_to((U0 + SLOPE * times)[None, :, None, None], (1, times.size, 2, 2))
    return wd.TurbulentField(data, dt=DT, y0=-50.0, dy=100.0, z0=30.0, dz=100.0, mean_speed=U0, x_start=0.0)


def expected(t, x):
    """The ramp at the file time that reaches x at time t."""
    return U0 + SLOPE * (t - x / U0)


@pytest.fixture(scope="module")
def base(windpact):
    return sy.build_system(windpact, wind=ramp_field(), pitch=jr.control.PitchSchedule.constant(np.radians(5.0)),
                           structural_model="reduced")


def test_the_deck_overhang(windpact):
    rotor = windpact.rotor
    assert float(rotor.overhang) == -3.3  # ElastoDyn's OverHang
    assert float(rotor.apex_x) == pytest.approx(-3.3 * np.cos(float(rotor.shaft_tilt)), rel=1e-12)


def test_the_rotor_samples_the_field_at_its_apex(base):
    """Rigid blades: every section sees the ramp 3.3 m upwind, 0.27 s ahead of the tower
    axis at 12 m/s; the controller's hub wind is the same point's."""
    t = 7.3
    x_apex = float(base.turbine.rotor.apex_x)
    _, u, u_t = sy.section_wind(base, jnp.asarray(t), jnp.asarray(0.4))
    np.testing.assert_allclose(np.asarray(u), expected(t, x_apex), rtol=1e-12)
    np.testing.assert_allclose(np.asarray(u_t), 0.0, atol=1e-12)
    tilt = float(base.turbine.rotor.shaft_tilt)  # (-5 deg in the bundled deck)
    assert expected(t, x_apex) - expected(t, 0.0) == pytest.approx(SLOPE * 3.3 * np.cos(tilt) / U0, rel=1e-12)
    np.testing.assert_allclose(float(sy.hub_wind(base, t)), expected(t, x_apex), rtol=1e-12)
    # an apex on the tower axis samples it there
    on_axis = eqx.tree_at(lambda s: s.turbine.rotor.overhang, base, jnp.asarray(0.0))
    np.testing.assert_allclose(np.asarray(sy.section_wind(on_axis, jnp.asarray(t), jnp.asarray(0.4))[1]),
                               expected(t, 0.0), rtol=1e-12)


def test_a_deflected_blade_samples_the_field_where_it_is(base):
    """A blade bent downwind (first coordinate, at rest) sees the ramp at the apex plus its
    out-of-plane deflection, section by section; without FSI, at the apex."""
    t = 9.1
    y = sy.initial_state(base, 2.0)
    prepared = sy.prepare(base)
    tip = float(np.max(np.abs(np.asarray(prepared.shape_flap)[0, :, 0])))  # the first coordinate's largest flap
    q = jnp.zeros_like(y.q).at[:, 0].set(jnp.asarray([1.0, -0.4, 0.0]) / tip)  # 1 m, -0.4 m, none
    y = eqx.tree_at(lambda s: s.q, y, q)
    theta = float(base.pitch.blade_pitch(t))
    flap = np.einsum("bpk,bk->bp", np.asarray(prepared.shape_flap), np.asarray(q))
    edge = np.einsum("bpk,bk->bp", np.asarray(prepared.shape_edge), np.asarray(q))
    x = float(base.turbine.rotor.apex_x) + np.cos(theta) * flap - np.sin(theta) * edge
    assert np.ptp(x) > 0.3  # the deflection varies along the span and between blades
    loads = jax.jit(lambda s, y: sy.evaluate(s, jnp.asarray(t), y)[1])
    np.testing.assert_allclose(np.asarray(loads(prepared, y).wind), expected(t, x), rtol=1e-12)
    rigid = dataclasses.replace(base, coupling=dataclasses.replace(base.coupling, fsi=False))
    np.testing.assert_allclose(np.asarray(loads(rigid, y).wind), expected(t, float(base.turbine.rotor.apex_x)),
                               rtol=1e-12)


def test_a_field_uniform_in_x_is_the_same_everywhere(windpact):
    """Steady and sheared wind (InflowWind's uniform wind is not advected): the apex and the
    deflection change nothing."""
    sheared = wd.PowerLawShear(wd.SteadyWind(11.0), hub_height=float(windpact.rotor.hub_height), exponent=0.2)
    system = sy.build_system(windpact, wind=sheared, pitch=0.0, structural_model="reduced")
    on_axis = eqx.tree_at(lambda s: s.turbine.rotor.overhang, system, jnp.asarray(0.0))
    a = sy.section_wind(system, jnp.asarray(3.0), jnp.asarray(1.0), jnp.full((3, 17), 2.0))[1]
    b = sy.section_wind(on_axis, jnp.asarray(3.0), jnp.asarray(1.0))[1]
    np.testing.assert_array_equal(np.asarray(a), np.asarray(b))


def test_a_non_finite_overhang_is_refused():
    with pytest.raises(jr.InputError, match="Rotor.overhang: must be finite, got nan"):
        jr.turbine.Rotor(3, 1.75, 35.0, overhang=float("nan"))
