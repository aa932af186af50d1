"""A ROSCO ``DISCON.IN`` read into the baseline controller (jaxrotor.control.read_discon):
ROSCO's own NREL 5-MW file (``tests/data/rosco``, from the ``rosco`` 2.10.6 wheel's
``Examples/Test_Cases``, Apache-2.0) field by field with ROSCO's signs flipped, what is
replaced or not modelled named in one warning; a file written from jaxrotor's own tuning
for WindPACT gives back that controller exactly; ``--discon`` on a case; bad fields named
with the file, line and value."""

import dataclasses
import warnings
from pathlib import Path

import equinox as eqx
import jax
import jax.numpy as jnp
import numpy as np
import pytest

import jaxrotor as jr
from jaxrotor import control as ct
from jaxrotor import system as sy
from jaxrotor.control import read_discon, read_discon_fields
from jaxrotor.errors import ControlWarning, InputError, PlausibilityWarning
from jaxrotor.io import write_discon

from helpers import ROSCO_NREL5_DISCON as NREL5
from helpers import with_fields

def read_quietly(path, **kw):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", ControlWarning)
        return read_discon(path, **kw)


def test_rosco_nrel_5mw_file_field_by_field():
    fields = read_discon_fields(NREL5)
    assert fields["PC_GS_n"] == (57, ["30"])
    with pytest.warns(ControlWarning) as record:
        c = read_discon(NREL5)
    message = str(record[0].message)
    for said in ("WE_Mode = 2 (ROSCO's Kalman wind-speed estimator): its measurement noise per sample taken at a "
                 "0.01 s sampling period", "PA_Mode = 0"):
        assert said in message, said
    # WE_Mode 2: ROSCO's extended Kalman filter, its constants, pole schedule and Cp table read
    est = c.wind_estimator
    assert isinstance(est, ct.KalmanWindEstimator)
    assert (float(est.inertia), float(est.radius), float(est.air_density), float(est.gearbox_ratio)) == (
        43702538.057, 63.0, 1.225, 97.0)
    assert est.poles.shape == est.pole_wind_speed.shape == (60,)
    assert (float(est.pole_wind_speed[0]), float(est.poles[0])) == (3.0, -1.647e-02)
    assert est.power_coefficient.shape == (36, 26) and float(est.sample_time) == 0.01
    assert float(est.min_rotor_speed) == pytest.approx(0.25 * 34.64286 / 97.0, rel=1e-15)
    assert float(est.min_torque) == pytest.approx(4.30935, rel=1e-12)
    with warnings.catch_warnings(record=True) as said:  # the sample time given: nothing to say about it
        warnings.simplefilter("always")
        assert float(read_discon(NREL5, sample_time=0.00625).wind_estimator.sample_time) == 0.00625
    assert not any("WE_Mode" in str(w.message) for w in said)
    assert float(c.max_torque_rate) == 40000.0  # VS_MaxRat, N m/s: modelled
    for modelled in ("VS_ConstPower", "VS_ControlMode", "SS_Mode", "PS_Mode", "VS_MaxRat"):
        assert modelled not in message, modelled
    # TSR tracking on the wind (VS_ControlMode 2), set-point smoothing, peak shaving: the file's values
    tr, ss, ps = c.tracking, c.setpoint_smoothing, c.pitch.peak_shaving
    assert tr.reference == "wind" and (float(tr.kp), float(tr.ki), float(tr.tsr)) == (697.771, 104.507, 7.5)
    assert (float(tr.radius), float(tr.gearbox_ratio), float(tr.min_speed)) == (63.0, 97.0, 34.64286)
    assert float(tr.reference_frequency) == 0.20944 and c.wind_filter_frequency == 0.20944
    assert (float(ss.torque_gain), float(ss.pitch_gain), float(ss.frequency)) == (1.0, 0.05, 0.6283)
    assert ps.wind_speed.shape == (60,) and float(ps.min_pitch[-1]) == 0.3265 and float(ps.wind_speed[0]) == 3.0
    assert (float(c.rated_power), float(c.max_torque)) == (5.0e6, 4.74029e4)
    p, t = c.pitch, c.torque
    assert p.schedule_pitch.shape == (30,) and float(p.schedule_pitch[0]) == 0.057
    assert float(p.kp[0]) == 2.075e-02 and float(p.ki[0]) == 8.417e-03  # ROSCO's -2.075e-02, -8.417e-03
    assert float(p.kp[-1]) == 2.155e-03 and float(p.ki[-1]) == 1.917e-03
    assert (float(p.reference_speed), float(p.min_pitch), float(p.max_pitch)) == (122.90967, 0.0, 1.57)
    assert (float(p.max_rate), float(p.filter_frequency)) == (0.1745, 1.5708)
    assert float(p.actuator_frequency) == jr.control.DEFAULT_ACTUATOR_FREQUENCY
    assert (float(t.region2_gain), float(t.rated_generator_speed), float(t.rated_generator_torque)) == (
        2.31055, 122.90967, 43093.5)
    assert float(t.generator_efficiency) == pytest.approx(0.944)
    # a first-order actuator is read (PA_Mode 1: PA_CornerFreq)
    assert float(read_quietly(_written(NREL5.read_text(), {"PA_Mode": 1}, "pa")).pitch.actuator_frequency) == 3.14


