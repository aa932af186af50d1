"""The baseline controller against ROSCO's own compiled controller (``libdiscon.so`` of the
``rosco`` wheel, called through the Bladed-style swap array, as
``rosco.toolbox.control_interface.ControllerInterface`` does): both driven by one generator
speed series, with jaxrotor's tuned WindPACT gains written into ROSCO's ``DISCON.IN``
(k w^2 torque, constant torque or constant power above rated, PI pitch, an ideal actuator;
and TSR-tracking torque control on the hub-wind estimate or on the power, with set-point
smoothing and peak shaving, driven by a hub-wind series too). Their pitch and torque
commands agree.

Runs where ROSCO's library is installed (``pip install --no-deps rosco``: the compiled
controller only, without the toolbox's dependencies); skipped otherwise, saying so."""

import ctypes
import dataclasses
import importlib.util
import os
import shutil
import warnings
from pathlib import Path

import equinox as eqx
import jax
import jax.numpy as jnp
import numpy as np
import pytest

from jaxrotor import control as ct
from jaxrotor import system as sy
from jaxrotor.io import write_discon
from jaxrotor.control import (ControllerState, controller_rates, loop_torque, pitch_command, read_discon,
                              read_discon_fields)

from helpers import ROSCO_NREL5_DISCON as NREL5


def _libdiscon() -> Path | None:
    path = os.environ.get("ROSCO_LIBDISCON")
    if path:
        return Path(path)
    spec = importlib.util.find_spec("rosco")
    if spec is None or not spec.submodule_search_locations:
        return None
    lib = Path(list(spec.submodule_search_locations)[0]) / "lib" / "libdiscon.so"
    return lib if lib.is_file() else None


LIB = _libdiscon()
pytestmark = pytest.mark.skipif(LIB is None, reason="ROSCO's compiled controller is not installed "
                                                    "(pip install --no-deps rosco, or ROSCO_LIBDISCON=path)")
DT = 0.01  # s, ROSCO's sampling period


class Rosco:
    """ROSCO's ``DISCON`` through the swap array (the fields OpenFAST's ServoDyn fills)."""

    def __init__(self, lib: Path, discon: Path, n_gear: float, efficiency: float):
        # a copy of the library per instance (ROSCO refuses a second start in one loaded
        # copy), where its RPATH $ORIGIN/../../rosco.libs finds the wheel's libraries
        own = discon.parent / "rosco" / "lib" / "libdiscon.so"
        own.parent.mkdir(parents=True, exist_ok=True)
        shutil.copyfile(lib, own)
        libs = lib.parent.parent.parent / "rosco.libs"
        if libs.is_dir() and not (discon.parent / "rosco.libs").exists():
            (discon.parent / "rosco.libs").symlink_to(libs)
        self.f = ctypes.cdll.LoadLibrary(str(own)).DISCON
        self.f.argtypes = [ctypes.POINTER(ctypes.c_float), ctypes.POINTER(ctypes.c_int32), ctypes.c_char_p,
                           ctypes.c_char_p, ctypes.c_char_p]
        self.swap = np.zeros(500, np.float32)
        self.fail = ctypes.c_int32(0)
        self.infile, self.outname = str(discon).encode(), str(discon.with_suffix("")).encode()
        self.msg = ctypes.create_string_buffer(1000)
        self.n_gear, self.efficiency = n_gear, efficiency

    def __call__(self, status: int, t: float, gen_speed: float, pitch: float, torque: float, wind: float = 12.0):
        s = self.swap
        s[0], s[1], s[2] = status, t, DT
        s[3] = s[32] = s[33] = pitch
        s[19], s[20] = gen_speed, gen_speed / self.n_gear
        s[22], s[14] = torque, gen_speed * torque * self.efficiency
        s[26] = wind  # the hub-height horizontal wind (HorWindV): the WE_Mode 0 estimate's input
        s[60], s[48], s[49], s[50], s[51] = 3, 500, len(self.infile), len(self.outname), 500
        self.f(s.ctypes.data_as(ctypes.POINTER(ctypes.c_float)), ctypes.byref(self.fail), self.infile,
               self.outname, self.msg)
        if self.fail.value < 0:
            raise RuntimeError(self.msg.value.decode(errors="replace").strip())
        return float(s[46]), float(s[41])  # generator torque, collective pitch commands


