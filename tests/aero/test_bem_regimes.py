"""Steady BEMT at the edges of the operating envelope: parked, idling, start-up and a
rotor turning backwards (one regime through Omega = 0), no wind, non-finite input, and
physical validity of every solution flagged ``converged``."""

import warnings

import jax
import jax.numpy as jnp
import numpy as np
import optimistix as optx
import pytest

import jaxrotor as jr
from helpers import central_difference
from jaxrotor.aero import INDUCED_VELOCITY_LIMIT, SectionStatus, section_radius
from jaxrotor.aero import AbstractInductionSolver, blade_element_loads
from jaxrotor.numerics import Chandrupatla, first_point

RHO = 1.225
SECTION_LOAD_BOUND = (1.0 + 2.0 * np.sqrt(2.0)) ** 2  # |W| <= (1 + 2 sqrt 2) W0 by construction


def _no_induction(turbine, wind, omega, pitch):
    """Rotor thrust and torque with the geometric inflow angle and no induction (N, N m)."""
    r = section_radius(turbine)
    vx, vy = jnp.full_like(r, wind), omega * r
    phi = jnp.arctan2(vx, vy)
    cl, cd, _ = turbine.aero_blade.polars.coefficients(phi - turbine.aero_blade.twist - pitch)
    pn, pt = blade_element_loads(RHO, turbine.aero_blade.chord, jnp.hypot(vx, vy), phi, cl, cd)
    thrust, torque = jr.aero.blade_thrust_torque(turbine, pn, pt)
    return 3 * thrust, 3 * torque


def _grid_run(turbine):
    r = section_radius(turbine)
    polars = turbine.aero_blade.polars
    c_max = jnp.max(jnp.hypot(polars.cl, polars.cd), axis=1)

    @jax.jit
    @jax.vmap
    def run(wind, omega, pitch):
        perf = jr.rotor_performance(turbine, jr.OperatingPoint(wind, omega, pitch))
        s = perf.sections
        w0 = jnp.hypot(wind, omega * r)
        scale = 0.5 * RHO * w0**2 * turbine.aero_blade.chord * c_max  # the no-induction load scale, N/m
        leaves = (perf.power, perf.thrust, perf.torque, s.axial_induction, s.tangential_induction,
                  s.axial_induced_velocity, s.tangential_induced_velocity, s.inflow_angle, s.normal_load,
                  s.tangential_load, s.relative_speed)
        thrust0, torque0 = _no_induction(turbine, wind, omega, pitch)
        return dict(
            finite=jnp.all(jnp.array([jnp.all(jnp.isfinite(v)) for v in leaves])),
            status=s.status,
            a=s.axial_induction,
            induced=jnp.maximum(jnp.abs(s.axial_induced_velocity), jnp.abs(s.tangential_induced_velocity)) / w0,
            load_ratio=jnp.max(jnp.maximum(jnp.abs(s.normal_load), jnp.abs(s.tangential_load)) / scale),
            thrust=perf.thrust, torque=perf.torque, thrust0=thrust0, torque0=torque0, cp=perf.cp,
        )

    return run


@pytest.fixture(scope="module")
def grid_run(windpact):
    return _grid_run(windpact)


