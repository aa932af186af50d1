"""The closed-loop baseline controller (jaxrotor.control._baseline) and its tuning from the
rotor's Cp surface (jaxrotor.system._tuning): the tuned schedule against the steady BEM, the
PI gains' closed-loop poles, and closed-loop runs: rated speed and power above rated, the
optimum tip-speed ratio below rated, a wind step without overspeed.

One tuning and one compiled simulation (the wind as a two-level time series) serve every
run."""

import equinox as eqx
import jax
import jax.numpy as jnp
import numpy as np
import pytest

import jaxrotor as jr
from jaxrotor import control as ct
from jaxrotor import system as sy
from jaxrotor.errors import ControlWarning
from jaxrotor.wind import WindTimeSeries

from helpers import ROSCO_NREL5_DISCON

RPM = 30.0 / np.pi


@pytest.fixture(scope="module")
def tuned(windpact):
    system, _, _ = sy.system_from_case(sy.Case(wind_speed=12.0), windpact)
    return sy.tune_baseline_controller(system)


@pytest.fixture(scope="module")
def run(windpact, tuned):
    """``run(before, after, t_step, t_final, rpm)``: a closed-loop run in a wind step (the
    same compiled solve for every call)."""
    controller, schedule = tuned

    def go(before, after, t_step, t_final, rpm, rise=1.0):
        wind = WindTimeSeries.step(t_step, before, after, rise_time=rise)
        system = sy.build_system(windpact, wind=wind, pitch=schedule.pitch_at(before), controller=controller)
        sim = sy.simulate(system, t_final, sy.initial_state(system, rpm / RPM), dt_save=0.25)
        return system, sim

    return go


def test_schedule_matches_the_steady_bem(windpact, tuned, performance):
    """The rated wind and the steady pitch at 18 m/s from the splines of the Cp surface: the
    BEM itself gives rated torque there within 0.5 %; k is the Cp-derived gain."""
    controller, s = tuned
    n = float(windpact.drivetrain.gearbox_ratio)
    need = n * float(windpact.controller.rated_generator_torque)
    omega_r = float(controller.pitch.reference_speed) / n
    at_rated = performance(windpact, jr.OperatingPoint(s.rated_wind_speed, omega_r, s.fine_pitch))
    assert float(at_rated.torque) == pytest.approx(need, rel=5e-3)
    at_18 = performance(windpact, jr.OperatingPoint(18.0, omega_r, s.pitch_at(18.0)))
    assert float(at_18.torque) == pytest.approx(need, rel=5e-3)
    assert 10.5 < s.rated_wind_speed < 12.0 and np.all(np.diff(s.pitch) > 0)
    assert float(controller.torque.region2_gain) == pytest.approx(
        float(ct.region2_gain_from_cp(windpact, s.cp_max, s.tsr_opt)), rel=1e-12)
    # the plant: torque falls with pitch (B < 0) and with speed (A < 0) above rated
    assert np.all(s.b < 0) and np.all(s.a < 0)
    assert s.inertia == pytest.approx(2962443.885 + 34600.0 + 87.965**2 * 53.036, rel=0.02)  # ED.sum's blades


def test_gains_place_the_closed_loop_poles(tuned):
    """s^2 - (A + B N Kp) s - B N Ki = 0 has the design's natural frequency and damping at
    every schedule point."""
    controller, s = tuned
    n = 87.965
    for a, b, kp, ki in zip(s.a, s.b, s.kp, s.ki):
        c1, c0 = -(a + b * n * kp), -b * n * ki
        assert np.sqrt(c0) == pytest.approx(0.8, rel=1e-9)
        assert c1 / (2 * np.sqrt(c0)) == pytest.approx(0.7, rel=1e-9)
    assert np.all(s.kp >= 0) and np.all(s.ki > 0)


def test_above_rated_holds_rated_speed_and_power(run, tuned):
    _, s = tuned
    system, sim = run(18.0, 18.0, 1e3, 40.0, 20.0)
    last = np.asarray(sim.ts) >= 30.0
    rpm = np.asarray(sim.states.rotor_speed)[last] * RPM
    power = np.asarray(sim.loads.generator_torque * sim.loads.generator_speed)[last] * 0.95
    assert rpm.mean() == pytest.approx(20.463, rel=0.01)
    assert power.mean() == pytest.approx(1.5e6, rel=0.01)
    # the PI's integral found the elastic rotor's pitch, close to the rigid schedule's
    assert np.degrees(np.asarray(sim.states.control.pitch)[last].mean()) == pytest.approx(
        np.degrees(s.pitch_at(18.0)), abs=0.5)


