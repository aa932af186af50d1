"""Physics tests of the generalized dynamic wake (Peters-He) inflow model."""

from __future__ import annotations

import math

import jax
import jax.numpy as jnp
import numpy as np
import pytest

import jaxrotor as jr
from helpers import central_difference
from jaxrotor._validate import InputError
from jaxrotor.aero import gdw
from jaxrotor.aero import BEMOptions, section_radius, solve_sections

S = gdw.THESIS_STATES
MN = S.cos_mn + S.sin_mn

# eager calls of the BEM solve are slow (optimistix dispatch): jit every entry point
initial_states = jax.jit(gdw.initial_states, static_argnames="options")
section_loads = jax.jit(gdw.gdw_section_loads, static_argnames="options")
bem_solve = jax.jit(solve_sections, static_argnames=("options", "solver"))


@pytest.fixture(scope="module")
def turbine():
    return jr.windpact15()


def _sections(turbine, wind, rpm, n_blades=3):
    r = section_radius(turbine)
    om = rpm * math.pi / 30.0
    vx = jnp.full((n_blades, r.shape[0]), wind)
    vy = om * jnp.broadcast_to(r, vx.shape)
    psi = 2.0 * math.pi * jnp.arange(n_blades) / n_blades
    return r, om, vx, vy, psi


def _rk4(turbine, opt, vx, vy, om, dt, n_steps, pitch_fn):
    """One fixed-step RK4 step of the GDW states at constant rotor speed, for ``lax.scan``
    over step indices k; emits the rotor thrust (N) at the start of each step. The four
    stages run in a ``fori_loop`` so that the (BEM-containing) load evaluation is traced
    and compiled once."""
    widths = gdw.element_widths(turbine)
    c = jnp.array([0.0, 0.5, 0.5, 1.0])
    wgt = jnp.array([1.0, 2.0, 2.0, 1.0])

    def step(carry, k):
        s, az = carry

        def stage(i, acc):
            total, kprev, thrust = acc
            out = gdw.gdw_section_loads(turbine, s + c[i] * dt * kprev, vx, vy, pitch_fn(k), az + c[i] * dt * om,
                                        om, options=opt)
            t_i = jnp.sum(out.sections.normal_load * widths)
            return total + wgt[i] * out.derivative, out.derivative, jnp.where(i == 0, t_i, thrust)

        z = jnp.zeros_like(s)
        total, _, thrust = jax.lax.fori_loop(0, 4, stage, (z, z, jnp.zeros(())))
        return (s + dt / 6.0 * total, az + dt * om), thrust

    return step


# --------------------------------------------------------------------------------------
# shape functions, M, L, V


def test_shape_functions_orthonormal():
    # int_0^1 phi_n^m phi_j^m nu r dr = delta_nj with nu = sqrt(1 - r^2); with r dr = -nu dnu
    # this is int_0^1 phi_n^m phi_j^m nu^2 dnu, a polynomial in nu: Gauss-Legendre is exact.
    x, w = np.polynomial.legendre.leggauss(20)
    nu, w = 0.5 * (x + 1.0), 0.5 * w
    r = np.sqrt(1.0 - nu**2)
    phi = np.asarray(gdw.shape_functions(jnp.asarray(r)))  # (q, S)
    gram = np.einsum("q,qa,qb->ab", w * nu**2, phi, phi)
    for a, (ma, na) in enumerate(MN):
        for b, (mb, nb) in enumerate(MN):
            if ma == mb:
                assert gram[a, b] == pytest.approx(float(na == nb), abs=1e-12), (MN[a], MN[b])
    # AeroDyn 14 xphi (Mathematica) polynomials
    rr = jnp.linspace(0.0, 1.0, 7)
    ref = np.stack([np.full(7, math.sqrt(3.0)), math.sqrt(7.0) * (1 - 2.5 * rr**2), math.sqrt(7.5) * rr,
                    4.0 * (15.0 / 4.0 * rr - 105.0 / 16.0 * rr**3) / math.sqrt(5.0),
                    math.sqrt(105.0 / 2.0) / 2.0 * rr**2, math.sqrt(35.0) * 3.0 / 4.0 * rr**3], 1)
    np.testing.assert_allclose(np.asarray(gdw.shape_functions(rr))[:, :6], ref, rtol=1e-12, atol=1e-12)
    np.testing.assert_allclose(gdw.shape_function(rr, 1, 4), ref[:, 3], rtol=1e-12, atol=1e-12)


