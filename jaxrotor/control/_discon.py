r"""Read a ROSCO controller input file (``DISCON.IN``) into a :class:`BaselineController`.

A ``DISCON.IN`` line is ``VALUE [VALUE ...]  ! NAME - description``; lines that start with
``!`` are headings. The fields read, and what they become (ROSCO v2.x names and units, all
SI, speeds on the high-speed shaft):

| DISCON.IN | jaxrotor | note |
|---|---|---|
| ``PC_GS_angles``, ``PC_GS_KP``, ``PC_GS_KI`` (``PC_GS_n`` entries) | ``PitchController.schedule_pitch``, ``kp``, ``ki`` | the gains with their sign flipped: ROSCO's error is $\omega_{ref} - \omega$, its gains negative |
| ``PC_RefSpd`` | ``reference_speed`` | |
| ``PC_FinePit`` (at least ``PC_MinPit``), ``PC_MaxPit`` | ``min_pitch``, ``max_pitch`` | |
| ``PC_MaxRat`` (``PC_MinRat`` = ``-PC_MaxRat``) | ``max_rate`` | |
| ``PC_Switch`` | ``switch_pitch`` | ROSCO's region 3: rated torque from this far above fine pitch (:func:`jaxrotor.control.loop_torque`) |
| ``F_LPFCornerFreq`` (``F_LPFType`` = 1) | ``filter_frequency`` | first-order filter only |
| ``PA_CornerFreq`` (``PA_Mode`` = 1) | ``actuator_frequency`` | ``PA_Mode`` = 0 (ROSCO's ideal actuator): ``actuator_frequency`` given, default 10 rad/s |
| ``VS_Rgn2K``, ``VS_RefSpd``, ``VS_RtTq``, ``VS_GenEff`` (%) | ``TorqueController`` $k$, rated speed, rated torque, efficiency | on the filtered generator speed, as ROSCO (``BaselineController.torque_on_filtered_speed``) |
| ``VS_ControlMode`` 1: ``VS_KP(1)``, ``VS_KI(1)``, ``VS_MinOMSpd``, ``VS_MinTq``, ``VS_ArSatTq`` | ``BaselineController.transitions`` (:class:`jaxrotor.control.TorqueTransitions`) | ROSCO's region 1 1/2 and 2 1/2 PIs and state machine; the gains with their sign flipped |
| ``VS_MaxRat`` | ``BaselineController.max_torque_rate`` | the applied torque a state that follows the command at most this fast (:mod:`jaxrotor.control._baseline`); absent: unlimited |
| ``VS_ConstPower`` 1: ``VS_RtPwr``, ``VS_MaxTq`` | ``BaselineController.rated_power``, ``max_torque`` | region 3 at constant power $P_r / (\eta\hat\omega)$ (:func:`jaxrotor.control.loop_torque`) |
| ``VS_ControlMode`` 2, 3, 4: ``VS_KP``, ``VS_KI``, ``VS_TSRopt``, ``VS_MinOMSpd``, ``VS_MinTq``, ``F_VSRefSpdCornerFreq``, ``WE_BladeRadius``, ``WE_GearboxRatio`` | ``BaselineController.tracking`` (:class:`jaxrotor.control.TorqueTracking`, reference ``"wind"``, ``"power"``, ``"torque"``) | TSR tracking; the gains with their sign flipped |
| ``PS_Mode`` 1-3: ``PS_BldPitchMin_N``, ``PS_WindSpeeds``, ``PS_BldPitchMin`` | ``PitchController.peak_shaving`` (:class:`jaxrotor.control.PeakShaving`) | the minimum pitch over the estimated wind (the controller uses the table the same way in all three modes) |
| ``SS_Mode`` 1: ``SS_VSGain``, ``SS_PCGain``, ``F_SSCornerFreq``, ``VS_RtPwr`` | ``BaselineController.setpoint_smoothing`` (:class:`jaxrotor.control.SetpointSmoothing`) | the two loops' references shifted apart |
| ``F_WECornerFreq`` (``WE_Mode`` 0) | ``BaselineController.wind_filter_frequency`` | the estimate: the hub wind low-passed twice |
| ``WE_Mode`` 1: ``WE_Gamma``, ``WE_Jtot``, ``WE_BladeRadius``, ``WE_RhoAir``, ``WE_GearboxRatio``, ``PerfFileName`` (its Cp table, ``PerfTableSize``) | ``BaselineController.wind_estimator`` (:class:`jaxrotor.control.WindSpeedEstimator`) | the immersion-and-invariance estimate from the rotor's torque balance |
| ``WE_Mode`` 2: ``WE_Jtot``, ``WE_BladeRadius``, ``WE_RhoAir``, ``WE_GearboxRatio``, ``WE_FOPoles_N``, ``WE_FOPoles_v``, ``WE_FOPoles``, ``PerfFileName``, ``VS_MinOMSpd``, ``PC_MinPit``, ``VS_RtTq`` | ``BaselineController.wind_estimator`` (:class:`jaxrotor.control.KalmanWindEstimator`) | the extended Kalman filter in continuous time, at ``read_discon``'s ``sample_time`` (ServoDyn's ``DT``; not given: 0.01 s, said in the warning) |

What the baseline controller does not have is refused or said, never dropped silently:
``PC_ControlMode`` 0 (no pitch control), ``VS_ControlMode`` 0, ``F_LPFType`` 2, a
derivative gain (``PC_GS_KD``, ``PC_GS_TF`` not zero), asymmetric rate limits and
``PA_Mode`` 2 are :class:`InputError`\ s; every other active mode
(set-point smoothing, pitch saturation, IPC, ...) are named in one :class:`ControlWarning`.

??? cite "References"

    - NREL, ROSCO v2.10 documentation, "ROSCO input file" (``DISCON.IN`` fields),
      https://rosco.readthedocs.io.
    - N. Abbas et al., "A reference open-source controller for fixed and floating offshore
      wind turbines", Wind Energy Science 7, 53-73, 2022, doi:10.5194/wes-7-53-2022.
"""