def test_envelope_of_ten_thousand_points_is_finite_converged_and_physical(grid_run):
    """3-25 m/s x 0-30 rpm (0 included) x pitch -10..90 deg (12 x 31 x 27 = 10044 points):
    every output finite, every section solved, every solution within the physical bounds
    (induced velocity <= 2 W0 per component, which bounds each section load by
    (1 + 2 sqrt 2)^2 times its no-induction scale; measured: below 1.0 times)."""
    wind, rpm, pitch = np.meshgrid(np.linspace(3, 25, 12), np.linspace(0, 30, 31), np.linspace(-10, 90, 27),
                                   indexing="ij")
    out = grid_run(jnp.asarray(wind.ravel()), jnp.asarray(rpm.ravel() * np.pi / 30),
                   jnp.radians(jnp.asarray(pitch.ravel())))
    assert wind.size == 10044
    assert bool(jnp.all(out["finite"]))
    status = np.asarray(out["status"])
    assert np.all(status == SectionStatus.successful), np.bincount(status.ravel())
    assert float(jnp.max(out["induced"])) <= INDUCED_VELOCITY_LIMIT
    assert float(jnp.max(out["load_ratio"])) < 1.0 < SECTION_LOAD_BOUND
    # |a| > 1 only where the rotor is a fan (high TSR, feathered: negative thrust)
    a_max = np.max(np.abs(np.asarray(out["a"])), axis=1)
    fan = np.asarray(out["thrust"]) < 0
    assert a_max.max() < 3.2 and a_max[~fan].max() < 1.0
    assert float(jnp.max(out["cp"])) < 16.0 / 27.0


def test_parked_and_idling_grid_has_no_runaway_roots(grid_run):
    """The probe of the issue: 5/15/25 m/s x 0-2 rpm x pitch 84-90 deg in 0.25 deg steps gave
    426 points with |Q| > 3 MN m or |T| > 1 MN, all flagged converged (worst 1.56e10 N m,
    3e8 N). Now every point is solved and near its no-induction estimate (feathered blades
    induce little: |a| < 0.12), the largest |Q| 0.97 MN m (25 m/s, 84 deg, parked)."""
    rpm = np.concatenate([[0.0, 1e-3, 1e-2], np.linspace(0.05, 2.0, 40)])
    wind, rpm, pitch = np.meshgrid([5.0, 15.0, 25.0], rpm, np.arange(84.0, 90.001, 0.25), indexing="ij")
    out = grid_run(jnp.asarray(wind.ravel()), jnp.asarray(rpm.ravel() * np.pi / 30),
                   jnp.radians(jnp.asarray(pitch.ravel())))
    assert bool(jnp.all(out["finite"]))
    assert np.all(np.asarray(out["status"]) == SectionStatus.successful)
    torque, thrust = np.asarray(out["torque"]), np.asarray(out["thrust"])
    assert np.abs(torque).max() < 1.0e6 and np.abs(thrust).max() < 1.0e4
    assert float(jnp.max(jnp.abs(out["a"]))) < 0.12
    torque0, thrust0 = np.asarray(out["torque0"]), np.asarray(out["thrust0"])
    # against the no-induction estimate, per wind speed, on the scale of its largest value
    # (the torque changes sign across the grid: a ratio point by point means nothing there);
    # measured: torque within 5.5 / 7.7 / 8.3 %, thrust within 10 / 19 / 28 % at 5 / 15 / 25 m/s
    w = wind.ravel()
    for speed in (5.0, 15.0, 25.0):
        m = w == speed
        assert np.abs(torque[m] - torque0[m]).max() < 0.1 * np.abs(torque0[m]).max()
        assert np.abs(thrust[m] - thrust0[m]).max() < 0.3 * np.abs(thrust0[m]).max()


def test_issue_example_section_is_physical(windpact, sections):
    """25 m/s, 0.001 rpm, pitch 84.74 deg, section 2 (r = 5.08 m): was phi = -5.45 deg,
    a = 16.86, a' = 7.8e6, W = 4172 m/s. Now the root near phi = 90 deg: small induction,
    W within a few per cent of the wind speed."""
    r = section_radius(windpact)
    s = sections(windpact, jnp.full_like(r, 25.0), 1e-3 * np.pi / 30 * r, jnp.radians(84.74))
    k = 2
    assert float(r[k]) == pytest.approx(5.08, abs=0.01)
    assert bool(s.converged[k])
    assert abs(np.degrees(float(s.inflow_angle[k])) - 90.0) < 10.0
    assert abs(float(s.axial_induction[k])) < 0.05
    assert abs(float(s.tangential_induced_velocity[k])) < 0.2 * 25.0
    assert float(s.relative_speed[k]) == pytest.approx(25.0, rel=0.05)


