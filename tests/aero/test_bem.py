"""Steady BEMT (thesis ch. 2.1): momentum identities, limits, CCBlade agreement,
robustness over the operating envelope, gradients by implicit differentiation."""

import equinox as eqx
import jax
import jax.numpy as jnp
import numpy as np
import pytest

import jaxrotor as jr
from helpers import INDUCTION_SOLVER_IDS, INDUCTION_SOLVERS, central_difference, run_python
from jaxrotor.aero import section_radius
from jaxrotor.aero import buhl_thrust_coefficient

RHO = 1.225
BETZ = 16.0 / 27.0


def _thin_airfoil_rotor(turbine, chord_scale=3.0):
    """Drag-free rotor with c_l = 2 pi sin(alpha) at every section and a larger chord, so
    that a = 1/3 is reachable at every station."""
    al = jnp.linspace(-jnp.pi, jnp.pi, 1441)
    n = turbine.aero_blade.radius.shape[0]
    polars = jr.PolarTable(
        alpha=al,
        cl=jnp.tile(2 * jnp.pi * jnp.sin(al), (n, 1)),
        cd=jnp.zeros((n, al.size)),
        cm=jnp.zeros((n, al.size)),
        names=("thin",) * n,
    )
    return eqx.tree_at(
        lambda t: (t.aero_blade.polars, t.aero_blade.chord), turbine, (polars, chord_scale * turbine.aero_blade.chord)
    )


IDEAL = jr.BEMOptions(tip_loss=False, hub_loss=False, high_induction=False, wake_rotation=False)


@pytest.fixture(scope="module")
def ideal_sweep(windpact):
    """Local power coefficient of each annulus of a drag-free, loss-free rotor without
    wake rotation, over a fine pitch sweep at 10 m/s, 13.44 rpm."""
    rotor = _thin_airfoil_rotor(windpact)
    omega = jr.units.rpm_to_rad_s(13.44)
    r = section_radius(rotor)

    @jax.jit
    @jax.vmap
    def local(pitch):
        s = jr.solve_sections(rotor, jnp.full_like(r, 10.0), omega * r, pitch, options=IDEAL)
        cp_local = rotor.rotor.n_blades * s.tangential_load * omega * r / (0.5 * RHO * 10.0**3 * 2 * jnp.pi * r)
        return cp_local, s.axial_induction, s.converged

    return local(jnp.radians(jnp.linspace(-30.0, 60.0, 1801)))


def test_actuator_disc_identity_cp_equals_4a_1_minus_a_squared(ideal_sweep):
    cp, a, ok = ideal_sweep
    assert bool(jnp.all(ok))
    windmill = (a > -0.5) & (a < 0.9)  # the windmill branch (a > 1 is the propeller brake)
    assert int(windmill.sum()) > 10000
    np.testing.assert_allclose(np.asarray(cp)[windmill], np.asarray(4 * a * (1 - a) ** 2)[windmill], atol=1e-12)


def test_betz_bound_is_reached_at_one_third(ideal_sweep):
    cp, a, _ = ideal_sweep
    assert float(cp.max()) <= BETZ + 1e-12
    best = jnp.argmax(cp, axis=0)
    cols = jnp.arange(cp.shape[1])
    # stations 1-15 can reach a = 1/3 (the outermost two lack lift): Cp_local -> 16/27
    np.testing.assert_allclose(cp[best, cols][:15], BETZ, atol=1e-5)
    np.testing.assert_allclose(a[best, cols][:15], 1.0 / 3.0, atol=2e-3)


OPS = [(10.0, 13.44, 15.0), (8.0, 16.0, 0.0), (12.0, 25.0, -2.0), (6.0, 20.0, 2.0), (25.0, 10.0, 30.0)]


