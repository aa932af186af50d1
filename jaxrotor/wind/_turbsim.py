r"""Read and write TurbSim full-field binary files (``.bts``, InflowWind ``WindType = 3``).

Layout (little-endian; TurbSim User's Guide v2, Annex D; OpenFAST InflowWind
``IfW_TSFFWind.f90`` / ``InflowWind_IO.f90``)::

    int16    ID          7: not periodic, 8: periodic in time
    int32    nz, ny      grid points vertically, laterally
    int32    ntwr        tower points (below the grid, on the tower axis)
    int32    nt          time steps
    float32  dz, dy, dt  grid spacings (m) and time step (s)
    float32  uhub        mean hub-height wind speed (m/s); InflowWind's advection speed
    float32  zhub        hub (reference) height (m)
    float32  zbottom     height of the lowest grid row (m)
    float32  Vslope_u, Voffset_u, Vslope_v, Voffset_v, Vslope_w, Voffset_w
    int32    nchar       length of the description
    byte     description[nchar]   (ASCII)
    int16    data: for it < nt: { for iz < nz: for iy < ny: (u, v, w) ;
                                  for itwr < ntwr: (u, v, w) }

Velocity = (int16 - ``Voffset``) / ``Vslope`` (m/s). Header size 70 + ``nchar`` bytes, data
$2 \cdot 3 \cdot (n_z n_y + n_{twr})\, n_t$ bytes. Grid:
$y_j = -(n_y - 1)\, dy / 2 + j\, dy$, $z_k = z_{bottom} + k\, dz$. Tower points are checked
for size and skipped (not used by :class:`TurbulentField`). Header reals are float32; they are read as the shortest decimal
that rounds to the stored value (``dt = 0.05`` reads back as 0.05).

Note: InflowWind reads ID 7 as non-periodic and 8 as periodic ("the number 7 is used for
non-periodic wind files; 8 is periodic wind", ``IfW_TSFFWind.f90``).
"""

from __future__ import annotations

import os
import struct
from typing import NamedTuple

import numpy as np

from .. import _validate as check
from ._fields import TurbulentField

_HEAD = struct.Struct("<h4i6f6fi")  # 70 bytes: ID, nz, ny, ntwr, nt, 6 reals, 6 scalings, nchar
_ID_NONPERIODIC = 7
_ID_PERIODIC = 8
_INT16_MIN = -32768
_INT16_RANGE = 65535


class BtsHeader(NamedTuple):
    """Header of a ``.bts`` file (SI units; the module docstring has the layout).

    Attributes:
        id: the file ID, 7 (not periodic) or 8 (periodic).
        periodic: ``id == 8``.
        nz: grid points vertically.
        ny: grid points laterally.
        n_tower: tower points below the grid (``ntwr``).
        nt: time steps.
        dz: vertical grid spacing, m.
        dy: lateral grid spacing, m.
        dt: time step, s.
        hub_speed: mean hub-height wind speed ``uhub``, m/s.
        hub_height: hub (reference) height ``zhub``, m.
        z_bottom: height of the lowest grid row, m.
        slopes: ``(Vslope_u, Vslope_v, Vslope_w)``.
        offsets: ``(Voffset_u, Voffset_v, Voffset_w)``.
        description: the file's description text.
    """

    id: int
    periodic: bool
    nz: int
    ny: int
    n_tower: int
    nt: int
    dz: float
    dy: float
    dt: float
    hub_speed: float
    hub_height: float
    z_bottom: float
    slopes: tuple[float, float, float]
    offsets: tuple[float, float, float]
    description: str

    @property
    def header_bytes(self) -> int:
        """Size of the header, bytes: 70 + ``nchar``."""
        return _HEAD.size + len(self.description.encode("latin-1"))

    @property
    def data_bytes(self) -> int:
        """Size of the velocity data, bytes."""
        return 2 * 3 * (self.nz * self.ny + self.n_tower) * self.nt


def _float32_decimal(x: float) -> float:
    """The shortest decimal that rounds to float32 ``x`` (``dt`` stored as float32 0.05
    reads back as 0.05, not 0.0500000007)."""
    return float(str(np.float32(x)))


def _bad(path, what: str) -> check.InputError:
    return check.InputError(f"TurbSim file {os.fspath(path)!r}: {what}")