def test_below_rated_tracks_the_optimum_tip_speed_ratio(run, tuned):
    """From 5 % below the optimum speed at 7 m/s the rotor settles on the optimum TSR
    within 2 %, at fine pitch."""
    _, s = tuned
    start = 0.95 * s.tsr_opt * 7.0 / 35.0 * RPM
    _, sim = run(7.0, 7.0, 1e3, 80.0, start)
    last = np.asarray(sim.ts) >= 70.0
    tsr = np.asarray(sim.states.rotor_speed)[last] * 35.0 / 7.0
    assert tsr.mean() == pytest.approx(s.tsr_opt, rel=0.02)
    assert np.degrees(np.asarray(sim.states.control.pitch)[last]).max() == pytest.approx(np.degrees(s.fine_pitch),
                                                                                         abs=1e-6)


def test_wind_step_settles_without_overspeed(run, tuned):
    """10 -> 18 m/s over 10 s (the rise of IEC 61400-1's extreme coherent gust with direction
    change) from 10 s: the peak rotor speed stays below 110 % of rated (measured 104.6 %) and
    the speed settles back to rated. (A sudden step cannot stay below 110 % with an 8 deg/s
    pitch rate: the 17 deg to feather take 2.1 s, in which the surplus torque of ~1.4 MN m
    on 3.4e6 kg m^2 adds ~25 %; measured 127 %.)"""
    _, sim = run(10.0, 18.0, 15.0, 70.0, 0.98 * 20.463, rise=10.0)
    rpm = np.asarray(sim.states.rotor_speed) * RPM
    assert rpm.max() < 1.10 * 20.463
    assert rpm[np.asarray(sim.ts) >= 60.0].mean() == pytest.approx(20.463, rel=0.01)


def test_bad_input_is_named(windpact, tuned):
    controller, _ = tuned
    with pytest.raises(jr.InputError, match="with a closed-loop controller the pitch schedule gives the initial"):
        sy.build_system(windpact, pitch=ct.PitchSchedule([0.0, 5.0], [0.1, 0.2]), controller=controller)
    with pytest.raises(jr.InputError, match="a prescribed pitch step is not used with --controller"):
        sy.Case(controller="baseline", pitch_step=(5.0, 10.0, 12.0),
                sources={"controller": "--controller", "pitch_step": "--pitch-step"}).validate()
    with pytest.raises(jr.InputError, match="--region3 needs the baseline controller .--controller baseline., got 'none'"):
        sy.Case(region3="power", sources={"region3": "--region3"}).validate()
    with pytest.raises(jr.InputError, match="--region3 is not used with --discon .the file's VS_ConstPower"):
        sy.Case(region3="power", controller="baseline", discon=str(ROSCO_NREL5_DISCON),
                sources={"region3": "--region3", "discon": "--discon"}).validate()
    with pytest.raises(jr.InputError, match="--region3"):
        sy.Case(region3="watts", controller="baseline", sources={"region3": "--region3"}).validate()
    with pytest.raises(jr.InputError, match="--region3 is not used with --discon"):
        jr.sweeps.LoadCaseSettings(region3="power", discon=str(ROSCO_NREL5_DISCON),
                                   sources={"region3": "--region3", "discon": "--discon"}).validate()
    with pytest.raises(jr.InputError, match="schedule_pitch: must increase"):
        ct.PitchController(100.0, [0.2, 0.1], [0.01, 0.01], [0.01, 0.01], min_pitch=0.0)


def test_above_cut_out_is_a_warning(windpact):
    """A closed-loop case above the schedule's cut-out (25 m/s) runs, and says that a
    turbine would be parked there."""
    case = sy.Case(wind_speed=30.0, controller="baseline", sources={"wind_speed": "--wind", "controller": "--controller"})
    with pytest.warns(jr.errors.PlausibilityWarning, match="--wind = 30 m/s is above the cut-out 25 m/s of the "
                                                           "--controller baseline schedule"):
        system, _, _ = sy.system_from_case(case, windpact)
    assert system.controller is not None