@pytest.fixture(scope="module", params=[0, 1], ids=["constant-torque", "constant-power"])
def controllers(windpact, tmp_path_factory, request):
    """jaxrotor's tuned WindPACT controller written into ROSCO's file, and jaxrotor's
    reading of that file (the tuned controller with ROSCO's region 3), region 3 at constant
    torque or (``VS_ConstPower`` 1) constant power."""
    return _controllers(windpact, tmp_path_factory, request.param)


#: the TSR-tracking cases: (the Case's region2, its peak shaving, DISCON.IN's VS_ControlMode, the
#: Case's wind estimator: hub, WE_Mode 0, immersion-invariance, WE_Mode 1, or kalman, WE_Mode 2)
TRACKING = {"tsr-wind-peak-shaving": ("tsr-wind", 0.8, 2, "hub"), "tsr-power": ("tsr-power", None, 3, "hub"),
            "tsr-wind-immersion-invariance": ("tsr-wind", None, 2, "immersion-invariance"),
            "tsr-wind-kalman": ("tsr-wind", None, 2, "kalman")}


@pytest.fixture(scope="module", params=list(TRACKING))
def tracking_controllers(windpact, tmp_path_factory, request):
    """As ``controllers``, with jaxrotor's tuned TSR-tracking torque PI (ROSCO's
    ``VS_ControlMode`` 2 on the WE_Mode 0 wind estimate, with the tuned peak-shaving table,
    ``PS_Mode`` 1; or 3, on the power) and region 3 at constant torque."""
    region2, shaving, mode, estimator = TRACKING[request.param]
    return _controllers(windpact, tmp_path_factory, 0, region2=region2, peak_shaving=shaving, vs_mode=mode,
                        wind_estimator=estimator)


def _controllers(windpact, tmp_path_factory, const_power: int, region2="kw2", peak_shaving=None, vs_mode=1,
                 wind_estimator="hub", max_torque_rate=40000.0):
    case = sy.Case(wind_speed=14.0, controller="baseline", t_final=1.0, region2=region2, peak_shaving=peak_shaving,
                   wind_estimator=wind_estimator)
    system, _, _ = sy.system_from_case(case, windpact)
    c = system.controller
    p, t = c.pitch, c.torque
    # this test's choices: ROSCO's torque rate limit, region 3 at constant power, and a faster
    # wind estimate than ROSCO's 0.209 rad/s for the tracking cases, so that it moves within the run
    c = dataclasses.replace(c, max_torque_rate=jnp.asarray(max_torque_rate))
    if const_power:
        c = dataclasses.replace(c, rated_power=t.rated_generator_torque * t.rated_generator_speed
                                * t.generator_efficiency, max_torque=1.1 * t.rated_generator_torque)
    if c.tracking is not None:
        c = dataclasses.replace(c, wind_filter_frequency=3.0)
    transitions = None
    if vs_mode == 1:  # the PI transitions' gains: the TSR-tracking PI's tuning (ROSCO's, for both modes)
        tuned, _ = sy.tune_baseline_controller(system, region2="tsr-wind")
        transitions = ct.TorqueTransitions(kp=tuned.tracking.kp, ki=tuned.tracking.ki,
                                           min_speed=0.3 * t.rated_generator_speed, min_torque=0.0,
                                           saturation_torque=t.rated_generator_torque)
    d = tmp_path_factory.mktemp("rosco")
    path = write_discon(d / "DISCON.IN", c, NREL5, transitions=transitions,
                        fields={"PA_Mode": 0, "LoggingLevel": 0})  # ROSCO's ideal actuator (ours made fast)
    assert read_discon_fields(path)["VS_ControlMode"][1] == [str(vs_mode)]
    est = c.wind_estimator
    with warnings.catch_warnings(record=True) as said:
        warnings.simplefilter("always")
        ours = read_discon(path, slip=float(t.slip), sample_time=DT)  # the tuned gains, ROSCO's region 3 (PC_Switch)
    # nothing jaxrotor would replace but ROSCO's ideal actuator (made fast in _ours), nothing
    # unmodelled; the torque rate limit (the file's 40 kN m/s: rated torque in 0.2 s) modelled
    notes = [note for w in said for note in str(w.message).split(": ", 1)[1].split("; ")]
    assert notes == ["PA_Mode = 0 (an ideal actuator): a first-order actuator of 10 rad/s is used"]
    assert float(ours.max_torque_rate) == max_torque_rate
    if est is not None:  # the estimator read back: the gain or poles as tuned, the table as the file has it
        back = ours.wind_estimator
        assert type(back) is type(est)
        np.testing.assert_allclose([back.inertia, back.radius], [est.inertia, est.radius], rtol=1e-15)
        if isinstance(est, ct.KalmanWindEstimator):
            np.testing.assert_allclose(back.poles, est.poles, rtol=1e-12)
            assert float(back.sample_time) == DT
        else:
            assert float(back.gamma) == pytest.approx(float(est.gamma), rel=1e-15)
        np.testing.assert_allclose(back.power_coefficient, est.power_coefficient, atol=1e-6)
    np.testing.assert_allclose(ours.pitch.kp, p.kp, rtol=1e-15)
    if c.tracking is not None:
        assert ours.tracking.reference == c.tracking.reference
        np.testing.assert_allclose([ours.tracking.kp, ours.tracking.ki], [c.tracking.kp, c.tracking.ki], rtol=1e-15)
    return ours, path, float(system.turbine.drivetrain.gearbox_ratio)