CONTINUITY_CASES = [(10.0, 15.0), (25.0, 90.0), (25.0, 84.74), (15.0, 0.0), (5.0, 45.0)]


@pytest.mark.parametrize("wind,pitch_deg", CONTINUITY_CASES)
def test_loads_are_continuous_through_zero_rotor_speed(windpact, performance, wind, pitch_deg):
    """Omega = -1e-9, 0, +1e-9 rad/s: the issue measured 7,085 / 95,552 / 96,548 N m (10 m/s,
    15 deg) and 5.06e9 / 2.18e5 / -5.94e7 N m (25 m/s, 90 deg). Now equal to round-off, at
    every section."""
    pitch = np.radians(pitch_deg)
    perfs = [performance(windpact, jr.OperatingPoint(wind, om, pitch)) for om in (-1e-9, 0.0, 1e-9)]
    for p in perfs:
        assert bool(p.converged)
    torques = np.array([float(p.torque) for p in perfs])
    thrusts = np.array([float(p.thrust) for p in perfs])
    np.testing.assert_allclose(torques, torques[1], rtol=1e-7, atol=1e-3)
    np.testing.assert_allclose(thrusts, thrusts[1], rtol=1e-7, atol=1e-3)
    for p in (perfs[0], perfs[2]):
        np.testing.assert_allclose(p.sections.normal_load, perfs[1].sections.normal_load, rtol=1e-6, atol=1e-3)
        np.testing.assert_allclose(p.sections.tangential_induced_velocity,
                                   perfs[1].sections.tangential_induced_velocity, atol=1e-6)


@pytest.mark.parametrize("wind,pitch_deg", CONTINUITY_CASES[:3])
def test_gradient_at_zero_rotor_speed_matches_central_differences(windpact, wind, pitch_deg):
    def torque(omega):
        return jr.rotor_performance(windpact, jr.OperatingPoint(wind, omega, np.radians(pitch_deg))).torque

    fd = float(central_difference(jax.jit(torque), 0.0, 1e-6))
    ad = float(jax.jit(jax.grad(torque))(0.0))
    assert ad == pytest.approx(fd, rel=1e-6)


def test_backwards_turning_rotor_reverses_the_drag_only_sections(windpact, sections):
    """Reversing the rotation of a section without lift (the cylinder roots: c_l = 0,
    constant c_d) reverses its in-plane load and keeps its thrust (mirror symmetry)."""
    r = section_radius(windpact)
    fwd = sections(windpact, jnp.full_like(r, 10.0), 1.0 * r, 0.2)
    bwd = sections(windpact, jnp.full_like(r, 10.0), -1.0 * r, 0.2)
    assert bool(jnp.all(fwd.converged)) and bool(jnp.all(bwd.converged))
    np.testing.assert_allclose(bwd.tangential_load[:2], -fwd.tangential_load[:2], rtol=1e-9)
    np.testing.assert_allclose(bwd.normal_load[:2], fwd.normal_load[:2], rtol=1e-9)


def _annulus_momentum(turbine, s):
    """Annulus momentum of a solution (N/m): thrust ``4 pi r rho F u W_x`` (with the sign of
    the flow through the disc) and swirl ``4 pi r rho F W_x v``, ``W_x = v_x - u``."""
    r = np.asarray(s.radius)
    f, u, v = (np.asarray(x) for x in (s.loss_factor, s.axial_induced_velocity, s.tangential_induced_velocity))
    return r, f, u, v


