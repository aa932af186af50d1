"""Rotor performance tables on disk: CSV, netCDF (via xarray) and ROSCO's ``Cp_Ct_Cq.txt``.

ROSCO's format (``ROSCO_toolbox.utilities.write_rotor_performance``; read by its
``load_from_txt``, which looks for the keywords ``Pitch angle``, ``TSR``, ``Wind speed``,
``Power``, ``Thrust`` and ``Torque``): pitch in degrees across the columns, TSR down
the rows, one wind speed, then the Cp, Ct and Cq matrices (rows = TSR). ROSCO's controller
reads the pitch and TSR vectors into a 1024-character line (``ParseDbAry``): they are
written with 6 significant digits, and a vector that still does not fit is refused.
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


#: the longest line ROSCO's controller reads for a vector (``ROSCO_Helpers.f90``,
#: ``ParseDbAry``: ``CHARACTER(1024) :: Line``)
ROSCO_LINE_LENGTH = 1024


def _vector_row(values, name: str, path: Path) -> str:
    line = "   ".join(f"{v:.6g}" for v in values) + "   \n"
    if len(line) > ROSCO_LINE_LENGTH:
        raise InputError(f"{path}: the {name} vector of {len(values)} entries takes {len(line)} characters, more than "
                         f"the {ROSCO_LINE_LENGTH} ROSCO's controller reads: use a coarser grid")
    return line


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
        f.write(_vector_row(np.degrees(np.asarray(surface.pitch)), "pitch", path))
        f.write(f"# TSR vector, {surface.tsr.shape[0]} entries - y axis (matrix rows) (-)\n")
        f.write(_vector_row(np.asarray(surface.tsr), "TSR", path))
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