def _ours(controller, ts, speed, wind):
    """jaxrotor's controller states integrated along the speed and hub-wind series (RK4 at
    DT/10, both linear in between; the actuator fast so that the actuated pitch is the
    command, as ROSCO's ideal actuator, and rate limited as ROSCO's command): the actuated pitch
    and the torque command at the samples."""
    pc = controller.pitch
    fast = eqx.tree_at(lambda c: c.pitch.actuator_frequency, controller, jnp.asarray(200.0))
    h, sub = DT / 10, 10

    def step(y, inputs):
        w0, w1, v0, v1 = inputs

        def one(y, k):
            a = k / sub
            w = lambda s: w0 + (w1 - w0) * (a + s / sub)  # noqa: E731
            v = lambda s: v0 + (v1 - v0) * (a + s / sub)  # noqa: E731
            dw = (w1 - w0) / DT  # the generator acceleration (the rate-limited torque's command rate)
            k1 = controller_rates(fast, y, w(0.0), v(0.0), dw)
            k2 = controller_rates(fast, jax.tree_util.tree_map(lambda u, d: u + 0.5 * h * d, y, k1), w(0.5), v(0.5), dw)
            k3 = controller_rates(fast, jax.tree_util.tree_map(lambda u, d: u + 0.5 * h * d, y, k2), w(0.5), v(0.5), dw)
            k4 = controller_rates(fast, jax.tree_util.tree_map(lambda u, d: u + h * d, y, k3), w(1.0), v(1.0), dw)
            return jax.tree_util.tree_map(lambda u, a1, a2, a3, a4: u + h / 6 * (a1 + 2 * a2 + 2 * a3 + a4),
                                          y, k1, k2, k3, k4), None

        y, _ = jax.lax.scan(one, y, jnp.arange(sub, dtype=float))
        return y, (y.pitch, loop_torque(controller, y, w1))

    y0 = ControllerState.settled(speed[0], pc.min_pitch, controller, wind[0])
    run = jax.jit(lambda s, v: jax.lax.scan(step, y0, (s[:-1], s[1:], v[:-1], v[1:])))
    _, (pitch, torque) = run(jnp.asarray(speed), jnp.asarray(wind))
    return np.r_[float(pitch_command(pc, y0)), np.asarray(pitch)], np.r_[float(loop_torque(
        controller, y0, speed[0])), np.asarray(torque)]


def rosco_and_ours(controllers, wind=None, speed_ratio=None, t_final=80.0):
    """Both controllers along one generator speed series (default: 85 % of rated for 10 s,
    region 2; a ramp to 102 % over 15 s and 5 s there, the pitch loop takes over; then rated
    +- 2 % at 0.1 Hz for 50 s; or ``speed_ratio(ts)`` times rated) and the hub wind
    ``wind(ts)`` (default 12 m/s). Both start from their settled states. Returns the times,
    the speed over rated, ROSCO's and jaxrotor's pitch and torque commands."""
    controller, path, n_gear = controllers
    w_rated = float(controller.torque.rated_generator_speed)
    ts = np.arange(0.0, t_final + DT / 2, DT)
    if speed_ratio is None:
        ramp = 0.85 + 0.17 * np.clip((ts - 10.0) / 15.0, 0.0, 1.0)
        speed = w_rated * np.where(ts < 30.0, ramp, 1.0 + 0.02 * np.sin(2 * np.pi * 0.1 * (ts - 30.0)))
    else:
        speed = w_rated * speed_ratio(ts)
    hub = np.full_like(ts, 12.0) if wind is None else wind(ts)
    o_pitch, o_torque = _ours(controller, ts, speed, hub)
    rosco = Rosco(LIB, path, n_gear, float(controller.torque.generator_efficiency))
    r_torque, r_pitch = np.zeros_like(ts), np.zeros_like(ts)
    torque, pitch = rosco(0, 0.0, speed[0], float(controller.pitch.min_pitch), 0.0, hub[0])
    for i, t in enumerate(ts):
        torque, pitch = rosco(1, t, speed[i], pitch, torque, hub[i])
        r_torque[i], r_pitch[i] = torque, pitch
    return ts, speed / w_rated, r_pitch, o_pitch, r_torque, o_torque