from __future__ import annotations

import os
import warnings
from pathlib import Path

import equinox as eqx
import numpy as np

from .. import _validate as check
from ..errors import ControlWarning
from ..turbine import TorqueController
from ._baseline import BaselineController, PitchController
from ._tracking import (DEFAULT_WIND_FILTER_FREQUENCY, TRACKING_REFERENCES, PeakShaving, SetpointSmoothing,
                        TorqueTracking, TorqueTransitions)
from ._kalman import KalmanWindEstimator
from ._wind_estimator import WindSpeedEstimator

#: modes of ROSCO that the baseline controller does not model, with what they do (named in
#: the warning when active, i.e. not 0)
UNMODELLED_MODES = {
    "IPC_ControlMode": "individual pitch control", "VS_FBP": "fixed-blade-pitch torque control",
    "Y_ControlMode": "yaw control", "PRC_Mode": "power reference tracking",
    "SU_Mode": "start-up", "SD_Mode": "shutdown",
    "Fl_Mode": "floating feedback", "TD_Mode": "tower damper", "TRA_Mode": "tower resonance avoidance",
    "Flp_Mode": "flap control", "OL_Mode": "open-loop control", "PF_Mode": "pitch faults",
    "AWC_Mode": "active wake control", "Ext_Mode": "an external controller", "ZMQ_Mode": "ZeroMQ",
    "CC_Mode": "cable control", "StC_Mode": "structural control", "F_NumNotchFilts": "notch filters",
}

DEFAULT_SAMPLE_TIME = 0.01
"""s: the controller's sampling period where :func:`read_discon` is not given one (ROSCO's
examples run at 0.005-0.025 s); it sets ``WE_Mode`` 2's measurement noise per unit time."""

DEFAULT_ACTUATOR_FREQUENCY = 10.0
"""rad/s: the pitch actuator's bandwidth where ``DISCON.IN`` has none (``PA_Mode`` 0),
well above the pitch loop's 0.6-1 rad/s."""