@pytest.mark.parametrize("wind,rpm,pitch", OPS)
def test_section_loads_satisfy_momentum_balance(windpact, sections, wind, rpm, pitch):
    """Axial: B p_n = 1/2 rho U^2 2 pi r C_T(a, F) with C_T = 4 F a (1 - a) (a <= 0.4) or
    Buhl's polynomial; tangential: B p_t r = 4 pi r^3 rho U Omega F a' (1 - a)."""
    omega = jr.units.rpm_to_rad_s(rpm)
    r = section_radius(windpact)
    s = sections(windpact, jnp.full_like(r, wind), omega * r, jnp.radians(pitch))
    assert bool(jnp.all(s.converged))
    a, ap, f = s.axial_induction, s.tangential_induction, s.loss_factor
    windmill = np.asarray((s.inflow_angle > 0) & (f > 1e-3))
    ct_momentum = jnp.where(a <= 0.4, 4 * f * a * (1 - a), buhl_thrust_coefficient(a, f))
    thrust_blade = 3 * s.normal_load
    thrust_momentum = 0.5 * RHO * wind**2 * 2 * jnp.pi * r * ct_momentum
    np.testing.assert_allclose(np.asarray(thrust_blade)[windmill], np.asarray(thrust_momentum)[windmill], rtol=1e-8)
    torque_blade = 3 * s.tangential_load * r
    torque_momentum = 4 * jnp.pi * r**3 * RHO * wind * omega * f * ap * (1 - a)
    np.testing.assert_allclose(np.asarray(torque_blade)[windmill], np.asarray(torque_momentum)[windmill], rtol=1e-7)


def test_coefficients_depend_only_on_tsr_and_scale_with_density(windpact, performance):
    p10 = performance(windpact, jr.OperatingPoint.from_rpm_deg(10.0, 13.44, 15.0))
    p15 = performance(windpact, jr.OperatingPoint.from_rpm_deg(15.0, 20.16, 15.0))
    assert float(p15.cp) == pytest.approx(float(p10.cp), rel=1e-11)
    assert float(p15.ct) == pytest.approx(float(p10.ct), rel=1e-11)
    assert float(p15.power) == pytest.approx(float(p10.power) * 1.5**3, rel=1e-11)
    dense = eqx.tree_at(lambda t: t.environment.air_density, windpact, jnp.asarray(2 * RHO))
    p_dense = performance(dense, jr.OperatingPoint.from_rpm_deg(10.0, 13.44, 15.0))
    assert float(p_dense.power) == pytest.approx(2 * float(p10.power), rel=1e-11)


def test_fixed_point_and_bracket_agree(windpact, performance):
    op = jr.OperatingPoint.from_rpm_deg(10.0, 13.44, 15.0)
    a = performance(windpact, op)
    b = performance(windpact, op, solver=jr.FixedPointInduction())
    assert bool(b.converged)
    assert float(b.power) == pytest.approx(float(a.power), rel=1e-9)
    np.testing.assert_allclose(b.sections.axial_induction, a.sections.axial_induction, atol=1e-9)


# --- CCBlade (wisdem 4.2.9) on the WindPACT rotor: ../shared/validation/ccblade_windpact.md
CCBLADE = [
    # wind, rpm, pitch, usecd, power kW, thrust kN, torque kN m, Cp, Ct
    (10.0, 13.44, 15.0, True, 444.23, 52.687, 315.63, 0.188458, 0.223515),
    (15.0, 20.16, 15.0, True, 1499.27, 118.545, 710.17, 0.188458, 0.223515),
    (10.0, 13.44, 15.0, False, 444.88, 52.847, 316.09, 0.188733, 0.224198),
    (15.0, 20.16, 15.0, False, 1501.46, 118.907, 711.21, 0.188733, 0.224198),
]


@pytest.mark.parametrize("case", CCBLADE)
def test_matches_ccblade_with_its_spline_polars(windpact_ccblade, performance, case):
    """With CCBlade's polar smoothing the two BEM codes agree to the table's 5-6 digits."""
    wind, rpm, pitch, usecd, power, thrust, torque, cp, ct = case
    p = performance(windpact_ccblade, jr.OperatingPoint.from_rpm_deg(wind, rpm, pitch),
                    options=jr.BEMOptions(drag_in_induction=usecd))
    assert float(p.power) / 1e3 == pytest.approx(power, rel=2e-5)
    assert float(p.thrust) / 1e3 == pytest.approx(thrust, rel=2e-5)
    assert float(p.torque) / 1e3 == pytest.approx(torque, rel=2e-5)
    assert float(p.cp) == pytest.approx(cp, rel=1e-5)
    assert float(p.ct) == pytest.approx(ct, rel=1e-5)
    assert float(p.tsr) == pytest.approx(4.92602, rel=1e-6)


