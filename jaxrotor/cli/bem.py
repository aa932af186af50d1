"""``jaxrotor bem``: steady BEM at one operating point (table or ``--json``)."""

from __future__ import annotations

import json

import numpy as np

from .._settings import Setting, value
from . import _common as c

HELP = "steady BEM at one operating point"

WIND_SPEED = c.CASE["wind_speed"].with_(default=10.0, help="free-stream wind speed (0: still air; the coefficients "
                                                           "are then undefined)")
RPM = c.CASE["rpm"].with_(default=13.44, help="rotor speed (0: parked; negative: turning backwards)")
PITCH = c.CASE["pitch"].with_(default=15.0)
SECTIONS = Setting("sections", bool, "also print the per-section solution", default=False, key="")
SETTINGS = (WIND_SPEED, RPM, PITCH, *c.TURBINE_SETTINGS, *c.BEM_SETTINGS, SECTIONS, c.JSON)


def add_arguments(parser) -> None:
    """Add the flags of ``jaxrotor bem``.

    Args:
        parser: the command's parser.
    """
    c.add_all(parser, SETTINGS)


def run(args) -> int:
    """Solve the BEM at the operating point and print the rotor loads (and sections).

    Args:
        args: the parsed arguments.

    Returns:
        The exit status, 0.
    """
    import warnings

    import jax

    from ..aero import SectionStatus, rotor_performance
    from ..errors import UndefinedCoefficientsWarning
    from ..turbine import OperatingPoint

    turbine = c.turbine(args)
    wind, rpm, pitch = value(args, WIND_SPEED), value(args, RPM), value(args, PITCH)
    options, solver = c.bem_options(args)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", UndefinedCoefficientsWarning)  # said in the output instead
        op = OperatingPoint.from_rpm_deg(wind, rpm, pitch)
    perf = jax.jit(lambda t, o: rotor_performance(t, o, options=options, solver=solver))(turbine, op)
    sec = perf.sections
    status = np.asarray(sec.status)
    notes = [f"section {i + 1}: {SectionStatus(int(k)).message}" for i, k in enumerate(status)
             if k != SectionStatus.successful]
    if wind == 0.0:
        notes.append("no wind: Cp, Ct, Cq and TSR are undefined (NaN)")
    mach = float(np.hypot(abs(rpm) * np.pi / 30 * float(turbine.rotor.tip_radius), wind)
                 / float(turbine.environment.speed_of_sound))
    if mach > 0.3:
        notes.append(f"tip Mach number {mach:.3g} > 0.3: beyond the incompressible polars")
    out = {
        "turbine": turbine.name, "wind_m_s": wind, "rotor_speed_rpm": rpm, "pitch_deg": pitch,
        "power_W": float(perf.power), "thrust_N": float(perf.thrust), "torque_Nm": float(perf.torque),
        "cp": float(perf.cp), "ct": float(perf.ct), "cq": float(perf.cq), "tsr": float(perf.tsr),
        "converged": bool(perf.converged), "warnings": notes,
    }
    if value(args, c.JSON):
        if value(args, SECTIONS):
            out["sections"] = {
                "radius_m": np.asarray(sec.radius).tolist(),
                "axial_induction": np.asarray(sec.axial_induction).tolist(),
                "tangential_induction": np.asarray(sec.tangential_induction).tolist(),
                "axial_induced_velocity_m_s": np.asarray(sec.axial_induced_velocity).tolist(),
                "tangential_induced_velocity_m_s": np.asarray(sec.tangential_induced_velocity).tolist(),
                "inflow_angle_deg": np.degrees(np.asarray(sec.inflow_angle)).tolist(),
                "angle_of_attack_deg": np.degrees(np.asarray(sec.angle_of_attack)).tolist(),
                "cl": np.asarray(sec.cl).tolist(),
                "cd": np.asarray(sec.cd).tolist(),
                "normal_load_N_m": np.asarray(sec.normal_load).tolist(),
                "tangential_load_N_m": np.asarray(sec.tangential_load).tolist(),
                "status": [SectionStatus(int(k)).name for k in status],
            }
        print(json.dumps(out))
        return 0
    print(f"{turbine.name}: steady BEM ({value(args, c.INDUCTION_SOLVER)}, polars {value(args, c.POLARS)})")
    print(f"  wind {wind:g} m/s, rotor {rpm:g} rpm, pitch {pitch:g} deg")
    rows = [("power", out["power_W"] / 1e3, "kW"), ("thrust", out["thrust_N"] / 1e3, "kN"),
            ("torque", out["torque_Nm"] / 1e3, "kN m"), ("Cp", out["cp"], "-"), ("Ct", out["ct"], "-"),
            ("Cq", out["cq"], "-"), ("TSR", out["tsr"], "-")]
    for name, v, unit in rows:
        print(f"  {name:<8}{v:>14.6g}  {unit}")
    print(f"  converged: {out['converged']}")
    for note in notes:
        print(f"  warning: {note}")
    if value(args, SECTIONS):
        print(f"\n  {'r (m)':>8} {'a':>9} {'a_t':>9} {'u (m/s)':>8} {'v (m/s)':>8} {'phi':>8} {'alpha':>8} "
              f"{'Cl':>8} {'Cd':>8} {'Fn (N/m)':>10} {'Ft (N/m)':>10}")
        for k in range(sec.radius.shape[0]):
            print(f"  {float(sec.radius[k]):8.3f} {float(sec.axial_induction[k]):9.5f} "
                  f"{float(sec.tangential_induction[k]):9.5f} {float(sec.axial_induced_velocity[k]):8.3f} "
                  f"{float(sec.tangential_induced_velocity[k]):8.3f} {np.degrees(float(sec.inflow_angle[k])):8.3f} "
                  f"{np.degrees(float(sec.angle_of_attack[k])):8.3f} {float(sec.cl[k]):8.4f} {float(sec.cd[k]):8.4f} "
                  f"{float(sec.normal_load[k]):10.2f} {float(sec.tangential_load[k]):10.2f}")
    return 0