def test_no_wind_hover_satisfies_annulus_momentum(windpact, sections):
    """vx = 0 (a rotor turning in still air, hover): the issue saw 'converged' sections with
    a = +-9e15. The factor a is undefined there (reported 0); the induced velocity u is
    finite and obeys hover momentum per annulus, B p_n = 4 pi r rho F u |u| and
    B p_t = 4 pi r rho F W_x v with W_x = -u, to round-off."""
    r = section_radius(windpact)
    vy = 2.0 * r
    s = sections(windpact, jnp.zeros_like(r), vy, jnp.radians(5.0))
    np.testing.assert_array_equal(np.asarray(s.axial_induction), 0.0)
    ok = np.asarray(s.converged)
    assert ok[2:].all()  # the airfoil sections; the drag-only cylinder has no momentum root
    rr, f, u, v = _annulus_momentum(windpact, s)
    assert np.abs(u[ok]).max() < 0.5 * np.asarray(vy)[ok].min()
    # (a vanishing load, N/m, is compared to round-off: the order of the products differs
    # with the compiler's contraction of them)
    pn, pt = (4 * np.pi * rr * RHO * f * u * np.abs(u))[ok], (4 * np.pi * rr * RHO * f * (-u) * v)[ok]
    np.testing.assert_allclose(3 * np.asarray(s.normal_load)[ok], pn, rtol=1e-9, atol=1e-12)
    np.testing.assert_allclose(3 * np.asarray(s.tangential_load)[ok], pt, rtol=1e-9, atol=1e-12)
    # no flow at all: no loads, exactly
    still = sections(windpact, jnp.zeros_like(r), jnp.zeros_like(r), 0.0)
    np.testing.assert_array_equal(np.asarray(still.normal_load), 0.0)
    np.testing.assert_array_equal(np.asarray(still.tangential_load), 0.0)


def test_parked_rotor_has_the_locked_rotor_swirl_of_annulus_momentum(windpact, sections):
    """vy = 0 (parked, 25 m/s, pitch 84.74 deg): a' is undefined (reported 0), the swirl
    velocity v is not: the blades' in-plane lift turns the wake, and per annulus
    B p_n = 4 pi r rho F u W_x (a < 0.4) and B p_t = 4 pi r rho F W_x v hold, to round-off."""
    r = section_radius(windpact)
    s = sections(windpact, jnp.full_like(r, 25.0), jnp.zeros_like(r), jnp.radians(84.74))
    assert bool(jnp.all(s.converged))
    np.testing.assert_array_equal(np.asarray(s.tangential_induction), 0.0)
    rr, f, u, v = _annulus_momentum(windpact, s)
    wx = 25.0 - u
    assert np.abs(v).max() > 0.1 and np.abs(v).max() < 0.2 * 25.0
    assert np.abs(u / 25.0).max() < 0.4
    np.testing.assert_allclose(3 * np.asarray(s.normal_load), 4 * np.pi * rr * RHO * f * u * wx, rtol=1e-8, atol=1e-9)
    np.testing.assert_allclose(3 * np.asarray(s.tangential_load), 4 * np.pi * rr * RHO * f * wx * v, rtol=1e-8,
                               atol=1e-9)


def test_zero_wind_operating_point_says_coefficients_are_undefined(windpact, performance):
    with pytest.warns(jr.errors.UndefinedCoefficientsWarning, match="coefficients"):
        op = jr.OperatingPoint(0.0, 2.0, 0.1)
    p = performance(windpact, op)
    assert np.isfinite(float(p.torque)) and np.isfinite(float(p.thrust))
    assert float(p.torque) < 0.0  # a rotor turning in still air is braked by its drag
    for c in (p.cp, p.ct, p.cq, p.tsr):
        assert np.isnan(float(c))
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        jr.OperatingPoint(5.0, 2.0, 0.1)  # with wind: no warning


def test_non_finite_input_is_flagged_not_solved(windpact, sections):
    r = section_radius(windpact)
    vx = jnp.full_like(r, 10.0).at[3].set(jnp.nan)
    s = sections(windpact, vx, 1.4 * r, 0.2)
    status = np.asarray(s.status)
    assert status[3] == SectionStatus.non_finite_input
    assert np.isnan(float(s.normal_load[3]))
    assert np.all(status[np.arange(r.size) != 3] == SectionStatus.successful)
    assert SectionStatus(int(status[3])).message.startswith("a non-finite")


