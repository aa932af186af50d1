"""The DC generator (thesis ch. 6.1, Eqs. 6.1-6.2): its sizing on the deck's rated point, the
one-way (thesis) output model, the two-way model with the current as a state, the power
balance, gradients, input errors; the region-2 gain from the Cp surface (thesis 6.2)."""

import dataclasses

import equinox as eqx
import jax
import jax.numpy as jnp
import numpy as np
import pytest

import jaxrotor as jr
from jaxrotor.control import (DCGenerator, dc_generator_outputs, generator_torque, region2_gain_from_cp,
                              terminal_voltage)
from jaxrotor.system import build_system, evaluate, initial_state

from helpers import central_difference

RPM = np.pi / 30.0


@pytest.fixture(scope="module")
def generator(windpact):
    return DCGenerator.rated(windpact.controller)


def test_rated_sizing_matches_the_deck(windpact, generator):
    """``DCGenerator.rated``: at the deck's rated point (1800 rpm, 8376.58 N m, GenEff 95 %)
    V I is the deck's electrical power, the losses are 1 - GenEff of the shaft power, and
    K_t = K_b (an ideal machine)."""
    c, g = windpact.controller, generator
    w, t = float(c.rated_generator_speed), float(c.rated_generator_torque)
    assert w == pytest.approx(1800 * RPM) and t == pytest.approx(8376.58)
    out = dc_generator_outputs(g, w, 0.0, t, 0.0)
    assert float(out.voltage) == pytest.approx(1000.0, rel=1e-12)
    assert float(out.current) == pytest.approx(1500.0, rel=1e-4)  # 1.5 MW / 1 kV
    assert float(out.power) == pytest.approx(float(c.generator_efficiency) * t * w, rel=1e-12)  # 1.5000 MW
    assert float(g.torque_constant) == float(g.emf_constant) == pytest.approx(5.5285, rel=1e-4)
    assert float(g.resistance) == pytest.approx(0.028070, rel=1e-4)
    assert float(g.friction) * w**2 == pytest.approx(0.01 * t * w, rel=1e-12)  # 1 % friction loss
    assert float(g.inductance / g.resistance) == pytest.approx(0.05)


def test_one_way_model_balances_exactly(generator):
    """Eqs. 6.1-6.2 one-way: V I + R I^2 + L I dI/dt = K_b w I and the shaft power
    T w = K_f w^2 + K_b w I, to rounding, for any torque, speed and rates."""
    g = generator
    rng = np.random.default_rng(0)
    w = rng.uniform(50.0, 200.0, 20)
    acc, torque, rate = rng.normal(0.0, 5.0, 20), rng.uniform(0.0, 9000.0, 20), rng.normal(0.0, 3e3, 20)
    out = dc_generator_outputs(g, w, acc, torque, rate)
    i, di, v = (np.asarray(x) for x in (out.current, out.current_rate, out.voltage))
    r, ind, kb, kf = (float(x) for x in (g.resistance, g.inductance, g.emf_constant, g.friction))
    np.testing.assert_allclose(v * i + r * i**2 + ind * i * di, kb * w * i, rtol=1e-12)
    np.testing.assert_allclose(torque * w, kf * w**2 + kb * w * i, rtol=1e-12)
    np.testing.assert_allclose(di, (rate - kf * acc) / float(g.torque_constant), rtol=1e-12)


def test_bad_constants_are_named(windpact):
    with pytest.raises(jr.InputError, match=r"DCGenerator.resistance: must be >= 0, got -0.1"):
        DCGenerator(5.5, 5.5, -0.1, 1e-3)
    with pytest.raises(jr.InputError, match="DCGenerator.torque_constant: must be > 0"):
        DCGenerator(0.0, 5.5, 0.03, 1e-3)
    with pytest.raises(jr.InputError, match="DCGenerator.current_time_constant: must be > 0"):
        DCGenerator(5.5, 5.5, 0.03, 1e-3, current_time_constant=0.0)
    with pytest.raises(jr.InputError, match="DCGenerator.inductance"):
        DCGenerator(5.5, 5.5, 0.03, float("nan"))
    with pytest.raises(jr.InputError, match="DCGenerator.rated.friction_loss"):
        DCGenerator.rated(windpact.controller, friction_loss=0.06)  # more than 1 - GenEff = 5 %
    with pytest.raises(jr.InputError, match="DCGenerator.rated.rated_voltage"):
        DCGenerator.rated(windpact.controller, rated_voltage=-690.0)
    with pytest.raises(jr.InputError, match="region2_gain_from_cp.cp_max"):
        region2_gain_from_cp(windpact, 0.0, 7.0)


