"""``jaxrotor simulate``: the coupled aeroelastic time simulation (the main job).

Every setting of :class:`jaxrotor.system.Case` is a flag (generated from its
declaration); ``--case FILE`` reads a TOML case first and the flags override it. Writes a
netCDF file with OpenFAST channel names and a PNG of time series and amplitude spectra,
and prints a summary over the last 30 s (or half the run), with the validity warnings.
"""

from __future__ import annotations

import json
import time
import warnings
from pathlib import Path

import numpy as np

from .._settings import Setting, add_argument, given, value
from . import _common as c

HELP = "coupled aeroelastic time simulation (the main job)"
READS_TOML = True

CASE_FILE = Setting("case", str, "TOML case file (flags override it)", metavar="FILE", key="")
PLOT = Setting("plot", bool, "write the PNG of time series and spectra", default=True, key="")
PROGRESS = Setting("progress", bool, "show a progress bar", default=True, key="")
SETTINGS = (CASE_FILE, *c.CASE.values(), PLOT, PROGRESS, c.JSON)


def add_arguments(parser) -> None:
    """Add the flags of ``jaxrotor simulate``: the case settings, the fault flags, the outputs.

    Args:
        parser: the command's parser.
    """
    from ..system import FAULT_FLAGS

    for s in SETTINGS:
        add_argument(parser, s)
    for kind, (flag, metavar, _, text) in FAULT_FLAGS.items():
        parser.add_argument(flag, dest=f"fault_{kind}", action="append", metavar=metavar, help=_help(kind, text))


def extra_markdown_rows() -> list[str]:
    """The fault flags' rows of the settings table (faults are ``[[faults]]`` tables in TOML).

    Returns:
        One Markdown table row per fault flag.
    """
    from .._settings import settings_of
    from ..system import FAULT_FLAGS, FaultSetting

    units = {s.name: s.unit for s in settings_of(FaultSetting)}
    rows = []
    for kind, (flag, metavar, _, text) in FAULT_FLAGS.items():
        keys = FaultSetting.KEYS[kind]
        unit = ", ".join(units[k] for k in keys if units[k]) or "-"
        valid = "1-based blade and element" if "element" in keys else "1-based blade"
        rows.append(f"| `{flag} {metavar}` | `[[faults]] kind = \"{kind}\"` | {unit} | {valid} | - | "
                    f"{_help(kind, text)} |")
    return rows


def _help(kind: str, text: str) -> str:
    """A fault flag's help: every fault flag repeats, but a run has one break."""
    return text if kind == "break" else f"{text}; repeatable"


def case_from_args(args):
    """The :class:`jaxrotor.system.Case` of the command line.

    The TOML file (``--case``) if given, overridden by the flags, with the source of each
    value recorded for the messages.

    Args:
        args: the parsed arguments.

    Returns:
        The validated case.

    Raises:
        InputError: an invalid case file or setting.
    """
    from ..system import FAULT_FLAGS, Case, fault_from_text, read_case

    case = read_case(value(args, CASE_FILE)) if given(args, "case") else Case()
    for s in c.CASE.values():
        got = given(args, s.name)
        if got is not None:
            setattr(case, s.name, got[0])
            case.sources[s.name] = got[1]
    faults = list(case.faults)
    for kind, (flag, *_) in FAULT_FLAGS.items():
        faults += [fault_from_text(kind, text, flag) for text in getattr(args, f"fault_{kind}") or []]
    case.faults = tuple(faults)
    return case.validate()