def test_apparent_mass_closed_form():
    # H_n^m = (n+m-1)!!(n-m-1)!!/((n+m)!!(n-m)!!): H_1^0 = 1, H_3^0 = 4/9, H_2^1 = 2/3,
    # H_4^1 = 16/45, H_3^2 = 8/15, H_4^3 = 16/35; K = (2/pi) H (Eq. 2.67)
    h = {(0, 1): 1.0, (0, 3): 4 / 9, (1, 2): 2 / 3, (1, 4): 16 / 45, (2, 3): 8 / 15, (3, 4): 16 / 35}
    np.testing.assert_allclose(gdw.apparent_mass(), [2 / math.pi * h[mn] for mn in MN], rtol=1e-14)


def test_inflow_gain_axial_and_skewed():
    h = {mn: gdw.h_coefficient(*mn) for mn in MN}
    l0 = np.asarray(gdw.inflow_gain_matrix(0.0))
    # axial flow: L is block diagonal in m, L = Gamma there; diagonal closed form
    # Gamma_nn^mm = (2n+1) / (2 n (n+1) H_n^m) (Eq. 2.73 with j = n, r = m, n - m odd)
    for a, (m, n) in enumerate(MN):
        assert l0[a, a] == pytest.approx((2 * n + 1) / (2 * n * (n + 1) * h[(m, n)]), rel=1e-14)
        for b, (mb, _) in enumerate(MN):
            if mb != m or S.is_sine[a] != S.is_sine[b]:
                assert l0[a, b] == 0.0
    assert l0[0, 0] == pytest.approx(0.75)  # 3/4
    assert l0[0, 1] == pytest.approx(math.sqrt(21.0) / 24.0, rel=1e-14)  # Gamma_13^00, erratum (j-n)^2-1
    assert l0[1, 0] == pytest.approx(math.sqrt(21.0) / 24.0, rel=1e-14)
    # skewed: X = 0.3. Row (1,2)c, column (0,1)c: [X + X] Gamma, Gamma (Eq. 2.74, r + m odd,
    # |j - n| = 1) = (pi/2) / sqrt(H_1^0 H_2^1) / sqrt(3 * 5) = pi / (2 sqrt 10); row (0,1)
    # column (1,2): X^1 Gamma with sign(r - m) = -1.
    x = 0.3
    lx = np.asarray(gdw.inflow_gain_matrix(x))
    g = math.pi / (2.0 * math.sqrt(10.0))
    assert lx[2, 0] == pytest.approx(2 * x * g, rel=1e-13)
    assert lx[0, 2] == pytest.approx(-x * g, rel=1e-13)
    # same-m entries of m = 1: cosine (1 - X^2) Gamma, sine (1 + X^2) Gamma (l = 1)
    assert lx[2, 2] == pytest.approx((1 - x**2) * 5 / 8, rel=1e-13)
    assert lx[6, 6] == pytest.approx((1 + x**2) * 5 / 8, rel=1e-13)
    # no cosine/sine coupling
    assert np.all(lx[:6, 6:] == 0.0) and np.all(lx[6:, :6] == 0.0)