def test_pi_law_and_anti_windup():
    """Below the schedule's ends the gains are held; the command is Kp e + I, clipped; the
    integral holds where it would push a saturated command further; the actuator is rate
    limited."""
    pc = ct.PitchController(100.0, [0.1, 0.3], [0.02, 0.01], [0.004, 0.002], min_pitch=0.05, max_pitch=0.5,
                            max_rate=0.1, actuator_frequency=10.0)
    ctrl = ct.BaselineController(jr.windpact15().controller, pc)
    kp, ki = ct.pi_gains(pc, 0.2)
    assert (float(kp), float(ki)) == pytest.approx((0.015, 0.003))
    assert float(ct.pi_gains(pc, 0.0)[0]) == pytest.approx(0.02)  # held below the first breakpoint
    # the gains at the schedule's filtered pitch (0.2 rad), the actuator at 0.25 rad
    state = ct.ControllerState(filtered_speed=102.0, integral=0.2, pitch=0.25, schedule_pitch=0.2,
                               schedule_pitch_rate=0.01)
    assert float(ct.pitch_command(pc, state)) == pytest.approx(0.2 + 0.015 * 2.0)
    rates = ct.controller_rates(ctrl, state, 104.0)
    assert float(rates.filtered_speed) == pytest.approx(float(pc.filter_frequency) * 2.0)
    assert float(rates.integral) == pytest.approx(0.003 * 2.0)
    assert float(rates.pitch) == pytest.approx(-0.1)  # 10 x (0.23 - 0.25) rad/s, limited to 0.1 rad/s
    # ROSCO's schedule filter: second order at a quarter of the speed filter's corner, damping 0.7
    w_s = float(pc.filter_frequency) / 4
    assert float(pc.schedule_frequency) == pytest.approx(w_s) and float(pc.schedule_damping) == 0.7
    assert float(rates.schedule_pitch) == 0.01
    assert float(rates.schedule_pitch_rate) == pytest.approx(w_s**2 * 0.05 - 2 * 0.7 * w_s * 0.01)
    below = ct.ControllerState.settled(90.0, 0.05)
    assert float(ct.controller_rates(ctrl, below, 90.0).integral) == 0.0  # held at fine pitch
    assert float(ct.pitch_command(pc, below)) == pytest.approx(0.05)


def _at(pitch, filtered_speed):
    """A settled controller state at a pitch (rad) and filtered generator speed (rad/s)."""
    return ct.ControllerState.settled(filtered_speed, pitch)


def test_region_3_holds_rated_torque_while_the_pitch_is_up(tuned):
    """ROSCO's region 3 (VS_ControlMode 1, constant torque), with a switch_pitch (as a
    DISCON.IN's PC_Switch gives): with the pitch more than PC_Switch (1 deg) above fine pitch the torque is rated even where the speed dips below
    rated; at fine pitch it is the ServoDyn law; half-way at the switch (a smoothstep over
    it +- 50 %), continuous in the pitch."""
    tuned_controller, _ = tuned
    w = 0.93 * float(tuned_controller.torque.rated_generator_speed)
    # the tuned controller has no switch: the torque law alone, pitched or not
    assert tuned_controller.pitch.switch_pitch is None
    assert float(ct.loop_torque(tuned_controller, _at(np.radians(20.0), w), w)) == float(
        ct.generator_torque(tuned_controller.torque, w))
    controller = ct.BaselineController(tuned_controller.torque, eqx.tree_at(
        lambda p: p.switch_pitch, tuned_controller.pitch, jnp.asarray(np.radians(1.0)), is_leaf=lambda x: x is None))
    law, pc = controller.torque, controller.pitch
    rated, servo = float(law.rated_generator_torque), float(ct.generator_torque(law, w))
    fine, switch = float(pc.min_pitch), float(pc.switch_pitch)
    assert switch == pytest.approx(np.radians(1.0), rel=1e-3) and servo < 0.8 * rated
    assert float(ct.loop_torque(controller, _at(fine, w), w)) == servo
    assert float(ct.loop_torque(controller, _at(fine + 0.5 * switch, w), w)) == servo
    assert float(ct.loop_torque(controller, _at(fine + switch, w), w)) == pytest.approx(0.5 * (servo + rated))
    assert float(ct.loop_torque(controller, _at(fine + 1.5 * switch, w), w)) == rated
    assert float(ct.loop_torque(controller, _at(fine + np.radians(10.0), w), w)) == rated
    betas = fine + np.linspace(0.0, 2.0 * switch, 201)
    torque = np.array([float(ct.loop_torque(controller, _at(b, w), w)) for b in betas])
    assert np.all(np.diff(torque) >= 0) and np.max(np.diff(torque)) < 0.02 * (rated - servo)


