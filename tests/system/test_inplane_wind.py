"""The lateral and vertical wind components in the rotor's inflow (AeroDyn's, not the
thesis'): with blade $j$ at azimuth $\\psi_j$ ($y = -r \\sin\\psi_j$, $z = z_{hub} + r
\\cos\\psi_j$, moving towards $(0, -\\cos\\psi_j, -\\sin\\psi_j)$), the wind $(u, v, w)$
adds $u_t = v \\cos\\psi_j + w \\sin\\psi_j$ to the section's in-plane inflow $\\Omega r$.

Checked on uniform three-component fields: the section loads are the BEM's with
$v_y = \\Omega r + u_t$ (an independent evaluation), a lateral wind at azimuth $\\psi$ acts as
the same vertical wind at $\\psi + 90$ deg, the in-plane wind drives the blade torques at
1P in antiphase while their sum changes only to second order, and a field with $u$ alone
is the thesis' inflow exactly."""

import equinox as eqx
import jax
import jax.numpy as jnp
import numpy as np
import pytest

from jaxrotor import aero
from jaxrotor import system as sy
from jaxrotor import wind as wd

U, V = 12.0, 2.0
PITCH = np.radians(10.0)
OMEGA = 2.0  # rad/s (19.1 rpm)


def uniform(u, v=0.0, w=0.0, components=3):
    """A uniform field (a 2 x 2 x 2 grid covering the rotor) with these components."""
    data = np.broadcast_to(np.array([u, v, w])[:components, None, None, None], (components, 2, 2, 2))
    return wd.TurbulentField(data, dt=1.0, y0=-50.0, dy=100.0, z0=30.0, dz=100.0, mean_speed=u, periodic=True)


@pytest.fixture(scope="module")
def base(windpact):
    return sy.build_system(windpact, wind=U, pitch=PITCH)


@pytest.fixture(scope="module")
def loads_in(base):
    """The loads of ``base`` in a field at a rotor azimuth (rigid blades at rest, so that
    the inflow is the wind's and the rotation's alone)."""
    y = sy.initial_state(base, OMEGA)
    f = jax.jit(lambda s, psi: sy.evaluate(s, 0.0, eqx.tree_at(lambda st: st.azimuth, y, psi))[1])

    def run(field, azimuth_deg):
        return f(eqx.tree_at(lambda s: s.wind, base, field), jnp.radians(azimuth_deg))
    return run


def test_section_loads_are_the_bem_with_the_in_plane_wind_added(windpact, base, loads_in):
    """At rotor azimuth 30 deg in (u, v, w) = (12, 2, -1) m/s the tangential and normal loads
    of every section equal ``solve_sections`` with $v_x = u$ and
    $v_y = \\Omega r + v \\cos\\psi_j + w \\sin\\psi_j$ (blade azimuths 30, 150, 270 deg)."""
    w = -1.0
    ld = loads_in(uniform(U, V, w), 30.0)
    psi = np.radians(30.0 + np.array([0.0, 120.0, 240.0]))[:, None]
    r = np.asarray(sy.prepare(base).radius)[None, :]
    vy = OMEGA * r + V * np.cos(psi) + w * np.sin(psi)
    ref = aero.solve_sections(windpact, jnp.full(vy.shape, U), jnp.asarray(vy), PITCH)
    np.testing.assert_allclose(ld.tangential_load, ref.tangential_load, rtol=1e-9, atol=1e-9)
    np.testing.assert_allclose(ld.normal_load, ref.normal_load, rtol=1e-9, atol=1e-9)
    # and the in-plane wind matters: blade 1 (at 30 deg, moving towards -y) meets the
    # lateral wind head-on: a faster in-plane inflow, a smaller inflow angle
    calm = loads_in(uniform(U), 30.0)
    assert np.all(np.asarray(ld.inflow_angle[0]) < np.asarray(calm.inflow_angle[0]))
    assert np.all(np.asarray(ld.inflow_angle[1]) > np.asarray(calm.inflow_angle[1]))  # at 150 deg: with it