@pytest.mark.parametrize("case", CCBLADE)
def test_linear_polars_differ_from_ccblade_by_interpolation_only(windpact, performance, case):
    """AeroDyn-style linear polars: a few tenths of a percent lower power (measured -0.29 %)."""
    wind, rpm, pitch, usecd, power, thrust, *_ = case
    p = performance(windpact, jr.OperatingPoint.from_rpm_deg(wind, rpm, pitch),
                    options=jr.BEMOptions(drag_in_induction=usecd))
    assert -0.5e-2 < float(p.power) / 1e3 / power - 1 < 0.0
    assert float(p.thrust) / 1e3 == pytest.approx(thrust, rel=5e-3)


def test_ccblade_optimum(windpact_ccblade):
    tsr = jnp.linspace(2.0, 14.0, 50)
    pitch = jnp.radians(jnp.linspace(-2.0, 30.0, 50))
    surf = eqx.filter_jit(jr.cp_surface)(windpact_ccblade, tsr, pitch)
    assert bool(jnp.all(surf.converged)) and bool(jnp.all(jnp.isfinite(surf.cp)))
    assert float(surf.cp.max()) < BETZ
    grid_best = jr.optimum_cp(windpact_ccblade, surf, refine=False)
    assert float(grid_best.cp) == pytest.approx(0.47962, abs=1e-5)
    assert float(grid_best.tsr) == pytest.approx(7.14, abs=0.01)
    assert np.degrees(float(grid_best.pitch)) == pytest.approx(1.92, abs=0.01)
    refined = jr.optimum_cp(windpact_ccblade, surf)
    assert float(refined.cp) == pytest.approx(0.47982, abs=1e-5)
    assert float(refined.tsr) == pytest.approx(7.001, abs=0.02)
    assert np.degrees(float(refined.pitch)) == pytest.approx(1.84, abs=0.03)


# --- robustness over the operating envelope
def test_envelope_sweep_finite_and_converged(windpact):
    wind = jnp.array([0.5, 1.0, 3.0, 10.0, 25.0, 50.0])
    tsr = jnp.array([0.0, 0.5, 2.0, 7.0, 15.0, 25.0])
    pitch = jnp.radians(jnp.array([-10.0, 0.0, 15.0, 45.0, 90.0]))
    w, x, p = (g.ravel() for g in jnp.meshgrid(wind, tsr, pitch, indexing="ij"))

    @jax.jit
    @jax.vmap
    def run(w, x, p):
        perf = jr.rotor_performance(windpact, jr.OperatingPoint(w, x * w / 35.0, p))
        s = perf.sections
        leaves = (perf.power, perf.thrust, perf.cp, perf.ct, s.axial_induction, s.tangential_induction,
                  s.inflow_angle, s.normal_load, s.tangential_load)
        return jnp.all(jnp.array([jnp.all(jnp.isfinite(v)) for v in leaves])), perf.converged, perf.cp

    finite, converged, cp = run(w, x, p)
    assert bool(jnp.all(finite)), "non-finite output somewhere in the envelope"
    assert bool(jnp.all(converged)), f"unconverged at {np.flatnonzero(~np.asarray(converged))}"
    assert float(cp.max()) < BETZ
    # no rotation, no power
    np.testing.assert_allclose(cp[x == 0.0], 0.0, atol=1e-15)


def test_parked_feathered_blades(windpact, performance):
    p = performance(windpact, jr.OperatingPoint.from_rpm_deg(50.0, 0.0, 90.0))
    assert bool(p.converged)
    assert float(p.power) == 0.0
    assert 0.0 < float(p.ct) < 0.05  # feathered blades: only drag-like thrust
    assert abs(float(p.cq)) < 0.01