@pytest.fixture(scope="module")
def coupled(windpact, generator):
    """The two-way system at 15 m/s, pitch 15 deg, its state at 19 rpm and the jitted
    evaluation (the two-way simulation: ``tests/cli/test_case_cli.py``)."""
    system = build_system(windpact, wind=15.0, pitch=np.radians(15.0), dc_generator=generator)
    return system, initial_state(system, 19.0 * RPM), evaluate


def test_two_way_steady_state_is_the_torque_law(windpact, generator, coupled):
    """With the current at its reference (zero lag, as ``initial_state`` starts it) the
    current loop is at rest (dI/dt = 0), the generator torque is the torque law's
    (K_t I + K_f w = T_ref) and current and voltage are the one-way model's at zero
    acceleration; off the reference the current relaxes as (I_ref - I)/tau and the lag
    state as that minus the reference's rate."""
    system, y0, ev = coupled
    g, n = generator, float(windpact.drivetrain.gearbox_ratio)
    w = n * float(y0.rotor_speed)
    t_ref = float(generator_torque(windpact.controller, w))
    assert float(y0.current_lag) == 0.0
    deriv, loads = ev(system, 0.0, y0)
    assert float(loads.generator_torque) == pytest.approx(t_ref, rel=1e-13)
    current = float(loads.generator_current)
    assert float(g.torque_constant) * current + float(g.friction) * w == pytest.approx(t_ref, rel=1e-13)
    steady = dc_generator_outputs(g, w, 0.0, t_ref, 0.0)
    assert current == pytest.approx(float(steady.current), rel=1e-13)
    assert float(loads.generator_voltage) == pytest.approx(float(steady.voltage), rel=1e-13)  # dI/dt = 0
    k = float(windpact.controller.region2_gain)  # region 2 at 19 rpm: dI_ref/dt = (2 k w - K_f) dw/dt / K_t
    ref_rate = (2 * k * w - float(g.friction)) * n * float(deriv.rotor_speed) / float(g.torque_constant)
    assert float(deriv.current_lag) == pytest.approx(-ref_rate, rel=1e-10)
    # the one-way system in the same state: the same torque and current, and its voltage
    # carries -L dI/dt of the rotor's acceleration (dI/dt = dI_ref/dt)
    one_way = eqx.tree_at(lambda s: s.dc_generator, system, DCGenerator.rated(windpact.controller, coupled=False))
    d1, l1 = ev(one_way, 0.0, dataclasses.replace(y0, current_lag=None))
    assert float(d1.rotor_speed) == pytest.approx(float(deriv.rotor_speed), rel=1e-12)
    assert float(l1.generator_torque) == pytest.approx(t_ref, rel=1e-13)
    assert float(l1.generator_current) == pytest.approx(current, rel=1e-13)
    assert float(l1.generator_voltage) == pytest.approx(float(steady.voltage) - float(g.inductance) * ref_rate,
                                                        rel=1e-12)
    # off the reference: 10 % more current relaxes at (I_ref - I)/tau and brakes the rotor more
    y1 = eqx.tree_at(lambda y: y.current_lag, y0, 0.1 * current)
    d2, l2 = ev(system, 0.0, y1)
    tau = float(g.current_time_constant)
    assert float(l2.generator_current) == pytest.approx(1.1 * current, rel=1e-13)
    assert float(l2.generator_voltage) == pytest.approx(
        float(terminal_voltage(g, w, 1.1 * current, -0.1 * current / tau)), rel=1e-13)
    assert float(d2.rotor_speed) < float(deriv.rotor_speed)
    ref_rate2 = (2 * k * w - float(g.friction)) * n * float(d2.rotor_speed) / float(g.torque_constant)
    assert float(d2.current_lag) == pytest.approx(-0.1 * current / tau - ref_rate2, rel=1e-10)