def read_discon_fields(path: str | os.PathLike) -> dict[str, tuple[int, list[str]]]:
    """The fields of a ``DISCON.IN``: name -> (1-based line number, the value tokens).

    Args:
        path: the file.

    Returns:
        The fields in file order (the first of a repeated name).

    Raises:
        InputError: the file does not exist or holds no ROSCO field.
    """
    p = Path(path)
    if not p.is_file():
        raise check.InputError(f"DISCON.IN: no such file {str(p)!r}")
    fields: dict[str, tuple[int, list[str]]] = {}
    for n, line in enumerate(p.read_text(errors="replace").splitlines(), start=1):
        value, sep, comment = line.partition("!")
        if not sep or not value.strip() or not comment.split():
            continue
        name = comment.split()[0]
        fields.setdefault(name, (n, value.split()))
    if not fields:
        raise check.InputError(f"{p}: not a ROSCO DISCON.IN (no line 'VALUE ! NAME - description')")
    return fields


class _Fields:
    """Typed access to the fields, every error naming the file, line, field and value."""

    def __init__(self, path):
        self.path = Path(path)
        self.fields = read_discon_fields(path)

    def _where(self, name):
        if name not in self.fields:
            raise check.InputError(f"{self.path}: the field {name} is missing (a ROSCO DISCON.IN has it)")
        return self.fields[name]

    def numbers(self, name: str, count: int | None = None) -> np.ndarray:
        line, tokens = self._where(name)
        values = [check.fortran_number(t.strip('"\'')) for t in tokens]
        if any(v is None for v in values):
            raise check.InputError(f"{self.path}:{line}: {name}: not a number, got {' '.join(tokens)!r}")
        values = np.array(values, float)
        if not np.all(np.isfinite(values)):
            raise check.InputError(f"{self.path}:{line}: {name}: must be finite, got {' '.join(tokens)!r}")
        if count is not None and values.size < count:
            raise check.InputError(f"{self.path}:{line}: {name}: {count} values expected, got {values.size} "
                                   f"({' '.join(tokens)!r})")
        return values if count is None else values[:count]

    def number(self, name: str) -> float:
        return float(self.numbers(name, 1)[0])

    def integer(self, name: str, default: int | None = None) -> int:
        if default is not None and name not in self.fields:
            return default
        v = self.number(name)
        if v != int(v):
            line, tokens = self._where(name)
            raise check.InputError(f"{self.path}:{line}: {name}: must be an integer, got {' '.join(tokens)!r}")
        return int(v)

    def require(self, name: str, ok: bool, why: str):
        """Refuse the field unless ``ok`` (a range check in the file's terms)."""
        if not ok:
            self.refuse(name, why)

    def refuse(self, name: str, why: str):
        line, tokens = self._where(name)
        raise check.InputError(f"{self.path}:{line}: {name} = {' '.join(tokens)}: {why}")


