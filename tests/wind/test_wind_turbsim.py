"""TurbSim ``.bts`` files: byte layout, round trip, InflowWind conventions and errors."""

import struct
from pathlib import Path

import jax
import numpy as np
import pytest

import jaxrotor  # noqa: F401  (float64)
from jaxrotor._validate import InputError
from jaxrotor.wind import (
    TurbulenceParams,
    TurbulentField,
    generate_turbulence,
    read_bts,
    read_bts_header,
    write_bts,
)


_u = jax.jit(lambda fld, t, y, z: fld.velocity(t, y, z))  # compiled once per shape


@pytest.fixture(scope="module")
def field():
    p = TurbulenceParams(
        12.0, hub_height=84.0, width=84.0, height=84.0, ny=7, nz=7, dt=0.05, duration=120.0, components=3
    )
    return jax.jit(generate_turbulence)(p, jax.random.key(42))


@pytest.fixture(scope="module")
def bts(field, tmp_path_factory):
    path = tmp_path_factory.mktemp("bts") / "turb.bts"
    write_bts(path, field, description="jaxrotor test field")
    return path


def _quantum(data):
    """Half an int16 step per component (the round-trip bound)."""
    span = data.max(axis=(1, 2, 3)) - data.min(axis=(1, 2, 3))
    return 0.5 * span / 65535


def test_round_trip_reproduces_field(field, bts):
    back = read_bts(bts)
    d0, d1 = np.asarray(field.data), np.asarray(back.data)
    assert d1.shape == d0.shape == (3, 2400, 7, 7)
    err = np.abs(d1 - d0).max(axis=(1, 2, 3))
    assert np.all(err <= 1.05 * _quantum(d0) + 1e-6 * np.abs(d0).max()), err
    assert back.periodic and float(back.x_start) == 0.0
    for name in ("dt", "dy", "dz", "y0", "z0", "mean_speed", "reference_height"):
        np.testing.assert_allclose(getattr(back, name), getattr(field, name), rtol=1e-7, err_msg=name)
    # evaluates the same (to quantisation) anywhere, including between grid nodes
    t = np.linspace(0, 119, 37)
    y = np.linspace(-42, 42, 37)
    z = np.linspace(42, 126, 37)
    np.testing.assert_allclose(_u(back, t, y, z), _u(field, t, y, z), atol=2 * _quantum(d0)[0])


def test_header_and_byte_layout(field, bts):
    head = read_bts_header(bts)
    assert (head.id, head.periodic) == (8, True)
    assert (head.nz, head.ny, head.n_tower, head.nt) == (7, 7, 0, 2400)
    assert (head.dz, head.dy, head.dt) == (14.0, 14.0, 0.05)  # float32 read back as decimals
    assert (head.hub_speed, head.hub_height, head.z_bottom) == (12.0, 84.0, 42.0)
    assert head.description == "jaxrotor test field"
    raw = Path(bts).read_bytes()
    assert len(raw) == 70 + len(head.description) + 2 * 3 * 7 * 7 * 2400
    # first sample: point (iy=0, iz=0), components u, v, w interleaved; then iy=1 ...
    ints = np.frombuffer(raw, "<i2", offset=head.header_bytes, count=6)
    d = np.asarray(field.data)
    u00 = (ints[0] - head.offsets[0]) / head.slopes[0]
    v00 = (ints[1] - head.offsets[1]) / head.slopes[1]
    u10 = (ints[3] - head.offsets[0]) / head.slopes[0]
    tol = 2 * _quantum(d)
    assert abs(u00 - d[0, 0, 0, 0]) < tol[0] and abs(v00 - d[1, 0, 0, 0]) < tol[1]
    assert abs(u10 - d[0, 0, 1, 0]) < tol[0]  # y runs fastest, then z


def test_hub_mean_is_uhub(bts):
    fld = read_bts(bts)
    head = read_bts_header(bts)
    t = np.arange(0.0, float(fld.period), float(fld.dt))
    u_hub = _u(fld, t, 0.0, head.hub_height)
    np.testing.assert_allclose(u_hub.mean(), head.hub_speed, rtol=1e-4)
    assert 1.0 < u_hub.std() < 3.0  # class A at 12 m/s: sigma1 = 2.336 m/s