def test_reversed_flow_pushes_upwind(windpact, sections):
    r = section_radius(windpact)
    omega = jr.units.rpm_to_rad_s(13.44)
    s = sections(windpact, jnp.full_like(r, -5.0), omega * r, jnp.radians(15.0))
    assert bool(jnp.all(s.converged))
    assert bool(jnp.all(jnp.isfinite(s.normal_load)))
    thrust, _ = jr.aero.blade_thrust_torque(windpact, s.normal_load, s.tangential_load)
    assert float(thrust) < 0.0


def test_hub_and_tip_nodes_are_moved_inside(windpact):
    r = np.asarray(section_radius(windpact))
    assert r[0] > 1.75 and r[-1] < 35.0
    np.testing.assert_array_equal(r[1:-1], np.asarray(windpact.aero_blade.radius)[1:-1])


# --- AeroDyn's treatment of the end nodes (BEMOptions(end_nodes="aerodyn"))
AERODYN = jr.BEMOptions(end_nodes="aerodyn", drag_in_induction=False)  # the deck: AIDrag = TIDrag = False


def test_aerodyn_end_nodes_fix_the_induction_at_the_tip(windpact, performance):
    """AeroDyn keeps the nodes on the hub and tip radii and sets a = 1, a' = 0 where the
    loss constant is 0 (BEMTU_InductionWithResidual): phi = 0, alpha = -(twist + pitch),
    W = Omega r, and the loads of that angle of attack."""
    pitch, omega = np.radians(15.0), 19.831 * np.pi / 30
    perf = performance(windpact, jr.OperatingPoint(15.0, omega, pitch), options=AERODYN)
    sec = perf.sections
    np.testing.assert_array_equal(np.asarray(sec.radius), np.asarray(windpact.aero_blade.radius))
    tip = -1
    assert float(sec.axial_induction[tip]) == 1.0 and float(sec.tangential_induction[tip]) == 0.0
    assert float(sec.inflow_angle[tip]) == 0.0
    theta = float(windpact.aero_blade.twist[tip]) + pitch
    assert float(sec.angle_of_attack[tip]) == pytest.approx(-theta, abs=1e-12)
    assert float(sec.relative_speed[tip]) == pytest.approx(omega * 35.0, rel=1e-12)
    q_c = 0.5 * RHO * (omega * 35.0) ** 2 * float(windpact.aero_blade.chord[tip])
    assert float(sec.normal_load[tip]) == pytest.approx(q_c * float(sec.cl[tip]), rel=1e-12)
    assert float(sec.tangential_load[tip]) == pytest.approx(-q_c * float(sec.cd[tip]), rel=1e-12)
    assert float(sec.normal_load[tip]) < 0.0  # the tip node pulls upwind
    assert bool(jnp.all(sec.converged))
    # every interior node is the default solution
    ref = performance(windpact, jr.OperatingPoint(15.0, omega, pitch), options=jr.BEMOptions(drag_in_induction=False))
    np.testing.assert_allclose(sec.normal_load[1:-1], ref.sections.normal_load[1:-1], rtol=1e-10)


@pytest.mark.parametrize("wind,rpm,torque_kNm,thrust_kN", [(15.0, 19.831, 692.0, 114.49), (10.0, 13.231, 308.0, 50.98)])
def test_aerodyn_end_nodes_reproduce_openfast_steady_loads(windpact, performance, wind, rpm, torque_kNm, thrust_kN):
    """OpenFAST v5 (``../shared/validation/openfast_windpact_steady.md``, pitch 15 deg): RotTorq
    and RotThrust at its steady rotor speed. With AeroDyn's end-node treatment our steady BEM
    gives them within 0.4 %; with CCBlade's (default) 4-5 % more."""
    op = jr.OperatingPoint(wind, rpm * np.pi / 30, np.radians(15.0))
    perf = performance(windpact, op, options=AERODYN)
    assert float(perf.torque) / 1e3 == pytest.approx(torque_kNm, rel=4e-3)
    assert float(perf.thrust) / 1e3 == pytest.approx(thrust_kN, rel=4e-3)
    default = performance(windpact, op, options=jr.BEMOptions(drag_in_induction=False))
    assert 1.04 < float(default.torque) / 1e3 / torque_kNm < 1.06