def test_pitch_and_torque_commands_agree_with_rosco(controllers):
    """Region 2: the torque k w^2 within 0.1 % (after ROSCO's start-up, its torque rate
    limit from its initial guess; measured 1e-8). Above rated: the pitch commands within
    0.05 deg of a 9.4 deg swing (measured 0.024 deg), and the torque at rated in both, or at
    constant power VS_RtPwr / (VS_GenEff w_f) on the filtered speed (within 1e-5: ROSCO's
    filter is discrete; measured 1.2e-7). (With the gains scheduled on the pitch itself
    rather than through ROSCO's second-order filter of it, the commands drifted 3 deg
    apart on a pitch ramp.)

    When the speed dips below rated with the pitch up, both hold region 3's torque (ROSCO's
    region 3 follows the pitch: jaxrotor.control.loop_torque with the file's PC_Switch; the
    ServoDyn law alone, the tuned controller's, follows its region-2 1/2 line down to 6534
    N m against ROSCO's 8377 N m). Through rated on the ramp the torque agrees within 0.1 %
    too (ROSCO's PI transitions, VS_ControlMode 1, read from the file: measured 1e-6 of rated),
    but for the 0.8 s over which jaxrotor blends ROSCO's instant switch to region 3."""
    ts, ratio, r_pitch, o_pitch, r_torque, o_torque = rosco_and_ours(controllers)
    constant_power = controllers[0].rated_power is not None
    region2, above = (ts > 2.0) & (ts < 10.0), ts > 25.0
    np.testing.assert_allclose(o_torque[region2], r_torque[region2], rtol=1e-3)
    # through rated on the ramp (ROSCO's region 2 1/2 PI and the torque its state machine holds
    # between the law and the PI, modelled), but for ROSCO's switch to region 3 at PC_Switch,
    # which jaxrotor blends over +-50 % of it (23.7-24.5 s: up to 10 % of rated apart)
    rated = float(controllers[0].torque.rated_generator_torque)
    assert controllers[0].transitions is not None
    ramp = ((ts > 2.0) & (ts < 23.7)) | (ts > 24.5)
    assert np.abs(o_torque - r_torque)[ramp].max() < 1e-3 * rated
    over = (ratio > 1.0) & (ts > 35.0)  # after ROSCO's region-2 1/2 PI transition
    np.testing.assert_allclose(o_torque[over], r_torque[over], rtol=1e-5 if constant_power else 1e-6)
    assert np.all(np.degrees(o_pitch[ts > 35.0] - float(controllers[0].pitch.min_pitch)) > 1.5)  # pitched
    swing = np.degrees(np.ptp(r_pitch[above]))
    assert swing > 1.0  # the pitch loop is at work
    assert np.degrees(np.abs(o_pitch[above] - r_pitch[above])).max() < 0.05
    dips = (ratio < 1.0) & (ts > 35.0)
    if constant_power:  # the torque follows the filtered speed: above rated in the dips, below over it
        np.testing.assert_allclose(o_torque[dips], r_torque[dips], rtol=1e-5)
        assert r_torque[dips].max() > 1.005 * rated and r_torque[over].min() < 0.995 * rated
    else:
        np.testing.assert_allclose(r_torque[dips], rated, rtol=1e-6)
        np.testing.assert_allclose(o_torque[dips], rated, rtol=1e-6)


def gust_speed(ts):
    """A generator speed over rated that jumps from 60 % to 95 % in 0.05 s at 10 s and back at
    17 s."""
    up = np.clip((ts - 10.0) / 0.05, 0.0, 1.0) - np.clip((ts - 17.0) / 0.05, 0.0, 1.0)
    return 0.6 + 0.35 * up