def test_flow_parameters_hand_values():
    f = gdw.flow_parameters(10.0, 0.0, 2.0)
    assert float(f.total) == pytest.approx(8.0)  # U - lambda_m
    assert float(f.mass_flow) == pytest.approx(6.0)  # U - 2 lambda_m
    assert float(f.x) == 0.0
    np.testing.assert_allclose(f.diagonal, [8.0] + [6.0] * 9)
    # mu = 3: lambda = 8, V_T = sqrt(73), V = (9 + 6 * 8) / sqrt(73), X = 3 / (sqrt(73) + 8)
    f = gdw.flow_parameters(10.0, 3.0, 2.0)
    assert float(f.total) == pytest.approx(math.sqrt(73.0))
    assert float(f.mass_flow) == pytest.approx(57.0 / math.sqrt(73.0))
    assert float(f.x) == pytest.approx(3.0 / (math.sqrt(73.0) + 8.0))
    # X = tan(chi / 2) with tan(chi) = mu / lambda
    assert float(f.x) == pytest.approx(math.tan(0.5 * math.atan(3.0 / 8.0)))


def test_uniform_load_equilibrium_is_momentum_theory(turbine):
    r, _, vx, _, psi = _sections(turbine, 11.0, 15.0)
    rho, rr = float(turbine.environment.air_density), float(turbine.rotor.tip_radius)
    widths = gdw.element_widths(turbine)
    pn = jnp.full(vx.shape, 900.0)  # N/m
    thrust = float(jnp.sum(pn * widths))
    g = gdw.load_forcing(pn, r, widths, psi, rho, rr)
    # Eq. 2.84: g_1^0 = sqrt(3) T / (2 pi rho R^2); 3 equal blades: no m = 1, 2 forcing
    assert float(g[0]) == pytest.approx(math.sqrt(3.0) * thrust / (2 * math.pi * rho * rr**2), rel=1e-12)
    np.testing.assert_allclose(g[jnp.array([2, 3, 4, 6, 7, 8])], 0.0, atol=1e-12)
    a = gdw.equilibrium_states(g, 11.0)
    lm = float(gdw.mean_induced_velocity(a, gdw.inflow_gain_matrix(0.0)))
    assert thrust == pytest.approx(2 * rho * math.pi * rr**2 * lm * (11.0 - lm), rel=1e-12)
    # the steady state solves the state equation
    np.testing.assert_allclose(gdw.state_derivative(a, g, 11.0, rr), 0.0, atol=1e-12)
    # nondimensional tau of the thesis
    om = 2.0
    tau = gdw.pressure_coefficients(pn, r, widths, psi, rho, om, rr)
    np.testing.assert_allclose(tau * (om * rr) ** 2, g, rtol=1e-14)
    np.testing.assert_allclose(gdw.from_thesis_states(gdw.to_thesis_states(a, om, rr), om, rr), a, rtol=1e-14)


def test_skewed_equilibrium_more_inflow_downstream():
    # in-plane wind (yaw): the skewed wake induces more on the downstream side (psi = 0 in
    # the Peters-He azimuth, module doc): w = w0 (1 + k r cos psi) with k > 0
    g = jnp.zeros(S.size).at[0].set(30.0)
    a = gdw.equilibrium_states(g, 12.0, 4.0)
    assert float(a[2]) > 0.0  # the (1,2) cosine state, driven by the (0,1) state through X
    w = np.asarray(gdw.induced_velocity(a, jnp.array([24.5]), jnp.array([0.0, math.pi]), 35.0)).ravel()
    assert w[0] > 1.5 * w[1] > 0.0
    np.testing.assert_allclose(gdw.state_derivative(a, g, 12.0, 35.0, 4.0), 0.0, atol=1e-4)
    # beyond the momentum limit (and at zero wind) the equilibrium stays finite
    a0 = gdw.equilibrium_states(g, 0.0)
    lm = float(gdw.mean_induced_velocity(a0, gdw.inflow_gain_matrix(0.0)))
    assert lm == pytest.approx(math.sqrt(30.0 / math.sqrt(3.0)), rel=1e-12)


def test_options_validation():
    with pytest.raises(InputError, match="swirl"):
        gdw.GDWOptions(swirl="bemt")
    with pytest.raises(InputError, match="max_mean_induction"):
        gdw.GDWOptions(max_mean_induction=0.7)
    with pytest.raises(InputError, match="sin_mn"):
        gdw.StateSet(cos_mn=((0, 1),), sin_mn=((0, 3),))
    with pytest.raises(InputError, match="cos_mn"):
        gdw.StateSet(cos_mn=((1, 3),), sin_mn=())