_TMP: dict = {}


def _written(text, values, name) -> Path:
    """The file with ``values`` in a temporary directory, its Cp table (WE_Mode 2) the
    bundled one by its absolute path unless ``values`` name one."""
    path = _TMP["dir"] / f"{name}.IN"
    path.write_text(with_fields(text, {"PerfFileName": f'"{NREL5.parent / "Cp_Ct_Cq.NREL5MW.txt"}"', **values}))
    return path


@pytest.fixture(autouse=True)
def _tmp_dir(tmp_path):
    _TMP["dir"] = tmp_path


@pytest.fixture(scope="module")
def tuned(windpact):
    """jaxrotor's own tuning for WindPACT (the case's baseline controller) and its system."""
    system, _, _ = sy.system_from_case(sy.Case(wind_speed=14.0, controller="baseline", t_final=1.0), windpact)
    return system


def test_a_file_of_the_tuned_controller_gives_it_back(tuned):
    """jaxrotor's tuned gains, filter and limits written into ROSCO's file
    (:func:`jaxrotor.io.write_discon`: signs flipped, PA_Mode 1 for the actuator,
    VS_ControlMode 1): the controller read equals the tuned one (with the template's
    PC_Switch: ROSCO's region 3; and the given PI transitions),
    and ``--discon`` with that file gives the case the same controller, without a warning of
    another turbine."""
    c = tuned.controller
    t = c.torque
    transitions = ct.TorqueTransitions(900.0, 120.0, 0.3 * t.rated_generator_speed, 0.0, t.rated_generator_torque)
    path = write_discon(_TMP["dir"] / "windpact.IN", dataclasses.replace(c, max_torque_rate=jnp.asarray(40000.0)),
                        NREL5, transitions=transitions)
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # nothing replaced, nothing unmodelled, the turbine's ratings
        back = read_discon(path, slip=float(t.slip))
        system, _, _ = sy.system_from_case(sy.Case(wind_speed=14.0, controller="baseline", discon=str(path),
                                                   t_final=1.0), jr.windpact15())
    # the template's PC_Switch (1 deg) adds ROSCO's region 3 to the tuned controller, VS_MaxRat
    # (40 kN m/s) the torque rate limit, VS_ControlMode 1 ROSCO's PI transitions
    with_switch = eqx.tree_at(lambda k: (k.pitch.switch_pitch, k.max_torque_rate, k.transitions), c,
                              (jnp.asarray(0.01745), jnp.asarray(40000.0), transitions), is_leaf=lambda x: x is None)
    for got in (back, system.controller):
        for a, b in zip(jax.tree_util.tree_leaves(got), jax.tree_util.tree_leaves(with_switch), strict=True):
            np.testing.assert_allclose(np.asarray(a), np.asarray(b), rtol=1e-15)