@pytest.mark.parametrize("rate", [40000.0, 1000.0], ids=["file-rate", "binding-rate"])
def test_torque_through_a_speed_jump_agrees_with_rosco(windpact, tmp_path_factory, rate):
    """A generator speed jump of 60 -> 95 -> 60 % of rated in 0.05 s. ROSCO's k w^2 is on the
    filtered speed (BaselineController.torque_on_filtered_speed, which read_discon sets):
    with the file's torque rate limit (VS_MaxRat 40 kN m/s, WindPACT's rated torque in
    0.21 s), which the filtered command (8.1 kN m/s at most) does not reach, the torques
    agree within 1e-4 of rated torque (measured 3.4e-5), where the law on the measured speed
    is 43 % off. At 1 kN m/s (rated torque in 8.4 s) both ramp at exactly the limit, up and
    down, and meet the command again, within 0.6 % of rated torque of each other (measured
    0.44 %: ROSCO's discrete limiter meets the command at the full rate, jaxrotor's
    continuous one within R / omega_T = 100 N m of it exponentially, in 0.1 s)."""
    controller, path, n_gear = controllers = _controllers(windpact, tmp_path_factory, 0, max_torque_rate=rate)
    assert controller.torque_on_filtered_speed
    ts, ratio, _, _, r_torque, o_torque = rosco_and_ours(controllers, speed_ratio=gust_speed, t_final=25.0)
    rated = float(controller.torque.rated_generator_torque)
    late = ts > 9.0  # ROSCO's start-up (from 7867 N m at 0.5 s, down at the limit) is over
    slope, r_slope = np.diff(o_torque) / DT, np.diff(r_torque) / DT
    law = np.asarray(ct.generator_torque(controller.torque, jnp.asarray(
        ratio * float(controller.torque.rated_generator_speed))))
    assert np.abs(law - r_torque)[late].max() > 0.3 * rated  # the law on the measured speed
    if rate > 10000.0:
        assert np.abs(o_torque - r_torque)[late].max() < 1e-4 * rated
        assert r_slope[late[1:]].max() < 0.25 * rate
        return
    assert np.abs(o_torque - r_torque)[late].max() < 6e-3 * rated
    for s in (slope, r_slope[late[1:]]):  # at the limit, up and down, never beyond
        assert s.max() == pytest.approx(rate, rel=1e-3) and s.min() == pytest.approx(-rate, rel=1e-3)
    for t in (16.9, 24.9):  # both back on the (filtered) law at the end of each dwell
        i = int(round(t / DT))
        assert o_torque[i] == pytest.approx(r_torque[i], rel=1e-4) and r_torque[i] == pytest.approx(law[i], rel=2e-3)


WARM_UP = 15.0
"""s: the TSR-tracking comparison's first phase, in which the pitch PIs rest at fine pitch
and the torque PIs wind up to rated torque on the wind (the speed above the TSR
reference, below rated) or rest on k w^2 on the power: the integrals of an open loop keep any difference of their start (ROSCO's first
call shifts its set points by an uninitialised pitch limit and power), so the comparison
starts from where both are clamped."""


def tracking_wind(ts):
    """The hub wind of the TSR-tracking comparison: 6 m/s during the warm-up, then a ramp to
    13 m/s over 20 s, +- 1 m/s at 0.05 Hz on top."""
    t = np.maximum(ts - WARM_UP, 0.0)
    return 6.0 + 7.0 * np.clip(t / 20.0, 0.0, 1.0) + np.sin(2 * np.pi * 0.05 * t)


def tracking_speed(ts):
    """Its generator speed over rated: 85 % to the end of the warm-up and 25 s on (the TSR
    reference rises above it: the torque falls), a ramp to 102 % over 15 s, then rated
    +- 2 % at 0.1 Hz."""
    t = ts - WARM_UP - 25.0
    ramp = 0.85 + 0.17 * np.clip(t / 15.0, 0.0, 1.0)
    return np.where(t < 20.0, ramp, 1.0 + 0.02 * np.sin(2 * np.pi * 0.1 * (t - 20.0)))


