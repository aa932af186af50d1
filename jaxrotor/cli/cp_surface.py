"""``jaxrotor cp-surface``: Cp/Ct/Cq over a TSR x pitch grid, its files and plot."""

from __future__ import annotations

import time
from pathlib import Path

import numpy as np

from .._settings import Setting, value
from . import _common as c

HELP = "Cp/Ct/Cq surface over TSR x pitch"

TSR_GRID = Setting("tsr_grid", list, "tip-speed-ratio grid, start:stop:count or a comma list", default="2:14:50",
                   minimum=0.0, maximum=50.0, flag_aliases=("--tsr",), metavar="START:STOP:COUNT", key="")
PITCH_GRID = Setting("pitch_grid", list, "pitch grid, start:stop:count or a comma list", "deg", default="-2:30:50",
                     minimum=-90.0, maximum=90.0, flag_aliases=("--pitch",), metavar="START:STOP:COUNT", key="")
WIND_SPEED = c.CASE["wind_speed"].with_(default=10.0, minimum=0.0, exclusive_minimum=True,
                                        help="wind speed (sets only the scale: the coefficients depend on TSR and pitch)")
OUTPUT = c.CASE["output"].with_(default="out/cp_surface", help="output path stem (.csv or .nc, .png)")
FORMAT = Setting("format", str, "table format", default="csv", choices=("csv", "netcdf"), key="")
ROSCO = Setting("rosco", bool, "also write ROSCO's Cp_Ct_Cq.txt next to the output", default=False, key="")
REFINE = Setting("refine", bool, "polish the best grid point by BFGS through the BEM", default=True,
                 flag_aliases=("--no-refine",), key="")
SETTINGS = (TSR_GRID, PITCH_GRID, WIND_SPEED, *c.TURBINE_SETTINGS, *c.BEM_SETTINGS, OUTPUT, FORMAT, ROSCO, REFINE)


def add_arguments(parser) -> None:
    """Add the flags of ``jaxrotor cp-surface``.

    Args:
        parser: the command's parser.
    """
    c.add_all(parser, SETTINGS)


def _grid(args, setting: Setting) -> np.ndarray:
    got = value(args, setting)
    if isinstance(got, str):  # the default, as text
        got = setting.parse_text(got, setting.cli_flag)
    return np.asarray(got, float)


def run(args) -> int:
    """Compute the surface, write the table, the plot and (``--rosco``) ROSCO's file.

    Args:
        args: the parsed arguments.

    Returns:
        The exit status, 0.
    """
    import jax

    from ..aero import cp_surface, optimum_cp
    from ..io import surface_to_dataset, write_rosco_performance, write_surface_csv
    from ..plots import plot_cp_surface

    turbine = c.turbine(args)
    tsr = _grid(args, TSR_GRID)
    pitch = np.radians(_grid(args, PITCH_GRID))
    options, solver = c.bem_options(args)
    wind = value(args, WIND_SPEED)
    t0 = time.perf_counter()
    surf = jax.jit(lambda t, x, p: cp_surface(t, x, p, wind_speed=wind, options=options, solver=solver))(
        turbine, tsr, pitch)
    surf.cp.block_until_ready()
    wall = time.perf_counter() - t0
    best = optimum_cp(turbine, surf, refine=value(args, REFINE), options=options, solver=solver)
    out = Path(value(args, OUTPUT))
    out.parent.mkdir(parents=True, exist_ok=True)
    files = []
    if value(args, FORMAT) == "csv":
        files.append(write_surface_csv(surf, out.with_suffix(".csv")))
    else:
        path = out.with_suffix(".nc")
        surface_to_dataset(surf, turbine.name).to_netcdf(path, engine="scipy")
        files.append(path)
    files.append(plot_cp_surface(surf, out.with_suffix(".png"), title=f"{turbine.name}: power coefficient"))
    if value(args, ROSCO):
        files.append(write_rosco_performance(surf, out.parent / "Cp_Ct_Cq.txt", turbine.name))
    n_bad = int(np.size(surf.converged) - np.count_nonzero(np.asarray(surf.converged)))
    print(f"{turbine.name}: Cp surface {tsr.size} TSR x {pitch.size} pitch in {wall:.2f} s (incl. compile), "
          f"{n_bad} unconverged points")
    print(f"  Cp max {float(best.cp):.5f} at TSR {float(best.tsr):.3f}, pitch {np.degrees(float(best.pitch)):.3f} deg "
          f"(Ct {float(best.ct):.3f})")
    for f in files:
        print(f"  wrote {f}")
    return 0