def test_bad_end_nodes_option():
    with pytest.raises(jr.InputError, match="BEMOptions.end_nodes"):
        jr.BEMOptions(end_nodes="qblade")


# --- gradients by implicit differentiation vs central finite differences
OP10 = (10.0, 13.44, 15.0)


def _power(turbine, pitch, omega, options=jr.BEMOptions(), solver=jr.InflowAngleBracket()):
    return jr.rotor_performance(turbine, jr.OperatingPoint(10.0, omega, pitch), options=options, solver=solver).power


@pytest.fixture(scope="module")
def power_grads(windpact):
    pitch, omega = jnp.radians(15.0), jr.units.rpm_to_rad_s(13.44)

    def f(chord, twist, pitch, omega):
        t = eqx.tree_at(lambda t: (t.aero_blade.chord, t.aero_blade.twist), windpact, (chord, twist))
        return _power(t, pitch, omega)

    f_jit = jax.jit(f)
    grads = jax.jit(jax.grad(f, argnums=(0, 1, 2, 3)))
    x = (windpact.aero_blade.chord, windpact.aero_blade.twist, pitch, omega)
    return f_jit, grads(*x), x


def test_power_gradient_wrt_pitch_and_rotor_speed(power_grads):
    f, g, (c, tw, p, w) = power_grads
    fd_pitch = central_difference(lambda v: f(c, tw, v, w), p, 1e-6)
    fd_omega = central_difference(lambda v: f(c, tw, p, v), w, 1e-6)
    assert float(g[2]) == pytest.approx(float(fd_pitch), rel=1e-6)
    assert float(g[3]) == pytest.approx(float(fd_omega), rel=1e-6)


def test_power_gradient_wrt_all_chords_and_twists(power_grads):
    f, g, (c, tw, p, w) = power_grads
    rng = np.random.default_rng(0)
    for k, x0 in ((0, c), (1, tw)):
        direction = jnp.asarray(rng.normal(size=x0.shape))
        args = lambda v: (c + v * direction, tw, p, w) if k == 0 else (c, tw + v * direction, p, w)  # noqa: E731
        fd = central_difference(lambda v: f(*args(v)), 0.0, 1e-6)
        assert float(g[k] @ direction) == pytest.approx(float(fd), rel=1e-6)
        # single component: the node-10 chord (1-based), the one CCBlade reports
        e = jnp.zeros_like(x0).at[9].set(1.0)
        args1 = lambda v: (c + v * e, tw, p, w) if k == 0 else (c, tw + v * e, p, w)  # noqa: E731
        assert float(g[k][9]) == pytest.approx(float(central_difference(lambda v: f(*args1(v)), 0.0, 1e-6)), rel=1e-6)


def test_cp_gradients_match_ccblade(windpact_ccblade):
    """CCBlade's analytic derivatives (spline polars): dCp/dpitch = -0.02380351 /deg,
    dCp/dchord[node 10] = 0.00744916 /m; our polars are its spline sampled every 0.05 deg.

    The reference calls the node "10, 1-based", but the value is that of the 11th node
    (r = 22.81 m, chord 1.751 m; 0-based index 10): ours there is 0.0074493, while the
    10th node (r = 20.59 m) has 0.0067373. The reference's index is 0-based."""
    def cp(chord, pitch):
        t = eqx.tree_at(lambda t: t.aero_blade.chord, windpact_ccblade, chord)
        return jr.rotor_performance(t, jr.OperatingPoint(10.0, jr.units.rpm_to_rad_s(13.44), pitch)).cp

    g_chord, g_pitch = jax.jit(jax.grad(cp, argnums=(0, 1)))(windpact_ccblade.aero_blade.chord, jnp.radians(15.0))
    assert float(g_pitch) * np.pi / 180 == pytest.approx(-0.02380351, rel=2e-3)
    assert float(g_chord[10]) == pytest.approx(0.00744916, rel=2e-4)


