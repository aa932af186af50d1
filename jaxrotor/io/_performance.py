"""Rotor performance tables on disk: CSV, netCDF (via xarray) and ROSCO's ``Cp_Ct_Cq.txt``.

ROSCO's format (``ROSCO_toolbox.utilities.write_rotor_performance``; read by its
``load_from_txt``, which looks for the keywords ``Pitch angle``, ``TSR``, ``Wind speed``,
``Power``, ``Thrust`` and ``Torque``): pitch in degrees across the columns, TSR down
the rows, one wind speed, then the Cp, Ct and Cq matrices (rows = TSR).
"""

from __future__ import annotations

import datetime
import os
from pathlib import Path

import numpy as np

from .._validate import InputError
from ..aero import CpSurface


def surface_to_dataset(surface: CpSurface, turbine_name: str = ""):
    """A Cp surface as an ``xarray.Dataset``.

    Args:
        surface: the :class:`jaxrotor.aero.CpSurface`.
        turbine_name: stored as the ``turbine`` attribute.

    Returns:
        The dataset, with coordinates ``tsr`` (-) and ``pitch`` (deg) and variables
        ``cp``, ``ct``, ``cq``, ``converged`` (0/1).
    """
    import xarray as xr

    coords = {
        "tsr": ("tsr", np.asarray(surface.tsr), {"long_name": "tip-speed ratio", "units": "-"}),
        "pitch": ("pitch", np.degrees(np.asarray(surface.pitch)), {"long_name": "blade pitch", "units": "deg"}),
    }
    dims = ("tsr", "pitch")
    data = {
        "cp": (dims, np.asarray(surface.cp), {"long_name": "power coefficient", "units": "-"}),
        "ct": (dims, np.asarray(surface.ct), {"long_name": "thrust coefficient", "units": "-"}),
        "cq": (dims, np.asarray(surface.cq), {"long_name": "torque coefficient", "units": "-"}),
        "converged": (dims, np.asarray(surface.converged).astype(np.int8), {"long_name": "BEM converged"}),
    }
    return xr.Dataset(
        data,
        coords=coords,
        attrs={"turbine": turbine_name, "wind_speed_m_s": float(surface.wind_speed), "source": "jaxrotor steady BEM"},
    )


def write_surface_csv(surface: CpSurface, path: str | os.PathLike) -> Path:
    """Write a Cp surface as a long-format CSV.

    One row per (TSR, pitch) with ``tsr, pitch_deg, cp, ct, cq, converged``.

    Args:
        surface: the :class:`jaxrotor.aero.CpSurface`.
        path: the file.

    Returns:
        The path.
    """
    path = Path(path)
    tsr, pitch = np.meshgrid(np.asarray(surface.tsr), np.degrees(np.asarray(surface.pitch)), indexing="ij")
    table = np.column_stack(
        [tsr.ravel(), pitch.ravel(), np.asarray(surface.cp).ravel(), np.asarray(surface.ct).ravel(),
         np.asarray(surface.cq).ravel(), np.asarray(surface.converged).ravel().astype(int)]
    )
    np.savetxt(path, table, delimiter=",", header="tsr,pitch_deg,cp,ct,cq,converged", comments="",
               fmt=["%.6f", "%.6f", "%.9g", "%.9g", "%.9g", "%d"])
    return path


def _row(values) -> str:
    return "   ".join(f"{v:.6f}" for v in values) + "   \n"


def write_rosco_performance(surface: CpSurface, path: str | os.PathLike, turbine_name: str = "jaxrotor") -> Path:
    """Write ROSCO's ``Cp_Ct_Cq.txt`` rotor-performance file (module docstring).

    Args:
        surface: the :class:`jaxrotor.aero.CpSurface`.
        path: the file.
        turbine_name: named in the header.

    Returns:
        The path.
    """
    path = Path(path)
    date = datetime.date.today().strftime("%b-%d-%y")
    with path.open("w") as f:
        f.write(f"# ----- Rotor performance tables for the {turbine_name} wind turbine ----- \n")
        f.write(f"# ------------ Written on {date} using jaxrotor ------------ \n\n")
        f.write(f"# Pitch angle vector, {surface.pitch.shape[0]} entries - x axis (matrix columns) (deg)\n")
        f.write(_row(np.degrees(np.asarray(surface.pitch))))
        f.write(f"# TSR vector, {surface.tsr.shape[0]} entries - y axis (matrix rows) (-)\n")
        f.write(_row(np.asarray(surface.tsr)))
        f.write("# Wind speed vector - z axis (m/s)\n")
        f.write(_row([float(surface.wind_speed)]))
        f.write("\n")
        for title, table in (("Power coefficient", surface.cp), ("Thrust coefficient", surface.ct),
                             ("Torque coefficient", surface.cq)):
            f.write(f"# {title}\n\n")
            for row in np.asarray(table):
                f.write(_row(row))
            f.write("\n\n")
    return path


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
            raise InputError(f"{path}:{i + 1}: expected a row of numbers, got {lines[i]!r}" if i < len(lines)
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
                        raise InputError(f"{path}:{i + 1}: table {key!r} before the TSR and pitch vectors")
                    rows = [numbers(i + 2 + k) for k in range(out["tsr"].size)]
                    table = np.array(rows)
                    if table.shape != (out["tsr"].size, out["pitch_deg"].size):
                        raise InputError(f"{path}:{i + 1}: {key} table has shape {table.shape}, expected "
                                         f"({out['tsr'].size}, {out['pitch_deg'].size})")
                    out[name] = table
        i += 1
    missing = [n for n in (*keys.values(), *tables.values()) if n not in out]
    if missing:
        raise InputError(f"{path}: not a ROSCO performance file, missing {missing}")
    return out