def test_gradient_of_the_voltage_wrt_constants(coupled):
    """d GenVolt / d(K_t, R, L) through the two-way right-hand side (the current off its
    reference: the current rate, the reference and the voltage all depend on them) matches
    central differences."""
    system, y0, ev = coupled
    y1 = eqx.tree_at(lambda y: y.current_lag, y0, jnp.asarray(100.0))
    names = ("torque_constant", "resistance", "inductance")

    def voltage(x, evaluate=evaluate):
        gen = system.dc_generator
        for name, v in zip(names, x):
            gen = eqx.tree_at(lambda g, name=name: getattr(g, name), gen, v)
        return evaluate(eqx.tree_at(lambda s: s.dc_generator, system, gen), 0.0, y1)[1].generator_voltage

    x0 = jnp.array([float(getattr(system.dc_generator, n)) for n in names])
    grad = jax.jit(jax.grad(voltage))(x0)
    fd = central_difference(lambda x: voltage(x, ev), x0, 1e-7)  # the fixture's compiled evaluation
    np.testing.assert_allclose(grad, fd, rtol=1e-5)
    current = float(ev(system, 0.0, y1)[1].generator_current)
    assert float(grad[1]) == pytest.approx(-current, rel=1e-10)  # dV/dR = -I


def test_region2_gain_from_the_cp_surface_holds_the_optimum_tsr(windpact, performance):
    """Thesis 6.2: k = rho pi R^5 Cp_max / (2 lambda_opt^3 N^3) from the rotor's own Cp
    surface puts the rotor on its optimum TSR in region 2. Checked as the steady trim of
    the rigid rotor at 6 and 7 m/s (aerodynamic torque = N k (N Omega)^2, by bisection on
    the rotor speed): the steady state of a region-2 simulation at the optimum pitch,
    without the slow (tens of seconds) spin-up a simulation would need to reach it, and
    without the ~0.1 % of the torque the blade deflection adds. The deck's VS_Rgn2K
    (0.2357 N m/(rad/s)^2) is 25 % above this rotor's 0.1889 and trims at a lower TSR."""
    surf = eqx.filter_jit(jr.cp_surface)(windpact, jnp.linspace(6.5, 8.0, 7), jnp.radians(jnp.array([1.0, 2.0, 3.0])))
    opt = jr.optimum_cp(windpact, surf, refine=False)  # 0.4849 at TSR 7.25, 2 deg
    k = region2_gain_from_cp(windpact, opt.cp, opt.tsr)
    assert float(k) == pytest.approx(0.18894, rel=1e-3)
    radius, n = float(windpact.rotor.tip_radius), float(windpact.drivetrain.gearbox_ratio)
    controller = eqx.tree_at(lambda c: c.region2_gain, windpact.controller, k)

    def trim(wind, ctrl):
        def residual(omega):
            aero = float(performance(windpact, jr.OperatingPoint(wind, omega, opt.pitch)).torque)
            return aero - n * float(generator_torque(ctrl, n * omega))

        lo, hi = 0.5 * float(opt.tsr) * wind / radius, 1.5 * float(opt.tsr) * wind / radius
        assert residual(lo) > 0 > residual(hi)  # a stable equilibrium between them
        for _ in range(40):
            mid = 0.5 * (lo + hi)
            lo, hi = (mid, hi) if residual(mid) > 0 else (lo, mid)
        return 0.5 * (lo + hi) * radius / wind

    for wind in (6.0, 7.0):
        tsr = trim(wind, controller)
        assert tsr == pytest.approx(float(opt.tsr), rel=0.02)
        cp = float(performance(windpact, jr.OperatingPoint(wind, tsr * wind / radius, opt.pitch)).cp)
        assert cp == pytest.approx(float(opt.cp), rel=1e-3)
    assert trim(6.5, windpact.controller) < 0.95 * float(opt.tsr)  # the deck's gain


def test_structural_jacobian_keeps_the_current_pole(coupled):
    """The Rosenbrock-W Jacobian (the FEM's default solver) holds the current loop's pole
    -1/tau: W = I - gamma h J inverts it on the current for any step, and (I - gamma h J)
    W^-1 rhs = rhs on the whole state."""
    from jaxrotor.system import StructuralJacobian, prepare

    system, y0, _ = coupled
    prepared = eqx.filter_jit(prepare)(system)
    gh = 0.05
    w = StructuralJacobian().linearise(None, 0.0, y0, prepared, gh)
    rng = np.random.default_rng(1)
    rhs = jax.tree_util.tree_map(lambda x: jnp.asarray(rng.normal(size=np.shape(x))), y0)
    x = w.solve(rhs)
    tau = float(system.dc_generator.current_time_constant)
    assert float(x.current_lag) == pytest.approx(float(rhs.current_lag) / (1.0 + gh / tau), rel=1e-13)
    back = jax.tree_util.tree_map(lambda a, b: a - gh * b, x, w.jacobian_product(x))
    for a, b in zip(jax.tree_util.tree_leaves(back), jax.tree_util.tree_leaves(rhs)):
        np.testing.assert_allclose(a, b, rtol=1e-9, atol=1e-9)