def _parse_header(path, raw: bytes) -> BtsHeader:
    if len(raw) < _HEAD.size:
        raise _bad(path, f"truncated header: expected at least {_HEAD.size} bytes, got {len(raw)}")
    (ident, nz, ny, ntwr, nt, dz, dy, dt, uhub, zhub, zbot, s_u, o_u, s_v, o_v, s_w, o_w, nchar) = (
        _HEAD.unpack_from(raw, 0)
    )
    if ident not in (_ID_NONPERIODIC, _ID_PERIODIC):
        raise _bad(
            path,
            f"ID: expected {_ID_NONPERIODIC} (non-periodic) or {_ID_PERIODIC} (periodic) TurbSim "
            f"full-field identifier, got {ident} (not a TurbSim .bts file? Bladed .wnd files "
            "start with -99)",
        )
    for name, n in (("nz", nz), ("ny", ny), ("nt", nt)):
        if n < 2:
            raise _bad(path, f"{name}: must be >= 2, got {n}")
    if ntwr < 0:
        raise _bad(path, f"ntwr: must be >= 0, got {ntwr}")
    for name, v in (("dz", dz), ("dy", dy), ("dt", dt), ("uhub", uhub)):
        if not (np.isfinite(v) and v > 0):
            raise _bad(path, f"{name}: must be finite and > 0, got {v!r}")
    for name, v in (("zhub", zhub), ("zbottom", zbot)):
        if not np.isfinite(v):
            raise _bad(path, f"{name}: must be finite, got {v!r}")
    for name, v in (("Vslope_u", s_u), ("Vslope_v", s_v), ("Vslope_w", s_w)):
        if not (np.isfinite(v) and v != 0):
            raise _bad(path, f"{name}: must be finite and non-zero, got {v!r}")
    for name, v in (("Voffset_u", o_u), ("Voffset_v", o_v), ("Voffset_w", o_w)):
        if not np.isfinite(v):
            raise _bad(path, f"{name}: must be finite, got {v!r}")
    if nchar < 0:
        raise _bad(path, f"nchar: must be >= 0, got {nchar}")
    if len(raw) < _HEAD.size + nchar:
        raise _bad(
            path,
            f"truncated header: expected {_HEAD.size + nchar} bytes (70 + nchar = {nchar} "
            f"description bytes), got {len(raw)}",
        )
    desc = raw[_HEAD.size : _HEAD.size + nchar].decode("latin-1")
    r = _float32_decimal
    return BtsHeader(
        ident, ident == _ID_PERIODIC, nz, ny, ntwr, nt, r(dz), r(dy), r(dt), r(uhub), r(zhub),
        r(zbot), (float(s_u), float(s_v), float(s_w)), (float(o_u), float(o_v), float(o_w)), desc,
    )


def read_bts_header(path: str | os.PathLike) -> BtsHeader:
    """Read and check only the header of a TurbSim ``.bts`` file.

    Args:
        path: the file.

    Returns:
        The :class:`BtsHeader`.

    Raises:
        InputError: the header is truncated or holds an invalid value (message names the
            file and the field); FileNotFoundError when the file does not exist.
    """
    with open(path, "rb") as fh:
        raw = fh.read(_HEAD.size)
        if len(raw) == _HEAD.size:
            nchar = struct.unpack_from("<i", raw, _HEAD.size - 4)[0]
            if nchar > 0:
                raw += fh.read(nchar)
    return _parse_header(path, raw)


def read_bts(path: str | os.PathLike, *, outside: str = "clamp") -> TurbulentField:
    """Read a TurbSim full-field ``.bts`` file as a :class:`TurbulentField`.

    The field holds ``(u, v, w)`` (``c = 3``) on the ``ny`` x ``nz`` grid,
    ``mean_speed = uhub``, ``reference_height = zhub``, ``periodic = (ID == 8)`` and
    InflowWind's start position (``x_start`` 0 if periodic, half the grid width if not).

    Args:
        path: the file.
        outside: out-of-grid behaviour passed to :class:`TurbulentField`.

    Returns:
        The :class:`TurbulentField`.

    Raises:
        InputError: a missing file, truncated file (expected vs actual bytes), trailing
            bytes, wrong ID, non-positive sizes or spacings; the message names the file.
    """
    if not os.path.isfile(path):
        raise _bad(path, "file not found")
    with open(path, "rb") as fh:
        raw = fh.read()
    head = _parse_header(path, raw)
    start = head.header_bytes
    have = len(raw) - start
    if have != head.data_bytes:
        what = "truncated data" if have < head.data_bytes else "unexpected trailing bytes"
        raise _bad(
            path,
            f"{what}: expected {start + head.data_bytes} bytes in all ({start} header + "
            f"{head.data_bytes} data for nt={head.nt}, nz={head.nz}, ny={head.ny}, "
            f"ntwr={head.n_tower}), got {len(raw)}",
        )
    per_step = head.nz * head.ny + head.n_tower
    ints = np.frombuffer(raw, dtype="<i2", count=3 * per_step * head.nt, offset=start)
    ints = ints.reshape(head.nt, per_step, 3)[:, : head.nz * head.ny, :]
    grid = ints.reshape(head.nt, head.nz, head.ny, 3).astype(np.float64)
    slope = np.asarray(head.slopes, dtype=np.float64)
    offset = np.asarray(head.offsets, dtype=np.float64)
    vel = (grid - offset) / slope  # (nt, nz, ny, 3)
    data = np.transpose(vel, (3, 0, 2, 1))  # (3, nt, ny, nz)
    return TurbulentField(
        data,
        head.dt,
        -0.5 * (head.ny - 1) * head.dy,
        head.dy,
        head.z_bottom,
        head.dz,
        head.hub_speed,
        reference_height=head.hub_height,
        periodic=head.periodic,
        outside=outside,
    )