def read_discon(path: str | os.PathLike, *, slip: float = 1e-7,
                actuator_frequency: float = DEFAULT_ACTUATOR_FREQUENCY,
                sample_time: float | None = None) -> BaselineController:
    r"""The :class:`BaselineController` of a ROSCO ``DISCON.IN`` (module docstring's table).

    Args:
        path: the ``DISCON.IN``.
        slip: region 2 1/2 slip of the torque law, fraction (default: a sharp corner):
            ServoDyn's line, which only ``generator_torque`` of the law itself uses; the
            controller's region 2 1/2 is ROSCO's PI (``VS_ControlMode`` 1) or TSR tracking
            (2-4).
        actuator_frequency: the pitch actuator's bandwidth, rad/s, where the file has
            ``PA_Mode`` 0.
        sample_time: the controller's sampling period (ServoDyn's ``DT``), s, > 0: the time
            scale of ``WE_Mode`` 2's per-sample measurement noise
            (:class:`jaxrotor.control.KalmanWindEstimator`); None: 0.01 s
            (:data:`DEFAULT_SAMPLE_TIME`), said in the warning where the file has
            ``WE_Mode`` 2.

    Returns:
        The controller (torque law and gain-scheduled PI pitch control).

    Raises:
        InputError: a missing, non-numeric or inconsistent field, or a mode the baseline
            controller does not have (named with the file and line).

    Warns:
        ControlWarning: the modes replaced or not modelled, in one message.
    """
    if sample_time is not None:
        check.positive("read_discon", "sample_time", sample_time)
    f = _Fields(path)
    if f.integer("PC_ControlMode") != 1:
        f.refuse("PC_ControlMode", "only active PI pitch control (1) is read: without it, run a fixed pitch "
                                         "(--controller none --pitch DEG)")
    if f.integer("F_LPFType") != 1:
        f.refuse("F_LPFType", "only the first-order generator-speed filter (1) is modelled")
    n = f.integer("PC_GS_n")
    if n < 1:
        f.refuse("PC_GS_n", "at least one gain-schedule entry is needed")
    angles, kp, ki = f.numbers("PC_GS_angles", n), f.numbers("PC_GS_KP", n), f.numbers("PC_GS_KI", n)
    for name in ("PC_GS_KD", "PC_GS_TF"):
        if name in f.fields and np.any(f.numbers(name, n) != 0):
            f.refuse(name, "the baseline controller is a PI controller: a derivative term is not modelled")
    if np.any(np.diff(angles) <= 0):
        f.refuse("PC_GS_angles", "the gain schedule's pitch angles must increase")
    for name, gains in (("PC_GS_KP", kp), ("PC_GS_KI", ki)):
        if np.any(gains > 0):
            f.refuse(name, "ROSCO's pitch gains are negative (its speed error is reference - speed): a "
                                 "positive gain would pitch to stall")
    max_rate = f.number("PC_MaxRat")
    f.require("PC_MaxRat", max_rate > 0, "must be > 0 rad/s")
    if "PC_MinRat" in f.fields and not np.isclose(f.number("PC_MinRat"), -max_rate, rtol=1e-6):
        f.refuse("PC_MinRat", f"only symmetric pitch rate limits are modelled (PC_MaxRat = {max_rate:g} rad/s)")
    pa_mode = f.integer("PA_Mode", default=0)
    f.require("PA_Mode", pa_mode in (0, 1), "only a first-order pitch actuator (1) or none (0) is modelled")
    actuator = f.number("PA_CornerFreq") if pa_mode == 1 else actuator_frequency
    if pa_mode == 1:
        f.require("PA_CornerFreq", actuator > 0, "must be > 0 rad/s")
    fine = max(f.number("PC_FinePit"), f.number("PC_MinPit"))
    f.require("PC_MaxPit", f.number("PC_MaxPit") > fine,
              f"must be above the fine pitch max(PC_FinePit, PC_MinPit) = {fine:g} rad")
    f.require("PC_RefSpd", f.number("PC_RefSpd") > 0, "must be > 0 rad/s")
    f.require("F_LPFCornerFreq", f.number("F_LPFCornerFreq") > 0, "must be > 0 rad/s")
    switch = f.number("PC_Switch") if "PC_Switch" in f.fields else 0.01745
    if not switch > 0:
        f.refuse("PC_Switch", "must be > 0 rad (how far above fine pitch region 3's rated torque begins)")
    pitch = PitchController(
        reference_speed=f.number("PC_RefSpd"), schedule_pitch=angles, kp=-kp, ki=-ki, min_pitch=fine,
        max_pitch=f.number("PC_MaxPit"), max_rate=max_rate, filter_frequency=f.number("F_LPFCornerFreq"),
        actuator_frequency=actuator, switch_pitch=switch)

    notes = []
    vs_mode = f.integer("VS_ControlMode")
    if vs_mode == 0:
        f.refuse("VS_ControlMode", "no torque control: the baseline controller needs a torque law (1: k w^2)")
    f.require("VS_ControlMode", vs_mode in (1, 2, 3, 4), "not one of ROSCO's modes 0-4")
    # the torque PI of every mode (mode 1's transitions, 2-4's tracking: the first of VS_n gains)
    # and the floors the Kalman estimator's inputs take from the torque fields
    for name in ("VS_KP", "VS_KI"):
        f.require(name, f.number(name) <= 0, "ROSCO's torque gains are negative (its speed error is reference - "
                                             "speed)")
    for name in ("VS_MinOMSpd", "VS_MinTq"):
        f.require(name, f.number(name) >= 0, "must be >= 0")
    f.require("VS_RtTq", f.number("VS_RtTq") >= 0, "must be >= 0 N m")
    ps_mode = f.integer("PS_Mode", default=0)
    f.require("PS_Mode", ps_mode in (0, 1, 2, 3), "not one of ROSCO's modes 0-3")
    estimates = vs_mode == 2 or ps_mode > 0
    wind_frequency, estimator = DEFAULT_WIND_FILTER_FREQUENCY, None
    if estimates:
        wind_frequency = f.number("F_WECornerFreq")
        f.require("F_WECornerFreq", wind_frequency > 0, "must be > 0 rad/s")
        we_mode = f.integer("WE_Mode", default=0)
        f.require("WE_Mode", we_mode in (0, 1, 2), "not one of ROSCO's modes 0-2")
        if we_mode == 1:
            estimator = _immersion_invariance(f)
        elif we_mode == 2:
            if sample_time is None:
                notes.append(f"WE_Mode = 2 (ROSCO's Kalman wind-speed estimator): its measurement noise per sample taken "
                             f"at a {DEFAULT_SAMPLE_TIME:g} s sampling period (read_discon's sample_time: the "
                             f"simulation's DT)")
            estimator = _kalman_filter(f, DEFAULT_SAMPLE_TIME if sample_time is None else sample_time)
    tracking = transitions = None
    if vs_mode == 1:
        f.require("VS_ArSatTq", f.number("VS_ArSatTq") > 0, "must be > 0 N m (region 2 1/2's torque ceiling)")
        transitions = TorqueTransitions(kp=-f.number("VS_KP"), ki=-f.number("VS_KI"),
                                        min_speed=f.number("VS_MinOMSpd"), min_torque=f.number("VS_MinTq"),
                                        saturation_torque=f.number("VS_ArSatTq"))
    if vs_mode in (2, 3, 4):
        for name in ("F_VSRefSpdCornerFreq", "WE_BladeRadius", "WE_GearboxRatio") + (
                ("VS_TSRopt",) if vs_mode == 2 else ()):
            f.require(name, f.number(name) > 0, "must be > 0")
        if vs_mode in (3, 4):
            f.require("VS_Rgn2K", f.number("VS_Rgn2K") > 0, f"must be > 0 with VS_ControlMode = {vs_mode} (the "
                                                            "reference inverts k w^2)")
        tracking = TorqueTracking(
            TRACKING_REFERENCES[vs_mode - 2], kp=-f.number("VS_KP"), ki=-f.number("VS_KI"),
            tsr=f.number("VS_TSRopt") if "VS_TSRopt" in f.fields else 1.0, radius=f.number("WE_BladeRadius"),
            gearbox_ratio=f.number("WE_GearboxRatio"), min_speed=f.number("VS_MinOMSpd"),
            min_torque=f.number("VS_MinTq"), reference_frequency=f.number("F_VSRefSpdCornerFreq"))
    smoothing = None
    ss_mode = f.integer("SS_Mode", default=0)
    f.require("SS_Mode", ss_mode in (0, 1), "0 (none) or 1 (set-point smoothing)")
    if ss_mode == 1:
        for name in ("VS_RtPwr", "F_SSCornerFreq"):
            f.require(name, f.number(name) > 0, "must be > 0 with SS_Mode = 1")
        for name in ("SS_VSGain", "SS_PCGain"):
            f.require(name, f.number(name) >= 0, "must be >= 0")
        smoothing = SetpointSmoothing(f.number("VS_RtPwr"), torque_gain=f.number("SS_VSGain"),
                                      pitch_gain=f.number("SS_PCGain"), frequency=f.number("F_SSCornerFreq"))
    if ps_mode > 0:
        m = f.integer("PS_BldPitchMin_N")
        if m < 1:
            f.refuse("PS_BldPitchMin_N", "at least one entry is needed with PS_Mode > 0")
        winds = f.numbers("PS_WindSpeeds", m)
        if np.any(np.diff(winds) <= 0):
            f.refuse("PS_WindSpeeds", "the peak-shaving table's winds must increase")
        pitch = eqx.tree_at(lambda c: c.peak_shaving, pitch, PeakShaving(winds, f.numbers("PS_BldPitchMin", m)),
                            is_leaf=lambda x: x is None)
    const_power = f.integer("VS_ConstPower", default=0)
    f.require("VS_ConstPower", const_power in (0, 1), "0 (constant torque) or 1 (constant power) above rated")
    if const_power == 1:
        for name in ("VS_RtPwr", "VS_MaxTq"):
            f.require(name, f.number(name) > 0, "must be > 0 with VS_ConstPower = 1")
    if pa_mode == 0:
        notes.append(f"PA_Mode = 0 (an ideal actuator): a first-order actuator of {actuator:g} rad/s is used")
    max_torque_rate = None
    if "VS_MaxRat" in f.fields:
        max_torque_rate = f.number("VS_MaxRat")
        f.require("VS_MaxRat", max_torque_rate > 0, "must be > 0 N m/s")
    active = [f"{name} = {f.integer(name)} ({what})" for name, what in UNMODELLED_MODES.items()
              if name in f.fields and f.integer(name) != 0]
    if active:
        notes.append("not modelled: " + ", ".join(active))
    efficiency = f.number("VS_GenEff") / 100.0 if "VS_GenEff" in f.fields else 1.0
    if "VS_GenEff" in f.fields:
        f.require("VS_GenEff", 0 < efficiency <= 1, "must lie in (0, 100] %")
    f.require("VS_Rgn2K", f.number("VS_Rgn2K") >= 0, "must be >= 0 N m/(rad/s)^2")
    f.require("VS_RefSpd", f.number("VS_RefSpd") > 0, "must be > 0 rad/s")
    torque = TorqueController(region2_gain=f.number("VS_Rgn2K"), rated_generator_speed=f.number("VS_RefSpd"),
                              rated_generator_torque=f.number("VS_RtTq"), slip=slip,
                              generator_efficiency=efficiency)
    if notes:
        warnings.warn(f"{f.path}: " + "; ".join(notes), ControlWarning, stacklevel=2)
    power = dict(rated_power=f.number("VS_RtPwr"), max_torque=f.number("VS_MaxTq")) if const_power == 1 else {}
    return BaselineController(torque, pitch, tracking=tracking, wind_filter_frequency=wind_frequency,
                              setpoint_smoothing=smoothing, wind_estimator=estimator, max_torque_rate=max_torque_rate,
                              torque_on_filtered_speed=True, transitions=transitions, **power)


