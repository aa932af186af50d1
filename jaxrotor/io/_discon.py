r"""Write a :class:`jaxrotor.control.BaselineController` as a ROSCO ``DISCON.IN``.

The inverse of :func:`jaxrotor.control.read_discon` over the fields of its table (its module
docstring): jaxrotor's tuned (or read) gains, filters, limits and modes go into a copy of a
template ``DISCON.IN`` (one of ROSCO's examples, say), every other line of which is kept, so
that ROSCO's compiled controller (through OpenFAST's ServoDyn, ``PCMode``/``VSContrl`` 5, or
its toolbox's ``ControllerInterface``) runs what jaxrotor simulates. Written as ROSCO reads
them: speeds on the high-speed shaft in rad/s, angles in rad, the PI gains with their sign
flipped (ROSCO's error is $\omega_{ref} - \omega$), the generator efficiency in percent.

What is set, beyond the table's fields:

- the modes jaxrotor does not model (``UNMODELLED_MODES`` of ``read_discon``: IPC,
  start-up, shutdown, floating feedback, ...) are switched off where the template has them;
- ``PC_ControlMode`` 1, ``F_LPFType`` 1, no derivative term (``PC_GS_KD``, ``PC_GS_TF`` 0),
  ``PC_MinPit`` = ``PC_FinePit``, symmetric pitch rates; the actuator ``PA_Mode`` 1 at the
  controller's ``actuator_frequency`` (ROSCO's first-order filter, what jaxrotor has);
- ROSCO's torque law acts on the filtered generator speed: a controller on the measured
  speed (``torque_on_filtered_speed`` False, jaxrotor's tuned one, ServoDyn's law) runs on
  the filtered one in ROSCO, and reads back so;
- ROSCO always holds region 3's torque from ``PC_Switch`` above fine pitch: a controller
  without a ``switch_pitch`` (jaxrotor's tuned one) keeps the template's ``PC_Switch``, and
  :func:`jaxrotor.control.read_discon` reads it back as the switch ROSCO will use;
- ``VS_MaxRat``: the controller's ``max_torque_rate``, or $10^{12}$ N m/s where it has none
  (unlimited; ROSCO has no "off"); ``VS_MaxTq``: the constant-power ceiling, or the rated
  torque with constant torque above rated (the most the law asks for);
- ROSCO's region 2 1/2 (``VS_ControlMode`` 1) is a PI; a controller with jaxrotor's
  slip-based region 2 1/2 (the tuned ``k w^2`` law, no ``transitions``) has no ROSCO
  equivalent: give ``transitions`` (its gains, e.g. the TSR-tracking PI's tuning, which
  ROSCO's toolbox uses for both) or the writer refuses it;
- with a wind-speed estimator (``WE_Mode`` 1 or 2) its $C_p$ table is written beside the
  file as ROSCO's performance file (``PerfFileName``, ``PerfTableSize``).

``fields`` sets any other field by name as it is (``{"LoggingLevel": 0}``).
"""

from __future__ import annotations

import os
import re
from pathlib import Path

import numpy as np

from .. import _validate as check
from ..aero import CpSurface
from ..control import (TRACKING_REFERENCES, UNMODELLED_MODES, BaselineController, KalmanWindEstimator,
                       TorqueTransitions)
from ._performance import write_rosco_performance

UNLIMITED_TORQUE_RATE = 1e12
"""N m/s: ``VS_MaxRat`` written for a controller without a torque rate limit."""


def set_discon_fields(text: str, values: dict) -> str:
    """A ``DISCON.IN`` text with the value part of each named field's line replaced: numbers
    and arrays written with 17 significant digits, a string as it is (quote a file name
    yourself), ``None`` removes the line.

    Raises:
        InputError: a field the text does not have.
    """
    for name, value in values.items():
        pattern = re.compile(rf"^[^!\n]*(!\s*{re.escape(name)}\b[^\n]*)\n", re.M)
        if not pattern.search(text):
            raise check.InputError(f"write_discon: the template has no field {name!r}")
        if value is None:
            text = pattern.sub("", text, count=1)
        else:
            tokens = value if isinstance(value, str) else " ".join(f"{v:.17g}" for v in np.atleast_1d(value))
            text = pattern.sub(lambda m: f"{tokens}   {m.group(1)}\n", text, count=1)
    return text