def test_a_file_of_another_turbine_is_said(tuned):
    """ROSCO's NREL 5-MW file on WindPACT: the controller is the file's, and its rated
    speed and torque (5 MW) are named beside the turbine's."""
    with pytest.warns(PlausibilityWarning, match=r"rated generator speed \(VS_RefSpd\) 122.91 rad/s differs from "
                                                 r"the turbine's 188.496 rad/s"):
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", ControlWarning)
            system, _, _ = sy.system_from_case(sy.Case(wind_speed=14.0, controller="baseline", discon=str(NREL5),
                                                       t_final=1.0), jr.windpact15())
    assert float(system.controller.pitch.kp[0]) == 2.075e-02


def test_discon_needs_the_baseline_controller(capsys):
    assert jr.cli.main(["simulate", "--discon", str(NREL5), "--tmax", "1"]) == 2
    err = capsys.readouterr().err.strip()
    assert "--discon needs the baseline controller (--controller baseline), got 'none'" in err and "\n" not in err


@pytest.mark.parametrize("values, message", [
    ({"PC_GS_KI": None}, "the field PC_GS_KI is missing"),
    ({"PC_GS_KP": "-0.02 abc"}, ":59: PC_GS_KP: not a number, got '-0.02 abc'"),
    ({"PC_GS_KP": "-0.02 -0.01"}, ":59: PC_GS_KP: 30 values expected, got 2"),
    ({"PC_GS_KI": np.full(30, 1e-3)}, "PC_GS_KI = 0.001"),
    ({"PC_GS_KD": np.full(30, -1e-3)}, "a derivative term is not modelled"),
    ({"F_LPFType": 2}, "F_LPFType = 2: only the first-order generator-speed filter"),
    ({"PC_ControlMode": 0}, "PC_ControlMode = 0: only active PI pitch control"),
    ({"VS_ControlMode": 0}, "VS_ControlMode = 0: no torque control"),
    ({"PC_MinRat": -0.1}, "PC_MinRat = -0.10000000000000001: only symmetric pitch rate limits"),
    ({"PC_RefSpd": "nan"}, "PC_RefSpd: must be finite, got 'nan'"),
    ({"PC_RefSpd": 0.0}, ":67: PC_RefSpd = 0: must be > 0 rad/s"),
    ({"PC_MaxRat": 0.0, "PC_MinRat": 0.0}, "PC_MaxRat = 0: must be > 0 rad/s"),
    ({"F_LPFCornerFreq": -1.0}, "F_LPFCornerFreq = -1: must be > 0 rad/s"),
    ({"PC_MaxPit": -0.1}, "PC_MaxPit = -0.10000000000000001: must be above the fine pitch"),
    ({"PA_Mode": 1, "PA_CornerFreq": 0.0}, "PA_CornerFreq = 0: must be > 0 rad/s"),
    ({"PA_Mode": 3}, "PA_Mode = 3: only a first-order pitch actuator"),
    ({"VS_ControlMode": 7}, "VS_ControlMode = 7: not one of ROSCO's modes 0-4"),
    ({"VS_GenEff": 150}, "VS_GenEff = 150: must lie in (0, 100] %"),
    ({"VS_RefSpd": 0.0}, "VS_RefSpd = 0: must be > 0 rad/s"),
    ({"VS_RtTq": -1.0}, "VS_RtTq = -1: must be >= 0 N m"),
    ({"VS_MaxRat": 0.0}, "VS_MaxRat = 0: must be > 0 N m/s"),
    ({"VS_ConstPower": 2}, "VS_ConstPower = 2: 0 (constant torque) or 1 (constant power)"),
    ({"VS_RtPwr": 0.0}, "VS_RtPwr = 0: must be > 0 with "),  # SS_Mode = 1 and VS_ConstPower = 1 need it
    ({"VS_MaxTq": None}, "the field VS_MaxTq is missing"),
    ({"WE_Mode": 1}, "WE_Gamma = 0.0: must be > 0 m/rad with WE_Mode = 1"),
    ({"WE_Mode": 1, "WE_Gamma": 5.0, "PerfFileName": '"Cp_Ct_Cq.NREL5MW.txt"'},
     "Cp_Ct_Cq.NREL5MW.txt is not found (WE_Mode = 1 reads its Cp table)"),
    ({"WE_Mode": 2, "PerfFileName": '"Cp_Ct_Cq.NREL5MW.txt"'},
     "Cp_Ct_Cq.NREL5MW.txt is not found (WE_Mode = 2 reads its Cp table)"),
    ({"WE_Mode": 2, "WE_Jtot": 0.0}, "WE_Jtot = 0: must be > 0 with WE_Mode = 2"),
])
def test_bad_fields_are_named_with_file_and_line(values, message):
    path = _written(NREL5.read_text(), values, "bad")
    with pytest.raises(jr.InputError) as err:
        read_quietly(path)
    assert message in str(err.value) and str(path) in str(err.value)