def _immersion_invariance(f: _Fields) -> WindSpeedEstimator:
    """ROSCO's ``WE_Mode`` 1 estimator: its ``WE_*`` fields and the Cp table of ``PerfFileName``
    (relative to the ``DISCON.IN``, as ROSCO resolves it), of ``PerfTableSize``."""
    f.require("WE_Gamma", f.number("WE_Gamma") > 0, "must be > 0 m/rad with WE_Mode = 1 (at 0 ROSCO's estimate "
                                                    "holds its start)")
    table = _estimator_table(f, 1)
    return WindSpeedEstimator(gamma=f.number("WE_Gamma"), **table)


def _kalman_filter(f: _Fields, sample_time: float) -> KalmanWindEstimator:
    """ROSCO's ``WE_Mode`` 2 estimator: the fields of ``WE_Mode`` 1 but ``WE_Gamma``, the pole
    schedule (``WE_FOPoles_N``, ``WE_FOPoles_v``, ``WE_FOPoles``) and the inputs' floors."""
    table = _estimator_table(f, 2)
    n = f.integer("WE_FOPoles_N")
    if n < 1:
        f.refuse("WE_FOPoles_N", "at least one pole is needed with WE_Mode = 2")
    winds, poles = f.numbers("WE_FOPoles_v", n), f.numbers("WE_FOPoles", n)
    if np.any(np.diff(winds) <= 0):
        f.refuse("WE_FOPoles_v", "the pole schedule's winds must increase")
    # (VS_MinOMSpd and VS_RtTq >= 0: read_discon has checked them)
    return KalmanWindEstimator(**table, pole_wind_speed=winds, poles=poles, sample_time=sample_time,
                               min_rotor_speed=0.25 * f.number("VS_MinOMSpd") / table["gearbox_ratio"],
                               min_pitch=f.number("PC_MinPit"), min_torque=1e-4 * f.number("VS_RtTq"))


