"""Reading and writing result files (CSV, netCDF, ROSCO performance tables)."""

from ..control import read_rosco_performance  # ROSCO's files are read beside its DISCON.IN
from ._performance import (
    surface_to_dataset,
    write_surface_csv,
    write_rosco_performance,
)

__all__ = ["read_rosco_performance", "surface_to_dataset", "write_surface_csv", "write_rosco_performance"]