def test_pi_transitions_are_read_and_switch_as_roscos_state_machine():
    """``VS_ControlMode`` 1: ROSCO's region 1 1/2 and 2 1/2 PIs from ``VS_KP(1)``,
    ``VS_KI(1)``, ``VS_MinOMSpd``, ``VS_MinTq``, ``VS_ArSatTq`` (gains sign-flipped); the
    torque of its state machine: region 1 1/2's PI below the minimum speed, k w^2 between,
    the held torque once past rated speed until the region 2 1/2 PI is 1 % above
    k w_rated^2, then that PI."""
    c = read_quietly(_written(NREL5.read_text(), {"VS_ControlMode": 1}, "mode1"))
    t, law = c.transitions, c.torque
    assert c.tracking is None
    assert (float(t.kp), float(t.ki), float(t.min_speed), float(t.min_torque), float(t.saturation_torque)) == (
        697.771, 104.507, 34.64286, 0.0, 43093.5)
    k, w_r = float(law.region2_gain), float(law.rated_generator_speed)
    (om, sat), (lo, mo) = ct.transition_limits(t, law.region2_gain, law.rated_generator_speed)
    assert float(om) == pytest.approx(k * w_r**2) and float(mo) == pytest.approx(k * 34.64286**2)

    def torque(w, i_ar, i_br, held=None):
        return float(ct.transition_torque(t, law.region2_gain, law.rated_generator_speed, jnp.asarray(w),
                                          jnp.asarray([i_ar, i_br]), held=held))

    w_min = float(t.min_speed)
    assert torque(0.99 * w_min, om, mo - 50.0) == pytest.approx(mo - 50.0 + float(t.kp) * (-0.01 * w_min))  # 1 1/2
    assert torque(0.9 * w_r, om, mo) == pytest.approx(k * (0.9 * w_r) ** 2, rel=1e-12)  # region 2
    assert torque(1.001 * w_r, om, mo, held=12345.0) == 12345.0  # ROSCO's error state: held
    assert torque(1.001 * w_r, om, mo) == pytest.approx(k * (1.001 * w_r) ** 2, rel=1e-12)  # (none held: k w^2)
    assert torque(1.001 * w_r, 1.02 * om, mo) == pytest.approx(1.02 * float(om) + float(t.kp) * 0.001 * w_r)  # 2 1/2
    assert torque(1.2 * w_r, 1e9, mo) == float(sat)  # saturated at VS_ArSatTq

    def rates(w, i_ar, i_br):
        return np.asarray(ct.transition_integral_rates(t, law.region2_gain, law.rated_generator_speed,
                                                       jnp.asarray(w), jnp.asarray([i_ar, i_br])))

    # both PIs integrate K_I times their speed error, each held on the limit it is pushed into
    np.testing.assert_allclose(rates(1.01 * w_r, om, mo), [float(t.ki) * 0.01 * w_r, 0.0], rtol=1e-12)
    np.testing.assert_allclose(rates(0.9 * w_min, om, mo), [0.0, float(t.ki) * (-0.1 * w_min)], rtol=1e-12)
    assert rates(1.01 * w_r, sat, mo)[0] == 0.0  # at VS_ArSatTq, still overspeeding: no wind-up
    for values, message in (({"VS_ControlMode": 1, "VS_ArSatTq": 0.0}, "VS_ArSatTq = 0: must be > 0 N m"),
                            ({"VS_ControlMode": 1, "VS_KP": 5.0}, "VS_KP = 5: ROSCO's torque gains are negative")):
        with pytest.raises(jr.InputError, match=message):
            read_quietly(_written(NREL5.read_text(), values, "mode1bad"))