def discon_values(controller: BaselineController, *, transitions: TorqueTransitions | None = None) -> dict:
    """The ``DISCON.IN`` fields of a controller (module docstring), name -> value, without
    the performance file's.

    Args:
        controller: the controller.
        transitions: ROSCO's region 1 1/2 and 2 1/2 PI for a ``k w^2`` controller that has
            none (``controller.transitions`` is used where it is set).

    Raises:
        InputError: a ``k w^2`` controller without transitions.
    """
    c, p, t = controller, controller.pitch, controller.torque
    n = int(np.size(p.kp))
    num = lambda v: np.asarray(v, float)  # noqa: E731
    values = {"PC_ControlMode": 1, "F_LPFType": 1, "PC_GS_n": n, "PC_GS_angles": num(p.schedule_pitch),
              "PC_GS_KP": -num(p.kp), "PC_GS_KI": -num(p.ki), "PC_GS_KD": np.zeros(n), "PC_GS_TF": np.zeros(n),
              "PC_RefSpd": num(p.reference_speed), "PC_FinePit": num(p.min_pitch), "PC_MinPit": num(p.min_pitch),
              "PC_MaxPit": num(p.max_pitch), "PC_MaxRat": num(p.max_rate), "PC_MinRat": -num(p.max_rate),
              "F_LPFCornerFreq": num(p.filter_frequency), "PA_Mode": 1,
              "PA_CornerFreq": num(p.actuator_frequency),
              "VS_Rgn2K": num(t.region2_gain), "VS_RefSpd": num(t.rated_generator_speed),
              "VS_RtTq": num(t.rated_generator_torque), "VS_GenEff": 100 * num(t.generator_efficiency),
              "VS_MaxRat": UNLIMITED_TORQUE_RATE if c.max_torque_rate is None else num(c.max_torque_rate),
              "WE_Mode": 0, "SS_Mode": 0, "PS_Mode": 0}
    if p.switch_pitch is not None:
        values["PC_Switch"] = num(p.switch_pitch)
    rated_power = t.rated_generator_torque * t.rated_generator_speed * t.generator_efficiency
    if c.rated_power is not None:
        values.update({"VS_ConstPower": 1, "VS_RtPwr": num(c.rated_power), "VS_MaxTq": num(c.max_torque)})
    else:
        values.update({"VS_ConstPower": 0, "VS_RtPwr": num(rated_power), "VS_MaxTq": num(t.rated_generator_torque)})
    if c.tracking is not None:
        tr = c.tracking
        values.update({"VS_ControlMode": 2 + TRACKING_REFERENCES.index(tr.reference), "VS_KP": -num(tr.kp),
                       "VS_KI": -num(tr.ki), "VS_TSRopt": num(tr.tsr), "WE_BladeRadius": num(tr.radius),
                       "WE_GearboxRatio": num(tr.gearbox_ratio), "VS_MinOMSpd": num(tr.min_speed),
                       "VS_MinTq": num(tr.min_torque), "F_VSRefSpdCornerFreq": num(tr.reference_frequency)})
    else:
        tt = c.transitions if c.transitions is not None else transitions
        if tt is None:
            raise check.InputError(
                "write_discon: the controller's region 2 1/2 is jaxrotor's slip-based k w^2 law, which ROSCO does not "
                "have (its VS_ControlMode 1 is a PI there): pass transitions=TorqueTransitions(...) (e.g. the "
                "TSR-tracking PI's tuning, as ROSCO's toolbox uses for both)")
        values.update({"VS_ControlMode": 1, "VS_KP": -num(tt.kp), "VS_KI": -num(tt.ki),
                       "VS_MinOMSpd": num(tt.min_speed), "VS_MinTq": num(tt.min_torque),
                       "VS_ArSatTq": num(tt.saturation_torque)})
    values["F_WECornerFreq"] = num(c.wind_filter_frequency)
    if c.setpoint_smoothing is not None:
        ss = c.setpoint_smoothing
        values.update({"SS_Mode": 1, "SS_VSGain": num(ss.torque_gain), "SS_PCGain": num(ss.pitch_gain),
                       "F_SSCornerFreq": num(ss.frequency), "VS_RtPwr": num(ss.rated_power)})
    if p.peak_shaving is not None:
        table = p.peak_shaving
        values.update({"PS_Mode": 1, "PS_BldPitchMin_N": int(np.size(table.wind_speed)),
                       "PS_WindSpeeds": num(table.wind_speed), "PS_BldPitchMin": num(table.min_pitch)})
    est = c.wind_estimator
    if est is not None:
        values.update({"WE_Mode": 2 if isinstance(est, KalmanWindEstimator) else 1, "WE_Jtot": num(est.inertia),
                       "WE_RhoAir": num(est.air_density), "WE_BladeRadius": num(est.radius),
                       "WE_GearboxRatio": num(est.gearbox_ratio),
                       "PerfTableSize": [int(np.size(est.pitch)), int(np.size(est.tsr))]})
        if isinstance(est, KalmanWindEstimator):
            values.update({"WE_FOPoles_N": int(np.size(est.poles)), "WE_FOPoles_v": num(est.pole_wind_speed),
                           "WE_FOPoles": num(est.poles)})
        else:
            values["WE_Gamma"] = num(est.gamma)
    return values


def write_discon(path: str | os.PathLike, controller: BaselineController, template: str | os.PathLike, *,
                 transitions: TorqueTransitions | None = None, fields: dict | None = None,
                 performance_file: str = "Cp_Ct_Cq.txt") -> Path:
    """Write ``controller`` as a ROSCO ``DISCON.IN`` from ``template`` (module docstring).

    Args:
        path: the file to write.
        controller: the :class:`jaxrotor.control.BaselineController`.
        template: an existing ``DISCON.IN`` whose other lines are kept.
        transitions: ROSCO's region 2 1/2 PI for a ``k w^2`` controller without one.
        fields: other fields to set, name -> value (numbers, arrays or a string as is).
        performance_file: the performance file's name, beside ``path``, written where the
            controller has a wind-speed estimator.

    Returns:
        The path.

    Raises:
        InputError: the template does not exist or lacks a field; a ``k w^2`` controller
            without transitions.
    """
    template = Path(template)
    if not template.is_file():
        raise check.InputError(f"write_discon.template: no such file {str(template)!r}")
    text = template.read_text(errors="replace")
    values = {name: 0 for name in UNMODELLED_MODES if re.search(rf"!\s*{re.escape(name)}\b", text)}
    values.update(discon_values(controller, transitions=transitions))
    path = Path(path)
    est = controller.wind_estimator
    if est is not None:
        table = np.asarray(est.power_coefficient).T  # ROSCO's rows are the TSR
        write_rosco_performance(CpSurface(tsr=np.asarray(est.tsr), pitch=np.asarray(est.pitch),
                                          wind_speed=np.asarray(10.0), cp=table, ct=np.zeros_like(table),
                                          cq=np.zeros_like(table), converged=np.ones_like(table, bool)),
                                path.parent / performance_file)
        values["PerfFileName"] = f'"{performance_file}"'
    values.update(fields or {})
    path.write_text(set_discon_fields(text, values))
    return path