# --------------------------------------------------------------------------------------
# steady limit and dynamics


@pytest.mark.parametrize("wind,rpm,swirl", [(12.0, 16.24, "bem"), (15.0, 20.2, "momentum")])
def test_steady_limit_matches_bem(turbine, wind, rpm, swirl):
    pitch = math.radians(15.0)
    r, om, vx, vy, psi = _sections(turbine, wind, rpm)
    opt = gdw.GDWOptions(swirl=swirl, fallback="none")
    s0 = initial_states(turbine, vx, vy, pitch, psi, rotor_speed=om)
    step = _rk4(turbine, opt, vx, vy, om, 0.05, 300, lambda k: pitch)
    (s, az), thrust = jax.jit(lambda s, a: jax.lax.scan(step, (s, a), jnp.arange(300)))(s0, psi)
    out = section_loads(turbine, s, vx, vy, pitch, az, om, options=opt)
    np.testing.assert_allclose(out.derivative[:2], 0.0, atol=1e-4)  # m = 0 states at rest
    bem = bem_solve(turbine, vx, vy, pitch)
    bem_nl = bem_solve(turbine, vx, vy, pitch, options=BEMOptions(tip_loss=False, hub_loss=False))
    widths = gdw.element_widths(turbine)
    t_g = float(jnp.sum(out.sections.normal_load * widths))
    t_b = float(jnp.sum(bem.normal_load * widths))
    q_g = float(jnp.sum(out.sections.tangential_load * widths * r))
    q_b = float(jnp.sum(bem.tangential_load * widths * r))
    a_g, a_b = np.asarray(out.sections.axial_induction[0]), np.asarray(bem.axial_induction[0])
    a_nl = np.asarray(bem_nl.axial_induction[0])
    rh = np.asarray(r / turbine.rotor.tip_radius)
    print(f"\n{wind} m/s {rpm} rpm: thrust GDW {t_g:.0f} N, BEM {t_b:.0f} N ({100 * (t_g / t_b - 1):+.2f} %);"
          f" torque GDW {q_g:.0f} N m, BEM {q_b:.0f} N m ({100 * (q_g / q_b - 1):+.2f} %)")
    print("r/R   a_GDW   a_BEM   a_BEM(no losses)   a_GDW - a_BEM")
    for i in range(rh.size):
        print(f"{rh[i]:.3f} {a_g[i]:.4f} {a_b[i]:.4f} {a_nl[i]:.4f} {a_g[i] - a_b[i]:+.4f}")
    assert t_g == pytest.approx(t_b, rel=0.05)
    assert q_g == pytest.approx(q_b, rel=0.10)
    mid = (rh > 0.3) & (rh < 0.85)
    assert np.max(np.abs(a_g - a_b)[mid]) < 0.02
    # the rotor-averaged thrust is steady once the 3P state settles
    assert float(jnp.ptp(thrust[-40:])) < 1e-3 * t_g
    # the BEMT start (periodic solution for the m = 3 states) is close to it already
    print(f"thrust at the BEMT start {float(thrust[0]):.0f} N, after 15 s {float(thrust[-1]):.0f} N")
    assert float(thrust[0]) == pytest.approx(float(thrust[-1]), rel=0.01)
    # without the periodic m = 3 solution (quasi-steady equilibrium) the start is far off
    g = gdw.load_forcing(bem.normal_load, r, widths, psi, turbine.environment.air_density, turbine.rotor.tip_radius)
    s_qs = gdw.equilibrium_states(g, wind)
    assert float(s_qs[5]) > 2.0 * float(jnp.hypot(s0[5], s0[9]))