def run(args) -> int:
    """Build the case's system, integrate it, write the files and print the summary.

    Args:
        args: the parsed arguments.

    Returns:
        The exit status, 0.
    """
    import jax

    from ..errors import ValidityWarning
    from ..plots import plot_simulation
    from ..system import (
        add_sensor_noise,
        channel_names,
        resolve_noise,
        simulate,
        summary,
        system_from_case,
        to_dataset,
        write_netcdf,
    )

    case = case_from_args(args)
    turbine = c.turbine(args, fst=case.fst, polars=case.polars)
    as_json = value(args, c.JSON)
    t_start = time.perf_counter()
    if case.controller != "none" and not as_json:
        print(f"tuning the {case.controller} controller on {turbine.name}'s Cp surface ...", flush=True)
    system, y0, solver = system_from_case(case, turbine)
    if case.noise is not None:  # before the run: a typo must not cost the run
        resolve_noise(case.noise, channel_names(system), owner=case.source("noise"))
    if not as_json:
        pitch = (f"pitch {case.pitch:g} deg" if case.controller == "none" else
                 f"{case.controller} controller from pitch {np.degrees(float(system.pitch.pitch[0])):.3g} deg")
        print(f"{turbine.name}: {case.t_final:g} s, {case.structural_model} structure "
              f"({system.n_dof} DOF per blade), wind {case.wind_speed:g} m/s, {pitch}")
    sim = simulate(system, case.t_final, y0, dt_save=case.dt_save, solver=solver, rtol=case.rtol, atol=case.atol,
                   max_steps=case.max_steps, progress=not as_json and value(args, PROGRESS))
    jax.block_until_ready(sim.states.rotor_speed)
    wall = time.perf_counter() - t_start
    with warnings.catch_warnings():  # the validity notes are printed with the summary instead
        warnings.simplefilter("ignore", ValidityWarning)
        ds = to_dataset(system, sim, attrs={k: v for k, v in vars(case).items() if isinstance(v, (int, float, str))})
    if case.noise is not None:  # the written channels are the measurement; the summary is of them too
        ds = add_sensor_noise(ds, case.noise, case.noise_seed, owner=case.source("noise"))
    out = Path(case.output)
    nc = write_netcdf(ds, out.with_suffix(".nc"))
    png = plot_simulation(ds, out.with_suffix(".png"), title=f"{turbine.name}") if value(args, PLOT) else None
    stats = summary(ds, window_s=min(30.0, case.t_final / 2))
    stats.update({"wall_s": wall, "num_steps": int(sim.stats["num_steps"]), "output": str(nc),
                  "plot": str(png) if png else None})
    if as_json:
        print(json.dumps(stats))
        return 0
    t_a, t_b = stats["window_s"]
    print(f"\n  statistics over t = {t_a:g}-{t_b:g} s (blade 1 deflections):")
    rows = [("rotor speed mean", stats["rotor_speed_rpm_mean"], "rpm"),
            ("OoP tip deflection mean", stats["oop_tip_defl_m_mean"], "m"),
            ("OoP tip deflection p2p", stats["oop_tip_defl_m_p2p"], "m"),
            ("IP tip deflection mean", stats["ip_tip_defl_m_mean"], "m"),
            ("IP tip deflection p2p", stats["ip_tip_defl_m_p2p"], "m"),
            ("rotor torque mean", stats["rot_torque_Nm_mean"] / 1e3, "kN m"),
            ("rotor thrust mean", stats["rot_thrust_N_mean"] / 1e3, "kN"),
            ("generator power mean", stats["gen_power_W_mean"] / 1e3, "kW"),
            ("blade 1 pitch mean", stats["pitch_deg_mean"], "deg")]
    if "gen_voltage_V_mean" in stats:
        rows += [("generator voltage mean", stats["gen_voltage_V_mean"], "V"),
                 ("generator current mean", stats["gen_current_A_mean"], "A")]
    for name, v, unit in rows:
        print(f"  {name:<26}{v:>12.5g}  {unit}")
    for note in stats["validity_warnings"]:
        print(f"  warning: {note}")
    print(f"  wall time {wall:.1f} s (incl. compile), {stats['num_steps']} solver steps")
    print(f"  wrote {nc}" + (f" and {png}" if png else ""))
    return 0