def test_tsr_tracking_and_peak_shaving_agree_with_rosco(tracking_controllers):
    """ROSCO's TSR-tracking torque PI (VS_ControlMode 2 on the WE_Mode 0 estimate of the hub
    wind, or 3 on the power; or 2 on ROSCO's immersion-and-invariance estimate, WE_Mode 1, on
    jaxrotor's tuned gain and Cp table written as ROSCO's performance file) with its
    set-point smoothing (SS_Mode 1) and its peak shaving (PS_Mode 1, jaxrotor's tuned
    table), both driven by one speed and hub-wind series: after the warm-up, the torque
    commands within 1 % of rated torque (measured 0.03 % on the hub wind, 0.6 % on the
    power, where the set-point shift moves fast, 0.76 % on the estimator), the pitch within
    0.1 deg (measured 0.09, 0.06 and 0.065 deg, while the peak-shaving floor rises under it).
    On ROSCO's extended Kalman filter (WE_Mode 2, jaxrotor's tuned poles and Cp table, the
    filter in continuous time at the test's 0.01 s sample time): the torque within 1 % of
    rated after the warm-up (measured 0.67 %, from the start-up's memory in the mean wind;
    ROSCO's debug output: the estimates 8.850 and 8.844 m/s at 20 s, 8.7814 and 8.7811 at
    40 s).
    Where the modes matter: the torque leaves k w^2 by more than 5 % of rated, and
    with peak shaving the pitch sits on the table's minimum, more than 0.5 deg above fine
    pitch, while the speed dips below rated."""
    controller, _, _ = tracking_controllers
    ts, ratio, r_pitch, o_pitch, r_torque, o_torque = rosco_and_ours(tracking_controllers, tracking_wind,
                                                                     tracking_speed, t_final=WARM_UP + 95.0)
    rated = float(controller.torque.rated_generator_torque)
    after = ts >= WARM_UP
    warm = (ts > 5.0) & ~after  # ROSCO's start-up has settled: both PIs at rest (wound up on the wind)
    if controller.wind_estimator is None:
        np.testing.assert_allclose(o_torque[warm], r_torque[warm], rtol=1e-3)
    elif isinstance(controller.wind_estimator, ct.KalmanWindEstimator):
        # ROSCO's own start-up torque (its first command, 4836 N m, where jaxrotor's filter starts
        # at the settled command) enters the filter's torque input, and the mean wind, which the
        # filter sees only through the rotor's torque balance, keeps it for tens of seconds:
        # 2.6 % of rated torque apart at 5 s, 0.5 % at 14 s, 0.09 % at 40 s
        assert np.abs(o_torque - r_torque)[warm].max() < 3e-2 * rated
    else:  # the estimate adapts from the hub wind to the torque balance's, and the torque follows
        assert np.abs(o_torque - r_torque)[warm].max() < 1e-2 * rated
    assert np.abs(o_torque - r_torque)[after].max() < 1e-2 * rated
    assert np.degrees(np.abs(o_pitch - r_pitch)[after]).max() < 0.1
    # not the k w^2 law (the power reference's equilibrium; nor the estimator's, whose wind is
    # the one that balances this series' torque at its speed: near the optimum's k w^2)
    if controller.tracking.reference == "wind" and controller.wind_estimator is None:
        law = np.asarray(ct.generator_torque(controller.torque, jnp.asarray(ratio * float(
            controller.torque.rated_generator_speed))))
        assert np.abs(r_torque - law)[after & (ratio < 0.95)].max() > 0.05 * rated
    fine = float(controller.pitch.min_pitch)
    if controller.pitch.peak_shaving is not None:
        shaved = np.degrees(r_pitch - fine) > 0.5
        assert np.any(shaved & (ratio < 0.995) & after)


if __name__ == "__main__":  # the numbers: PYTHONPATH=tests python tests/control/test_rosco_compiled.py [VS_ConstPower]
    import sys
    import tempfile

    import jaxrotor as jr

    class _Tmp:
        def mktemp(self, name):
            return Path(tempfile.mkdtemp(prefix=name))

    warnings.simplefilter("ignore")
    mode = int(sys.argv[1]) if len(sys.argv) > 1 else 0  # VS_ConstPower
    ts, ratio, r_pitch, o_pitch, r_torque, o_torque = rosco_and_ours(_controllers(jr.windpact15(), _Tmp(), mode))
    above, region2 = ts > 25.0, (ts > 2.0) & (ts < 10.0)
    print(f"pitch swing above rated {np.degrees(np.ptp(r_pitch[above])):.3f} deg; largest difference "
          f"{np.degrees(np.abs(o_pitch - r_pitch)[above]).max():.4f} deg; region-2 torque difference "
          f"{np.max(np.abs(o_torque / r_torque - 1)[region2]):.2e}; above rated "
          f"{np.max(np.abs(o_torque / r_torque - 1)[ts > 35.0]):.2e}", file=sys.stderr)
    dips = (ratio < 1.0) & (ts > 35.0)
    print(f"torque in the dips below rated speed: ROSCO {r_torque[dips].min():.1f}-{r_torque[dips].max():.1f} N m, "
          f"jaxrotor {o_torque[dips].min():.1f}-{o_torque[dips].max():.1f} N m", file=sys.stderr)
