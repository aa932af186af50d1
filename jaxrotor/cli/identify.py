"""``jaxrotor identify``: which blade carries which fault, where and how large, from a
measured record (:func:`jaxrotor.analysis.identify`).

The flags are the declarations of :class:`jaxrotor.analysis.IdentifySettings`; the case
(wind, pitch, turbine, initial rotor speed) comes from the record's attributes, which
``jaxrotor simulate`` writes.
"""

from __future__ import annotations

import json
import os
import sys

from .._settings import Setting, add_argument, given
from ..analysis import identify_settings
from . import _common as c

HELP = ("identify a blade fault (ice, stiffness loss, pitch offset, point mass) from a measured record by gradient "
        "descent")

MEASURED = Setting("measured", str, "the measured record (netCDF with OpenFAST channel names)", metavar="MEASURED.nc",
                   key="", flag="")
SETTINGS = (*identify_settings(), c.JSON)


def add_arguments(parser) -> None:
    """Add the arguments of ``jaxrotor identify``: the record, the identification settings.

    Args:
        parser: the command's parser.
    """
    parser.add_argument("measured", metavar=MEASURED.metavar, help=MEASURED.help)
    for s in SETTINGS:
        add_argument(parser, s)


def extra_markdown_rows() -> list[str]:
    """The positional argument's row of the settings table.

    Returns:
        One Markdown table row.
    """
    return [f"| `{MEASURED.metavar}` | - | text | - | {MEASURED.help} (positional) |"]


def _pin_to_one_cpu() -> None:
    """Run the command again pinned to one CPU when it was started from the command line
    on several (:data:`jaxrotor.analysis.SINGLE_CPU_NOTE`: XLA's CPU runtime can deadlock
    on the vmapped forward-mode solves otherwise; JAX fixes its threads when it starts, so
    the process is replaced)."""
    if (not hasattr(os, "sched_setaffinity") or len(os.sched_getaffinity(0)) <= 1 or sys.argv[1:2] != ["identify"]
            or os.environ.get("JAXROTOR_PINNED") == "1"):
        return
    os.sched_setaffinity(0, {min(os.sched_getaffinity(0))})
    os.environ["JAXROTOR_PINNED"] = "1"
    sys.stdout.flush()
    os.execv(sys.executable, [sys.executable, "-m", "jaxrotor.cli", *sys.argv[1:]])


def run(args) -> int:
    """Identify the fault and print it (a table, or one JSON object with ``--json``).

    Args:
        args: the parsed arguments.

    Returns:
        The exit status: 0 when the identification converged, 1 when it did not.
    """
    from ..analysis import identify

    _pin_to_one_cpu()
    kw, sources = {}, {}
    for s in identify_settings():
        got = given(args, s.name)
        if got is not None:
            kw[s.name], sources[s.name] = got
    as_json = given(args, "json") is not None and given(args, "json")[0]
    res = identify(args.measured, sources=sources, **kw)
    if as_json:
        print(json.dumps(res.to_dict()))
        return 0 if res.converged else 1
    print(f"{res.fault} on blade {res.blade}{'' if res.element is None else f', element {res.element}'}: "
          f"{_magnitude(res)}")
    (a, b), (la, lb) = res.window_s, res.localisation_window_s or res.window_s
    located = "" if (la, lb) == (a, b) else f"; blade and element located on {la:g}-{lb:g} s"
    print(f"  fitted {','.join(res.signals)} on {a:g}-{b:g} s{located}")
    if res.inflow == "estimated":
        print("  inflow: the record's rotor-effective wind (torque balance), the mean fitted; each signal's residual "
              "whitened by an autoregressive model of the intact model's (innovations: "
              + ", ".join(f"{n} {v:.3g}" for n, v in zip(res.signals, res.noise_std)) + ")")
    if res.wind_speed is not None:
        print(f"  mean wind speed {res.wind_speed:.4g} m/s (+/- {res.crb['wind_speed']:.2g})")
    alone = "the noise alone" if res.inflow == "record" else "the noise and the unmodelled inflow"
    print(f"  cost {res.cost:.5g} ({alone}: ~{res.expected_cost:.5g}), {res.iterations} iterations, "
          f"{res.simulations} simulations with {res.jacobian_columns} tangents, {res.wall_s:.1f} s")
    for w in res.poorly_determined:
        combo = " ".join(f"{v:+.2f} x[{f'e{e}' if isinstance(e, int) else e}]" for e, v in w["combination"].items())
        print(f"  least determined combination: {combo} (std {w['std']:.3g})")
    print(f"  {'converged' if res.converged else 'NOT converged'}: {res.message}")
    return 0 if res.converged else 1


def _magnitude(res) -> str:
    """The identified magnitude and its Cramer-Rao bound, in words."""
    crb = res.crb
    if res.fault == "ice":
        return (f"mass factor {res.mass_factor:.4g} ({res.added_mass_kg:.4g} kg added, +/- {crb['added_mass_kg']:.2g}; "
                f"moment {res.mass_moment_kgm:.4g} kg m, +/- {crb['mass_moment_kgm']:.2g})")
    if res.fault == "point-mass":
        return (f"{res.added_mass_kg:.4g} kg (+/- {crb['added_mass_kg']:.2g}) at r = {res.radius_m:.4g} m "
                f"(+/- {crb['radius_m']:.2g}; moment {res.mass_moment_kgm:.4g} kg m, +/- {crb['mass_moment_kgm']:.2g})")
    if res.fault == "pitch-offset":
        return f"pitch offset {res.pitch_offset_deg:+.4g} deg (+/- {crb['pitch_offset_deg']:.2g})"
    return f"stiffness fraction {res.stiffness_fraction:.4g} (+/- {crb['stiffness_fraction']:.2g})"