class _BrakeOnly(AbstractInductionSolver):
    """A deliberately bad solver for the test: the root in [-pi/4, -eps] (the propeller
    brake branch), which for a feathered, nearly parked rotor is the runaway root."""

    def inflow_angle(self, s):
        lo, hi = jnp.full_like(s.vx, -0.25 * jnp.pi), jnp.full_like(s.vx, -1e-6)
        sol = optx.root_find(lambda p, sec: jr.aero._bem._evaluate(p, sec).residual, Chandrupatla(),
                             first_point(lo, hi), args=s, options=dict(lower=lo, upper=hi), throw=False)
        return sol.value, jnp.full(s.vx.shape, SectionStatus.successful)


def test_a_runaway_root_is_flagged_inadmissible(windpact):
    r = section_radius(windpact)
    s = jr.solve_sections(windpact, jnp.full_like(r, 25.0), 1e-3 * np.pi / 30 * r, jnp.radians(84.74),
                          solver=_BrakeOnly())
    status = np.asarray(s.status)
    assert status[2] == SectionStatus.inadmissible
    # flagged sections carry no induction and the geometric inflow angle
    assert float(s.axial_induction[2]) == 0.0
    assert np.degrees(float(s.inflow_angle[2])) == pytest.approx(90.0, abs=0.01)


def test_fixed_point_iteration_reports_why_it_fails(windpact, sections):
    """The thesis' fixed point does not converge for a parked rotor; it says so."""
    r = section_radius(windpact)
    s = sections(windpact, jnp.full_like(r, 25.0), 0.0 * r, jnp.radians(84.0), solver=jr.FixedPointInduction())
    status = np.asarray(s.status)
    assert np.all((status == SectionStatus.successful) | (status == SectionStatus.max_steps))
    assert bool(jnp.all(jnp.isfinite(s.normal_load)))


@pytest.mark.parametrize("wind, omega, pitch_deg", [(10.0, 2.0, 0.0), (25.0, 2.1, 25.0), (4.0, 2.2, -3.0),
                                                    (12.0, -1.5, 10.0), (8.0, 0.0, 0.0), (10.0, 0.05, 90.0),
                                                    (0.0, 2.0, 5.0), (15.0, 6.0, -10.0), (20.0, -0.3, 60.0)])
def test_far_intervals_on_demand_choose_the_root_of_the_full_scan(windpact, sections, wind, omega, pitch_deg):
    """``InflowAngleBracket`` scans (pi/2, pi) and the brake interval only where some
    section may need them: every regime (turning in wind, parked, idling, feathered,
    turning backwards, no wind, propeller-like) gets the root of the scan of every
    interval, to round-off; blades solved together get each its own root."""
    r = section_radius(windpact)
    vx, vy = jnp.full_like(r, wind), omega * r
    pitch = jnp.radians(pitch_deg)
    full = sections(windpact, vx, vy, pitch, solver=jr.InflowAngleBracket(far_on_demand=False))
    alone = sections(windpact, vx, vy, pitch)
    beside = sections(windpact, jnp.stack([vx, jnp.full_like(r, 10.0)]), jnp.stack([vy, jnp.zeros_like(vy)]), pitch)
    for got in (alone, jax.tree_util.tree_map(lambda a: a[0], beside)):  # beside a parked blade: the full scan
        np.testing.assert_array_equal(np.asarray(got.status), np.asarray(full.status))
        np.testing.assert_allclose(np.asarray(got.inflow_angle), np.asarray(full.inflow_angle), rtol=0, atol=1e-12)
        np.testing.assert_allclose(np.asarray(got.normal_load), np.asarray(full.normal_load), rtol=1e-10, atol=1e-9)


def test_far_on_demand_must_be_a_bool():
    with pytest.raises(jr.InputError, match=r"InflowAngleBracket.far_on_demand: must be one of True, False, got 'no'"):
        jr.InflowAngleBracket(far_on_demand="no")