def test_non_periodic_file_uses_inflowwind_start(field, tmp_path):
    f = TurbulentField(field.data[:1], field.dt, field.y0, field.dy, field.z0, field.dz, field.mean_speed)
    path = tmp_path / "np.bts"
    write_bts(path, f)
    head = read_bts_header(path)
    assert head.id == 7 and not head.periodic
    back = read_bts(path)
    assert not back.periodic
    np.testing.assert_allclose(back.x_start, 42.0)  # half the grid width ahead of the rotor
    # at t = 0 the rotor sees the slice at tau = 42 m / 12 m/s = 3.5 s
    np.testing.assert_allclose(_u(back, 0.0, 0.0, 84.0), f.data[0, 70, 3, 3], atol=1e-3)
    np.testing.assert_allclose(back.data[1:], 0.0, atol=1e-12)  # u-only field: v = w = 0


def test_truncated_data_names_file_and_sizes(bts, tmp_path):
    raw = Path(bts).read_bytes()
    cut = tmp_path / "cut.bts"
    cut.write_bytes(raw[:-10])
    with pytest.raises(InputError, match=r"cut\.bts.*truncated data: expected (\d+) bytes.*got (\d+)") as e:
        read_bts(cut)
    assert f"expected {len(raw)} bytes" in str(e.value) and f"got {len(raw) - 10}" in str(e.value)


def test_truncated_header(bts, tmp_path):
    raw = Path(bts).read_bytes()
    cut = tmp_path / "head.bts"
    cut.write_bytes(raw[:30])
    with pytest.raises(InputError, match=r"head\.bts.*truncated header: expected at least 70 bytes, got 30"):
        read_bts(cut)
    cut.write_bytes(raw[:75])  # description cut short
    with pytest.raises(InputError, match=r"truncated header: expected 89 bytes"):
        read_bts_header(cut)


def test_trailing_bytes(bts, tmp_path):
    extra = tmp_path / "extra.bts"
    extra.write_bytes(Path(bts).read_bytes() + b"\0\0")
    with pytest.raises(InputError, match="unexpected trailing bytes"):
        read_bts(extra)


def _patched(bts, tmp_path, fmt, offset, value):
    raw = bytearray(Path(bts).read_bytes())
    struct.pack_into(fmt, raw, offset, value)
    path = tmp_path / "patched.bts"
    path.write_bytes(bytes(raw))
    return path


def test_wrong_id(bts, tmp_path):
    path = _patched(bts, tmp_path, "<h", 0, -99)  # a Bladed .wnd starts with -99
    with pytest.raises(InputError, match=r"ID: expected 7 \(non-periodic\) or 8 \(periodic\).*got -99"):
        read_bts(path)


@pytest.mark.parametrize(
    "fmt, offset, value, message",
    [
        ("<i", 2, 0, "nz: must be >= 2, got 0"),
        ("<i", 6, -3, "ny: must be >= 2, got -3"),
        ("<i", 10, -1, "ntwr: must be >= 0, got -1"),
        ("<i", 14, 1, "nt: must be >= 2, got 1"),
        ("<f", 18, 0.0, "dz: must be finite and > 0"),
        ("<f", 26, -0.05, "dt: must be finite and > 0"),
        ("<f", 30, float("nan"), "uhub: must be finite and > 0"),
        ("<f", 42, 0.0, "Vslope_u: must be finite and non-zero"),
    ],
)
def test_bad_header_values(bts, tmp_path, fmt, offset, value, message):
    path = _patched(bts, tmp_path, fmt, offset, value)
    with pytest.raises(InputError, match=message):
        read_bts(path)


def test_write_rejects_uncentred_grid(field, tmp_path):
    f = TurbulentField(field.data, field.dt, 0.0, field.dy, field.z0, field.dz, field.mean_speed)
    with pytest.raises(InputError, match="write_bts.field.y0"):
        write_bts(tmp_path / "x.bts", f)