def _estimator_table(f: _Fields, mode: int) -> dict:
    """The fields both estimators share: ``WE_Jtot``, ``WE_RhoAir``, ``WE_BladeRadius``,
    ``WE_GearboxRatio`` and the Cp table of ``PerfFileName`` (relative to the ``DISCON.IN``,
    as ROSCO resolves it), of ``PerfTableSize``; keyword arguments of the estimators."""
    for name in ("WE_Jtot", "WE_RhoAir", "WE_BladeRadius"):
        f.require(name, f.number(name) > 0, f"must be > 0 with WE_Mode = {mode}")
    f.require("WE_GearboxRatio", f.number("WE_GearboxRatio") >= 1, "must be >= 1")
    _, tokens = f._where("PerfFileName")
    name = tokens[0].strip('"\'') if tokens else ""
    table_path = Path(name) if Path(name).is_absolute() else f.path.parent / name
    if not name or not table_path.is_file():
        f.refuse("PerfFileName", f"the rotor performance file {table_path} is not found (WE_Mode = {mode} reads its "
                                 "Cp table)")
    table = read_rosco_performance(table_path)
    sizes = f.numbers("PerfTableSize", 2)
    found = (table["pitch_deg"].size, table["tsr"].size)
    f.require("PerfTableSize", tuple(int(v) for v in sizes) == found, f"the file {table_path} has {found[0]} pitch "
                                                                        f"angles and {found[1]} tip-speed ratios")
    return dict(inertia=f.number("WE_Jtot"), radius=f.number("WE_BladeRadius"), air_density=f.number("WE_RhoAir"),
                gearbox_ratio=f.number("WE_GearboxRatio"), pitch=np.deg2rad(table["pitch_deg"]), tsr=table["tsr"],
                power_coefficient=table["cp"].T)