def test_kalman_estimator_bad_fields(tmp_path):
    """``WE_Mode`` 2 beside its Cp table: a pole schedule whose winds do not increase, too few
    poles, or a non-positive sample time are named."""
    import shutil

    shutil.copyfile(NREL5.parent / "Cp_Ct_Cq.NREL5MW.txt", tmp_path / "Cp_Ct_Cq.NREL5MW.txt")
    text = NREL5.read_text()
    winds = np.linspace(3.0, 25.0, 60)
    for values, message in (({"WE_FOPoles_v": winds[::-1]}, "WE_FOPoles_v = 25 24.6"),
                            ({"WE_FOPoles_N": 0}, "WE_FOPoles_N = 0: at least one pole is needed with WE_Mode = 2")):
        path = tmp_path / "DISCON.IN"
        path.write_text(with_fields(text, values))
        with pytest.raises(jr.InputError) as err:
            read_quietly(path)
        assert message in str(err.value) and str(path) in str(err.value)
    with pytest.raises(jr.InputError, match=r"read_discon.sample_time: must be > 0"):
        read_discon(NREL5, sample_time=0.0)


def test_not_a_discon_file(tmp_path):
    with pytest.raises(jr.InputError, match="no such file"):
        read_discon(tmp_path / "missing.IN")
    (tmp_path / "empty.IN").write_text("# nothing\n")
    with pytest.raises(jr.InputError, match="not a ROSCO DISCON.IN"):
        read_discon(tmp_path / "empty.IN")


def test_immersion_invariance_estimator_is_read(tmp_path):
    """``WE_Mode`` 1: the estimator's constants from the ``WE_*`` fields and its Cp table from
    ``PerfFileName`` (beside the file, as ROSCO resolves it); a ``PerfTableSize`` that is not
    the table's is named."""
    from jaxrotor.aero import CpSurface
    from jaxrotor.io import write_rosco_performance

    pitch, tsr = np.radians([0.0, 5.0, 10.0]), np.array([4.0, 6.0, 8.0, 10.0])
    cp = 0.45 - 0.01 * (tsr[:, None] - 7.0) ** 2 - 0.02 * np.degrees(pitch)[None, :]  # (tsr, pitch)
    write_rosco_performance(CpSurface(tsr=tsr, pitch=pitch, wind_speed=jnp.asarray(10.0), cp=cp, ct=cp, cq=cp,
                                      converged=np.ones_like(cp, bool)), tmp_path / "perf.txt")
    values = {"WE_Mode": 1, "WE_Gamma": 5.0, "WE_Jtot": 3.4e6, "WE_RhoAir": 1.2, "WE_BladeRadius": 35.0,
              "WE_GearboxRatio": 87.965, "PerfFileName": '"perf.txt"', "PerfTableSize": [3, 4]}
    est = read_quietly(_written(NREL5.read_text(), values, "ii")).wind_estimator
    np.testing.assert_allclose([est.gamma, est.inertia, est.air_density, est.radius, est.gearbox_ratio],
                               [5.0, 3.4e6, 1.2, 35.0, 87.965], rtol=1e-15)
    np.testing.assert_allclose(est.pitch, pitch, atol=1e-12)
    np.testing.assert_allclose(est.tsr, tsr)
    np.testing.assert_allclose(est.power_coefficient, cp.T, atol=1e-6)
    with pytest.raises(jr.InputError, match=r"PerfTableSize = 3 5: the file .*perf.txt has 3 pitch angles and 4 "):
        read_quietly(_written(NREL5.read_text(), {**values, "PerfTableSize": [3, 5]}, "ii2"))


