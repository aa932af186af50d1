"""Reading and writing result files (CSV, netCDF, ROSCO performance tables and ``DISCON.IN``)."""

from ..control import read_rosco_performance  # ROSCO's files are read beside its DISCON.IN
from ._discon import discon_values, set_discon_fields, write_discon
from ._performance import (
    surface_to_dataset,
    write_surface_csv,
    write_rosco_performance,
)

__all__ = ["discon_values", "read_rosco_performance", "set_discon_fields", "surface_to_dataset", "write_discon",
           "write_surface_csv", "write_rosco_performance"]