@pytest.fixture(scope="module")
def constant_power(windpact):
    """The controller tuned for region 3 at constant power, and its schedule."""
    system, _, _ = sy.system_from_case(sy.Case(wind_speed=12.0), windpact)
    return sy.tune_baseline_controller(system, constant_power=True)


def test_constant_power_law_and_its_tuning(tuned, constant_power):
    """Region 3 at constant power (ROSCO's VS_ConstPower 1): the torque is min(T_law(w),
    P_r / (eta w_f)) on the filtered speed w_f, P_r = eta T_rated w_rated: the law below
    rated, P_r / (eta w_f) above, continuous through rated. The tuning adds the falling
    torque's + N T_rated / Omega_r to the plant's A J and keeps the poles."""
    ct_controller, ct_schedule = tuned
    controller, s = constant_power
    law = controller.torque
    w_r, t_r, eta = (float(law.rated_generator_speed), float(law.rated_generator_torque),
                     float(law.generator_efficiency))
    assert float(controller.rated_power) == pytest.approx(eta * t_r * w_r, rel=1e-15)
    for w, w_f in ((0.9 * w_r, 0.9 * w_r), (1.05 * w_r, 1.05 * w_r), (1.05 * w_r, 1.02 * w_r), (0.99 * w_r, 1.03 * w_r)):
        want = min(float(ct.generator_torque(law, w)), t_r * w_r / w_f)
        assert float(ct.loop_torque(controller, _at(0.3, w_f), w)) == pytest.approx(want, rel=1e-14)
    assert float(ct.loop_torque(controller, _at(0.3, 1.1 * w_r), 1.1 * w_r)) * eta * 1.1 * w_r == pytest.approx(
        float(controller.rated_power), rel=1e-14)  # constant electrical power
    near = [float(ct.loop_torque(controller, _at(0.3, w_r * (1 + d)), w_r * (1 + d))) for d in (-1e-9, 1e-9)]
    assert near == pytest.approx([t_r, t_r], rel=1e-7)  # (the 2 1/2 line slope below)
    n, omega_r = 87.965, w_r / 87.965
    np.testing.assert_allclose((s.a - ct_schedule.a) * s.inertia, n * t_r / omega_r, rtol=1e-6)
    np.testing.assert_allclose(s.b, ct_schedule.b, rtol=1e-12)
    for a, b, kp, ki in zip(s.a, s.b, s.kp, s.ki):
        c1, c0 = -(a + b * n * kp), -b * n * ki
        assert np.sqrt(c0) == pytest.approx(0.8, rel=1e-9) and c1 / (2 * np.sqrt(c0)) == pytest.approx(0.7, rel=1e-9)
    assert np.all(s.kp > ct_schedule.kp)  # the destabilising torque asks for more proportional gain
    with pytest.raises(jr.InputError, match="max_torque: caps the constant-power torque, so it needs rated_power"):
        ct.BaselineController(law, controller.pitch, max_torque=1e4)


def test_constant_power_holds_rated_power_through_a_wind_step(windpact, constant_power):
    """14 -> 20 m/s over 5 s at constant power: the electrical power eta T w is rated within
    0.2 % before and after, within 2 % through the step (measured 1.0 %; at constant torque
    it rises with the overspeed, measured 4.7 %), the rotor speed within 1 % of rated, and
    the torque moves against the speed."""
    controller, schedule = constant_power
    wind = WindTimeSeries.step(20.0, 14.0, 20.0, rise_time=5.0)
    system = sy.build_system(windpact, wind=wind, pitch=schedule.pitch_at(14.0), controller=controller)
    sim = sy.simulate(system, 60.0, sy.initial_state(system, 20.463 / RPM), dt_save=0.25)
    ts = np.asarray(sim.ts)
    eta = float(controller.torque.generator_efficiency)
    power = np.asarray(sim.loads.generator_torque * sim.loads.generator_speed) * eta
    rpm = np.asarray(sim.states.rotor_speed) * RPM
    for window in ((ts >= 10.0) & (ts < 20.0), ts >= 50.0):
        assert power[window].mean() == pytest.approx(1.5e6, rel=2e-3)
        assert rpm[window].mean() == pytest.approx(20.463, rel=0.01)
    assert np.abs(power[ts >= 5.0] / 1.5e6 - 1).max() < 0.02
    torque = np.asarray(sim.loads.generator_torque)
    assert np.corrcoef(torque[ts > 20.0], rpm[ts > 20.0])[0, 1] < -0.9