def read_rosco_performance(path: str | os.PathLike) -> dict[str, np.ndarray]:
    """Read a ROSCO ``Cp_Ct_Cq.txt`` file.

    Args:
        path: the file.

    Returns:
        A dict: ``pitch_deg``, ``tsr``, ``wind_speed`` (vectors) and ``cp``, ``ct``,
        ``cq`` (matrices with TSR rows, pitch columns).

    Raises:
        InputError: a row that is not numbers, a table of the wrong shape or before the
            vectors, or a missing table (the message names the file and line).
    """
    path = Path(path)
    lines = path.read_text().splitlines()
    out: dict[str, np.ndarray] = {}
    keys = {"Pitch angle": "pitch_deg", "TSR": "tsr", "Wind speed": "wind_speed"}
    tables = {"Power": "cp", "Thrust": "ct", "Torque": "cq"}

    def numbers(i):
        try:
            return np.array([float(x) for x in lines[i].split()])
        except (ValueError, IndexError):
            raise check.InputError(f"{path}:{i + 1}: expected a row of numbers, got {lines[i]!r}" if i < len(lines)
                                   else f"{path}: file ends before line {i + 1}") from None

    i = 0
    while i < len(lines):
        line = lines[i]
        if line.startswith("#"):
            for key, name in keys.items():
                if key in line and name not in out:
                    out[name] = numbers(i + 1)
            for key, name in tables.items():
                if key in line and name not in out:
                    if "tsr" not in out or "pitch_deg" not in out:
                        raise check.InputError(f"{path}:{i + 1}: table {key!r} before the TSR and pitch vectors")
                    rows = [numbers(i + 2 + k) for k in range(out["tsr"].size)]
                    table = np.array(rows)
                    if table.shape != (out["tsr"].size, out["pitch_deg"].size):
                        raise check.InputError(f"{path}:{i + 1}: {key} table has shape {table.shape}, expected "
                                         f"({out['tsr'].size}, {out['pitch_deg'].size})")
                    out[name] = table
        i += 1
    missing = [n for n in (*keys.values(), *tables.values()) if n not in out]
    if missing:
        raise check.InputError(f"{path}: not a ROSCO performance file, missing {missing}")
    return out