def write_bts(
    path: str | os.PathLike,
    field: TurbulentField,
    *,
    description: str = "Written by jaxrotor.wind.write_bts",
) -> None:
    r"""Write a :class:`TurbulentField` as a TurbSim ``.bts`` file (no tower points).

    Each component is quantised to int16 over its own range, as TurbSim does:
    ``Vslope`` $= 65535 / (\max - \min)$, ``Voffset`` $= -32768 -$ ``Vslope`` $\min$; a
    constant component gets ``Vslope = 1``. The round-trip error is at most
    $(\max - \min)/131070$ per component, plus float32 rounding of the header values. A
    ``u``-only field is written with $v = w = 0$. ID is 8 for a periodic field, 7
    otherwise; ``uhub`` is ``field.mean_speed`` and ``zhub`` ``field.reference_height``.
    The grid must be centred laterally ($y_0 = -(n_y - 1)\, dy / 2$), as the format
    implies.

    Args:
        path: the file to write.
        field: the field (concrete values, one field, not a batch).
        description: the description text (latin-1).

    Raises:
        InputError: the field holds tracers or a batch, or its grid is not centred
            laterally.
    """
    if not check.is_concrete(field):
        raise check.InputError("write_bts.field: must hold concrete values (call outside jit)")
    data = np.asarray(field.data, dtype=np.float64)
    if data.ndim != 4:
        raise check.InputError(
            f"write_bts.field: data must have shape (c, nt, ny, nz), got {data.shape} "
            "(write one field of a batch at a time)"
        )
    nc, nt, ny, nz = data.shape
    if nc == 1:
        data = np.concatenate([data, np.zeros((2, nt, ny, nz))], axis=0)
    dy = float(field.dy)
    y0 = float(field.y0)
    if not np.isclose(y0, -0.5 * (ny - 1) * dy, rtol=1e-9, atol=1e-9 * max(1.0, dy)):
        raise check.InputError(
            f"write_bts.field.y0: a .bts grid is centred on y = 0, so y0 must be "
            f"-(ny-1) dy/2 = {-0.5 * (ny - 1) * dy!r}, got {y0!r}"
        )
    desc = description.encode("latin-1")
    slopes = np.empty(3)
    offsets = np.empty(3)
    ints = np.empty((3, nt, ny, nz), dtype="<i2")
    for k in range(3):
        lo, hi = float(data[k].min()), float(data[k].max())
        s = np.float32(_INT16_RANGE / (hi - lo)) if hi > lo else np.float32(1.0)
        o = np.float32(_INT16_MIN - float(s) * lo)
        slopes[k], offsets[k] = s, o
        q = np.rint(data[k] * float(s) + float(o))
        ints[k] = np.clip(q, _INT16_MIN, _INT16_MIN + _INT16_RANGE).astype("<i2")
    ident = _ID_PERIODIC if field.periodic else _ID_NONPERIODIC
    head = _HEAD.pack(
        ident, nz, ny, 0, nt,
        float(field.dz), dy, float(field.dt), float(field.mean_speed),
        float(field.reference_height), float(field.z0),
        slopes[0], offsets[0], slopes[1], offsets[1], slopes[2], offsets[2],
        len(desc),
    )
    body = np.transpose(ints, (1, 3, 2, 0))  # (nt, nz, ny, 3): components fastest, then y, z
    with open(path, "wb") as fh:
        fh.write(head)
        fh.write(desc)
        fh.write(np.ascontiguousarray(body).tobytes())