def test_lateral_wind_acts_as_the_vertical_wind_a_quarter_turn_later(loads_in):
    """$v \\cos\\psi = w \\sin(\\psi + 90)$: every blade's loads with the lateral wind V at
    azimuth 20 deg equal those with the vertical wind V at 110 deg."""
    lateral, vertical = loads_in(uniform(U, v=V), 20.0), loads_in(uniform(U, w=V), 110.0)
    np.testing.assert_allclose(lateral.tangential_load, vertical.tangential_load, rtol=1e-12, atol=1e-9)
    np.testing.assert_allclose(lateral.blade_torque, vertical.blade_torque, rtol=1e-12)


def test_in_plane_wind_splits_the_blade_torques_at_one_p(loads_in):
    """A lateral wind over one revolution: each blade's torque varies as $\\cos\\psi_j$ to first
    order (extreme at 0 deg, where blade 1 moves against the wind, and at 180 deg),
    the blades 120 deg apart, and the rotor torque changes at 3P by less than a tenth of
    one blade's 1P amplitude (second order in $V / \\Omega r$)."""
    az = np.arange(0.0, 360.0, 30.0)
    torques = np.array([np.asarray(loads_in(uniform(U, v=V), a).blade_torque) for a in az])  # (12, 3)
    calm = np.asarray(loads_in(uniform(U), 0.0).blade_torque)
    d1 = torques[:, 0] - calm[0]
    amp = 0.5 * (d1.max() - d1.min())
    assert {az[np.argmax(d1)], az[np.argmin(d1)]} == {0.0, 180.0} and amp > 0.02 * abs(calm[0])
    fit = np.linalg.lstsq(np.c_[np.cos(np.radians(az)), np.ones_like(az)], d1, rcond=None)[0]
    np.testing.assert_allclose(d1, fit[0] * np.cos(np.radians(az)) + fit[1], atol=0.1 * amp)
    np.testing.assert_allclose(torques[:, 1], np.roll(torques[:, 0], -4), rtol=1e-10)  # blade 2: 120 deg later
    total = torques.sum(axis=1) - calm.sum()  # second order in V / (Omega r): 3P, under a tenth of it
    assert np.max(np.abs(total)) < 0.1 * amp
    np.testing.assert_allclose(total, np.roll(total, 4), rtol=1e-9)


def test_longitudinal_only_field_is_the_thesis_inflow(windpact, base, loads_in):
    """A field with $u$ alone (steady, or a one-component turbulence) has no in-plane wind,
    and with $v = w = 0$ the loads are the BEM's of $v_y = \\Omega r$ exactly."""
    for field in (wd.SteadyWind(U), uniform(U, components=1)):
        _, u, u_t = sy.section_wind(eqx.tree_at(lambda s: s.wind, base, field), 0.0, 0.7)
        np.testing.assert_allclose(u, U, rtol=1e-14)
        assert np.all(np.asarray(u_t) == 0.0)
    ld = loads_in(uniform(U), 45.0)
    r = np.asarray(sy.prepare(base).radius)
    ref = aero.solve_sections(windpact, jnp.full((3, r.size), U), jnp.asarray(np.tile(OMEGA * r, (3, 1))), PITCH)
    np.testing.assert_allclose(ld.tangential_load, ref.tangential_load, rtol=1e-12, atol=1e-12)
    np.testing.assert_allclose(ld.normal_load, ref.normal_load, rtol=1e-12, atol=1e-12)


def test_the_generated_turbulence_has_three_components():
    """``generate_turbulence`` makes u, v and w by default (TurbSim's), so turbulent runs
    and sweeps see the in-plane wind; the IEC ratios sigma_v / sigma_u = 0.8,
    sigma_w / sigma_u = 0.5 hold on the expected spectrum."""
    p = wd.TurbulenceParams(12.0, ny=3, nz=3, width=40.0, height=40.0, dt=0.2, duration=60.0)
    assert p.components == 3
    np.testing.assert_allclose(np.asarray(p.sigmas()) / float(p.sigmas()[0]), [1.0, 0.8, 0.5])
    field = wd.generate_turbulence(p, jax.random.key(0))
    u, v, w = field.velocity_uvw(np.arange(0.0, 60.0, 0.2), 0.0, 84.0)
    assert float(jnp.std(v)) > 0.1 and float(jnp.std(w)) > 0.1