def test_pitch_step_time_constant_vs_oye(turbine):
    wind, rpm = 12.0, 16.24
    p0, p1 = math.radians(15.0), math.radians(12.0)
    r, om, vx, vy, psi = _sections(turbine, wind, rpm)
    opt = gdw.GDWOptions(swirl="momentum", fallback="none")
    s0 = initial_states(turbine, vx, vy, p0, psi, rotor_speed=om)
    dt, n0, n = 0.05, 200, 500  # 10 s at 15 deg, then 15 s at 12 deg
    step = _rk4(turbine, opt, vx, vy, om, dt, n, lambda k: jnp.where(k < n0, p0, p1))
    (s, _), thrust = jax.jit(lambda s, a: jax.lax.scan(step, (s, a), jnp.arange(n)))(s0, psi)
    thrust = np.asarray(thrust)
    t_before, t_inf = thrust[n0 - 1], thrust[-1]
    # the first sample after the step already has the new pitch with nearly frozen inflow
    y = thrust[n0:] - t_inf
    peak = y[0]
    assert peak > 0.05 * (t_inf - t_before)  # overshoot
    assert t_inf > t_before
    k_e = int(np.argmax(y < peak / math.e))
    tau_gdw = (k_e + 1) * dt  # first sample at t = dt after the step
    # Oye's time constants with the final mean induction
    a_mean = float(jnp.mean(section_loads(turbine, s, vx, vy, p1, psi, om, options=opt)
                            .sections.axial_induction))
    rr = float(turbine.rotor.tip_radius)
    tau1 = 1.1 / (1.0 - 1.3 * a_mean) * rr / wind
    tau2 = lambda x: (0.39 - 0.26 * x**2) * tau1  # noqa: E731
    print(f"\npitch step 15 -> 12 deg at 12 m/s: thrust {t_before:.0f} -> peak {t_inf + peak:.0f} -> "
          f"{t_inf:.0f} N (overshoot {100 * peak / (t_inf - t_before):.0f} % of the change); "
          f"1/e time {tau_gdw:.2f} s; Oye a = {a_mean:.3f}: tau1 = {tau1:.2f} s, "
          f"tau2(0.5 R) = {tau2(0.5):.2f} s, tau2(0.9 R) = {tau2(0.9):.2f} s, R/U = {rr / wind:.2f} s")
    assert tau2(1.0) < tau_gdw < tau1


def test_gradient_through_integration(turbine):
    r, om, vx, vy, psi = _sections(turbine, 12.0, 16.24)
    opt = gdw.GDWOptions(swirl="momentum", fallback="none")
    # start: equilibrium of the loads with no induction (no BEM solve: cheaper to compile)
    out = section_loads(turbine, jnp.zeros(S.size), vx, vy, math.radians(15.0), psi, om, options=opt)
    s0 = gdw.equilibrium_states(out.forcing, 12.0)

    def final_thrust(pitch, wind):
        step = _rk4(turbine, opt, wind + 0.0 * vx, vy, om, 0.05, 20, lambda k: pitch)
        _, thrust = jax.lax.scan(step, (s0, psi), jnp.arange(20))
        return thrust[-1]

    f = jax.jit(final_thrust)
    g = jax.jit(jax.grad(final_thrust, argnums=(0, 1)))
    x = (jnp.asarray(math.radians(13.0)), jnp.asarray(12.0))
    gp, gw = g(*x)
    fd_p = central_difference(lambda v: f(v, x[1]), x[0], 1e-6)
    fd_w = central_difference(lambda v: f(x[0], v), x[1], 1e-6)
    assert float(gp) == pytest.approx(float(fd_p), rel=1e-5)
    assert float(gw) == pytest.approx(float(fd_w), rel=1e-5)


def test_fallback_below_8_mps(turbine):
    r, om, vx, vy, psi = _sections(turbine, 6.0, 9.0)
    pitch = math.radians(2.0)
    s0 = jnp.zeros(S.size)  # the fallback loads do not depend on the states
    out = section_loads(turbine, s0, vx, vy, pitch, psi, om)
    bem = bem_solve(turbine, vx, vy, pitch)
    assert bool(out.fallback)
    np.testing.assert_allclose(out.sections.normal_load, bem.normal_load, rtol=1e-12)
    # the states still follow the equilibrium of the BEMT loads
    g = gdw.load_forcing(bem.normal_load, r, gdw.element_widths(turbine), psi, turbine.environment.air_density,
                         turbine.rotor.tip_radius)
    np.testing.assert_allclose(out.forcing, g, rtol=1e-12, atol=1e-12)
    out = section_loads(turbine, s0, vx, vy, pitch, psi, om,
                        options=gdw.GDWOptions(swirl="momentum", fallback="none"))
    assert not bool(out.fallback)


