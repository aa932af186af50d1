"""Wind input: uniform, sheared and turbulent wind fields, TurbSim ``.bts`` I/O and an
IEC Kaimal turbulence generator.

Every field implements :class:`AbstractWindField`: ``velocity(t, y, z)`` (longitudinal
speed, m/s; ``t`` s, ``y`` lateral m, ``z`` height above ground m; broadcasting, jit-,
vmap- and grad-safe), ``velocity_uvw(t, y, z, *, x=0.0)`` (the three components at
downwind position ``x`` from the tower axis, m: only a turbulent field's frozen turbulence
depends on it) and ``mean_hub_speed()`` (the field's stated mean at hub height, m/s).
"""

from ._fields import (
    AbstractWindField,
    PowerLawShear,
    ShiftedWind,
    SteadyWind,
    TurbulentField,
    WindTimeSeries,
)
from ._turbsim import BtsHeader, read_bts, read_bts_header, write_bts
from ._turbulence import (
    IEC_REFERENCE_INTENSITY,
    TurbulenceParams,
    generate_turbulence,
    iec_coherence,
    kaimal_spectrum,
)

__all__ = [
    "AbstractWindField",
    "BtsHeader",
    "IEC_REFERENCE_INTENSITY",
    "PowerLawShear",
    "ShiftedWind",
    "SteadyWind",
    "TurbulenceParams",
    "TurbulentField",
    "WindTimeSeries",
    "generate_turbulence",
    "iec_coherence",
    "kaimal_spectrum",
    "read_bts",
    "read_bts_header",
    "write_bts",
]