def test_torque_rate_limit_ramps_from_a_zero_torque_start(windpact, tuned):
    """ROSCO's torque rate limit (``BaselineController.max_torque_rate``, ``VS_MaxRat``) in
    the coupled run: from the optimum speed at 8 m/s with the applied torque at zero (a
    start-up), it ramps at exactly the limit, T_g = R t, while the rotor speeds up on the
    missing torque; it meets the rising k w^2 command (R t = T_c(t)) and follows it from then on
    (T_g = T_c within 0.2 %, measured 0.04 %: the command's own rate is fed forward, the
    rest is the solver's tolerance). A settled start has the
    torque at its command; a state or call without what the limit needs is refused."""
    controller, schedule = tuned
    rate = 2000.0  # N m/s
    limited = eqx.tree_at(lambda c: c.max_torque_rate, controller, jnp.asarray(rate), is_leaf=lambda x: x is None)
    system = sy.build_system(windpact, wind=8.0, pitch=schedule.pitch_at(8.0), controller=limited)
    omega0 = schedule.tsr_opt * 8.0 / 35.0
    n = float(windpact.drivetrain.gearbox_ratio)
    settled = sy.initial_state(system, omega0)
    command0 = float(ct.torque_command(limited, settled.control, n * omega0))
    assert float(settled.control.generator_torque) == command0 and command0 > 2000.0
    y0 = eqx.tree_at(lambda y: y.control.generator_torque, settled, jnp.zeros(()))
    sim = sy.simulate(system, 5.0, y0, dt_save=0.05)
    ts, torque = np.asarray(sim.ts), np.asarray(sim.loads.generator_torque)
    command = np.asarray(jax.vmap(lambda c, w: ct.torque_command(limited, c, w))(sim.states.control,
                                                                                  sim.loads.generator_speed))
    meet = ts[np.argmax(torque >= 0.99 * command)]
    # after T_c(0) / R = 2.0 s: the command has risen with the speed (measured 2.3 s)
    assert command0 / rate < meet < 1.25 * command0 / rate
    ramp = rate * ts < 0.9 * command  # (the catch-up starts R / omega_T = 200 N m short of it)
    np.testing.assert_allclose(torque[ramp], rate * ts[ramp], rtol=1e-9, atol=1e-6)
    assert np.all(torque[ramp] < command[ramp])
    assert np.all(np.diff(torque) <= rate * 0.05 * 1.05)  # (samples of the solver's interpolant, past a kink)
    after = ts > meet + 0.5  # (the catch-up: R / omega_T = 200 N m in 0.1 s)
    np.testing.assert_allclose(torque[after], command[after], rtol=2e-3)
    rpm = np.asarray(sim.states.rotor_speed) * RPM
    assert rpm[ts <= meet].max() > omega0 * RPM * 1.001  # the missing torque speeds the rotor up
    with pytest.raises(jr.InputError, match=r"give the generator acceleration"):
        ct.controller_rates(limited, settled.control, n * omega0)
    with pytest.raises(jr.InputError, match=r"loop_torque: the controller limits the torque rate \(VS_MaxRat\)"):
        ct.loop_torque(limited, _at(0.0, n * omega0), n * omega0)
    with pytest.raises(jr.InputError, match=r"BaselineController.max_torque_rate"):
        ct.BaselineController(controller.torque, controller.pitch, max_torque_rate=0.0)


def test_rosco_torque_law_is_on_the_filtered_speed(tuned):
    """ROSCO's k w^2 is on the filtered generator speed (Controllers.f90, VS_Rgn2K *
    GenSpeedF^2; read_discon sets torque_on_filtered_speed), ServoDyn's (the tuned
    controller's) on the measured one."""
    import dataclasses

    controller, _ = tuned
    rosco = dataclasses.replace(controller, torque_on_filtered_speed=True)
    law, w_r = controller.torque, float(controller.torque.rated_generator_speed)
    state = _at(0.0, 0.7 * w_r)  # filtered 70 %, measured 60 % of rated: region 2 for both
    assert float(ct.torque_command(rosco, state, 0.6 * w_r)) == pytest.approx(
        float(law.region2_gain) * (0.7 * w_r) ** 2, rel=1e-14)
    assert float(ct.torque_command(controller, state, 0.6 * w_r)) == pytest.approx(
        float(law.region2_gain) * (0.6 * w_r) ** 2, rel=1e-14)
    assert not controller.torque_on_filtered_speed
    with pytest.warns(ControlWarning, match="WE_Mode = 2"):  # (the file's Kalman estimator's sample time)
        assert ct.read_discon(ROSCO_NREL5_DISCON).torque_on_filtered_speed