@pytest.mark.parametrize("solver", INDUCTION_SOLVERS, ids=INDUCTION_SOLVER_IDS)
def test_pitch_gradient_through_each_solver(windpact, solver):
    """The implicit adjoint of either induction solve against central differences."""
    pitch, omega = jnp.radians(15.0), jr.units.rpm_to_rad_s(13.44)
    f = jax.jit(lambda p: _power(windpact, p, omega, solver=solver))
    g = jax.jit(jax.grad(lambda p: _power(windpact, p, omega, solver=solver)))(pitch)
    assert float(g) == pytest.approx(float(central_difference(f, pitch, 1e-6)), rel=1e-6)
    assert float(g) < 0.0  # more pitch, less power (below rated)


# --- bad input
_JIT_ERROR = """
import equinox as eqx, jax.numpy as jnp, jaxrotor as jr
t = jr.windpact15()
run = eqx.filter_jit(lambda w: jr.rotor_performance(t, jr.OperatingPoint(w, 1.0, 0.0)).power)
print("zero wind power finite:", bool(jnp.isfinite(run(jnp.asarray(0.0)))))
try:
    run(jnp.asarray(-1.0))
    print("no error")
except Exception as err:
    print(str(err).splitlines()[0] if "wind_speed must be finite" in str(err).splitlines()[0] else str(err))
"""


def test_negative_wind_inside_jit_raises():
    """Known only inside jit (a traced wind speed): ``equinox.error_if`` for a negative (or
    non-finite) wind; zero wind is a valid state (loads defined, coefficients NaN). Run in a
    fresh interpreter (:func:`helpers.run_python`)."""
    run = run_python(_JIT_ERROR)
    assert "zero wind power finite: True" in run.stdout
    assert "OperatingPoint: wind_speed must be finite and >= 0 m/s" in run.stdout


def test_bad_operating_point_raises_at_construction():
    with pytest.raises(jr.InputError, match="wind_speed"):
        jr.OperatingPoint(-3.0, 1.0)
    with pytest.raises(ValueError, match="pitch"):
        jr.OperatingPoint(10.0, 1.0, float("nan"))


def test_gradients_finite_over_the_envelope(windpact):
    """No NaN gradients anywhere: high induction (Buhl), parked, brake and stalled states."""
    wind = jnp.array([1.0, 10.0, 50.0])
    tsr = jnp.array([0.0, 2.0, 7.0, 20.0])
    pitch = jnp.radians(jnp.array([-10.0, 0.0, 20.0, 90.0]))
    w, x, p = (g.ravel() for g in jnp.meshgrid(wind, tsr, pitch, indexing="ij"))

    def thrust_and_torque(w, x, p):
        perf = jr.rotor_performance(windpact, jr.OperatingPoint(w, x * w / 35.0, p))
        return perf.thrust + perf.torque

    g = jax.jit(jax.vmap(jax.grad(thrust_and_torque, argnums=(0, 1, 2))))(w, x, p)
    for gi in g:
        assert bool(jnp.all(jnp.isfinite(gi)))


@pytest.mark.parametrize("sx,sy", [(1, 1), (1, -1), (-1, 1), (-1, -1)])
def test_inflow_angle_kinematics_in_every_flow_quadrant(windpact, sections, sx, sy):
    """tan(phi) = vx (1 - a) / (vy (1 + a')) (thesis Eq. 2.25) for normal, reversed and
    backwards-turning flow: the mirroring of the solver is consistent."""
    r = section_radius(windpact)
    omega = jr.units.rpm_to_rad_s(13.44)
    s = sections(windpact, jnp.full_like(r, 8.0 * sx), sy * omega * r, jnp.radians(5.0))
    assert bool(jnp.all(s.converged))
    phi = jnp.arctan2(8.0 * sx * (1 - s.axial_induction), sy * omega * r * (1 + s.tangential_induction))
    np.testing.assert_allclose(jnp.angle(jnp.exp(1j * (s.inflow_angle - phi))), 0.0, atol=1e-12)
    assert bool(jnp.all(jnp.abs(s.inflow_angle) <= jnp.pi))