@pytest.mark.parametrize("wind,rpm,scale,on", [(6.0, 9.0, 1.0, True), (15.0, 20.2, 1.0, False),
                                               (15.0, 20.2, 6.0, True)])
def test_fallback_on_the_wake_induction(turbine, wind, rpm, scale, on):
    """With the momentum swirl the fallback tests the wake's own mean induction (no BEMT
    solve unless it is on): below 8 m/s, or with the states scaled until the mean of w / v_x
    passes 0.45, the loads are the BEMT's exactly; else the GDW's of ``fallback="none"``."""
    r, om, vx, vy, psi = _sections(turbine, wind, rpm)
    pitch = math.radians(2.0 if wind < 8 else 14.0)
    s = scale * initial_states(turbine, vx, vy, pitch, psi, rotor_speed=om)
    fast = gdw.GDWOptions(swirl="momentum")
    out = section_loads(turbine, s, vx, vy, pitch, psi, om, options=fast)
    plain = section_loads(turbine, s, vx, vy, pitch, psi, om, options=gdw.GDWOptions(swirl="momentum", fallback="none"))
    a_wake = float(jnp.mean(plain.sections.axial_induction))
    assert (a_wake > fast.max_mean_induction) == (scale > 1.0)  # the scaled states do pass the threshold
    assert bool(out.fallback) == on
    want = bem_solve(turbine, vx, vy, pitch) if on else plain.sections
    np.testing.assert_array_equal(out.sections.normal_load, want.normal_load)
    np.testing.assert_array_equal(out.sections.tangential_load, want.tangential_load)
    np.testing.assert_array_equal(out.sections.axial_induction, want.axial_induction)
    g = gdw.load_forcing(want.normal_load, r, gdw.element_widths(turbine), psi, turbine.environment.air_density,
                         turbine.rotor.tip_radius)
    np.testing.assert_allclose(out.forcing, g, rtol=1e-12, atol=1e-12)  # the states follow the loads used


@pytest.mark.parametrize("wind,rpm,mean_wind,on", [(9.0, 17.0, 7.5, True), (6.5, 12.0, 8.5, False),
                                                   (6.5, 12.0, None, True)])
def test_fallback_decides_on_the_run_mean_wind(turbine, wind, rpm, mean_wind, on):
    """Given the run's mean wind (``mean_wind_speed``, the field's ``mean_hub_speed()``),
    the 8 m/s test is made on it, not on the wind at this instant (AeroDyn 14 decided once
    per run on the wind file's mean): a 9 m/s gust in a 7.5 m/s run keeps the BEMT's loads,
    a 6.5 m/s lull in an 8.5 m/s run keeps the wake's; without it, the instant decides."""
    r, om, vx, vy, psi = _sections(turbine, wind, rpm)
    pitch = math.radians(1.0)
    s = initial_states(turbine, vx, vy, pitch, psi, rotor_speed=om)
    fast = gdw.GDWOptions(swirl="momentum")
    out = section_loads(turbine, s, vx, vy, pitch, psi, om, mean_wind_speed=mean_wind, options=fast)
    plain = section_loads(turbine, s, vx, vy, pitch, psi, om, options=gdw.GDWOptions(swirl="momentum", fallback="none"))
    assert float(jnp.mean(plain.sections.axial_induction)) < fast.max_mean_induction  # the wind test alone decides
    assert bool(out.fallback) == on
    want = bem_solve(turbine, vx, vy, pitch) if on else plain.sections
    np.testing.assert_array_equal(out.sections.normal_load, want.normal_load)
    np.testing.assert_array_equal(out.sections.tangential_load, want.tangential_load)