@pytest.mark.parametrize("values", [
    {"SU_Mode": 1, "TD_Mode": 1},  # ROSCO's NREL 5-MW file (TSR tracking on the Kalman filter,
    # constant power, peak shaving) with two modes on that jaxrotor does not model
    {"VS_ConstPower": 0, "PS_Mode": 0, "WE_Mode": 0, "VS_ControlMode": 3},  # tracking on the power, hub wind
    {"WE_Mode": 1, "WE_Gamma": 0.5, "SS_Mode": 1, "VS_ControlMode": 4},  # I&I estimate, set-point smoothing
    {"VS_ControlMode": 1, "WE_Mode": 0, "PS_Mode": 0, "PA_Mode": 1},  # k w^2 with ROSCO's PI transitions
], ids=["nrel5", "power-tracking", "immersion-invariance", "transitions"])
def test_write_discon_gives_back_the_controller_read(values):
    """A controller read from a DISCON.IN, written by ``write_discon`` into the same template
    and read again, is the same controller leaf by leaf (the Cp table through the
    performance file's 6 digits); the modes jaxrotor does not model are off in the file
    written, so that reading it says nothing unmodelled."""
    first = read_quietly(_written(NREL5.read_text(), values, "first"))
    path = write_discon(_TMP["dir"] / "DISCON.IN", first, NREL5)
    fields = read_discon_fields(path)
    assert all(fields[name][1] == ["0"] for name in ct.UNMODELLED_MODES if name in fields)
    with warnings.catch_warnings(record=True) as said:
        warnings.simplefilter("always")
        back = read_discon(path)
    assert not [w for w in said if "not modelled" in str(w.message)], [str(w.message) for w in said]
    a, b = jax.tree_util.tree_flatten(first), jax.tree_util.tree_flatten(back)
    assert a[1] == b[1]
    for x, y in zip(a[0], b[0], strict=True):
        np.testing.assert_allclose(np.asarray(y), np.asarray(x), rtol=1e-12, atol=1e-6)


def test_write_discon_refuses_what_rosco_cannot_run(tuned, tmp_path):
    """jaxrotor's slip-based k w^2 law has no ROSCO counterpart (its region 2 1/2 is a PI):
    refused, saying what to give; a template without a field it must set is named."""
    with pytest.raises(InputError, match="transitions=TorqueTransitions"):
        write_discon(tmp_path / "DISCON.IN", tuned.controller, NREL5)
    short = tmp_path / "short.IN"
    short.write_text("".join(line + "\n" for line in NREL5.read_text().splitlines() if "! PC_GS_KD" not in line))
    transitions = ct.TorqueTransitions(900.0, 120.0, 50.0, 0.0, 8000.0)
    with pytest.raises(InputError, match="no field 'PC_GS_KD'"):
        write_discon(tmp_path / "DISCON.IN", tuned.controller, short, transitions=transitions)
    with pytest.raises(InputError, match="write_discon.template: no such file"):
        write_discon(tmp_path / "DISCON.IN", tuned.controller, tmp_path / "none.IN", transitions=transitions)
